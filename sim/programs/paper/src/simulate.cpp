// Host-only.
#include "loom/sim/paper/simulate.hpp"

#include <algorithm>
#include <cmath>

namespace loom::sim::paper {
namespace {

double point_segment_distance(const Vec<2>& p, const Vec<2>& a, const Vec<2>& b) {
  const Vec<2> ab = b - a;
  const double len2 = double(ab.squaredNorm());
  double t = len2 > 0 ? double((p - a).dot(ab)) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return double((p - (a + Scalar(t) * ab)).norm());
}

double directed(const std::vector<Vec<2>>& a, const std::vector<Vec<2>>& b) {
  double worst = 0;
  for (const auto& p : a) {
    double best = b.size() == 1 ? double((p - b[0]).norm()) : INFINITY;
    for (std::size_t i = 1; i < b.size(); ++i) {
      best = std::min(best, point_segment_distance(p, b[i - 1], b[i]));
      if (best <= worst) break;  // cannot raise the maximum any more
    }
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

double path_distance(const std::vector<Vec<2>>& a, const std::vector<Vec<2>>& b) {
  if (a.empty() || b.empty()) return INFINITY;
  return std::max(directed(a, b), directed(b, a));
}

}  // namespace loom::sim::paper
