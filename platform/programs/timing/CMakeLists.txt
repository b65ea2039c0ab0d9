# loom-timing: the executive at 1 kHz on the real clock, its wake-up latency
# measured side by side with cyclictest (rt-tests). Host program (Linux).
if(LOOM_BARE_METAL)
  return()
endif()
add_executable(loom-timing main.cpp cyclictest.cpp workloads.cpp)
target_link_libraries(loom-timing PRIVATE loom::exec loom::rt loom::command_line loom::json)
# The fabric workload needs a fabric from robots/ (core's fabric API plus the
# paper's particle fabric); without it the program offers none and synthetic.
if(TARGET loom_point2d AND EXISTS ${PROJECT_SOURCE_DIR}/core/include/loom/core/fabric.hpp)
  target_link_libraries(loom-timing PRIVATE loom::point2d)
  target_compile_definitions(loom-timing PRIVATE LOOM_TIMING_HAVE_FABRIC=1)
endif()
install(TARGETS loom-timing RUNTIME DESTINATION bin)
