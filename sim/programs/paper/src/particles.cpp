// Host-only: trajectories in std::vector, strings for JSON.
#include "loom/sim/paper/particles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "loom/sim/paper/output.hpp"

namespace loom::sim::paper {
namespace {

const char* form_name(PolicyForm f) {
  return f == PolicyForm::geometric ? "geometric" : "lagrangian";
}
const char* metric_name(bool gated) {
  return gated ? "velocity_gated" : "position_only";
}

double s_beta_at(const SpeedControlParams& p, double distance) {
  return 0.5 * (std::tanh(-double(p.alpha_beta) * (distance - double(p.radius_r))) + 1.0);
}

void say(ProgressFn progress, const char* line) {
  if (progress) progress(line);
}

// L_ex = qd'qd / v_d equals v_d at |qd| = v_d (execution_energy.hpp).
SpeedControlParams speed_params_for(const ParticlesConfig& c, double v_d) {
  SpeedControlParams p = c.speed_control;
  p.desired_execution_energy = Scalar(v_d);
  return p;
}

Trajectory<2> run_one(const ParticlesConfig& c, const point2d::ParticleFabric& fabric, const Vec<2>& start,
                      const SpeedControlParams* speed, double beta) {
  const Vec<2> target = c.scene.target;
  if (speed) {
    const SpeedControlParams p = *speed;
    return simulate(fabric, start, Vec<2>::Zero(), c.dt_s, c.duration_s, Integrator::rk4,
                    [&](const RootChannels<2>& ch, const Vec<2>& q, const Vec<2>& qd) {
                      return solve_with_speed_control(ch, qd, (q - target).norm(), p);
                    });
  }
  return simulate(fabric, start, Vec<2>::Zero(), c.dt_s, c.duration_s, Integrator::rk4,
                  [&](const RootChannels<2>& ch, const Vec<2>&, const Vec<2>& qd) {
                    return solve_with_damping(ch, qd, Scalar(beta));
                  });
}

ParticleRun summarise(const ParticlesConfig& c, Trajectory<2>&& t) {
  ParticleRun r;
  r.min_clearance_m = INFINITY;
  for (const auto& s : t.samples)
    r.min_clearance_m =
        std::min(r.min_clearance_m, double((s.q - c.scene.obstacle_center).norm() - c.scene.obstacle_radius));
  r.final_error_m = double((t.samples.back().q - c.scene.target).norm());
  r.entered_obstacle = r.min_clearance_m <= 0;
  r.reached =
      t.status == Status::ok && std::isfinite(r.final_error_m) && r.final_error_m < c.reach_tolerance_m;
  r.trajectory = std::move(t);
  return r;
}

std::vector<Vec<2>> path_of(const Trajectory<2>& t) {
  std::vector<Vec<2>> p;
  p.reserve(t.samples.size());
  for (const auto& s : t.samples) p.push_back(s.q);
  return p;
}

SpeedProfileStats speed_stats(const ParticlesConfig& c, const char* strategy,
                              std::vector<Trajectory<2>>&& runs) {
  SpeedProfileStats st;
  st.strategy = strategy;
  const double v_d = c.speed_test_v_d;
  st.all_reached_target = true;
  for (const auto& t : runs) {
    double t_reach = INFINITY, t_rise_end = INFINITY, band = 0;
    bool risen = false;
    for (const auto& s : t.samples) {
      const double v = double(s.qd.norm());
      const double distance = double((s.q - c.scene.target).norm());
      if (s_beta_at(c.speed_control, distance) > c.damping_region_s_beta)
        break;  // damping region: window ends
      if (t_reach == INFINITY && v >= c.reach_fraction * v_d) t_reach = s.t;
      if (!risen && std::abs(v / v_d - 1.0) <= c.rise_end_band) {
        t_rise_end = s.t;
        risen = true;
      }
      if (risen) band = std::max(band, std::abs(v / v_d - 1.0));
    }
    if (!risen) band = INFINITY;
    st.t_reach_s.push_back(t_reach);
    st.t_rise_end_s.push_back(t_rise_end);
    st.hold_band.push_back(band);
    st.worst_t_reach_s = std::max(st.worst_t_reach_s, t_reach);
    st.worst_t_rise_end_s = std::max(st.worst_t_rise_end_s, t_rise_end);
    st.worst_hold_band = std::max(st.worst_hold_band, band);
    const double err = double((t.samples.back().q - c.scene.target).norm());
    if (!(t.status == Status::ok && err < c.reach_tolerance_m)) st.all_reached_target = false;
  }
  st.trajectories = std::move(runs);
  return st;
}

}  // namespace

ParticlesResult run_particles(const ParticlesConfig& c, ProgressFn progress) {
  ParticlesResult res;
  const auto starts = point2d::particle_starts(c.scene);
  char line[200];
  for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian}) {
    for (bool gated : {false, true}) {
      for (double v_d : c.desired_speeds) {
        point2d::ParticleFabricParams fp = c.fabric;
        fp.form = form;
        fp.velocity_gated_obstacle = gated;
        fp.desired_speed = Scalar(v_d);
        const auto fabric = point2d::make_particle_fabric(c.scene, fp);
        const SpeedControlParams sp = speed_params_for(c, v_d);
        int reached = 0;
        for (int i = 0; i < point2d::particle_count; ++i) {
          ParticleRun r = summarise(c, run_one(c, fabric, starts[i], &sp, 0));
          r.form = form;
          r.velocity_gated = gated;
          r.desired_speed = v_d;
          r.particle = i;
          reached += r.reached ? 1 : 0;
          res.runs.push_back(std::move(r));
        }
        std::snprintf(line, sizeof line, "particles: %-10s %-14s v_d=%.1f: %d/%d reached the target",
                      form_name(form), metric_name(gated), v_d, reached, point2d::particle_count);
        say(progress, line);
      }
    }
  }
  // Path spread across the desired speeds (first vs last of desired_speeds).
  for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian}) {
    for (bool gated : {false, true}) {
      PathSpread sp;
      sp.form = form;
      sp.velocity_gated = gated;
      double sum = 0;
      for (int i = 0; i < point2d::particle_count; ++i) {
        const ParticleRun *slow = nullptr, *fast = nullptr;
        for (const auto& r : res.runs) {
          if (r.form != form || r.velocity_gated != gated || r.particle != i) continue;
          if (r.desired_speed == c.desired_speeds.front()) slow = &r;
          if (r.desired_speed == c.desired_speeds.back()) fast = &r;
        }
        const double d = path_distance(path_of(slow->trajectory), path_of(fast->trajectory));
        sum += d;
        sp.max_m = std::max(sp.max_m, d);
      }
      sp.mean_m = sum / point2d::particle_count;
      res.spreads.push_back(sp);
    }
  }
  // Speed control vs basic damping, geometric fabric with the gated metric.
  {
    point2d::ParticleFabricParams fp = c.fabric;
    fp.form = PolicyForm::geometric;
    fp.velocity_gated_obstacle = true;
    fp.desired_speed = Scalar(c.speed_test_v_d);
    const auto fabric = point2d::make_particle_fabric(c.scene, fp);
    const SpeedControlParams sp = speed_params_for(c, c.speed_test_v_d);
    std::vector<Trajectory<2>> controlled, damped;
    for (int i = 0; i < point2d::particle_count; ++i) {
      controlled.push_back(run_one(c, fabric, starts[i], &sp, 0));
      damped.push_back(run_one(c, fabric, starts[i], nullptr, c.basic_damping_beta));
    }
    res.speed_control = speed_stats(c, "speed_control", std::move(controlled));
    res.basic_damping = speed_stats(c, "basic_damping", std::move(damped));
    std::snprintf(line, sizeof line,
                  "particles: speed control v_d=%.1f: 90%% of v_d after %.2f s, within %.1f%% from the rise's end "
                  "(%.2f s) until damping; basic damping beta=%.0f: %.2f s, %.1f%%",
                  c.speed_test_v_d, res.speed_control.worst_t_reach_s,
                  100 * res.speed_control.worst_hold_band, res.speed_control.worst_t_rise_end_s,
                  c.basic_damping_beta, res.basic_damping.worst_t_reach_s,
                  100 * res.basic_damping.worst_hold_band);
    say(progress, line);
  }
  res.geometric_all_reach = true;
  for (const auto& r : res.runs)
    if (r.form == PolicyForm::geometric && (!r.reached || r.entered_obstacle))
      res.geometric_all_reach = false;
  res.geometric_spread_smaller = true;
  for (const auto& g : res.spreads) {
    if (g.form != PolicyForm::geometric) continue;
    for (const auto& l : res.spreads)
      if (l.form == PolicyForm::lagrangian && l.velocity_gated == g.velocity_gated && !(g.mean_m < l.mean_m))
        res.geometric_spread_smaller = false;
  }
  res.speed_control_reaches_in_time = res.speed_control.worst_t_reach_s <= 1.5;
  res.speed_control_holds_band = res.speed_control.worst_hold_band <= c.hold_band_limit;
  return res;
}

