# sim/programs/paper: the loom-paper host program (the paper's planar-arm and
# particle experiments). Host only: allocates (trajectories, JSON, CSV).
if(LOOM_BARE_METAL OR LOOM_CORE_ONLY)
  return()
endif()
# Nothing else needs loom-paper where its tests are not built (the asan and
# aarch64 presets leave out label "experiment"): build it there only on request.
if("experiment" IN_LIST LOOM_TEST_LABELS_NOT_BUILT)
  set_property(DIRECTORY PROPERTY EXCLUDE_FROM_ALL ON)
endif()

# The experiments as a library, so that tests call them directly.
add_library(loom_paper_experiments STATIC src/command.cpp src/output.cpp src/simulate.cpp
            src/particles.cpp src/particles_command.cpp src/planar.cpp src/planar_command.cpp)
target_include_directories(loom_paper_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(loom_paper_experiments PUBLIC loom::core loom::point2d loom::planar3 loom::json)
target_link_libraries(loom_paper_experiments PRIVATE loom::command_line)
target_compile_options(loom_paper_experiments PRIVATE -Wall -Wextra -Wshadow)

# The Franka cubby experiments (cubbies, speeds): the fabric alone, or loom-panda's
# controller against the simulated arm in lockstep (--plant sim).
add_library(loom_paper_cubbies STATIC src/cubbies.cpp src/cubbies_command.cpp)
target_link_libraries(loom_paper_cubbies PUBLIC loom_paper_experiments loom::panda loom::controller
                      loom::sim loom::sim_replay)
target_link_libraries(loom_paper_cubbies PRIVATE loom::command_line)
target_compile_options(loom_paper_cubbies PRIVATE -Wall -Wextra -Wshadow)

add_executable(loom-paper main.cpp)
target_link_libraries(loom-paper PRIVATE loom_paper_experiments loom_paper_cubbies)
# OPTIONAL: where loom-paper is left out of "all" (above), `cmake --install`
# skips it unless it was built by name.
install(TARGETS loom-paper RUNTIME DESTINATION bin OPTIONAL)
