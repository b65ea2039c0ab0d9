// loom's hand-written Panda against the same chain in Orocos KDL: flange pose
// and Jacobian at 1000 seeded random configurations within limits, to 1e-12, plus every collision point's position, Jacobian
// and Jdot*qd.
#include <doctest/doctest.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jntarrayvel.hpp>

#include "kdl_panda_chain.hpp"
#include "loom/robots/panda/kinematics.hpp"
#include "random_configs.hpp"

using namespace loom::panda;
using V7 = Eigen::Matrix<double, 7, 1>;

namespace {

KDL::JntArray to_kdl(const V7& v, int n) {
  KDL::JntArray a(n);
  for (int i = 0; i < n; ++i) a(i) = v[i];
  return a;
}

double max_abs_diff(const KDL::Frame& F, const Mat3<double>& R, const Vec3<double>& p) {
  double e = 0;
  for (int r = 0; r < 3; ++r) {
    e = std::max(e, std::abs(F.p(r) - p[r]));
    for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(F.M(r, c) - R(r, c)));
  }
  return e;
}

}  // namespace

TEST_CASE("flange pose and 6x7 Jacobian equal KDL's to 1e-12 at 1000 seeded configurations within limits") {
  const KDL::Chain chain = loom::test::kdl_chain_to_point(Frame::flange, Eigen::Vector3d::Zero());
  REQUIRE(chain.getNrOfJoints() == 7);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  loom::test::PandaConfigSampler sampler(1);
  double worst_pose = 0, worst_jac = 0;
  for (int c = 0; c < 1000; ++c) {
    const V7 q = sampler.position();
    PandaKinematicsData<double> d;
    REQUIRE(forward_kinematics(PandaModel{}, d, q) == loom::Status::ok);
    Eigen::Matrix<double, 6, 7> J;
    frame_jacobian(d, Frame::flange, J);

    const KDL::JntArray qk = to_kdl(q, 7);
    KDL::Frame F;
    KDL::Jacobian Jk(7);
    REQUIRE(fk.JntToCart(qk, F) >= 0);
    REQUIRE(jac.JntToJac(qk, Jk) >= 0);
    const int f = frame_index(Frame::flange);
    const double pose_err = max_abs_diff(F, d.rotation[f], d.position_m[f]);
    const double jac_err = (Jk.data - J).cwiseAbs().maxCoeff();
    worst_pose = std::max(worst_pose, pose_err);
    worst_jac = std::max(worst_jac, jac_err);
    INFO("configuration " << c);
    CHECK(pose_err <= 1e-12);
    CHECK(jac_err <= 1e-12);
  }
  MESSAGE("worst flange pose difference " << worst_pose << ", worst Jacobian difference " << worst_jac);
}

TEST_CASE("every collision point and the TCP: position, Jacobian and Jdot*qd to 1e-12 of KDL's") {
  // KDL's ChainJntToJacDotSolver (hybrid representation: the point's
  // acceleration at qdd = 0, base frame) is a different algorithm (sums of
  // Jacobian-column brackets); both agree to rounding (~5e-15 observed).
  struct KdlPoint {
    PointOnFrame<double> point;
    KDL::Chain chain;
  };
  std::vector<KdlPoint> points;  // host-only test: allocates
  for (const auto& p : collision_sphere_centers<double>())
    points.push_back({p, loom::test::kdl_chain_to_point(p.frame, p.offset_m)});
  points.push_back({{Frame::tcp, Vec3<double>::Zero()},
                    loom::test::kdl_chain_to_point(Frame::tcp, Eigen::Vector3d::Zero())});

  loom::test::PandaConfigSampler sampler(2);
  double worst_x = 0, worst_j = 0, worst_b = 0;
  for (int c = 0; c < 100; ++c) {
    const V7 q = sampler.position(), qd = sampler.velocity();
    PandaKinematicsData<double> d;
    REQUIRE(forward_kinematics(PandaModel{}, d, q, qd) == loom::Status::ok);
    for (auto& kp : points) {
      const int n = static_cast<int>(kp.chain.getNrOfJoints());
      KDL::ChainFkSolverPos_recursive fk(kp.chain);
      KDL::ChainJntToJacSolver jac(kp.chain);
      KDL::ChainJntToJacDotSolver jacdot(kp.chain);
      KDL::Frame F;
      KDL::Jacobian Jk(n);
      KDL::Twist bias;
      KDL::JntArrayVel qv(to_kdl(q, n), to_kdl(qd, n));
      REQUIRE(fk.JntToCart(qv.q, F) >= 0);
      REQUIRE(jac.JntToJac(qv.q, Jk) >= 0);
      REQUIRE(jacdot.JntToJacDot(qv, bias) >= 0);

      PointState<double> st;
      point_state(d, kp.point, st);
      Eigen::Matrix<double, 6, 7> J;
      point_jacobian(d, kp.point, J);
      const Eigen::Matrix<double, 6, 1> b = point_bias_acceleration(d, kp.point);
      double ex = 0, ej = 0, eb = 0;
      for (int r = 0; r < 3; ++r) {
        ex = std::max(ex, std::abs(F.p(r) - st.x[r]));
        eb = std::max({eb, std::abs(bias.vel(r) - b[r]), std::abs(bias.rot(r) - b[3 + r])});
      }
      ej = (Jk.data - J.leftCols(n)).cwiseAbs().maxCoeff();
      if (n < 7) ej = std::max(ej, J.rightCols(7 - n).cwiseAbs().maxCoeff());
      worst_x = std::max(worst_x, ex);
      worst_j = std::max(worst_j, ej);
      worst_b = std::max(worst_b, eb);
      INFO("configuration " << c << ", point on frame " << frame_index(kp.point.frame));
      CHECK(ex <= 1e-12);
      CHECK(ej <= 1e-12);
      CHECK(eb <= 1e-12);
    }
  }
  MESSAGE("worst point differences: position " << worst_x << ", Jacobian " << worst_j << ", Jdot*qd "
                                               << worst_b);
}
