#pragma once
// Test helper (host only, allocates): the Panda's joint limits read from
// tests/data/panda/panda_limits.csv (rows "Panda(FER),joint,...", Franka docs'
// control parameters), so the tests use the documented numbers. The bare-metal
// build has no files and uses a literal copy of the same rows.
#include <array>
#include <string>
#if !defined(LOOM_TEST_LIMITS_FROM_LITERALS)
#include <fstream>
#include <sstream>
#endif

#include <doctest/doctest.h>

#include "loom/platform/supervisor/joint_limits.hpp"

namespace loom::test {

inline bool read_panda_limits(supervisor::JointLimits<7>& out, std::string* error = nullptr) {
#if defined(LOOM_TEST_LIMITS_FROM_LITERALS)
  (void)out;
  if (error) *error = "built without file access (bare metal)";
  return false;
#else
  const std::string path = std::string(LOOM_SOURCE_DIR) + "/tests/data/panda/panda_limits.csv";
  std::ifstream file(path);
  if (!file) {
    if (error) *error = "cannot open " + path;
    return false;
  }
  int found = 0;
  std::string line;
  while (std::getline(file, line)) {
    std::stringstream row(line);
    std::string model, space, quantity, index, value;
    std::getline(row, model, ',');
    std::getline(row, space, ',');
    std::getline(row, quantity, ',');
    std::getline(row, index, ',');
    std::getline(row, value, ',');
    if (model != "Panda(FER)" || space != "joint" || index.rfind("joint", 0) != 0) continue;
    const int j = std::stoi(index.substr(5)) - 1;
    if (j < 0 || j >= 7) continue;
    const Scalar v = static_cast<Scalar>(std::stod(value));
    if (quantity == "q_min")
      out.position_min[j] = v, ++found;
    else if (quantity == "q_max")
      out.position_max[j] = v, ++found;
    else if (quantity == "dq_max")
      out.velocity_max[j] = v, ++found;
    else if (quantity == "ddq_max")
      out.acceleration_max[j] = v, ++found;
    else if (quantity == "dddq_max")
      out.jerk_max[j] = v, ++found;
    else if (quantity == "tau_max")
      out.torque_max[j] = v, ++found;
  }
  if (found != 6 * 7) {
    if (error)
      *error = "expected 42 Panda(FER) joint limit rows in " + path + ", found " + std::to_string(found);
    return false;
  }
  return true;
#endif
}

/// The limits for a test case: from the CSV on the host (a missing file fails
/// the test case, naming it), the literal copy on bare metal.
inline supervisor::JointLimits<7> panda_limits() {
  supervisor::JointLimits<7> l;
#if !defined(LOOM_TEST_LIMITS_FROM_LITERALS)
  std::string error;
  const bool read = read_panda_limits(l, &error);
  REQUIRE_MESSAGE(read, error);
#else
  {
    // The same numbers, literally (panda_limits.csv, Panda(FER) rows).
    l.position_min = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
    l.position_max = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
    l.velocity_max = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
    l.acceleration_max = {15, 7.5, 10, 12.5, 15, 20, 20};
    l.jerk_max = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
    l.torque_max = {87, 87, 87, 87, 12, 12, 12};
  }
#endif
  return l;
}

/// libfranka's "ready" pose (q = 0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4): inside every limit.
inline constexpr std::array<Scalar, 7> panda_ready_pose = {0, -0.785398163, 0,          -2.35619449,
                                                           0, 1.57079633,   0.785398163};

}  // namespace loom::test
