#pragma once
// Everything in loom::core in one include.
#include "loom/core/demand.hpp"
#include "loom/core/fabric.hpp"
#include "loom/core/integrators.hpp"
#include "loom/core/linalg.hpp"
#include "loom/core/maps.hpp"
#include "loom/core/numeric.hpp"
#include "loom/core/scalar.hpp"
#include "loom/core/spec.hpp"
#include "loom/core/speed_control.hpp"
#include "loom/core/status.hpp"
#include "loom/core/task_map.hpp"
#include "loom/core/terms.hpp"
