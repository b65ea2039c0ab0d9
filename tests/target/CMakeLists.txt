# tests/target: checks that only make sense on the Cortex-M7 (QEMU mps2-an500):
# the runtime itself, the poison allocator, and the fabric firmware image.

# Host side: the recorder of the fabric references, and a check that the host
# still reproduces the recorded references (so they never go stale silently).
# Two fabrics: the Panda layer-1 fabric and the full three-layer cubby fabric.
# One library holds the (template-heavy) control cycle; everything else calls it.
if(TARGET loom::panda)
  add_library(loom_firmware_cycle STATIC fabric/control_cycle.cpp)
  target_link_libraries(loom_firmware_cycle PUBLIC loom::panda loom_firmware_flags)
  target_include_directories(loom_firmware_cycle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fabric)
endif()

if(NOT LOOM_BARE_METAL)
  if(TARGET loom::panda)
    if(NOT LOOM_SCALAR_FLOAT)
      # Developer tools, built by name (`cmake --build build --target ...`): the
      # recorder when a reference is re-recorded, the counter by scripts/measure-target.
      add_executable(record_fabric_reference EXCLUDE_FROM_ALL fabric/record_reference.cpp)
      target_link_libraries(record_fabric_reference PRIVATE loom_firmware_cycle)
      loom_add_doctest(test_target_fabric_reference_on_host SOURCES fabric/reference_host_test.cpp
                       LIBS loom_firmware_cycle)
    endif()
    # The same control cycle for instruction counting under qemu-aarch64.
    add_executable(fabric_cycle_count EXCLUDE_FROM_ALL fabric/cycle_count_main.cpp)
    target_link_libraries(fabric_cycle_count PRIVATE loom_firmware_cycle)
  endif()
  return()
endif()

loom_add_doctest(test_target_runtime SOURCES target_runtime_test.cpp LABELS portable target TIMEOUT 120)

# The poison allocator works: images that allocate (operator new, malloc,
# newlib-internal _malloc_r, stdio buffers) fail to link naming the poison
# symbol, and a control image without heap use links. The probes are not part
# of `all`; the test builds them (serialised: it runs the build tool).
set(LOOM_POISON_PROBES operator_new malloc newlib_internal stdio)
loom_target_image(poison_probe_clean SOURCES poison/clean_probe.cpp)
set(allocating_targets)
foreach(probe IN LISTS LOOM_POISON_PROBES)
  loom_target_image(poison_probe_${probe} SOURCES poison/${probe}_probe.cpp)
  set_target_properties(poison_probe_${probe} PROPERTIES EXCLUDE_FROM_ALL ON)
  list(APPEND allocating_targets poison_probe_${probe})
endforeach()
add_test(NAME test_target_poison_allocator
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DCLEAN=poison_probe_clean
                 "-DALLOCATING=${allocating_targets}" -P ${CMAKE_CURRENT_SOURCE_DIR}/poison/check_poison.cmake)
set_tests_properties(test_target_poison_allocator PROPERTIES LABELS "target" RESOURCE_LOCK loom_build_tree
                                                              TIMEOUT 300)
# The control image also runs on the board (it must exit 0).
add_test(NAME test_target_poison_clean_image_runs COMMAND poison_probe_clean)
set_tests_properties(test_target_poison_clean_image_runs PROPERTIES LABELS "target" TIMEOUT 60)

# The Panda fabrics on the target (needs robots/panda), each as a replay of
# the host-recorded run compared with the host's accelerations, and a
# closed-loop image that scripts/measure-target sizes and counts:
#   fabric_*  the layer-1 fabric (kept: cheap, and the goal of 10 % of a
#             cycle is stated for it),
#   cubby_*   the full three-layer cubby fabric the controller runs.
if(TARGET loom::panda)
  # loom_fabric_images(prefix reference.bin test_suffix [definitions...])
  function(loom_fabric_images prefix reference test_suffix)
    set(ref ${CMAKE_CURRENT_SOURCE_DIR}/fabric/${reference})
    loom_target_image(${prefix}_compare_image SOURCES fabric/compare_image.cpp LIBS loom_firmware_cycle)
    target_compile_definitions(${prefix}_compare_image PRIVATE LOOM_REFERENCE_FILE="${ref}" ${ARGN})
    # The reference is .incbin'd: rebuild when it changes (per target: both images share the source).
    set_property(TARGET ${prefix}_compare_image APPEND PROPERTY LINK_DEPENDS ${ref})
    set_property(SOURCE fabric/compare_image.cpp APPEND PROPERTY OBJECT_DEPENDS ${ref})
    add_test(NAME test_target_${test_suffix}matches_host_reference COMMAND ${prefix}_compare_image)
    set_tests_properties(test_target_${test_suffix}matches_host_reference PROPERTIES LABELS "target" TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL|fault")

    loom_target_image(${prefix}_cycle_image SOURCES fabric/cycle_image.cpp LIBS loom_firmware_cycle)
    target_compile_definitions(${prefix}_cycle_image PRIVATE ${ARGN})
    # Deterministic instruction counting needs -icount: run through the runner directly.
    add_test(NAME test_target_${test_suffix}closed_loop_stack_and_instructions
             COMMAND ${LOOM_TARGET_RUNNER} --icount $<TARGET_FILE:${prefix}_cycle_image>)
    set_tests_properties(test_target_${test_suffix}closed_loop_stack_and_instructions PROPERTIES LABELS "target"
                         TIMEOUT 300 PASS_REGULAR_EXPRESSION "icount_mode 1.*PASS" FAIL_REGULAR_EXPRESSION "FAIL|fault")
  endfunction()
  loom_fabric_images(fabric panda_layer1_reference.bin fabric_)
  loom_fabric_images(cubby panda_cubby_reference.bin cubby_fabric_ LOOM_FABRIC_CUBBY=1)
endif()
