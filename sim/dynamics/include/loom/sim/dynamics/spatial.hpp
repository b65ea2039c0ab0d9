#pragma once
// Spatial (6D) vector algebra for rigid-body dynamics, after Featherstone,
// "Rigid Body Dynamics Algorithms" (Springer 2008), chapter 2. Vectors are
// [angular; linear]. Fixed-size Eigen only: nothing here allocates.
#include <Eigen/Geometry>

#include "loom/core/scalar.hpp"

namespace loom::sim::dynamics {

using Vec3 = Vec<3>;
using Vec6 = Vec<6>;
using Mat3 = Mat<3, 3>;
using Mat6 = Mat<6, 6>;

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
inline Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

/// Plücker transform from a parent frame to a child frame (Featherstone eq. 2.24):
/// `rotation` maps parent coordinates to child coordinates (E), `origin` is the
/// child origin expressed in parent coordinates (r).
struct SpatialTransform {
  Mat3 rotation = Mat3::Identity();
  Vec3 origin = Vec3::Zero();

  /// Motion vector from parent to child coordinates: [E w; E (v - r x w)].
  Vec6 apply_motion(const Vec6& m) const {
    Vec6 out;
    out.head<3>() = rotation * m.head<3>();
    out.tail<3>() = rotation * (m.tail<3>() - origin.cross(m.head<3>()));
    return out;
  }
  /// Force vector from child to parent coordinates (X^T f): [E^T n + r x E^T f; E^T f].
  Vec6 apply_transpose_force(const Vec6& f) const {
    Vec6 out;
    out.tail<3>() = rotation.transpose() * f.tail<3>();
    out.head<3>() = rotation.transpose() * f.head<3>() + origin.cross(out.tail<3>());
    return out;
  }
  /// The 6x6 motion transform matrix [E 0; -E r^ E].
  Mat6 motion_matrix() const {
    Mat6 x;
    x.topLeftCorner<3, 3>() = rotation;
    x.topRightCorner<3, 3>().setZero();
    x.bottomLeftCorner<3, 3>() = -rotation * skew(origin);
    x.bottomRightCorner<3, 3>() = rotation;
    return x;
  }
};

/// Spatial motion cross product v x m (Featherstone eq. 2.31).
inline Vec6 cross_motion(const Vec6& v, const Vec6& m) {
  Vec6 out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

/// Spatial force cross product v x* f (Featherstone eq. 2.32).
inline Vec6 cross_force(const Vec6& v, const Vec6& f) {
  Vec6 out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

/// Inertia of one rigid body: mass, centre of mass in the body frame and the
/// rotational inertia about the centre of mass with axes parallel to the body
/// frame (the convention of URDF <inertial>, MJCF fullinertia and Gaz et al.).
struct RigidBodyInertia {
  Scalar mass = 0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia_about_com = Mat3::Zero();

  /// The 6x6 spatial inertia about the body origin (Featherstone eq. 2.63).
  Mat6 spatial_matrix() const {
    const Mat3 c = skew(com);
    Mat6 s;
    s.topLeftCorner<3, 3>() = inertia_about_com + mass * c * c.transpose();
    s.topRightCorner<3, 3>() = mass * c;
    s.bottomLeftCorner<3, 3>() = mass * c.transpose();
    s.bottomRightCorner<3, 3>() = Mat3::Identity() * mass;
    return s;
  }
  /// Spatial momentum I * v without forming the 6x6 matrix.
  Vec6 apply(const Vec6& v) const {
    const Vec3 lin = mass * (v.tail<3>() - com.cross(v.head<3>()));
    Vec6 out;
    out.head<3>() = inertia_about_com * v.head<3>() + com.cross(lin);
    out.tail<3>() = lin;
    return out;
  }
};

/// Rigid attachment of `payload` (its inertia given in a frame with rotation
/// `rotation` and origin `origin` relative to the body frame) to `body`: the
/// combined inertia in the body frame (parallel-axis theorem).
inline RigidBodyInertia combine(const RigidBodyInertia& body, const RigidBodyInertia& payload,
                                const Mat3& rotation, const Vec3& origin) {
  RigidBodyInertia out;
  out.mass = body.mass + payload.mass;
  const Vec3 payload_com = origin + rotation * payload.com;
  out.com = (body.mass * body.com + payload.mass * payload_com) / out.mass;
  const Mat3 payload_inertia = rotation * payload.inertia_about_com * rotation.transpose();
  const auto shift = [](Scalar m, const Vec3& d) {
    return Mat3(m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()));
  };
  out.inertia_about_com = body.inertia_about_com + shift(body.mass, body.com - out.com) + payload_inertia +
                          shift(payload.mass, payload_com - out.com);
  return out;
}

}  // namespace loom::sim::dynamics
