# platform/cia402: CiA 402 drive profile over canopen (freestanding).
loom_firmware_library(loom_cia402 cia402 SOURCES src/cia402.cpp DEPS loom::canopen loom::supervisor loom::core)
