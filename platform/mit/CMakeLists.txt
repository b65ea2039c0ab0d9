# platform/mit: MIT-mode actuator protocol (freestanding).
loom_firmware_library(loom_mit mit SOURCES src/mit.cpp DEPS loom::canopen loom::supervisor loom::core)
