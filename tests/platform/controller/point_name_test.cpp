// Point targets are named without stdio (newlib's printf of a double allocates):
// the name must still be, byte for byte, what snprintf "%.3f" writes on the host.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "loom/platform/controller/controller.hpp"

using namespace loom;

namespace {
bool same_as_snprintf(const panda::CubbyScene& scene, double x, double y, double z) {
  const controller::Target t = controller::make_point_target(scene, Vec<3>(Scalar(x), Scalar(y), Scalar(z)));
  char expected[controller::target_name_capacity];
  std::snprintf(expected, sizeof expected, "(%.3f,%.3f,%.3f)", x, y, z);
  if (std::strcmp(expected, t.name.data()) == 0) return true;
  MESSAGE("snprintf: " << expected << "  name: " << t.name.data());
  return false;
}
}  // namespace

TEST_CASE("a point target's name is what snprintf \"%.3f\" writes, ties, signs, NaN and truncation included") {
  const panda::CubbyScene scene = panda::make_cubby_scene();
  // Halves of the last decimal (exact in binary: ties, rounded to even) and values just beside them.
  for (double v : {0.0005, 0.0015, 0.0025, 0.1235, 0.1245, 2.0625, 2.0635, 0.00049999999999999999, -0.0005,
                   -0.0001, -0.0, 0.0, 1e-320, 123456.7895, 4503599627370495.5, 9007199254740993.0})
    CHECK(same_as_snprintf(scene, v, 0.5, 0.25));
  CHECK(same_as_snprintf(scene, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::infinity()));
  CHECK(same_as_snprintf(scene, -std::numeric_limits<double>::quiet_NaN(), 1e15, -1e15));  // truncated at 39
  std::mt19937_64 rng(7);
  int mismatches = 0;
  for (int i = 0; i < 100000; ++i) {
    const int decade = static_cast<int>(rng() % 12) - 6;  // 1e-6 .. 1e5 m
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double scale = std::pow(10.0, decade);
    // Every fourth value a multiple of 1/2048 m: exact binary, many of them ties at the 4th decimal.
    const double x = i % 4 == 0 ? std::round(u(rng) * 2048.0 * 4) / 2048.0 : u(rng) * scale;
    if (!same_as_snprintf(scene, x, u(rng), u(rng) * 3)) ++mismatches;
    if (mismatches > 5) break;
  }
  CHECK(mismatches == 0);
}
