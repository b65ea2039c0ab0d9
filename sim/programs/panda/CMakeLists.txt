# loom-panda: the controller as a Linux program, on SocketCAN (--bus) or, with
# --virtual, against the simulated arm in-process. It combines the controller
# with the simulator, so it sits above both.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
add_executable(loom-panda main.cpp)
target_link_libraries(loom-panda PRIVATE loom::controller loom::socketcan loom::rt loom::exec
                      loom::busplan_report loom::sim loom::sim_replay loom::command_line loom::json)
target_compile_definitions(loom-panda PRIVATE LOOM_PANDA_HAVE_SIM=1)
install(TARGETS loom-panda RUNTIME DESTINATION bin)
# The aarch64 controller build leaves the simulator's programs out of "all"
# (sim/programs/CMakeLists.txt); loom-panda is the controller it ships.
set_target_properties(loom-panda PROPERTIES EXCLUDE_FROM_ALL OFF)
