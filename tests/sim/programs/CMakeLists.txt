# Tests of sim/programs/<program>: one folder per program.
loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR})