std::string particles_json(const ParticlesConfig& c, const ParticlesResult& r) {
  Json runs = Json::array();
  for (const auto& run : r.runs)
    runs.push_back({{"fabric", form_name(run.form)},
                    {"obstacle_metric", metric_name(run.velocity_gated)},
                    {"v_d", run.desired_speed},
                    {"particle", run.particle},
                    {"final_error_m", run.final_error_m},
                    {"min_clearance_m", run.min_clearance_m},
                    {"reached", run.reached},
                    {"entered_obstacle", run.entered_obstacle}});
  Json spreads = Json::array();
  for (const auto& s : r.spreads)
    spreads.push_back({{"fabric", form_name(s.form)},
                       {"obstacle_metric", metric_name(s.velocity_gated)},
                       {"mean_m", s.mean_m},
                       {"max_m", s.max_m}});
  auto profile = [&](const SpeedProfileStats& s) {
    return Json{{"t_reach_s", s.worst_t_reach_s},
                {"t_rise_end_s", s.worst_t_rise_end_s},
                {"hold_band", s.worst_hold_band},
                {"all_reached_target", s.all_reached_target}};
  };
  return Json{{"experiment", "particles"},
              {"runs", runs},
              {"path_spread", spreads},
              {"speed_control",
               {{"v_d", c.speed_test_v_d},
                {"t_reach_s", r.speed_control.worst_t_reach_s},
                {"t_rise_end_s", r.speed_control.worst_t_rise_end_s},
                {"hold_band", r.speed_control.worst_hold_band},
                {"hold_band_limit", c.hold_band_limit},
                {"all_reached_target", r.speed_control.all_reached_target}}},
              {"basic_damping", {{"beta", c.basic_damping_beta}, {"profile", profile(r.basic_damping)}}},
              {"expected",
               {{"geometric_all_reach", r.geometric_all_reach},
                {"geometric_spread_smaller", r.geometric_spread_smaller},
                {"speed_control_reaches_in_time", r.speed_control_reaches_in_time},
                {"speed_control_holds_band", r.speed_control_holds_band}}}}
      .dump();
}

