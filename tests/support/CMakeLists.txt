# Test support: doctest main, helpers, and the allocation counter.
add_library(loom_test_support INTERFACE)
target_include_directories(loom_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(loom_test_support INTERFACE loom_doctest_headers Eigen3::Eigen)
target_compile_definitions(loom_test_support INTERFACE
  LOOM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" $<$<BOOL:${LOOM_SCALAR_FLOAT}>:LOOM_SCALAR_FLOAT=1>)
# Sanitizer and emulated builds run long sampled checks at a tenth of their
# length (loom/test/effort.hpp); the native builds run them in full.
if(LOOM_SANITIZE OR CMAKE_CROSSCOMPILING)
  target_compile_definitions(loom_test_support INTERFACE LOOM_TEST_REDUCED_EFFORT=1)
endif()

if(LOOM_BARE_METAL)
  # Startup, linker script, semihosting and heap/poison runtimes of the images.
  add_subdirectory(${PROJECT_SOURCE_DIR}/toolchains/cortex-m7 ${CMAKE_BINARY_DIR}/target-runtime)
endif()

# One precompiled header (Eigen, doctest and the standard headers every test
# parses) built once and reused by each test (loom_add_doctest). GCC checks
# that a test's options match the header's and otherwise reads the headers as
# text, so a test with other flags builds the same, only without the saving.
if(LOOM_PRECOMPILE_TEST_HEADERS AND NOT LOOM_BARE_METAL)
  add_library(loom_test_pch OBJECT test_pch.cpp)
  target_link_libraries(loom_test_pch PRIVATE loom_test_support loom_firmware_flags)
  target_precompile_headers(loom_test_pch PRIVATE
    <Eigen/Core> <Eigen/LU> <Eigen/Cholesky> <doctest/doctest.h>
    <algorithm> <array> <cmath> <cstdint> <cstdio> <cstring> <string> <vector>)
endif()

add_library(loom_doctest_main STATIC doctest_main.cpp)
target_link_libraries(loom_doctest_main PUBLIC loom_doctest_headers)

if(NOT LOOM_BARE_METAL AND NOT LOOM_SANITIZE)
  # Replaces malloc/calloc/realloc/free and every operator new/delete in the
  # test binary that links it, counting calls. Not under ASan, which owns malloc.
  add_library(loom_alloc_counter STATIC alloc_counter.cpp)
  target_include_directories(loom_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  set(LOOM_HAVE_ALLOC_COUNTER ON CACHE INTERNAL "")
else()
  set(LOOM_HAVE_ALLOC_COUNTER OFF CACHE INTERNAL "")
endif()
