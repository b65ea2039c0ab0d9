#pragma once
// The benchmarked computations, shared by the Google Benchmark binary and the
// callgrind counter so both measure exactly the same code. Host-only: the KDL
// side allocates in its constructors (never in run()).
//
//  (a) flange pose + 6x7 Jacobian
//      loom: forward_kinematics(q) (poses only) + frame_jacobian(flange)
//      KDL:  ChainFkSolverPos_recursive::JntToCart + ChainJntToJacSolver::JntToJac
//  (b) position + 3x7 (loom) / 6x7 (KDL) Jacobian + Jdot*qd of every collision sphere centre
//      loom: forward_kinematics(q, qd) + point_states over the 59 centres
//      (and LoomSpheres6: the same with KDL's 6x7 Jacobian and 6-D bias)
//      KDL, used as a KDL user would: one chain to link 7 with a segment end at every
//      link frame, solved once per call -- JntToCart of every segment, JntToJac once at
//      link 7, JntToJacDot once per link (7) -- then each sphere placed on its link's
//      frame: x = p + R o, J by changeRefPoint, Jdot*qd = a + alpha x r + w x (w x r).
//      (Solving a chain per sphere from the base costs about 8x more: not the best use.)
// Inputs cycle through 64 seeded configurations inside the limits.
#include <algorithm>
#include <array>
#include <cmath>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jntarrayvel.hpp>
#include <memory>
#include <vector>

#include "kdl_panda_chain.hpp"
#include "loom/robots/panda/kinematics.hpp"
#include "random_configs.hpp"

