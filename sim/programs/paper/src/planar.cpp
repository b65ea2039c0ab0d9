// Host-only: trajectories in std::vector, strings for JSON.
#include "loom/sim/paper/planar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "loom/sim/paper/output.hpp"

namespace loom::sim::paper {
namespace {

constexpr double pi = 3.14159265358979323846;

const char* form_name(PolicyForm f) {
  return f == PolicyForm::geometric ? "geometric" : "lagrangian";
}

void say(ProgressFn progress, const char* line) {
  if (progress) progress(line);
}

// Distance from a circle's surface to the segment a-b (negative: they overlap).
double segment_clearance(const Vec<2>& a, const Vec<2>& b, const planar3::Circle& c) {
  const Vec<2> ab = b - a;
  const double len2 = double(ab.squaredNorm());
  const double t = len2 > 0 ? std::clamp(double((c.center - a).dot(ab)) / len2, 0.0, 1.0) : 0.0;
  return double((c.center - (a + Scalar(t) * ab)).norm() - c.radius);
}

double arm_clearance(const planar3::ArmModel& arm, const Vec<3>& q, const planar3::Circle& c) {
  const auto joints = planar3::joint_positions(arm, q);
  double m = INFINITY;
  for (int k = 0; k < planar3::dof; ++k) m = std::min(m, segment_clearance(joints[k], joints[k + 1], c));
  return m;
}

// A uniform double in [lo, hi) from the standard-defined mt19937 output (std::
// uniform_real_distribution is implementation-defined: not bit-reproducible
// across standard libraries).
double uniform(std::mt19937& rng, double lo, double hi) {
  const double u = double(rng()) / 4294967296.0;
  return lo + (hi - lo) * u;
}

template <int K>
PlanarRun run_scene(const PlanarConfig& config, const planar3::PlanarScene<K>& scene, PolicyForm form) {
  planar3::PlanarFabricParams fp = config.fabric;
  fp.form = form;
  const auto fabric = planar3::make_planar_fabric(scene, fp);
  SpeedControlParams sp = config.speed_control;
  sp.desired_execution_energy = fp.desired_speed;  // L_ex = |qd|^2 / v_d equals v_d at |qd| = v_d
  const planar3::ArmModel arm = fp.arm;
  const Vec<2> target = scene.target;
  PlanarRun run;
  run.form = form;
  run.target = target;
  run.trajectory =
      simulate(fabric, fp.default_config, Vec<3>::Zero(), config.dt_s, config.duration_s, Integrator::rk4,
               [&](const RootChannels<3>& ch, const Vec<3>& q, const Vec<3>& qd) {
                 const Vec<2> ee = planar3::link_point_position(arm, q, planar3::dof - 1, Scalar(1));
                 return solve_with_speed_control(ch, qd, (ee - target).norm(), sp);
               });
  run.min_clearance_m = INFINITY;
  run.min_limit_margin_rad = INFINITY;
  for (const auto& s : run.trajectory.samples) {
    for (const auto& c : scene.obstacles)
      run.min_clearance_m = std::min(run.min_clearance_m, arm_clearance(arm, s.q, c));
    for (int j = 0; j < planar3::dof; ++j)
      run.min_limit_margin_rad =
          std::min(run.min_limit_margin_rad, double(scene.joint_limit - std::abs(s.q[j])));
  }
  const Vec<3> q_end = run.trajectory.samples.back().q;
  run.final_error_m =
      double((planar3::link_point_position(arm, q_end, planar3::dof - 1, Scalar(1)) - target).norm());
  run.reached = run.trajectory.status == Status::ok && std::isfinite(run.final_error_m) &&
                run.final_error_m < config.reach_tolerance_m;
  return run;
}

}  // namespace

planar3::PlanarFabricParams PlanarConfig::default_fabric_params() {
  planar3::PlanarFabricParams p;
  p.arm.link_length_m = {Scalar(0.5), Scalar(0.4), Scalar(0.3)};
  // End-effector attraction (eq. potential_priority, eq. attractor_potential).
  p.attractor.m_high = Scalar(2);
  p.attractor.m_low = Scalar(0.2);
  p.attractor.alpha_m = Scalar(0.75);
  p.attractor.k = Scalar(10);
  p.attractor.alpha_psi = Scalar(10);
  // Obstacles (gated metric). The paper's particle value k_b = 20 is for a 1 m
  // obstacle; the metric in the plane is k_b / (x r)^2, so for our 0.1-0.15 m
  // obstacles k_b = 0.5 gives the same order of priority relative to the
  // attractor's G_psi (a few units) at x ~ 1; with k_b = 20 the barrier's mass
  // (~1e3) made the arm crawl the last centimetres to a target next to it.
  p.obstacle.k_b = Scalar(0.5);
  p.obstacle.alpha_b = Scalar(1);
  p.obstacle.velocity_gated = true;
  // Joint limits (eq. limit_potential), gated metric.
  p.limit.lambda = Scalar(0.25);
  // alpha_1 is small because experiment 3 starts 0.01 rad from two limits
  // (default configuration vs limits +-(pi/2 + 0.01)): alpha_1 / x^2 must stay
  // moderate there; the SmoothReLU (alpha_2..4) acts over the last ~0.2 rad.
  p.limit.alpha_1 = Scalar(1e-4);
  p.limit.alpha_2 = Scalar(2);
  p.limit.alpha_3 = Scalar(20);
  p.limit.alpha_4 = Scalar(0.2);
  p.limit.velocity_gated = true;
  // Default configuration.
  p.default_term.lambda_dc = Scalar(1);
  p.default_term.k = Scalar(8);
  p.default_term.alpha_psi = Scalar(5);
  p.desired_speed = Scalar(1);
  return p;
}

std::vector<PlanarCase> PlanarConfig::default_cases() {
  const Scalar wide = Scalar(pi), narrow = Scalar(pi / 2 + 0.01);
  std::vector<PlanarCase> cases;
  // 1: the target sits 0.13 m below the surface of an obstacle of radius 0.15 m (x = 0.87).
  cases.push_back({1, "target near an obstacle", Vec<2>(Scalar(0.75), Scalar(0.22)), true,
                   planar3::Circle{Vec<2>(Scalar(0.75), Scalar(0.5)), Scalar(0.15)}, wide});
  // 2: tucked under the base, far from the default configuration (which pulls the other way).
  cases.push_back({2, "awkward target", Vec<2>(Scalar(0.15), Scalar(-0.35)), true,
                   planar3::Circle{Vec<2>(Scalar(0.7), Scalar(-0.3)), Scalar(0.1)}, wide});
  // 3: the mirror image of the start: q ~ [-1.55, 1.55, 1.55], every joint near its opposite limit.
  cases.push_back(
      {3, "extreme target", Vec<2>(Scalar(0.42), Scalar(-0.2)), false, planar3::Circle{}, narrow});
  return cases;
}

PlanarRun run_planar_case(const PlanarConfig& config, const PlanarCase& c, PolicyForm form) {
  PlanarRun run;
  if (c.has_obstacle) {
    planar3::PlanarScene<1> scene;
    scene.target = c.target;
    scene.obstacles[0] = c.obstacle;
    scene.joint_limit = c.joint_limit;
    run = run_scene(config, scene, form);
  } else {
    planar3::PlanarScene<0> scene;
    scene.target = c.target;
    scene.joint_limit = c.joint_limit;
    run = run_scene(config, scene, form);
  }
  run.case_id = c.id;
  return run;
}

std::vector<RandomSample> make_random_family(const PlanarConfig& config, bool base_restricted) {
  // Each family has its own stream: the restricted and the full-box family do not share draws.
  std::mt19937 rng(config.random_seed + (base_restricted ? 0u : 1u));
  const planar3::ArmModel arm = config.fabric.arm;
  const Vec<3> q0 = config.fabric.default_config;
  std::vector<RandomSample> family;
  while (int(family.size()) < config.random_count) {
    RandomSample s;
    s.index = int(family.size());
    s.joint_limit = Scalar(pi);
    // A target the arm reaches within its limits: the end effector of a random
    // configuration at least random_joint_margin_rad inside them. The main
    // family keeps to the region the default configuration covers: the base
    // joint within random_base_span_rad of its default angle and the elbows
    // bent in the default's sense (see PlanarConfig).
    const double span = double(s.joint_limit) - config.random_joint_margin_rad;
    for (int j = 0; j < planar3::dof; ++j) {
      double lo = -span, hi = span;
      if (j == 0 && base_restricted) {
        lo = std::max(lo, double(q0[0]) - config.random_base_span_rad);
        hi = std::min(hi, double(q0[0]) + config.random_base_span_rad);
      }
      if (j > 0 && base_restricted && config.random_default_posture) {
        if (q0[j] < 0) hi = 0;
        if (q0[j] > 0) lo = 0;
      }
      s.target_config[j] = Scalar(uniform(rng, lo, hi));
    }
    s.target = planar3::link_point_position(arm, s.target_config, planar3::dof - 1, Scalar(1));
    // One obstacle anywhere in the arm's reach.
    const double reach = double(arm.reach_m());
    s.obstacle.radius = Scalar(uniform(rng, 0.05, 0.12));
    s.obstacle.center = Vec<2>(Scalar(uniform(rng, -reach, reach)), Scalar(uniform(rng, -reach, reach)));
    // The obstacle must leave the arm free at the start and at the target configuration.
    if (arm_clearance(arm, q0, s.obstacle) < config.random_obstacle_clearance_m) continue;
    if (arm_clearance(arm, s.target_config, s.obstacle) < config.random_obstacle_clearance_m) continue;
    family.push_back(s);
  }
  return family;
}

/// Runs both fabrics on every sample of a family; success fractions out.
static void run_family(const PlanarConfig& config, std::vector<RandomSample>& family, const char* label,
                       ProgressFn progress, double& geometric_success, double& lagrangian_success) {
  char line[200];
  int geometric_ok = 0, lagrangian_ok = 0;
  for (auto& s : family) {
    PlanarCase c{0, "random", s.target, true, s.obstacle, s.joint_limit};
    const PlanarRun g = run_planar_case(config, c, PolicyForm::geometric);
    const PlanarRun l = run_planar_case(config, c, PolicyForm::lagrangian);
    s.geometric_error_m = g.final_error_m;
    s.lagrangian_error_m = l.final_error_m;
    s.geometric_reached = g.reached;
    s.lagrangian_reached = l.reached;
    geometric_ok += g.reached ? 1 : 0;
    lagrangian_ok += l.reached ? 1 : 0;
    if ((s.index + 1) % 25 == 0 || s.index + 1 == int(family.size())) {
      std::snprintf(line, sizeof line, "planar: %s %d/%zu: geometric %d reached, lagrangian %d", label,
                    s.index + 1, family.size(), geometric_ok, lagrangian_ok);
      say(progress, line);
    }
  }
  const double n = double(family.size());
  geometric_success = n > 0 ? geometric_ok / n : 0;
  lagrangian_success = n > 0 ? lagrangian_ok / n : 0;
}

PlanarResult run_planar(const PlanarConfig& config, ProgressFn progress) {
  PlanarResult res;
  char line[200];
  res.geometric_reaches_all_cases = true;
  res.lagrangian_misses_all_cases = true;
  for (const auto& c : config.cases) {
    for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian}) {
      PlanarRun run = run_planar_case(config, c, form);
      std::snprintf(line, sizeof line, "planar: case %d (%s), %-10s fabric: final error %.4f m%s%s", c.id,
                    c.name, form_name(form), run.final_error_m,
                    run.trajectory.status == Status::ok ? "" : ", stopped: ",
                    run.trajectory.status == Status::ok ? "" : to_string(run.trajectory.status));
      say(progress, line);
      if (form == PolicyForm::geometric && !run.reached) res.geometric_reaches_all_cases = false;
      if (form == PolicyForm::lagrangian && !(run.final_error_m > config.miss_distance_m))
        res.lagrangian_misses_all_cases = false;
      res.cases.push_back(std::move(run));
    }
  }
  res.random = make_random_family(config, true);
  run_family(config, res.random, "random family", progress, res.geometric_success, res.lagrangian_success);
  if (config.run_full_box_family) {
    res.random_full_box = make_random_family(config, false);
    run_family(config, res.random_full_box, "full-box family (for information)", progress,
               res.full_box_geometric_success, res.full_box_lagrangian_success);
  }
  res.geometric_random_ok = res.geometric_success >= 0.99;
  return res;
}

