# Tests of sim/dynamics: internal consistency, and KDL / MuJoCo as references.
set(sim_dyn_libs loom::sim_dynamics)
if(LOOM_HAVE_ALLOC_COUNTER)
  list(APPEND sim_dyn_libs loom_alloc_counter)
endif()
loom_add_doctest(test_sim_dynamics SOURCES serial_chain_test.cpp LIBS ${sim_dyn_libs})
if(LOOM_HAVE_ALLOC_COUNTER)
  target_compile_definitions(test_sim_dynamics PRIVATE LOOM_HAVE_ALLOC_COUNTER=1)
endif()

# KDL 1.5 (liborocos-kdl-dev): pkg-config only, its CMake config has no imported target.
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(OROCOS_KDL IMPORTED_TARGET orocos-kdl)
endif()
if(OROCOS_KDL_FOUND)
  loom_add_doctest(test_sim_dynamics_vs_kdl SOURCES kdl_reference_test.cpp LIBS loom::sim_dynamics PkgConfig::OROCOS_KDL)
else()
  message(STATUS "sim: orocos-kdl not found, test_sim_dynamics_vs_kdl not built (apt-get install liborocos-kdl-dev)")
endif()

# MuJoCo 2.2.2 (libmujoco-dev; its CMake config needs libqhull-dev): test-only reference.
find_package(mujoco CONFIG QUIET)
if(mujoco_FOUND)
  loom_add_doctest(test_sim_dynamics_vs_mujoco SOURCES mujoco_reference_test.cpp LIBS loom::sim_dynamics mujoco::mujoco)
  target_compile_definitions(test_sim_dynamics_vs_mujoco PRIVATE
    LOOM_PANDA_MJCF="${PROJECT_SOURCE_DIR}/sim/models/panda_gaz2019.xml")
else()
  message(STATUS "sim: mujoco not found, test_sim_dynamics_vs_mujoco not built (apt-get install libmujoco-dev libqhull-dev)")
endif()
# The controller's gravity model (robots/panda) against this simulator's dynamics.
loom_add_doctest(test_sim_dynamics_gravity_vs_rnea SOURCES gravity_vs_rnea_test.cpp LIBS loom::sim_dynamics loom::panda)
