// The forward pass, the point queries and the task maps never touch the heap
// (zero allocations during 10,000 evaluations), nor does the comparison fabric
// (both of its evaluations). The counter replaces malloc/calloc/realloc/free
// and every operator new.
#include <doctest/doctest.h>

#include "loom/robots/panda/comparison_fabric.hpp"
#include "loom/robots/panda/task_maps.hpp"
#include "loom/test/alloc_counter.hpp"
#include "random_configs.hpp"

using namespace loom::panda;
using loom::Scalar;
using loom::Status;

TEST_CASE("10,000 evaluations of the pass, point queries and every task map allocate nothing") {
  // Inputs and outputs are prepared before the window opens.
  loom::test::PandaConfigSampler sampler(21);
  constexpr int n = 10000;
  std::array<loom::Vec<7>, 64> qs, qds;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    qs[i] = sampler.position().cast<Scalar>();
    qds[i] = sampler.velocity().cast<Scalar>();
  }
  PandaKinematicsCache cache;
  const auto ee = end_effector_position_map(cache);
  const auto spheres = collision_points_map(cache);
  const PandaJointSpaceMap joints;
  loom::TaskState<3, 7> ee_out;
  loom::TaskState<7, 7> joint_out;
  PandaCollisionPointsMap::Output sphere_out;
  PandaKinematicsData<double> data;
  PandaKinematicsData<float> data_f;
  Eigen::Matrix<double, 6, 7> J6;
  const auto centers = collision_sphere_centers<double>();
  std::array<PointState<double>, PandaModel::collision_sphere_count> states;
  double checksum = 0;
  int ok = 0;

  loom::test::AllocationWindow window;
  for (int i = 0; i < n; ++i) {
    const loom::Vec<7>& q = qs[i % qs.size()];
    const loom::Vec<7>& qd = qds[i % qds.size()];
    ok += spheres.evaluate(q, qd, sphere_out) == Status::ok;
    ok += ee.evaluate(q, qd, ee_out) == Status::ok;
    ok += joints.evaluate(q, qd, joint_out) == Status::ok;
    const Eigen::Matrix<double, 7, 1> qdd = q.cast<double>(), qdd_v = qd.cast<double>();
    ok += forward_kinematics(PandaModel{}, data, qdd, qdd_v) == Status::ok;
    ok += forward_kinematics(PandaModel{}, data_f, Eigen::Matrix<float, 7, 1>(q.cast<float>()),
                             Eigen::Matrix<float, 7, 1>(qd.cast<float>())) == Status::ok;
    point_states(data, centers, states);
    frame_jacobian(data, Frame::flange, J6);
    checksum += sphere_out[i % 59].x[0] + ee_out.Jdot_qd[1] + states[i % 59].J(0, 0) + J6(5, 6);
  }
  const auto allocations = window.allocations();
  CHECK(allocations == 0);
  CHECK(ok == 5 * n);
  CHECK(std::isfinite(checksum));  // keeps the work observable
}

TEST_CASE("2,000 evaluations of the comparison fabric, fast and by parts, allocate nothing") {
  loom::test::PandaConfigSampler sampler(22);
  std::array<ComparisonFabricInput, 64> inputs;
  for (auto& in : inputs) {
    in.q = sampler.position().cast<Scalar>();
    in.qd = sampler.velocity().cast<Scalar>();
    in.g0 = loom::Vec<3>(Scalar(0.4), Scalar(0.1), Scalar(0.5));
    in.g1 = loom::Vec<3>(Scalar(0), Scalar(0), Scalar(-0.107));
  }
  const ComparisonFabricModel model{};
  static ComparisonFabricData fast;
  static ComparisonFabricPartsData parts;
  constexpr int n = 2000;
  int usable = 0;
  double checksum = 0;

  loom::test::AllocationWindow window;
  for (int i = 0; i < n; ++i) {
    const ComparisonFabricInput& in = inputs[i % inputs.size()];
    usable += loom::is_usable(evaluate_comparison_fabric(model, fast, in));
    usable += loom::is_usable(evaluate_comparison_fabric_by_parts(model, parts, in));
    checksum += double(fast.solve.qdd(i % 7) + parts.solve.qdd(i % 7));
  }
  const auto allocations = window.allocations();
  CHECK(allocations == 0);
  CHECK(usable == 2 * n);
  CHECK(std::isfinite(checksum));  // keeps the work observable
}
