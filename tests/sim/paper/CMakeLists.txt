# Tests of the loom-paper experiments: they call the experiment functions
# directly (sim/programs/paper, library loom_paper_experiments).
if(LOOM_BARE_METAL OR LOOM_CORE_ONLY OR NOT TARGET loom_paper_experiments)
  return()
endif()
loom_add_doctest(test_sim_paper_particles SOURCES particles_test.cpp LIBS loom_paper_experiments LABELS experiment TIMEOUT 300)
loom_add_doctest(test_sim_paper_planar SOURCES planar_test.cpp LIBS loom_paper_experiments LABELS experiment TIMEOUT 600)
if(TARGET loom_paper_cubbies)
  # The cubby path-consistency experiment (about 45 s CPU in release).
  loom_add_doctest(test_sim_paper_speeds SOURCES speeds_test.cpp LIBS loom_paper_cubbies LABELS experiment TIMEOUT 300)
endif()
