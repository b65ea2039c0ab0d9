# Tests of the loom-paper experiments (sim/programs/paper): they call the
# experiment functions directly (libraries loom_paper_experiments, loom_paper_cubbies).
if(LOOM_BARE_METAL OR LOOM_CORE_ONLY OR NOT TARGET loom_paper_experiments)
  return()
endif()
loom_add_doctest(test_sim_paper_particles SOURCES particles_test.cpp LIBS loom_paper_experiments LABELS experiment TIMEOUT 300)
loom_add_doctest(test_sim_paper_planar SOURCES planar_test.cpp LIBS loom_paper_experiments LABELS experiment TIMEOUT 600)
if(TARGET loom_paper_cubbies)
  # The cubby experiment library (cubbies.hpp), and its path-consistency experiment (about 45 s CPU in release).
  loom_add_doctest(test_sim_paper_cubbies SOURCES cubbies_test.cpp LIBS loom_paper_cubbies LABELS experiment TIMEOUT 900)
  loom_add_doctest(test_sim_paper_speeds SOURCES speeds_test.cpp LIBS loom_paper_cubbies LABELS experiment TIMEOUT 300)
endif()