namespace loom::bench {

using V7 = Eigen::Matrix<double, 7, 1>;
inline constexpr int kInputs = 64;
inline constexpr int kSpheres = panda::PandaModel::collision_sphere_count;

struct Inputs {
  std::array<V7, kInputs> q, qd;
  Inputs() {
    test::PandaConfigSampler s(42);
    for (int i = 0; i < kInputs; ++i) {
      q[i] = s.position();
      qd[i] = s.velocity();
    }
  }
};

struct LoomFlange {
  Inputs in;
  panda::PandaKinematicsData<double> data;
  Eigen::Matrix<double, 6, 7> J;
  double sink = 0;
  void run(int i) {
    // the measured call: inputs finite, its status checked by the tests
    (void)panda::forward_kinematics(panda::PandaModel{}, data, in.q[i % kInputs]);
    panda::frame_jacobian(data, panda::Frame::flange, J);
    sink += J(0, 0) + data.position_m[panda::frame_index(panda::Frame::flange)][2] +
            data.rotation[panda::frame_index(panda::Frame::flange)](1, 1);
  }
};

struct KdlFlange {
  Inputs in;
  KDL::Chain chain = test::kdl_chain_to_point(panda::Frame::flange, Eigen::Vector3d::Zero());
  KDL::ChainFkSolverPos_recursive fk{chain};
  KDL::ChainJntToJacSolver jac{chain};
  KDL::JntArray q{7};
  KDL::Frame F;
  KDL::Jacobian J{7};
  double sink = 0;
  void run(int i) {
    q.data = in.q[i % kInputs];
    fk.JntToCart(q, F);
    jac.JntToJac(q, J);
    sink += J(0, 0) + F.p(2) + F.M(1, 1);
  }
};

struct LoomSpheres {
  Inputs in;
  panda::PandaKinematicsData<double> data;
  std::array<panda::PointOnFrame<double>, kSpheres> points = panda::collision_sphere_centers<double>();
  std::array<panda::PointState<double>, kSpheres> out;
  double sink = 0;
  void run(int i) {
    // the measured call: inputs finite, its status checked by the tests
    (void)panda::forward_kinematics(panda::PandaModel{}, data, in.q[i % kInputs], in.qd[i % kInputs]);
    panda::point_states(data, points, out);
    sink += out[i % kSpheres].J(0, 0) + out[(i + 7) % kSpheres].Jdot_qd[1] + out[(i + 3) % kSpheres].x[2];
  }
};

/// (b) with KDL's full outputs: 6x7 Jacobian and 6-D Jdot*qd per point, for
/// a like-for-like comparison (the fabric itself needs only LoomSpheres' 3-D).
struct LoomSpheres6 {
  Inputs in;
  panda::PandaKinematicsData<double> data;
  std::array<panda::PointOnFrame<double>, kSpheres> points = panda::collision_sphere_centers<double>();
  std::array<Eigen::Matrix<double, 6, 7>, kSpheres> J;
  std::array<Eigen::Matrix<double, 6, 1>, kSpheres> bias;
  std::array<Eigen::Vector3d, kSpheres> x;
  double sink = 0;
  void run(int i) {
    // the measured call: inputs finite, its status checked by the tests
    (void)panda::forward_kinematics(panda::PandaModel{}, data, in.q[i % kInputs], in.qd[i % kInputs]);
    for (int k = 0; k < kSpheres; ++k) {
      x[k] = panda::point_position(data, points[k]);
      panda::point_jacobian(data, points[k], J[k]);
      bias[k] = panda::point_bias_acceleration(data, points[k]);
    }
    sink += J[i % kSpheres](0, 0) + bias[(i + 7) % kSpheres][1] + x[(i + 3) % kSpheres][2];
  }
};

struct KdlSpheres {
  struct Sphere {
    int link = 1;       ///< the link (1..7) whose frame carries it
    KDL::Vector offset; ///< in that link's frame
  };
  Inputs in;
  KDL::Chain chain = test::kdl_chain_with_link_frames();
  KDL::ChainFkSolverPos_recursive fk{chain};
  KDL::ChainJntToJacSolver jac{chain};
  KDL::ChainJntToJacDotSolver jacdot{chain};
  KDL::JntArrayVel qv{7};
  std::vector<KDL::Frame> frames = std::vector<KDL::Frame>(chain.getNrOfSegments());
  KDL::Jacobian J7{7};
  std::array<KDL::Jacobian, 8> link_J;  ///< [k]: the Jacobian of link k's origin (k = 1..7)
  std::array<KDL::Twist, 8> link_bias;  ///< [k]: Jdot*qd of link k's origin
  std::array<KDL::Vector, 8> link_w;    ///< [k]: link k's angular velocity
  std::array<Sphere, kSpheres> spheres;
  std::array<KDL::Vector, kSpheres> x;
  std::array<KDL::Jacobian, kSpheres> J;
  std::array<KDL::Twist, kSpheres> bias;
  double sink = 0;
  KdlSpheres() {
    const auto centers = panda::collision_sphere_centers<double>();
    for (int k = 0; k < kSpheres; ++k) {
      const int n = panda::moving_joint_count(centers[k].frame);
      const KDL::Vector o(centers[k].offset_m.x(), centers[k].offset_m.y(), centers[k].offset_m.z());
      // Frames past link 7 (flange, hand, tcp) are fixed on it: their points are link-7 points.
      spheres[k] = {n, n == 7 ? test::kdl_link7_to(centers[k].frame) * o : o};
      J[k] = KDL::Jacobian(7);
    }
    for (auto& j : link_J) j = KDL::Jacobian(7);
  }
  void run(int i) {
    qv.q.data = in.q[i % kInputs];
    qv.qdot.data = in.qd[i % kInputs];
    fk.JntToCart(qv.q, frames);
    jac.JntToJac(qv.q, J7);
    const KDL::Vector& p7 = frames[test::kdl_link_segment(7)].p;
    for (int k = 1; k <= 7; ++k) {
      const KDL::Frame& F = frames[test::kdl_link_segment(k)];
      KDL::Jacobian& Jk = link_J[k];
      KDL::Twist w = KDL::Twist::Zero();
      for (int c = 0; c < 7; ++c) {
        KDL::Twist col = c < k ? J7.getColumn(c).RefPoint(F.p - p7) : KDL::Twist::Zero();
        Jk.setColumn(c, col);
        w += col * qv.qdot(c);
      }
      link_w[k] = w.rot;
      jacdot.JntToJacDot(qv, link_bias[k], test::kdl_link_segment(k) + 1);
    }
    for (int s = 0; s < kSpheres; ++s) {
      const int k = spheres[s].link;
      const KDL::Frame& F = frames[test::kdl_link_segment(k)];
      const KDL::Vector r = F.M * spheres[s].offset;
      x[s] = F.p + r;
      KDL::changeRefPoint(link_J[k], r, J[s]);
      const KDL::Vector& w = link_w[k];
      bias[s] = KDL::Twist(link_bias[k].vel + link_bias[k].rot * r + w * (w * r), link_bias[k].rot);
    }
    sink += J[i % kSpheres](0, 0) + bias[(i + 7) % kSpheres].vel(1) + x[(i + 3) % kSpheres](2);
  }
};

/// The largest difference between KdlSpheres and LoomSpheres6 over every input, in each
/// output: both must compute the same thing for the comparison to be like for like.
struct SphereDifference {
  double position = 0, jacobian = 0, bias = 0;
};
inline SphereDifference compare_sphere_cases() {
  LoomSpheres6 loom;
  KdlSpheres kdl;
  SphereDifference d;
  for (int i = 0; i < kInputs; ++i) {
    loom.run(i);
    kdl.run(i);
    for (int s = 0; s < kSpheres; ++s)
      for (int r = 0; r < 3; ++r) {
        d.position = std::max(d.position, std::abs(loom.x[s][r] - kdl.x[s](r)));
        d.bias = std::max({d.bias, std::abs(loom.bias[s][r] - kdl.bias[s].vel(r)),
                           std::abs(loom.bias[s][3 + r] - kdl.bias[s].rot(r))});
        for (int c = 0; c < 7; ++c)
          d.jacobian = std::max({d.jacobian, std::abs(loom.J[s](r, c) - kdl.J[s](r, c)),
                                 std::abs(loom.J[s](3 + r, c) - kdl.J[s](3 + r, c))});
      }
  }
  return d;
}

}  // namespace loom::bench
