#include "workloads.hpp"

#include <array>
#include <cmath>

#if defined(LOOM_TIMING_HAVE_FABRIC)
#include "loom/core/integrators.hpp"
#include "loom/core/speed_control.hpp"
#include "loom/robots/point2d/particle_fabric.hpp"
#endif

namespace loom::timing {

bool parse_workload(const std::string& name, Workload& out) {
  if (name == "none") return out = Workload::none, true;
  if (name == "synthetic") return out = Workload::synthetic, true;
  if (name == "fabric") return out = Workload::fabric, true;
  return false;
}

const char* to_string(Workload w) {
  switch (w) {
    case Workload::none:
      return "none";
    case Workload::synthetic:
      return "synthetic";
    case Workload::fabric:
      return "fabric";
  }
  return "unknown";
}

bool fabric_available() {
#if defined(LOOM_TIMING_HAVE_FABRIC)
  return true;
#else
  return false;
#endif
}

double synthetic_work(std::uint32_t iterations) {
  std::array<std::array<double, 7>, 7> m{};
  std::array<double, 7> v{};
  for (int i = 0; i < 7; ++i) {
    v[i] = 1.0 + i;
    for (int j = 0; j < 7; ++j) m[i][j] = 1.0 / (1.0 + i + j);  // Hilbert-like, well defined
  }
  for (std::uint32_t k = 0; k < iterations; ++k) {
    std::array<double, 7> w{};
    double norm = 0;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) w[i] += m[i][j] * v[j];
      norm += w[i] * w[i];
    }
    const double inv = 1.0 / std::sqrt(norm);
    for (int i = 0; i < 7; ++i) v[i] = w[i] * inv;
  }
  return v[0];
}

double fabric_work() {
#if defined(LOOM_TIMING_HAVE_FABRIC)
  using namespace loom;
  static const point2d::ParticleScene scene;
  static const auto fabric = point2d::make_particle_fabric(scene, point2d::ParticleFabricParams{});
  static point2d::ParticleFabric::Data data;
  static std::array<Vec<2>, point2d::particle_count> q = point2d::particle_starts(scene);
  static std::array<Vec<2>, point2d::particle_count> qd{};
  static int step = 0;
  // Restart every 5 s so the particles keep moving (a settled fabric is cheaper).
  if (++step % 5000 == 0) {
    q = point2d::particle_starts(scene);
    for (auto& v : qd) v.setZero();
  }
  double checksum = 0;
  for (int i = 0; i < point2d::particle_count; ++i) {
    // A load to time, not a result: a step that fails leaves the particle where it is (euler_step
    // changes nothing then) until the restart above.
    (void)euler_step(q[i], qd[i], Scalar(1e-3), [&](const Vec<2>& qq, const Vec<2>& vv) {
      // evaluate()'s status is also data.channels.status, which the solve checks first (an
      // unusable one gives qdd = 0).
      (void)evaluate(fabric, data, qq, vv);
      return solve_with_damping(data.channels, vv, Scalar(0.5)).qdd;
    });
    checksum += q[i].x();
  }
  return checksum;
#else
  return 0;
#endif
}

}  // namespace loom::timing
