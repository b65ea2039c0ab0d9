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
  # A seeded subset of the random family: closed-loop runs, so not under the sanitizers (label experiment).
  loom_add_doctest(test_sim_paper_random_family SOURCES random_family_test.cpp LIBS loom_paper_cubbies LABELS experiment
    TIMEOUT 300)
  loom_add_doctest(test_sim_paper_random_family_full SOURCES random_family_full_test.cpp LIBS loom_paper_cubbies
    LABELS extended experiment TIMEOUT 3600)
endif()
if(TARGET loom-paper AND NOT "experiment" IN_LIST LOOM_TEST_LABELS_NOT_BUILT)
  # docs/tuning.md's table of defaults and its --set names against the program (no motion run;
  # where loom-paper is not built by default, neither is this test).
  loom_program_command(loom_paper_command loom-paper)
  add_test(NAME test_docs_tuning COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tuning_doc_test.sh
           ${PROJECT_SOURCE_DIR}/docs/tuning.md ${loom_paper_command})
  set_tests_properties(test_docs_tuning PROPERTIES TIMEOUT 60)
endif()
