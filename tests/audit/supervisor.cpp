// Heap audit of platform/supervisor: the supervisor and its stop trajectory for the Panda's 7 joints.
#include "loom/platform/supervisor/stop_trajectory.hpp"
#include "loom/platform/supervisor/supervisor.hpp"

template class loom::supervisor::Supervisor<7>;
template class loom::supervisor::StopTrajectory<7>;
