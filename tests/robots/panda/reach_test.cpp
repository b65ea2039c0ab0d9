// PandaModel::tcp_reach_bound_m holds for the kinematics (no configuration
// puts the TCP farther from the shoulder) and is not vacuous (a search over
// the joint box comes within 0.1 m of it: 0.947 m, the bend the elbow keeps
// at its limit and the wrist offset).
#include <doctest/doctest.h>

#include <cmath>

#include "loom/robots/panda/kinematics.hpp"
#include "loom/test/effort.hpp"
#include "random_configs.hpp"

namespace {

using namespace loom::panda;
using Q = Eigen::Matrix<double, 7, 1>;

double tcp_distance_from_shoulder(const Q& q) {
  PandaKinematicsData<double> d;
  REQUIRE(forward_kinematics(PandaModel{}, d, q) == loom::Status::ok);
  const Eigen::Vector3d shoulder(0.0, 0.0, PandaModel::shoulder_height_m);
  return (d.position_m[frame_index(Frame::tcp)] - shoulder).norm();
}

}  // namespace

TEST_CASE(
    "no configuration in the joint box puts the TCP beyond tcp_reach_bound_m; the farthest found is within "
    "0.1 m") {
  loom::test::PandaConfigSampler sampler(20261218);
  double farthest = 0.0;
  Q best = Q::Zero();
  const int samples = loom::test::scaled_count(20000);
  for (int i = 0; i < samples; ++i) {
    const Q q = sampler.position();
    const double r = tcp_distance_from_shoulder(q);
    CHECK(r <= PandaModel::tcp_reach_bound_m);
    if (r > farthest) {
      farthest = r;
      best = q;
    }
  }
  // Coordinate ascent from the farthest sample, inside the box: how close the
  // arm really gets to the bound (the elbow cannot straighten fully: q4 <= -0.0698).
  for (double step = 0.2; step > 1e-4; step /= 2) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int j = 0; j < 7; ++j)
        for (double sign : {-1.0, 1.0}) {
          Q q = best;
          q[j] = std::fmin(std::fmax(q[j] + sign * step, PandaModel::q_min_rad[j]), PandaModel::q_max_rad[j]);
          const double r = tcp_distance_from_shoulder(q);
          CHECK(r <= PandaModel::tcp_reach_bound_m);
          if (r > farthest + 1e-12) {
            farthest = r;
            best = q;
            improved = true;
          }
        }
    }
  }
  MESSAGE("farthest TCP from the shoulder found: " << farthest << " m (bound "
                                                   << PandaModel::tcp_reach_bound_m << " m)");
  CHECK(farthest <= PandaModel::tcp_reach_bound_m);
  CHECK(farthest >= PandaModel::tcp_reach_bound_m - 0.1);  // found 0.947 m: 72 mm below the bound
}
