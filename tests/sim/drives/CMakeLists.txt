# Tests of sim/drives' virtual CiA 402 drive on its own: the CiA 301/402 details a master checks
# (object dictionary against sim/drives/loom_virtual_drive.eds, SDO aborts, EMCY, watchdogs,
# NMT), golden frames byte for byte.
loom_add_doctest(test_sim_drives SOURCES virtual_drive_test.cpp LIBS loom::sim_drives loom::panda_bus_plan loom::cia402 loom::canopen loom::can)
# An independent master: cia402_master.py (python-can, written from CiA 301/402) against
# loom-sim over a real kernel CAN stack (scripts/vcan; exit 77 where no vcan can be had).
if(TARGET loom-sim)
  loom_add_vcan_test_command(NAME test_sim_python_master_vcan
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/python_master_vcan_test.sh $<TARGET_FILE:loom-sim>
            ${CMAKE_CURRENT_SOURCE_DIR}/cia402_master.py)
endif()
# The virtual MIT-mode actuators, and the arm driven by an MIT master (sim/arm).
loom_add_doctest(test_sim_mit SOURCES mit_actuator_test.cpp LIBS loom::sim loom::mit loom::can)
