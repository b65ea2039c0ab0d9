# examples/ built as a user builds them: each is its own CMake project that
# finds loom with find_package(loom) in a scratch install of this build
# (test_examples_install, the fixture the others need), is configured and
# built there, and runs; each example checks its own result (exit status).
#   host builds:        fabric_host, custom_controller
#   bare-metal builds:  bare_metal_cycle, cross-built with the same toolchain
#                       and run on QEMU mps2-an500 by the installed runner
# The sanitizer, float and aarch64 builds leave them to these.
if(LOOM_SANITIZE OR LOOM_CORE_ONLY OR (CMAKE_CROSSCOMPILING AND NOT LOOM_BARE_METAL))
  return()
endif()
set(prefix ${CMAKE_BINARY_DIR}/examples-install)
add_test(NAME test_examples_install
         COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${prefix})
set_tests_properties(test_examples_install PROPERTIES FIXTURES_SETUP loom_examples_install TIMEOUT 300
                     LABELS examples)

# loom_example_test(name program runner [configure args...])
function(loom_example_test name program runner)
  add_test(NAME test_example_${name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/example_test.sh ${CMAKE_COMMAND} ${CMAKE_GENERATOR}
                   ${PROJECT_SOURCE_DIR}/examples/${name} ${CMAKE_BINARY_DIR}/examples/${name} ${prefix}
                   ${runner} ${program} ${ARGN})
  set_tests_properties(test_example_${name} PROPERTIES FIXTURES_REQUIRED loom_examples_install TIMEOUT 600
                       LABELS examples)
endfunction()

if(LOOM_BARE_METAL)
  set(fpu OFF)
  if(LOOM_SINGLE_PRECISION_FPU)
    set(fpu ON)
  endif()
  loom_example_test(bare_metal_cycle bare_metal_cycle.elf ${prefix}/lib/loom/mps2-an500/run-qemu
                    -DCMAKE_TOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE} -DLOOM_SINGLE_PRECISION_FPU=${fpu})
  set_tests_properties(test_example_bare_metal_cycle PROPERTIES PASS_REGULAR_EXPRESSION "PASS"
                       FAIL_REGULAR_EXPRESSION "FAIL|fault")
else()
  loom_example_test(fabric_host fabric_host -)
  loom_example_test(custom_controller custom_controller -)
endif()
