// Poses of every row of tests/data/panda/fk_vectors.csv, the published ones included.
//
// Tolerances (max abs element difference of the 3x4 pose):
//  * rows computed from the Franka DH table (printed to 9 decimals): 1e-9;
//  * PUBLISHED rows cannot match to 1e-9 because their source rounded them,
//    so each uses its source's precision (panda_reference.md sections 4, 8):
//      "PUBLISHED (rounded" (robotics-toolbox issue 125, 4 decimals): 5e-5,
//      frankaemika/docs echo_robot_state (real robot, 6 significant digits
//      in q and pose; reference analysis found 9.6e-6): 2e-5,
//      mujoco_menagerie issue 85 (MuJoCo float32 poses; found 1.4e-4): 2e-4.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "csv.hpp"
#include "loom/robots/panda/kinematics.hpp"

namespace {

using namespace loom::panda;

struct Vector {
  std::string id, frame_name, source;
  Eigen::Matrix<double, 7, 1> q;
  Eigen::Matrix<double, 4, 4> T;
};

std::vector<Vector> load_vectors() {
  std::vector<Vector> out;
  loom::test::CsvRow header;
  for (const auto& row : loom::test::reference_rows("fk_vectors.csv", &header)) {
    REQUIRE(row.size() == 26);
    Vector v;
    v.id = row[0];
    for (int i = 0; i < 7; ++i) v.q[i] = std::stod(row[1 + i]);
    for (int i = 0; i < 16; ++i) v.T(i / 4, i % 4) = std::stod(row[8 + i]);
    v.frame_name = row[24];
    v.source = row[25];
    out.push_back(v);
  }
  return out;
}

Frame frame_of(const std::string& name) {
  if (name.rfind("flange", 0) == 0) return Frame::flange;
  if (name.rfind("hand TCP", 0) == 0) return Frame::tcp;
  REQUIRE_MESSAGE(name.rfind("link", 0) == 0, "unknown frame name in fk_vectors.csv: " << name);
  const int i = name[4] - '0';
  REQUIRE(i >= 1);
  REQUIRE(i <= 7);
  return static_cast<Frame>(i);
}

double tolerance_of(const Vector& v) {
  if (v.source.find("PUBLISHED (rounded") != std::string::npos) return 5e-5;
  if (v.source.find("PUBLISHED: frankaemika/docs") != std::string::npos) return 2e-5;
  if (v.source.find("PUBLISHED: github.com/google-deepmind/mujoco_menagerie") != std::string::npos)
    return 2e-4;
  REQUIRE_MESSAGE(v.source.find("PUBLISHED") == std::string::npos, "unclassified published row " << v.id);
  return 1e-9;
}

template <typename S>
double pose_error(const Vector& v, Frame f) {
  PandaKinematicsData<S> data;
  const Eigen::Matrix<S, 7, 1> q = v.q.cast<S>();
  REQUIRE(forward_kinematics(PandaModel{}, data, q, Eigen::Matrix<S, 7, 1>::Zero()) == loom::Status::ok);
  const int i = frame_index(f);
  const double rot =
      (data.rotation[i].template cast<double>() - v.T.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff();
  const double pos =
      (data.position_m[i].template cast<double>() - v.T.topRightCorner<3, 1>()).cwiseAbs().maxCoeff();
  return std::max(rot, pos);
}

}  // namespace

TEST_CASE(
    "every fk_vectors.csv row matches in double: computed rows to 1e-9, published rows to their rounding") {
  const auto vectors = load_vectors();
  REQUIRE(vectors.size() == 42);  // the file's documented row count
  int published = 0;
  for (const auto& v : vectors) {
    const double tol = tolerance_of(v);
    if (tol > 1e-9) ++published;
    const double err = pose_error<double>(v, frame_of(v.frame_name));
    INFO("row " << v.id << " / " << v.frame_name << ": error " << err << ", tolerance " << tol);
    CHECK(err <= tol);
  }
  CHECK(published == 10);  // 1 docs + 2 RTB + 7 menagerie rows
}

TEST_CASE("every fk_vectors.csv row matches in float to 5e-5 plus the row's rounding") {
  for (const auto& v : load_vectors()) {
    const double tol = tolerance_of(v) + 5e-5;
    const double err = pose_error<float>(v, frame_of(v.frame_name));
    INFO("row " << v.id << " / " << v.frame_name << ": error " << err);
    CHECK(err <= tol);
  }
}

// Bit-identical where the compiler evaluates a*b+c as written. Where it may contract
// them into fused multiply-adds (GCC's default -ffp-contract=fast on targets with an FMA
// unit, which define __FP_FAST_FMA: aarch64, Cortex-M7), the two passes are inlined
// differently and may round differently, by a few ulp of the 1 m scale.
#if defined(__FP_FAST_FMA)
constexpr double pose_pass_tolerance = 1e-15;
#else
constexpr double pose_pass_tolerance = 0.0;
#endif

TEST_CASE("the pose-only pass gives the poses of the pass with velocities (bit-identical without FMA)") {
  for (const auto& v : load_vectors()) {
    PandaKinematicsData<double> with_velocity, poses_only;
    const Eigen::Matrix<double, 7, 1> qd = Eigen::Matrix<double, 7, 1>::Constant(0.3);
    REQUIRE(forward_kinematics(PandaModel{}, with_velocity, v.q, qd) == loom::Status::ok);
    REQUIRE(forward_kinematics(PandaModel{}, poses_only, v.q) == loom::Status::ok);
    CHECK_FALSE(poses_only.has_velocities);
    for (int f = 0; f < frame_count; ++f) {
      CHECK((with_velocity.rotation[f] - poses_only.rotation[f]).cwiseAbs().maxCoeff() <=
            pose_pass_tolerance);
      CHECK((with_velocity.position_m[f] - poses_only.position_m[f]).cwiseAbs().maxCoeff() <=
            pose_pass_tolerance);
    }
  }
}
