loom_add_doctest(test_sim_scene SOURCES scene_test.cpp LIBS loom::sim_scene)
loom_add_doctest(test_sim_scene_fabric_cover SOURCES fabric_cover_test.cpp LIBS loom::sim_scene loom::panda)
