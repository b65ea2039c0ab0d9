# The composed Panda controller (loom::controller): drive bring-up, the cycle,
# the tour of targets and the supervisor's verdicts, on robots/panda's fabric
# and the platform's protocols. The one part of platform/ that depends on
# robots/; nothing below it includes it. The lockstep harness (header-only,
# host tests and tools) runs it on the in-process virtual bus.
# The Panda's bus plan (panda_bus_plan.hpp, header-only and freestanding) is
# built everywhere, bare metal included: the plan's tests run on the target.
loom_firmware_library(loom_panda_bus_plan panda_bus_plan DEPS loom::panda loom::busplan)
if(LOOM_BARE_METAL)
  return()
endif()
loom_firmware_library(loom_controller controller SOURCES src/controller.cpp
  DEPS loom::panda_bus_plan loom::panda loom::cia402 loom::canopen loom::busplan loom::supervisor loom::can)
