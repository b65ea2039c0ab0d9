# The numbers in docs/results: each page that has deterministic rows (instruction
# counts, lockstep experiments, the fault table) is regenerated from its commands
# and compared with the committed file (scripts/report --check PAGE); a page that
# differs fails with the diff and the command that regenerates it. Host release
# build only: the committed numbers are of that build.
find_program(LOOM_PYTHON3 python3)
if(LOOM_PYTHON3 AND NOT CMAKE_CROSSCOMPILING AND NOT LOOM_BARE_METAL AND NOT LOOM_SANITIZE AND NOT LOOM_CORE_ONLY)
  # No issue numbers anywhere in the tree: history belongs to git log and CHANGELOG.md.
  add_test(NAME test_docs_no_issue_numbers COMMAND ${LOOM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/no_issue_numbers.py
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_docs_no_issue_numbers PROPERTIES TIMEOUT 60)
endif()
if(NOT LOOM_PYTHON3 OR LOOM_BARE_METAL OR CMAKE_CROSSCOMPILING OR LOOM_SANITIZE OR LOOM_CORE_ONLY
   OR NOT CMAKE_BUILD_TYPE STREQUAL "Release" OR NOT LOOM_BUILD_BENCHMARKS)
  return()
endif()
execute_process(COMMAND ${LOOM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/report --list
                OUTPUT_VARIABLE pages RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(WARNING "loom: scripts/report --list failed; the docs/results checks are not registered")
  return()
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/lib/report_pages)
add_test(NAME test_docs_results_index COMMAND ${LOOM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/report --check-index)
set_tests_properties(test_docs_results_index PROPERTIES LABELS results TIMEOUT 60)
string(REPLACE "\n" ";" lines "${pages}")
foreach(line IN LISTS lines)
  if(line MATCHES "^([a-z0-9-]+) +default +checked ")
    set(page ${CMAKE_MATCH_1})
    add_test(NAME test_docs_results_${page}
             COMMAND ${LOOM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/report --check --no-build
                     --build-dir ${CMAKE_BINARY_DIR} ${page})
    set_tests_properties(test_docs_results_${page} PROPERTIES LABELS results TIMEOUT 600)
  endif()
endforeach()
