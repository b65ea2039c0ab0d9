# Tests of sim/replay: the limit ratios, the recorder's samples against the simulator's
# kinematics and box distance; and the replay page in headless Chromium (skipped, exit 77,
# where Chromium, Node.js or the npm packages cannot be had).
if(LOOM_BARE_METAL OR NOT TARGET loom::sim_replay)
  return()
endif()
loom_add_doctest(test_sim_replay SOURCES replay_recorder_test.cpp LIBS loom::sim_replay loom::sim_scene TIMEOUT 120)
# Runs loom-panda natively, so not in a cross build (its programs run under an emulator there and
# the page would be the same).
if(TARGET loom-panda AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME test_sim_replay_page COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_page_test.sh $<TARGET_FILE:loom-panda>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_sim_replay_page PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS "experiment;browser")
endif()
# loom-replay against loom-panda's own replay data of the same run.
if(TARGET loom-panda AND TARGET loom-replay AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME test_sim_replay_cli COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/replay_cli_test.py
           $<TARGET_FILE:loom-panda> $<TARGET_FILE:loom-replay>)
  set_tests_properties(test_sim_replay_cli PROPERTIES TIMEOUT 300)
endif()
