// The constants copied into robots/panda/model.hpp equal the reference tables
// they cite (tests/data/panda/*.csv), so a typo in a copy fails here.
#include "loom/robots/panda/model.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "csv.hpp"

using namespace loom::panda;

namespace {
double twist_rad(Twist t) {
  switch (t) {
    case Twist::zero:
      return 0.0;
    case Twist::plus_half_pi:
      return std::numbers::pi / 2;
    case Twist::minus_half_pi:
      return -std::numbers::pi / 2;
  }
  return NAN;
}
}  // namespace

TEST_CASE("the DH table, flange, hand and TCP constants equal panda_dh.csv") {
  const auto rows = loom::test::reference_rows("panda_dh.csv");
  CHECK(rows.size() == 10);
  if (rows.size() != 10) return;  // (no exceptions: REQUIRE would not leave the test case)
  for (int i = 0; i < dof; ++i) {
    INFO("joint " << i + 1);
    CHECK(rows[i][0] == "joint" + std::to_string(i + 1));
    CHECK(PandaModel::dh[i].a_m == std::stod(rows[i][1]));
    CHECK(PandaModel::dh[i].d_m == std::stod(rows[i][2]));
    CHECK(std::abs(twist_rad(PandaModel::dh[i].alpha) - std::stod(rows[i][4])) < 1e-14);
  }
  CHECK(std::stod(rows[7][1]) == 0.0);  // flange a
  CHECK(PandaModel::flange_d_m == std::stod(rows[7][2]));
  CHECK(std::stod(rows[7][4]) == 0.0);                                            // flange alpha
  CHECK(std::abs(PandaModel::hand_rotation_rad - (-0.785398163397448)) < 1e-14);  // rows[8] rpy z
  CHECK(rows[8][7] == "0 0 -0.785398163397448");
  CHECK(PandaModel::tcp_offset_m == std::stod(rows[9][2]));
}

TEST_CASE("the joint limits equal the Franka control-parameters rows of panda_limits.csv") {
  std::map<std::string, const std::array<double, dof>*> table{
      {"q_min", &PandaModel::q_min_rad},           {"q_max", &PandaModel::q_max_rad},
      {"dq_max", &PandaModel::qd_max_rad_s},       {"ddq_max", &PandaModel::qdd_max_rad_s2},
      {"dddq_max", &PandaModel::qddd_max_rad_s3},  {"tau_max", &PandaModel::tau_max_Nm},
      {"dtau_max", &PandaModel::tau_rate_max_Nm_s}};
  std::map<std::string, double> cartesian{
      {"dp_max/translation", PandaModel::ee_translational_velocity_max_m_s},
      {"dp_max/rotation", PandaModel::ee_rotational_velocity_max_rad_s},
      {"ddp_max/translation", PandaModel::ee_translational_acceleration_max_m_s2},
      {"ddp_max/rotation", PandaModel::ee_rotational_acceleration_max_rad_s2},
      {"dddp_max/translation", PandaModel::ee_translational_jerk_max_m_s3},
      {"dddp_max/rotation", PandaModel::ee_rotational_jerk_max_rad_s3}};
  int joint_checked = 0, cartesian_checked = 0;
  for (const auto& row : loom::test::reference_rows("panda_limits.csv")) {
    if (row[0] != "Panda(FER)") continue;
    if (row[1] == "joint" && table.count(row[2])) {
      const int j = row[3].back() - '1';
      INFO(row[2] << " " << row[3]);
      CHECK((*table[row[2]])[j] == std::stod(row[4]));
      ++joint_checked;
    } else if (row[1] == "cartesian" && cartesian.count(row[2] + "/" + row[3])) {
      CHECK(cartesian[row[2] + "/" + row[3]] == std::stod(row[4]));
      ++cartesian_checked;
    }
  }
  CHECK(joint_checked == 7 * 7);
  CHECK(cartesian_checked == 6);
  for (int j = 0; j < dof; ++j) CHECK(PandaModel::q_min_rad[j] < PandaModel::q_max_rad[j]);
}

TEST_CASE("the collision spheres are cuRobo v2 minus link0, fingers moved into the hand frame") {
  const std::map<std::string, Frame> frames{{"panda_link1", Frame::link1}, {"panda_link2", Frame::link2},
                                            {"panda_link3", Frame::link3}, {"panda_link4", Frame::link4},
                                            {"panda_link5", Frame::link5}, {"panda_link6", Frame::link6},
                                            {"panda_link7", Frame::link7}, {"panda_hand", Frame::hand}};
  int k = 0, fingers = 0;
  for (const auto& row : loom::test::reference_rows("panda_collision_spheres.csv")) {
    if (row[0] != "curobo_v2" || row[1] == "panda_link0") continue;
    REQUIRE(k < PandaModel::collision_sphere_count);
    const CollisionSphere& s = PandaModel::collision_spheres[k];
    std::array<double, 3> c{std::stod(row[3]), std::stod(row[4]), std::stod(row[5])};
    INFO("sphere " << k << " (" << row[1] << " " << row[2] << ")");
    if (row[1] == "panda_leftfinger" || row[1] == "panda_rightfinger") {
      // cuRobo's right finger frame is not rotated (its y is already negated),
      // so both fingers shift by +-opening along y and by the finger origin along z.
      const double side = row[1] == "panda_leftfinger" ? 1.0 : -1.0;
      c[1] += side * PandaModel::finger_opening_m;
      c[2] += PandaModel::finger_origin_z_m;
      CHECK(s.frame == Frame::hand);
      ++fingers;
    } else {
      REQUIRE(frames.count(row[1]) == 1);
      CHECK(s.frame == frames.at(row[1]));
    }
    for (int i = 0; i < 3; ++i) CHECK(std::abs(s.center_m[i] - c[i]) < 1e-15);
    CHECK(s.radius_m == std::stod(row[6]));
    ++k;
  }
  CHECK(k == PandaModel::collision_sphere_count);
  CHECK(fingers == 4);
}

TEST_CASE("tcp_reach_bound_m is the triangle-inequality sum of the DH rows, rounded up by < 0.1 mm") {
  const auto& dh = PandaModel::dh;
  CHECK(PandaModel::shoulder_height_m == dh[0].d_m);
  CHECK(dh[1].a_m == 0.0);  // joints 1 and 2 share the shoulder
  CHECK(dh[1].d_m == 0.0);
  CHECK(dh[5].a_m == 0.0);  // o5 = o6
  CHECK(dh[5].d_m == 0.0);
  CHECK(dh[3].d_m == 0.0);
  CHECK(dh[6].d_m == 0.0);
  const double sum = dh[2].d_m + std::abs(dh[3].a_m) + std::hypot(dh[4].a_m, dh[4].d_m) +
                     std::hypot(dh[6].a_m, PandaModel::flange_d_m + PandaModel::tcp_offset_m);
  CHECK(PandaModel::tcp_reach_bound_m >= sum);
  CHECK(PandaModel::tcp_reach_bound_m - sum < 1e-4);
}