std::string planar_json(const PlanarConfig&, const PlanarResult& r) {
  Json cases = Json::array();
  for (const auto& run : r.cases)
    cases.push_back({{"case", run.case_id},
                     {"fabric", form_name(run.form)},
                     {"final_error_m", run.final_error_m},
                     {"min_obstacle_clearance_m", run.min_clearance_m},
                     {"min_limit_margin_rad", run.min_limit_margin_rad}});
  Json failures = Json::array();
  for (const auto& s : r.random)
    if (!s.geometric_reached) failures.push_back(s.index);
  return Json{{"experiment", "planar"},
              {"cases", cases},
              {"random",
               {{"n", r.random.size()},
                {"geometric_success", r.geometric_success},
                {"lagrangian_success", r.lagrangian_success},
                {"geometric_failures", failures}}},
              {"random_full_box",
               {{"n", r.random_full_box.size()},
                {"geometric_success", r.full_box_geometric_success},
                {"lagrangian_success", r.full_box_lagrangian_success}}},
              {"expected",
               {{"geometric_reaches_all_cases", r.geometric_reaches_all_cases},
                {"lagrangian_misses_all_cases", r.lagrangian_misses_all_cases},
                {"geometric_random_success_at_least_99", r.geometric_random_ok}}}}
      .dump();
}