std::string write_particles_outputs(const std::string& dir, const ParticlesConfig& c,
                                    const ParticlesResult& r) {
  if (auto e = make_directories(dir); !e.empty()) return e;
  // One CSV per (fabric, metric, v_d): particle, t, x, y, vx, vy.
  for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian})
    for (bool gated : {false, true})
      for (double v_d : c.desired_speeds) {
        CsvTable t{{"particle", "t_s", "x_m", "y_m", "vx_mps", "vy_mps"}, {}};
        for (const auto& run : r.runs) {
          if (run.form != form || run.velocity_gated != gated || run.desired_speed != v_d) continue;
          for (const auto& s : run.trajectory.samples)
            t.rows.push_back({double(run.particle), s.t, double(s.q[0]), double(s.q[1]), double(s.qd[0]),
                              double(s.qd[1])});
          t.rows.push_back({});  // blank line: gnuplot starts a new curve per particle
        }
        char name[128];
        std::snprintf(name, sizeof name, "/particles_%s_%s_v%.0f.csv", form_name(form), metric_name(gated),
                      v_d);
        if (auto e = write_csv(dir + name, t); !e.empty()) return e;
      }
  for (const SpeedProfileStats* s : {&r.speed_control, &r.basic_damping}) {
    CsvTable t{{"particle", "t_s", "speed_mps", "x_m", "y_m", "eta", "s_beta"}, {}};
    for (std::size_t i = 0; i < s->trajectories.size(); ++i) {
      for (const auto& x : s->trajectories[i].samples)
        t.rows.push_back({double(i), x.t, double(x.qd.norm()), double(x.q[0]), double(x.q[1]), double(x.eta),
                          double(x.s_beta)});
      t.rows.push_back({});
    }
    if (auto e = write_csv(dir + "/speed_" + s->strategy + ".csv", t); !e.empty()) return e;
  }
  // Paths: rows = obstacle metric, columns = fabric kind; v_d = 2 solid, v_d = 4 dashed.
  std::string g = format(
      "set terminal pngcairo size 1200,1000 font ',10'\nset output '%s/particles_paths.png'\n"
      "set datafile separator ','\nset multiplot layout 2,2 title 'Particles: paths at v_d = %g (blue) and "
      "%g "
      "(red, dashed); target = black square'\nset size ratio -1\nunset key\n"
      "set xrange [%g:%g]\nset yrange [-3:3]\n"
      "set object 1 circle at %g,%g size %g fc rgb 'gray' fs solid 0.5 noborder\n"
      "set object 2 rect center %g,%g size 0.15,0.15 fc rgb 'black' fs solid\n",
      dir.c_str(), c.desired_speeds.front(), c.desired_speeds.back(), double(c.scene.target[0]) - 1.5,
      double(c.scene.start_x) + 0.5, double(c.scene.obstacle_center[0]), double(c.scene.obstacle_center[1]),
      double(c.scene.obstacle_radius), double(c.scene.target[0]), double(c.scene.target[1]));
  for (bool gated : {false, true})
    for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian})
      g += format(
          "set title '%s fabric, %s obstacle metric'\n"
          "plot '%s/particles_%s_%s_v%.0f.csv' skip 1 using 3:4 with lines lc rgb '#1f4e9c' lw 1.2, "
          "'%s/particles_%s_%s_v%.0f.csv' skip 1 using 3:4 with lines lc rgb '#c0392b' dt 2 lw 1.2\n",
          form_name(form), gated ? "G_b(x, xd) (velocity gated)" : "G_b(x) (position only)", dir.c_str(),
          form_name(form), metric_name(gated), c.desired_speeds.front(), dir.c_str(), form_name(form),
          metric_name(gated), c.desired_speeds.back());
  g += "unset multiplot\n";
  if (auto e = run_gnuplot(dir + "/particles_paths.gp", g); !e.empty()) return e;
  g = format(
      "set terminal pngcairo size 1200,500 font ',10'\nset output '%s/particles_speed.png'\n"
      "set datafile separator ','\nset multiplot layout 1,2\nunset key\nset xlabel 't [s]'\n"
      "set ylabel '|qd| [m/s]'\nset yrange [0:*]\nset xrange [0:%g]\n"
      "set arrow 1 from 0,%g to %g,%g nohead dt 3 lc rgb 'black'\n"
      "set title '(a) basic damping, beta = %g'\nplot '%s/speed_basic_damping.csv' skip 1 using 2:3 with "
      "lines lw 1\n"
      "set title '(b) speed control, v_d = %g'\nplot '%s/speed_speed_control.csv' skip 1 using 2:3 with "
      "lines lw 1\n"
      "unset multiplot\n",
      dir.c_str(), c.duration_s, c.speed_test_v_d, c.duration_s, c.speed_test_v_d, c.basic_damping_beta,
      dir.c_str(), c.speed_test_v_d, dir.c_str());
  return run_gnuplot(dir + "/particles_speed.gp", g);
}

}  // namespace loom::sim::paper
