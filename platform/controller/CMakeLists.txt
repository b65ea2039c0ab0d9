# The composed Panda controller (loom::controller): drive bring-up, the cycle,
# the tour of targets and the supervisor's verdicts, on robots/panda's fabric
# and the platform's protocols. The one part of platform/ that depends on
# robots/; nothing below it includes it. Firmware: no heap, no exceptions, no
# OS, built in every preset (bare metal included). The lockstep harness
# (lockstep.hpp: header-only, allocates its buses, for host tests and tools)
# runs it on the in-process virtual bus.
# The Panda's bus plan (panda_bus_plan.hpp, header-only and freestanding) is
# built everywhere too: the plan's tests run on the target.
loom_firmware_library(loom_panda_bus_plan panda_bus_plan DEPS loom::panda loom::busplan)
loom_firmware_library(loom_controller controller SOURCES src/controller.cpp
  DEPS loom::panda_bus_plan loom::panda loom::cia402 loom::canopen loom::busplan loom::supervisor loom::can)
