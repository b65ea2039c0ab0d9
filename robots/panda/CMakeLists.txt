# robots/panda: hand-written Franka Emika Panda kinematics, limits and collision
# spheres. Firmware library: allocation-free, no exceptions, builds for
# bare metal and for float. Every src/*.cpp is part of it (later Panda parts,
# e.g. the cubby fabric, add files here without editing this list).
file(GLOB LOOM_PANDA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
loom_firmware_library(loom_panda panda SOURCES ${LOOM_PANDA_SOURCES} DEPS loom::core)
