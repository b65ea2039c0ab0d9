# The layers of the tree (core <- robots, platform <- controller <- sim <- programs):
# every #include points down them. The second test runs the same check on a
# fixture tree with eight planted violations and passes only if it names all
# eight and exits 1, so the check itself can fail. Source-tree checks: the host
# builds run them once.
if(CMAKE_CROSSCOMPILING OR LOOM_SANITIZE)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME test_layering COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
         ${PROJECT_SOURCE_DIR})
add_test(NAME test_layering_detects_violations
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/expect_violations.sh ${Python3_EXECUTABLE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${CMAKE_CURRENT_SOURCE_DIR}/fixture 8)
set_tests_properties(test_layering test_layering_detects_violations PROPERTIES TIMEOUT 60 LABELS layering)
