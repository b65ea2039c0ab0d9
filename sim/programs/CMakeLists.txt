# Host programs built on the simulator and the robots: one folder each.
# A build that leaves out the simulator's tests (label "sim" in
# LOOM_TEST_LABELS_NOT_BUILT: the aarch64 preset) does not build these host
# tools either unless asked for by name (but loom-panda, the controller program
# itself, panda/CMakeLists.txt): the controller target runs it, loom-timing and loom-busplan.
if("sim" IN_LIST LOOM_TEST_LABELS_NOT_BUILT)
  set_property(DIRECTORY PROPERTY EXCLUDE_FROM_ALL ON)
endif()
loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR})
