# loom: geometric fabrics as allocation-free robot firmware.
cmake_minimum_required(VERSION 3.25)
project(loom VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Programs land in <build>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(LOOM_SCALAR_FLOAT "loom::Scalar is float instead of double" OFF)
option(LOOM_BARE_METAL "Build only the freestanding firmware parts (Cortex-M)" OFF)
option(LOOM_BUILD_TESTS "Build the test suite" ON)
option(LOOM_BUILD_BENCHMARKS "Build tests/bench (needs Google Benchmark)" ON)
option(LOOM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LOOM_CORE_ONLY "Build only core/, robots/ and their tests (float check build)" OFF)
option(LOOM_PRECOMPILE_TEST_HEADERS "Host and aarch64 tests share one precompiled header (Eigen, doctest, std)" ON)
set(LOOM_TEST_LABELS_NOT_BUILT "" CACHE STRING
  "Test labels whose tests are not built (;-list; \"sim\": every test of the host-side simulator, tests/sim). Presets asan: experiment;campaign, aarch64: experiment;campaign;sim")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LoomHelpers)
include(LoomHostLibraries)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(LOOM_SANITIZE)
  # vptr checks need RTTI, which the firmware parts are built without.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# loom::firmware_flags: the flags loom's firmware parts (core, robots, the
# freestanding platform, the controller) are compiled with -- no exceptions, no
# RTTI, and the warnings that catch lossy conversions. Each library links it
# PRIVATE, so a program that uses loom keeps its own flags (exceptions, RTTI,
# host libraries); a firmware target opts in by linking loom::firmware_flags,
# and so do loom's own tests (loom_add_doctest), which compile the headers
# under the same flags. LOOM_SCALAR_FLOAT is not a flag but the definition of
# loom::Scalar: it stays on the libraries' public interface
# (loom_firmware_library), so every user of the headers sees the same Scalar.
add_library(loom_firmware_flags INTERFACE)
add_library(loom::firmware_flags ALIAS loom_firmware_flags)
set_target_properties(loom_firmware_flags PROPERTIES EXPORT_NAME firmware_flags)
target_compile_options(loom_firmware_flags INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
install(TARGETS loom_firmware_flags EXPORT loomTargets)

if(NOT LOOM_BARE_METAL AND NOT LOOM_CORE_ONLY)
  loom_host_libraries()  # loom::cli11, loom::json: the host programs' command lines and JSON
endif()

loom_add_layer(core)
loom_add_layer(robots)
if(NOT LOOM_CORE_ONLY)
  loom_add_layer(platform)
  if(NOT LOOM_BARE_METAL)
    loom_add_layer(sim)
  endif()
endif()

if(LOOM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package config: find_package(loom) gives loom::core, loom::panda, ... and
# loom::firmware_flags (opt-in); a bare-metal build's package adds
# loom::no_heap and loom::mps2_an500 (toolchains/cortex-m7). examples/ shows each.
include(CMakePackageConfigHelpers)
install(EXPORT loomTargets NAMESPACE loom:: DESTINATION lib/cmake/loom)
configure_package_config_file(cmake/loomConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/loomConfig.cmake INSTALL_DESTINATION lib/cmake/loom)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/loomConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/loomConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/loomConfigVersion.cmake DESTINATION lib/cmake/loom)
