// Heap audit of platform/can: the virtual bus as the lockstep runs use it.
#include "loom/platform/can/virtual_bus.hpp"

template class loom::can::VirtualBus<2, 64, 256, 32>;
