# Tests of the virtual MIT-mode actuators (sim/drives) and the arm driven by an MIT master (sim/arm).
loom_add_doctest(test_sim_mit SOURCES mit_actuator_test.cpp LIBS loom::sim loom::mit loom::can)
