# What a bare-metal Cortex-M7 image needs (QEMU mps2-an500): startup and vector
# table, linker script, semihosting I/O and exit codes, and one of two heaps:
#   loom_target_test_runtime      newlib's malloc over a real heap (doctest
#                                 programs: doctest itself allocates)
#   loom_target_firmware_runtime  the poison allocator (firmware images: any heap
#                                 use fails the link, naming
#                                 loom_heap_use_is_forbidden_in_firmware)
# Added by tests/support/CMakeLists.txt when LOOM_BARE_METAL is ON.
#
# The bare-metal package (cmake --install of a cortex-m7 or cortex-m4f build)
# carries two of these parts for a user's own images (examples/bare_metal_cycle):
#   loom::no_heap     the poison allocator: for any arm-none-eabi (newlib) image
#   loom::mps2_an500  the board runtime: startup, linker script, semihosting and
#                     the stack and instruction meters (loom/target/*.hpp); with
#                     lib/loom/mps2-an500/run-qemu to run an image.
# Both are object libraries: an image that links them gets their objects.
# loom::mps2_an500 is for QEMU's board model only (its memory map, semihosting
# for output and the exit code); firmware for real hardware brings its vendor's
# startup and linker script instead and keeps loom::no_heap.
set(LOOM_TARGET_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run-qemu CACHE INTERNAL "runs an image on QEMU mps2-an500")
set(LOOM_TARGET_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld
    CACHE INTERNAL "linker script of the bare-metal images")
set(board_dir lib/loom/mps2-an500)

add_library(loom_target_base OBJECT startup.cpp semihosting.cpp syscalls.cpp stack_paint.cpp
                                    instruction_counter.cpp)
add_library(loom::mps2_an500 ALIAS loom_target_base)
set_target_properties(loom_target_base PROPERTIES EXPORT_NAME mps2_an500)
target_include_directories(loom_target_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_options(loom_target_base INTERFACE
  $<BUILD_INTERFACE:-T${LOOM_TARGET_LINKER_SCRIPT}>
  $<INSTALL_INTERFACE:-T$<INSTALL_PREFIX>/${board_dir}/mps2-an500.ld>)
add_library(loom_target_heap_objects OBJECT heap.cpp)
add_library(loom_target_poison_objects OBJECT poison.cpp)
add_library(loom::no_heap ALIAS loom_target_poison_objects)
set_target_properties(loom_target_poison_objects PROPERTIES EXPORT_NAME no_heap)
install(TARGETS loom_target_base loom_target_poison_objects EXPORT loomTargets
        OBJECTS DESTINATION ${board_dir}/objects)
install(FILES ${LOOM_TARGET_LINKER_SCRIPT} DESTINATION ${board_dir})
install(PROGRAMS ${LOOM_TARGET_RUNNER} DESTINATION ${board_dir})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)

file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/maps)
foreach(kind test firmware)
  add_library(loom_target_${kind}_runtime INTERFACE)
  target_include_directories(loom_target_${kind}_runtime INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_sources(loom_target_${kind}_runtime INTERFACE $<TARGET_OBJECTS:loom_target_base>)
  target_link_options(loom_target_${kind}_runtime INTERFACE -T${LOOM_TARGET_LINKER_SCRIPT}
                      -Wl,-Map=${CMAKE_BINARY_DIR}/maps/$<TARGET_PROPERTY:NAME>.map)
  set_property(TARGET loom_target_${kind}_runtime APPEND PROPERTY INTERFACE_LINK_DEPENDS
                                                                   ${LOOM_TARGET_LINKER_SCRIPT})
endforeach()
target_sources(loom_target_test_runtime INTERFACE $<TARGET_OBJECTS:loom_target_heap_objects>)
# doctest prints doubles through newlib's printf family: nano.specs leaves the
# float formatter out unless asked for.
target_link_options(loom_target_test_runtime INTERFACE -u _printf_float)
target_sources(loom_target_firmware_runtime INTERFACE $<TARGET_OBJECTS:loom_target_poison_objects>)

# loom_target_image(name SOURCES ... [LIBS ...]): a firmware image (ELF) with
# the poison allocator, a link map, and a size report after the build.
function(loom_target_image name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX .elf)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} loom_target_firmware_runtime loom_firmware_flags)
  add_custom_command(TARGET ${name} POST_BUILD COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}> VERBATIM)
endfunction()
