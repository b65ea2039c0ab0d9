// A geometric fabric for a point in the plane, built from loom::core's parts
// and stepped on the host:
//   - a point attractor on x = q - target (the forcing term),
//   - a circular obstacle on x = |q - center| / r - 1 (a geometric term with a
//     velocity-gated barrier metric: it acts only while the point approaches),
//   - the execution energy qd'qd / v_d on q (what speed control regulates).
// Every control period: evaluate the fabric (forward pass through the maps,
// backward pass of every term into the root's channels), solve at the root
// with speed control, integrate with explicit Euler. Prints the path every
// 0.5 s; exits 0 if the point ends within 1 cm of the target without ever
// touching the obstacle, 1 otherwise.
#include <cmath>
#include <cstdio>

#include "loom/core/core.hpp"

// loom's firmware flags (no exceptions, no RTTI) stay with loom's own
// libraries: a program that uses them keeps its language whole.
#if !defined(__cpp_exceptions) || !defined(__cpp_rtti)
#error "loom's firmware flags reached a program that did not ask for them (loom::firmware_flags)"
#endif

int main() {
  using loom::Scalar;
  using loom::Vec;
  const Vec<2> target(-2, 0);
  const Vec<2> obstacle_center(0, 0);
  const Scalar obstacle_radius = 0.5;

  loom::AttractorTerm<2> attractor;  // the paper's particle values by default
  attractor.params.form = loom::PolicyForm::lagrangian;
  attractor.params.as_forcing_term = true;
  loom::CircleRepulsionTerm obstacle;
  obstacle.params.form = loom::PolicyForm::geometric;

  const Scalar desired_speed = 1;  // m/s
  const auto fabric = loom::make_fabric<2>(
      loom::attach(loom::OffsetMap<2>{target}, attractor),
      loom::attach(loom::CircleDistanceMap<2>{obstacle_center, obstacle_radius}, obstacle),
      loom::attach(loom::IdentityMap<2>{}, loom::ExecutionEnergy<2>::for_desired_speed(desired_speed)));
  decltype(fabric)::Data data;  // per-cycle scratch: the maps' states and the root channels

  loom::SpeedControlParams speed;
  speed.radius_r = Scalar(0.5);  // start damping half a metre from the target
  speed.desired_execution_energy = desired_speed;

  Vec<2> q(2, 0.2), qd = Vec<2>::Zero();
  const Scalar dt = Scalar(0.001);
  Scalar min_clearance = (q - obstacle_center).norm() - obstacle_radius;
  int unusable = 0;
  std::printf("    t [s]      x [m]      y [m]  |qd| [m/s]\n");
  for (int step = 0; step <= 10000; ++step) {
    if (step % 500 == 0)
      std::printf("%9.2f %10.4f %10.4f %10.4f\n", double(step) * double(dt), double(q.x()), double(q.y()),
                  double(qd.norm()));
    const loom::Status status = loom::euler_step(q, qd, dt, [&](const Vec<2>& q_now, const Vec<2>& qd_now) {
      // evaluate()'s status is also the channels' status, which the solve checks first.
      (void)loom::evaluate(fabric, data, q_now, qd_now);
      return loom::solve_with_speed_control(data.channels, qd_now, (q_now - target).norm(), speed).qdd;
    });
    if (!loom::is_usable(status) || !loom::is_usable(data.channels.status)) ++unusable;
    min_clearance = std::fmin(min_clearance, (q - obstacle_center).norm() - obstacle_radius);
  }
  const Scalar error = (q - target).norm();
  std::printf("final error %.4f m, smallest clearance to the obstacle %.4f m, unusable steps %d\n", double(error),
              double(min_clearance), unusable);
  return error < Scalar(0.01) && min_clearance > 0 && unusable == 0 ? 0 : 1;
}
