// How the cubby fabric's collision layer scales: callgrind instructions of one
// collision pass (cubby_collision.hpp, add_collision_barriers: broad phase,
// nearest walls, barriers, their pull-backs) with K barrier spheres on the
// Panda (15, 30, 59, 120) against W walls (6, 22, 60), at the state of the
// cubby-cycle benchmark (cubby_bench_state.hpp), beside the whole cubby cycle
// and its own collision pass measured the same way. Each count is one
// valgrind run of this program (`--case`), started by the program itself.
//
// The sphere sets: 59 is the fitted (cuRobo) set of PandaModel; 15 and 30
// take every 59/K-th of it (spread over the whole arm); 120 adds the 59 again
// shifted by half a radius along their frame's +z, and two more shifted
// along -z. The scenes: 22 is the cubby scene (three shelves and the
// table); 6 is its right-hand shelf alone (the one the arm moves toward);
// 60 is the cubby scene with 38 boxes (5 x 5 x 10 cm) standing in its
// cubbies, three to a cubby, grouped with their shelf.
#include <valgrind/callgrind.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "cubby_bench_state.hpp"

namespace {
using loom::Scalar;
using loom::Vec;
namespace panda = loom::panda;

constexpr std::array<int, 4> sphere_counts = {15, 30, 59, 120};
constexpr std::array<int, 3> wall_counts = {6, 22, 60};
constexpr long default_cycles = 200;

void usage() {
  std::puts(
      "usage: loom_bench_collision_scaling [--json] [--cycles N] [--help]\n"
      "  Callgrind instructions of one collision pass of the cubby fabric with K barrier\n"
      "  spheres (15, 30, 59, 120) against W walls (6, 22, 60), and of the whole cubby cycle\n"
      "  and its own collision pass, N passes each (default 200), one valgrind run per count\n"
      "  (valgrind must be on the PATH). Prints a table, or with --json one JSON line.\n"
      "  --case K W | --case fabric-layer | --case fabric-cycle  (what each valgrind run does;\n"
      "  --state H,H,... passes the measured state: 14 hexadecimal floats, q then qd)");
}

/// K spheres (see the header comment), all with the fitted barrier.
template <std::size_t K>
struct SphereSet {
  std::array<panda::PointOnFrame<Scalar>, K> centers{};
  std::array<Scalar, K> radii{};
  std::array<bool, K> cover{};
  panda::SphereClusters<K> clusters{};
  SphereSet() {
    const auto fitted = panda::collision_sphere_centers<Scalar>();
    constexpr std::size_t n = panda::PandaModel::collision_sphere_count;
    for (std::size_t k = 0; k < K; ++k) {
      const std::size_t source = K <= n ? k * n / K : k % n;
      const Scalar r = Scalar(panda::PandaModel::collision_spheres[source].radius_m);
      const std::size_t copy = K <= n ? 0 : k / n;  // 0: as fitted, 1: +z, 2: -z
      centers[k] = fitted[source];
      if (copy > 0) centers[k].offset_m.z() += (copy == 1 ? Scalar(0.5) : Scalar(-0.5)) * r;
      radii[k] = r;
    }
    clusters = panda::make_sphere_clusters(centers);
  }
};

/// W walls (see the header comment) in the shelves' frame (the nominal base: no yaw).
struct Walls {
  std::vector<panda::AlignedBox> walls;
  std::vector<panda::AlignedWallGroup> groups;
  panda::WallSet set() const { return {1, 0, walls.data(), walls.size(), groups.data(), groups.size()}; }
};

void add_group(Walls& out, std::size_t first) {
  Vec<3> lo = Vec<3>::Constant(Scalar(1e30)), hi = Vec<3>::Constant(Scalar(-1e30));
  for (std::size_t i = first; i < out.walls.size(); ++i) {
    lo = lo.cwiseMin(out.walls[i].center - out.walls[i].half_extents);
    hi = hi.cwiseMax(out.walls[i].center + out.walls[i].half_extents);
  }
  // 1 um larger than its walls, as make_cubby_scene's groups.
  out.groups.push_back(
      {{(lo + hi) / 2, (hi - lo) / 2 + Vec<3>::Constant(Scalar(1e-6))}, first, out.walls.size() - first});
}

Walls make_walls(const panda::CubbyScene& scene, int count) {
  Walls out;
  const panda::WallSet all = scene.wall_set();
  if (count == 22) {
    out.walls.assign(all.walls, all.walls + all.count);
    out.groups.assign(all.groups, all.groups + all.group_count);
    return out;
  }
  if (count == 6) {  // the right-hand shelf: group 2 of the scene
    const panda::AlignedWallGroup& g = all.groups[2];
    out.walls.assign(all.walls + g.first, all.walls + g.first + g.count);
    add_group(out, 0);
    return out;
  }
  // 60: each shelf's walls, then the boxes standing in its cubbies (3 a cubby, 38 in all).
  constexpr Scalar s = panda::CubbyLayout::cubby_size, t = panda::CubbyLayout::wall_thickness;
  const Vec<3> half(Scalar(0.025), Scalar(0.025), Scalar(0.05));
  std::size_t boxes = 0, cubby = 0;
  for (std::size_t g = 0; g < all.group_count; ++g) {
    const std::size_t first = out.walls.size();
    for (std::size_t i = all.groups[g].first; i < all.groups[g].first + all.groups[g].count; ++i)
      out.walls.push_back(all.walls[i]);
    const std::size_t shelf_cubbies = g == 0 ? 9 : g < 3 ? 2 : 0;  // front 3x3, the sides 2 each
    for (std::size_t c = 0; c < shelf_cubbies; ++c, ++cubby) {
      const panda::Cubby& k = scene.cubbies[cubby];
      const Vec<3> middle = k.opening_center - k.outward * (s / 2);
      const Vec<3> lateral = k.outward.cross(Vec<3>::UnitZ());
      const Scalar floor_z = k.opening_center.z() - s / 2 + t / 2;
      for (int b = -1; b <= 1 && boxes < 38; ++b, ++boxes) {
        Vec<3> center = middle + lateral * (Scalar(0.09) * Scalar(b));
        center.z() = floor_z + half.z();
        out.walls.push_back({center, half});
      }
    }
    add_group(out, first);
  }
  return out;
}

std::vector<std::string> split_state(const loom::bench::CubbyBenchState& c) {
  std::vector<std::string> out;
  char buf[64];
  for (int j = 0; j < panda::dof; ++j) out.push_back((std::snprintf(buf, sizeof buf, "%a", c.q(j)), buf));
  for (int j = 0; j < panda::dof; ++j) out.push_back((std::snprintf(buf, sizeof buf, "%a", c.qd(j)), buf));
  return out;
}

template <std::size_t K>
void collision_passes(const loom::bench::CubbyBenchState& c, const panda::PandaKinematicsData<Scalar>& kin,
                      const panda::WallSet& walls, long n) {
  static const SphereSet<K> spheres;  // static: the model part, built before the markers
  const loom::CircleRepulsionTerm barrier{c.model.params.collision};
  const panda::BarrierClamp clamp{c.model.params.collision_margin_m, c.model.params.collision_floor_m};
  loom::RootChannelBatch<panda::dof> batch;
  Scalar sink = 0;
  CALLGRIND_START_INSTRUMENTATION;
  for (long i = 0; i < n; ++i) {
    batch.reset();
    const panda::CollisionReport r = panda::add_collision_barriers(
        kin, walls, spheres.centers, spheres.radii, spheres.cover, spheres.clusters,
        [&](std::size_t) { return &barrier; }, clamp, batch);
    sink += r.min_fitted_clearance_m + batch.fabric_energy;
  }
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("%ld passes, %zu spheres, %zu walls: %g\n", n, K, walls.count, double(sink));
}

int run_case(const loom::bench::CubbyBenchState& c, const char* what, int k, int w, long n) {
  panda::PandaKinematicsData<Scalar> kin;
  if (panda::forward_kinematics(c.model.kinematics, kin, c.q, c.qd) != loom::Status::ok) {
    std::fprintf(stderr, "loom_bench_collision_scaling: the benchmark state is not finite\n");
    return 1;
  }
  if (std::strcmp(what, "fabric-cycle") == 0) {
    loom::bench::callgrind_cubby_cycles(c, n);
    return 0;
  }
  if (std::strcmp(what, "fabric-layer") == 0) {  // the fabric's own pass, as evaluate_cubby_fabric calls it
    const panda::CubbyFabricModel& m = c.model;
    const loom::CircleRepulsionTerm fitted{m.params.collision};
    const auto barrier_of = [&](std::size_t i) -> const loom::CircleRepulsionTerm* {
      return i < std::size_t(panda::fitted_point_count) ? &fitted : nullptr;  // defaults: no cover barrier
    };
    loom::RootChannelBatch<panda::dof> batch;
    static panda::CollisionCache<panda::collision_point_count> memos;  // kept from pass to pass, as in its Data
    Scalar sink = 0;
    CALLGRIND_START_INSTRUMENTATION;
    for (long i = 0; i < n; ++i) {
      batch.reset();
      sink += panda::add_collision_barriers(kin, m.scene.wall_set(), m.collision_points, m.collision_radii,
                                            m.collision_cover, m.collision_clusters, barrier_of,
                                            {m.params.collision_margin_m, m.params.collision_floor_m}, batch,
                                            &memos)
                  .min_cover_clearance_m;
    }
    CALLGRIND_STOP_INSTRUMENTATION;
    std::printf("%ld passes: %g\n", n, double(sink));
    return 0;
  }
  const Walls walls = make_walls(c.model.scene, w);
  bool found = false;
  [&]<std::size_t... K>(std::index_sequence<K...>) {
    ((k == int(K) ? (collision_passes<K>(c, kin, walls.set(), n), found = true) : false), ...);
  }
  (std::index_sequence<15, 30, 59, 120>{});
  if (!found) std::fprintf(stderr, "error: no sphere set of %d\n", k);
  return found ? 0 : 2;
}

/// One valgrind run of this program; the instructions between its markers, or -1.
long long count(const std::string& self, const std::vector<std::string>& case_args,
                const std::vector<std::string>& state, long n) {
  char dir[] = "/tmp/loom-collision-scaling.XXXXXX";
  if (mkdtemp(dir) == nullptr) return -1;
  const std::string out = std::string(dir) + "/callgrind.out";
  std::string cmd = "valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=" + out + " '" + self +
                    "' --cycles " + std::to_string(n) + " --case";
  for (const auto& a : case_args) cmd += " " + a;
  cmd += " --state ";
  for (std::size_t i = 0; i < state.size(); ++i) cmd += (i ? "," : "") + state[i];
  cmd += " >/dev/null 2>&1";
  long long total = -1;
  if (std::system(cmd.c_str()) == 0) {
    if (FILE* f = std::fopen(out.c_str(), "r")) {
      char line[512];
      while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, "totals:", 7) == 0) total = std::atoll(line + 7);
      std::fclose(f);
    }
  }
  std::remove(out.c_str());
  rmdir(dir);
  return total;
}
}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  long n = default_cycles;
  std::vector<std::string> case_args, state_args;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      usage();
      return 0;
    } else if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) {
      n = std::strtol(argv[++i], nullptr, 10);
    } else if (std::strcmp(argv[i], "--case") == 0 && i + 1 < argc) {
      case_args.push_back(argv[++i]);
      if (std::strncmp(case_args[0].c_str(), "fabric", 6) != 0 && i + 1 < argc)
        case_args.push_back(argv[++i]);
    } else if (std::strcmp(argv[i], "--state") == 0 && i + 1 < argc) {
      for (const char* p = argv[++i]; *p != '\0';) {  // comma-separated
        const char* end = std::strchr(p, ',');
        state_args.emplace_back(p, end ? end : p + std::strlen(p));
        p = end ? end + 1 : p + std::strlen(p);
      }
    } else {
      std::fprintf(stderr, "error: unknown argument '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }
  if (n <= 0) {
    std::fprintf(stderr, "error: --cycles needs a positive count\n");
    return 2;
  }
  loom::bench::CubbyBenchState c;
  if (!case_args.empty()) {
    if (state_args.size() == 14) {  // the parent's state, exactly (the generator run is not repeated here)
      for (int j = 0; j < panda::dof; ++j) c.q(j) = std::strtod(state_args[j].c_str(), nullptr);
      for (int j = 0; j < panda::dof; ++j) c.qd(j) = std::strtod(state_args[7 + j].c_str(), nullptr);
    }
    const bool fabric = case_args[0].rfind("fabric", 0) == 0;
    return run_case(c, case_args[0].c_str(), fabric ? 0 : std::atoi(case_args[0].c_str()),
                    fabric ? 0 : std::atoi(case_args.size() > 1 ? case_args[1].c_str() : "0"), n);
  }
  const std::string self = argv[0];
  const auto state = split_state(c);
  auto measure = [&](std::vector<std::string> args) {
    std::string name;
    for (const auto& a : args) name += " " + a;
    std::fprintf(stderr, "[collision-scaling] callgrind:%s\n", name.c_str());
    const long long total = count(self, args, state, n);
    if (total < 0) {
      std::fprintf(stderr, "error: the callgrind run of%s failed (is valgrind installed?)\n", name.c_str());
      std::exit(1);
    }
    return double(total) / double(n);
  };
  const double cycle = measure({"fabric-cycle"}), layer = measure({"fabric-layer"});
  std::vector<std::vector<double>> grid;
  for (int k : sphere_counts) {
    grid.emplace_back();
    for (int w : wall_counts) grid.back().push_back(measure({std::to_string(k), std::to_string(w)}));
  }
  if (json) {
    std::printf("{\"passes\": %ld, \"fabric_cycle\": %.1f, \"fabric_collision_layer\": %.1f, \"spheres\": [",
                n, cycle, layer);
    for (std::size_t i = 0; i < sphere_counts.size(); ++i)
      std::printf("%s%d", i ? ", " : "", sphere_counts[i]);
    std::printf("], \"walls\": [");
    for (std::size_t i = 0; i < wall_counts.size(); ++i) std::printf("%s%d", i ? ", " : "", wall_counts[i]);
    std::printf("], \"collision_layer\": [");
    for (std::size_t i = 0; i < grid.size(); ++i) {
      std::printf("%s[", i ? ", " : "");
      for (std::size_t j = 0; j < grid[i].size(); ++j) std::printf("%s%.1f", j ? ", " : "", grid[i][j]);
      std::printf("]");
    }
    std::printf("]}\n");
    return 0;
  }
  std::printf("cubby cycle %.0f instructions, of which its collision pass %.0f\n", cycle, layer);
  std::printf("collision pass, instructions: spheres \\ walls");
  for (int w : wall_counts) std::printf(" %8d", w);
  std::printf("\n");
  for (std::size_t i = 0; i < grid.size(); ++i) {
    std::printf("%27d", sphere_counts[i]);
    for (double v : grid[i]) std::printf(" %8.0f", v);
    std::printf("\n");
  }
  return 0;
}
