#pragma once
// The same Panda built as an Orocos KDL chain, independently of loom's pass:
// KDL's own frame algebra composes the Craig rows. Used by test_panda_vs_kdl
// and the benchmark (host-only; KDL allocates).
//
// One chain per point, ending exactly at that point, with no extra fixed
// segments (fixed transforms are merged into the joint segments' tips), so
// KDL does the least work it can for that point: segment i is
// Joint(RotZ) with tip TransZ(d_i) * RotX(alpha_i) TransX(a_i), where
// (alpha_i, a_i) belong to the next Craig row.
#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/segment.hpp>
#include <numbers>

#include "loom/robots/panda/model.hpp"

namespace loom::test {

inline double kdl_twist_rad(panda::Twist t) {
  switch (t) {
    case panda::Twist::zero:
      return 0.0;
    case panda::Twist::plus_half_pi:
      return std::numbers::pi / 2;
    case panda::Twist::minus_half_pi:
      return -std::numbers::pi / 2;
  }
  return 0.0;
}

/// Fixed transform from link7 to frame f (identity for link1..7 themselves).
inline KDL::Frame kdl_link7_to(panda::Frame f) {
  using panda::PandaModel;
  const KDL::Frame flange(KDL::Vector(0, 0, PandaModel::flange_d_m));
  const KDL::Frame hand = flange * KDL::Frame(KDL::Rotation::RotZ(PandaModel::hand_rotation_rad));
  switch (f) {
    case panda::Frame::flange:
      return flange;
    case panda::Frame::hand:
      return hand;
    case panda::Frame::tcp:
      return hand * KDL::Frame(KDL::Vector(0, 0, PandaModel::tcp_offset_m));
    default:
      return KDL::Frame::Identity();
  }
}

/// Chain from the base to the point `offset` (in frame f coordinates) on
/// frame f (f != link0). Its joint count is moving_joint_count(f).
inline KDL::Chain kdl_chain_to_point(panda::Frame f, const Eigen::Vector3d& offset) {
  using panda::PandaModel;
  static_assert(PandaModel::dh[0].a_m == 0.0 && PandaModel::dh[0].alpha == panda::Twist::zero,
                "the chain starts with joint 1 at the base origin");
  const int n = panda::moving_joint_count(f);
  KDL::Chain chain;
  for (int i = 1; i <= n; ++i) {
    KDL::Frame tip(KDL::Vector(0, 0, PandaModel::dh[i - 1].d_m));
    if (i < n) {
      tip = tip * KDL::Frame(KDL::Rotation::RotX(kdl_twist_rad(PandaModel::dh[i].alpha)),
                             KDL::Vector(PandaModel::dh[i].a_m, 0, 0));
    } else {
      tip = tip * kdl_link7_to(f) * KDL::Frame(KDL::Vector(offset.x(), offset.y(), offset.z()));
    }
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), tip));
  }
  return chain;
}

/// One chain from the base to link 7 whose segment ends include every link frame: joint
/// segment i (RotZ, tip TransZ(d_i)) ends at link i's frame, and a fixed segment after it
/// (RotX(alpha_i) TransX(a_i) of the next Craig row) leads to joint i + 1. A KDL user solves
/// this chain once and places points on the link frames (the benchmark's KdlSpheres).
inline KDL::Chain kdl_chain_with_link_frames() {
  using panda::PandaModel;
  KDL::Chain chain;
  for (int i = 1; i <= panda::dof; ++i) {
    chain.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(KDL::Vector(0, 0, PandaModel::dh[i - 1].d_m))));
    if (i < panda::dof)
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                                    KDL::Frame(KDL::Rotation::RotX(kdl_twist_rad(PandaModel::dh[i].alpha)),
                                               KDL::Vector(PandaModel::dh[i].a_m, 0, 0))));
  }
  return chain;
}
/// The index of the segment of kdl_chain_with_link_frames() that ends at link i's frame (1..7).
constexpr int kdl_link_segment(int link) { return 2 * (link - 1); }

}  // namespace loom::test