std::string write_planar_outputs(const std::string& dir, const PlanarConfig& config, const PlanarResult& r) {
  if (auto e = make_directories(dir); !e.empty()) return e;
  const planar3::ArmModel arm = config.fabric.arm;
  // Per run: the joint trajectory and, for plotting, the arm's joint positions.
  for (const auto& run : r.cases) {
    CsvTable t{{"t_s", "q0", "q1", "q2", "x1", "y1", "x2", "y2", "x_ee", "y_ee"}, {}};
    for (const auto& s : run.trajectory.samples) {
      const auto p = planar3::joint_positions(arm, s.q);
      t.rows.push_back({s.t, double(s.q[0]), double(s.q[1]), double(s.q[2]), double(p[1][0]), double(p[1][1]),
                        double(p[2][0]), double(p[2][1]), double(p[3][0]), double(p[3][1])});
    }
    const std::string name = format("/planar_case%d_%s.csv", run.case_id, form_name(run.form));
    if (auto e = write_csv(dir + name, t); !e.empty()) return e;
  }
  {
    CsvTable t{{"index", "target_x", "target_y", "obstacle_x", "obstacle_y", "obstacle_r",
                "geometric_error_m", "lagrangian_error_m"},
               {}};
    for (const auto& s : r.random)
      t.rows.push_back({double(s.index), double(s.target[0]), double(s.target[1]),
                        double(s.obstacle.center[0]), double(s.obstacle.center[1]), double(s.obstacle.radius),
                        s.geometric_error_m, s.lagrangian_error_m});
    if (auto e = write_csv(dir + "/planar_random.csv", t); !e.empty()) return e;
  }
  // Arm snapshots: rows = cases, columns = Lagrangian | geometric (as the paper's figure);
  // light grey early, dark late; target a green star; final pose in blue.
  std::string g = format(
      "set terminal pngcairo size 1000,1400 font ',10'\nset output '%s/planar_cases.png'\n"
      "set datafile separator ','\nset multiplot layout %zu,2 title 'Planar arm: Lagrangian (left) vs "
      "geometric (right) fabric; target = green star'\nset size ratio -1\nunset key\n"
      "set xrange [-1.3:1.3]\nset yrange [-1.0:1.3]\n",
      dir.c_str(), config.cases.size());
  const int snapshots = 12;
  for (const auto& c : config.cases) {
    for (PolicyForm form : {PolicyForm::lagrangian, PolicyForm::geometric}) {
      const PlanarRun* run = nullptr;
      for (const auto& x : r.cases)
        if (x.case_id == c.id && x.form == form) run = &x;
      g += "unset object\n";
      if (c.has_obstacle)
        g += format("set object 1 circle at %g,%g size %g fc rgb 'gray' fs solid 0.6 noborder\n",
                    double(c.obstacle.center[0]), double(c.obstacle.center[1]), double(c.obstacle.radius));
      g += format("set title 'case %d (%s), %s: final error %.1f mm'\n", c.id, c.name, form_name(form),
                  1000 * run->final_error_m);
      const std::string file = dir + format("/planar_case%d_%s.csv", c.id, form_name(form));
      const std::size_t n = run->trajectory.samples.size();
      const std::size_t every = std::max<std::size_t>(1, n / snapshots);
      g += "plot ";
      for (int k = 0; k <= snapshots; ++k) {
        const std::size_t row = std::min(n - 1, std::size_t(k) * every);
        const int shade = 220 - (180 * k) / snapshots;
        // One snapshot: base -> joint 1 -> joint 2 -> end effector, drawn from the CSV row.
        g += format(
            "'%s' skip %zu every ::0::0 using (0):(0):5:6 with vectors nohead lc rgb '#%02x%02x%02x' lw 2, "
            "'' skip %zu every ::0::0 using 5:6:($7-$5):($8-$6) with vectors nohead lc rgb '#%02x%02x%02x' "
            "lw 2, "
            "'' skip %zu every ::0::0 using 7:8:($9-$7):($10-$8) with vectors nohead lc rgb '#%02x%02x%02x' "
            "lw 2, ",
            file.c_str(), row + 1, shade, shade, shade, row + 1, shade, shade, shade, row + 1, shade, shade,
            shade);
      }
      g += format(
          "'%s' skip 1 using 9:10 with lines lc rgb '#1f4e9c' lw 1, '+' using (%g):(%g) every ::0::0 with "
          "points pt 3 ps 3 lc rgb '#00a000'\n",
          file.c_str(), double(c.target[0]), double(c.target[1]));
    }
  }
  g += "unset multiplot\n";
  if (auto e = run_gnuplot(dir + "/planar_cases.gp", g); !e.empty()) return e;
  g = format(
      "set terminal pngcairo size 700,760 font ',10'\nset output '%s/planar_random.png'\n"
      "set datafile separator ','\nset size ratio -1\nset key below\n"
      "set title 'Random family (n = %zu): geometric %.0f%% / Lagrangian %.0f%% end within 1 cm'\n"
      "set xrange [-1.3:1.3]\nset yrange [-1.3:1.3]\n"
      "set object 1 circle at 0,0 size %g fc rgb 'black' fs empty dt 2\n"
      "plot '%s/planar_random.csv' skip 1 using 4:5:6 with circles lc rgb 'gray' fs transparent solid 0.2 "
      "noborder title 'obstacles', "
      "'' skip 1 using 2:($7 < 0.01 ? $3 : 1/0) with points pt 7 ps 0.8 lc rgb 'black' "
      "title 'target reached by the geometric fabric', "
      "'' skip 1 using 2:($7 < 0.01 ? 1/0 : $3) with points pt 7 ps 1.2 lc rgb 'red' "
      "title 'target missed by the geometric fabric'\n",
      dir.c_str(), r.random.size(), 100 * r.geometric_success, 100 * r.lagrangian_success,
      double(arm.reach_m()), dir.c_str());
  return run_gnuplot(dir + "/planar_random.gp", g);
}

}  // namespace loom::sim::paper
