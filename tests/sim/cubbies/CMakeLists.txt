# Tests of loom-paper's cubby experiment library (sim/programs/paper, cubbies.hpp).
if(LOOM_BARE_METAL OR LOOM_CORE_ONLY OR NOT TARGET loom_paper_cubbies)
  return()
endif()
loom_add_doctest(test_sim_paper_cubbies SOURCES cubbies_test.cpp LIBS loom_paper_cubbies LABELS experiment TIMEOUT 900)
loom_add_doctest(test_sim_paper_random_family SOURCES random_family_test.cpp LIBS loom_paper_cubbies TIMEOUT 120)
loom_add_doctest(test_sim_paper_random_family_full SOURCES random_family_full_test.cpp LIBS loom_paper_cubbies
  LABELS extended experiment TIMEOUT 3600)
