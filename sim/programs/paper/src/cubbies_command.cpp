// loom-paper cubbies and loom-paper speeds (host program entries).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <string>

#include "loom/platform/programs/command_line.hpp"
#include "loom/robots/panda/cubby_fabric_params_by_name.hpp"
#include "loom/sim/paper/command.hpp"
#include "loom/sim/paper/cubbies.hpp"
#include "loom/sim/paper/output.hpp"
#include "loom/sim/replay/replay_recorder.hpp"

namespace loom::sim::paper {

namespace {

void to_stderr(const std::string& line) {
  std::fprintf(stderr, "%s\n", line.c_str());
}

/// Options of both subcommands beyond the common ones; unknown ones are errors.
struct CubbyOptions {
  CommonOptions common;
  int max_pairs = -1;
  std::string bases = "all";
  bool ablation = true;
  double time_limit_s = 10;
  CubbyPlant plant = CubbyPlant::sim;
  bool plant_given = false;
  bool both_plants = false;  ///< speeds --plant both: the ideal plant's table and the sim plant's beside it
  double dwell_s = 0.2;
  std::string pair_from, pair_to;                             ///< --pair FROM,TO: that one pair only
  std::vector<int> pair_layers{3};                            ///< --layers L,...: --pair with these layers
  std::vector<std::pair<std::string, double>> fabric_params;  ///< --set NAME=VALUE
  std::vector<std::string> tour;                              ///< speeds --tour A,B,...
  int random_n = 0;                                           ///< cubbies --random N (0: the named pairs)
  unsigned long long seed = 1;                                ///< cubbies --seed S
  int first = 0;                                              ///< cubbies --first K
  double wall_clearance_m = RandomCubbyFamily{}.wall_clearance_m;  ///< cubbies --wall-clearance M
  double hand_clearance_m = RandomCubbyFamily{}.hand_clearance_m;  ///< cubbies --hand-clearance M
};

/// The values of CubbyOptions as given (CLI11 takes the command line apart; validate() reads them).
struct CubbyArguments {
  std::string pairs, bases, plant, pair, dwell, tour, random, seed, first, wall_clearance, hand_clearance,
      layers, time_limit;
  std::vector<std::string> set;  ///< --set NAME=VALUE, every one given
};

/// Adds every option of cubbies and speeds to `app` (the common ones too).
void add_cubby_options(CLI::App& app, CubbyOptions& o, CubbyArguments& a) {
  programs::configure(app);
  add_common_options(app, o.common);
  app.add_option("--pairs", a.pairs);
  app.add_option("--bases", a.bases);
  app.add_option("--plant", a.plant);
  app.add_option("--pair", a.pair);
  app.add_option("--dwell", a.dwell);
  programs::add_repeatable_option(app, "--set", a.set);
  app.add_option("--tour", a.tour);
  app.add_option("--random", a.random);
  app.add_option("--seed", a.seed);
  app.add_option("--first", a.first);
  app.add_option("--wall-clearance", a.wall_clearance);
  app.add_option("--hand-clearance", a.hand_clearance);
  app.add_option("--layers", a.layers);
  app.add_flag_callback("--no-ablation", [&o] { o.ablation = false; });
  app.add_option("--time-limit", a.time_limit);
}

/// The options given in `app`, checked and converted into `o`. \return an error message, empty if
/// every one is valid.
std::string validate(const CLI::App& app, const CubbyArguments& a, CubbyOptions& o) {
  auto given = [&](const char* name) { return app.count(name) > 0; };
  if (given("--pairs")) o.max_pairs = std::atoi(a.pairs.c_str());
  if (given("--bases")) o.bases = a.bases;
  if (given("--plant")) {
    const std::string& v = a.plant;
    if (v != "sim" && v != "ideal" && v != "both") return "--plant needs sim or ideal (speeds: also both)";
    o.plant = v == "sim" ? CubbyPlant::sim : CubbyPlant::ideal;
    o.both_plants = v == "both";
    o.plant_given = true;
  }
  if (given("--pair")) {
    const std::size_t comma = a.pair.find(',');
    if (comma == std::string::npos) return "--pair needs FROM,TO (cubby names)";
    o.pair_from = a.pair.substr(0, comma);
    o.pair_to = a.pair.substr(comma + 1);
  }
  if (given("--dwell")) {
    if (std::atof(a.dwell.c_str()) < 0) return "--dwell needs seconds >= 0";
    o.dwell_s = std::atof(a.dwell.c_str());
  }
  for (const std::string& v : a.set) {
    const std::size_t eq = v.find('=');
    if (eq == std::string::npos) return "--set needs NAME=VALUE";
    const std::string name = v.substr(0, eq);
    const char* value = v.c_str() + eq + 1;
    char* end = nullptr;
    const double x = std::strtod(value, &end);
    panda::CubbyFabricParams probe;
    if (end == value || *end != '\0' || !std::isfinite(x)) return "--set " + name + " needs a number";
    if (!set_fabric_param(probe, name, x))
      return "--set: no fabric parameter '" + name + "' (known: " + fabric_param_names() + ")";
    o.fabric_params.emplace_back(name, x);
  }
  if (given("--tour")) {
    if (a.tour.empty()) return "--tour needs cubby names, comma-separated";
    o.tour.clear();
    for (std::size_t p = 0;;) {
      const std::size_t comma = a.tour.find(',', p);
      o.tour.push_back(a.tour.substr(p, comma == std::string::npos ? std::string::npos : comma - p));
      if (comma == std::string::npos) break;
      p = comma + 1;
    }
  }
  if (given("--random")) {
    if (std::atoi(a.random.c_str()) <= 0) return "--random needs a number of problems > 0";
    o.random_n = std::atoi(a.random.c_str());
  }
  if (given("--seed")) {
    char* end = nullptr;
    o.seed = std::strtoull(a.seed.c_str(), &end, 10);
    if (end == a.seed.c_str() || *end != '\0') return "--seed needs a non-negative integer";
  }
  if (given("--first")) {
    if (std::atoi(a.first.c_str()) < 0) return "--first needs an index >= 0";
    o.first = std::atoi(a.first.c_str());
  }
  if (given("--wall-clearance")) {
    const double m = std::atof(a.wall_clearance.c_str());
    if (!(m >= 0) || m > 0.13) return "--wall-clearance needs metres in [0, 0.13]";
    o.wall_clearance_m = m;
  }
  if (given("--hand-clearance")) {
    char* end = nullptr;
    o.hand_clearance_m = std::strtod(a.hand_clearance.c_str(), &end);
    if (end == a.hand_clearance.c_str() || *end != '\0' || o.hand_clearance_m > 0.1)
      return "--hand-clearance needs metres <= 0.1 (negative: keep every point)";
  }
  if (given("--layers")) {
    const std::string& v = a.layers;
    if (v.empty()) return "--layers needs 1, 2 or 3, comma-separated";
    o.pair_layers.clear();
    for (const char* p = v.c_str(); *p;) {
      if ((*p != '1' && *p != '2' && *p != '3') || (p[1] != ',' && p[1] != '\0'))
        return "--layers needs 1, 2 or 3, comma-separated, got '" + v + "'";
      o.pair_layers.push_back(*p - '0');
      p += p[1] == ',' ? 2 : 1;
    }
  }
  if (given("--time-limit")) {
    if (std::atof(a.time_limit.c_str()) <= 0) return "--time-limit needs seconds > 0";
    o.time_limit_s = std::atof(a.time_limit.c_str());
  }
  return {};
}

/// Parses and checks the command line of `name` (cubbies or speeds). \return -1 to go on, otherwise
/// the exit code (0 after --help, which print_help() printed; 2 on a usage error).
int parse(const char* name, int argc, char** argv, CubbyOptions& o, const std::function<void()>& print_help) {
  CLI::App app{std::string("loom-paper ") + name};
  CubbyArguments a;
  add_cubby_options(app, o, a);
  if (const int status = parse_command_line(app, argc, argv, print_help); status >= 0) return status;
  if (const std::string e = validate(app, a, o); !e.empty()) {
    std::fprintf(stderr, "loom-paper %s: %s (try --help)\n", name, e.c_str());
    return 2;
  }
  return -1;
}

/// The outcome fields every cubby sweep reports, named alike in its JSON, added to `fields`.
void add_outcome_fields(Json& fields, int n, double success, int contacts, int limit_violations,
                        double mean_time_s, double min_clearance_m) {
  fields["n"] = n;
  fields["success"] = success;
  fields["contacts"] = contacts;
  fields["limit_violations"] = limit_violations;
  fields["mean_time_s"] = mean_time_s;
  fields["min_clearance_m"] = min_clearance_m;
}

Json base_json(const SweepSummary& s) {
  Json fields{{"base", s.base}, {"plant", s.plant}};
  add_outcome_fields(fields, s.n, s.success_rate(), s.contacts, s.limit_violations, s.mean_time_s,
                     s.min_clearance_m);
  fields["mean_path_length_m"] = s.mean_path_length_m;
  return fields;
}

void print_summary(const SweepSummary& s) {
  std::printf(
      "  %-20s %3d pairs  success %5.1f%%  contacts %2d  limit violations %2d  mean time %.2f s  "
      "mean path %.2f m  min clearance %.3f m\n",
      s.base.c_str(), s.n, 100 * s.success_rate(), s.contacts, s.limit_violations, s.mean_time_s,
      s.mean_path_length_m, s.min_clearance_m);
}

/// A file name made of `name` (a base's name has parentheses, commas and slashes).
std::string file_safe(std::string name) {
  for (char& c : name)
    if (c == '(' || c == ')' || c == ',' || c == '/') c = '_';
  return name;
}

std::string layers_label(int layers) {
  return layers == 1 ? "layer 1" : format("layers 1-%d", layers);
}

/// The replay page's data of a run beside its CSV (sim/replay; docs/replay.md): the tour's
/// cubbies as its targets, a time-line entry at each goal change.
std::string write_replay(const std::string& csv_path, const panda::CubbyFabricModel& model,
                         const CubbyTrace& trace, const std::vector<int>& tour, sim::replay::ReplayRunInfo info) {
  sim::replay::ReplayRecorder rec(model);
  for (int c : tour) rec.add_cubby_target(c);
  std::size_t goal = 0;
  int last_goal = -1;
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const int cubby = k < trace.goal.size() ? trace.goal[k] : -1;
    for (std::size_t g = goal; g < tour.size(); ++g)
      if (tour[g] == cubby) {
        goal = g;
        break;
      }
    if (cubby >= 0 && cubby != last_goal)
      rec.add_event(trace.t[k], std::string("goal ") + model.scene.cubbies[std::size_t(cubby)].name);
    last_goal = cubby;
    rec.record(trace.t[k], trace.q[k], tour.empty() ? -1 : int(goal),
               k < trace.command.size() ? trace.command[k] : supervisor::TrajectoryRatios{});
  }
  info.csv = csv_path.substr(csv_path.find_last_of('/') + 1);
  rec.set_info(std::move(info));
  return rec.write(sim::replay::replay_path_for(csv_path));
}

/// With --out, a sweep's end-effector paths: ee_paths_<sweep>.csv, one row per 20 ms of every
/// pair (from, to: scene cubby indices; success 0/1; t_s; x_m, y_m, z_m in the robot's frame).
class PathLog {
 public:
  explicit PathLog(std::string dir) : dir_(std::move(dir)) {}
  /// The sweep's on_trace (none without --out).
  std::function<void(const PairResult&, const CubbyTrace&)> collect() {
    table_.columns = {"from", "to", "success", "t_s", "x_m", "y_m", "z_m"};
    table_.rows.clear();
    if (dir_.empty()) return nullptr;
    return [this](const PairResult& r, const CubbyTrace& tr) {
      constexpr std::size_t every = 20;  // 1 ms samples
      for (std::size_t k = 0; k < tr.t.size(); ++k)
        if (k % every == 0 || k + 1 == tr.t.size())
          table_.rows.push_back({double(r.from), double(r.to), r.success ? 1.0 : 0.0, tr.t[k],
                                 double(tr.ee[k](0)), double(tr.ee[k](1)), double(tr.ee[k](2))});
    };
  }
  std::string write(const std::string& sweep) {
    if (dir_.empty()) return "";
    written_[sweep] = table_;
    return write_csv(path(sweep), table_);
  }
  /// The paths of a sweep already written, under another name (the ablation's layers 1-3 is the
  /// nominal base's sweep).
  std::string copy(const std::string& from, const std::string& to) {
    if (dir_.empty() || written_.count(from) == 0) return "";
    return write_csv(path(to), written_[from]);
  }

 private:
  std::string path(const std::string& sweep) const { return dir_ + "/ee_paths_" + file_safe(sweep) + ".csv"; }
  std::string dir_;
  CsvTable table_;
  std::map<std::string, CsvTable> written_;
};

/// One row of cubby_sweeps.csv.
struct SweepRow {
  std::string sweep;
  int layers = 3;
  SweepSummary summary;
};

std::string write_sweeps_csv(const std::string& path, const std::vector<SweepRow>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return "cannot write " + path;
  std::fprintf(f,
               "sweep,base,layers,pairs,successes,pairs_with_contact,limit_violations,mean_time_s,"
               "mean_path_m,min_clearance_m\n");
  for (const SweepRow& r : rows) {
    const SweepSummary& s = r.summary;
    std::fprintf(f, "\"%s\",\"%s\",%d,%d,%d,%d,%d,%.4f,%.4f,%.4f\n", r.sweep.c_str(), s.base.c_str(),
                 r.layers, s.n, s.successes, s.contacts, s.limit_violations, s.mean_time_s,
                 s.mean_path_length_m, s.min_clearance_m);
  }
  return std::fclose(f) == 0 ? "" : "cannot write " + path;
}

/// --pair FROM,TO: one run per base (and per --layers), its trajectory with --out.
int one_pair(const CubbyOptions& o, const std::vector<CubbyBase>& bases, const CubbyRunOptions& run) {
  int failures = 0;
  for (const CubbyBase& b : bases) {
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model(b.pose);
    const int from = model.scene.find(o.pair_from.c_str()), to = model.scene.find(o.pair_to.c_str());
    if (from < 0 || to < 0) {
      std::fprintf(stderr, "loom-paper cubbies: no cubby called '%s'\n",
                   (from < 0 ? o.pair_from : o.pair_to).c_str());
      return 2;
    }
    for (const int layers : o.pair_layers) {
      CubbyRunOptions layer_run = run;
      layer_run.layers = layers;
      CubbyTrace trace;
      const PairResult r = run_pair(model, from, to, layer_run, o.common.out_dir.empty() ? nullptr : &trace);
      std::printf(
          "%s %s -> %s (plant %s%s%s): %s  final error %.4f m  time to target %.2f s  path %.3f m  min "
          "clearance %.3f m  contacts %d (deepest %.4f m)  limit violation %s%s%s\n",
          b.name.c_str(), o.pair_from.c_str(), o.pair_to.c_str(), to_string(run.plant),
          layers == 3 ? "" : ", ", layers == 3 ? "" : layers_label(layers).c_str(),
          r.success ? "success" : "FAIL", r.final_error_m, r.time_to_target_s, r.path_length_m,
          r.min_clearance_m, r.contacts, r.max_depth_m, r.limit_violation ? "yes" : "no",
          r.note.empty() ? "" : "  -- ", r.note.c_str());
      failures += r.success ? 0 : 1;
      if (!o.common.out_dir.empty()) {
        if (auto e = make_directories(o.common.out_dir); !e.empty()) {
          std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
          return 1;
        }
        CsvTable t;
        t.columns = {"t_s", "q1", "q2", "q3", "q4", "q5", "q6", "q7", "x_m", "y_m", "z_m", "speed_m_s"};
        for (std::size_t k = 0; k < trace.t.size(); ++k) {
          std::vector<double> row{trace.t[k]};
          for (int j = 0; j < panda::dof; ++j) row.push_back(double(trace.q[k](j)));
          for (int i = 0; i < 3; ++i) row.push_back(double(trace.ee[k](i)));
          row.push_back(trace.speed[k]);
          t.rows.push_back(std::move(row));
        }
        // Layers 1-3 (the default) keep the plain name; fewer layers add _layers<L>.
        const std::string csv = o.common.out_dir + "/pair_" + file_safe(b.name) +
                                (layers == 3 ? "" : format("_layers%d", layers)) + ".csv";
        if (auto e = write_csv(csv, t); !e.empty()) {
          std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
          return 1;
        }
        sim::replay::ReplayRunInfo info;
        info.label = o.pair_layers.size() > 1 ? layers_label(layers) : b.name;
        info.group = "pair";
        info.order = static_cast<int>(&b - bases.data()) * 10 + layers;
        info.program =
            format("loom-paper cubbies --pair %s,%s --bases %s --plant %s --layers %d", o.pair_from.c_str(),
                   o.pair_to.c_str(), b.name.c_str(), to_string(run.plant), layers);
        info.facts = {{"base", b.name},
                      {"layers", layers_label(layers)},
                      {"result", r.success ? "success" : "FAIL" + (r.note.empty() ? "" : ": " + r.note)},
                      {"final error", format("%.4f m", r.final_error_m)},
                      {"time to target", format("%.2f s", r.time_to_target_s)},
                      {"min clearance", format("%.3f m", r.min_clearance_m)},
                      {"contacts", format("%d", r.contacts)}};
        if (auto e = write_replay(csv, model, trace, {from, to}, info); !e.empty()) {
          std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
          return 1;
        }
      }
    }
  }
  return failures == 0 ? 0 : 1;
}

Json vec3_json(const Vec<3>& v) {
  return Json::array({double(v.x()), double(v.y()), double(v.z())});
}

/// --random N --seed S: problems first .. first + N - 1 of the random family.
int random_family(const CubbyOptions& o, const CubbyRunOptions& run) {
  std::fprintf(stderr, "cubbies: random family, seed %llu, problems %d..%d, plant %s\n", o.seed, o.first,
               o.first + o.random_n - 1, to_string(run.plant));
  RandomCubbyFamily family;
  family.wall_clearance_m = o.wall_clearance_m;
  family.hand_clearance_m = o.hand_clearance_m;
  const RandomSweepResult r = run_random(o.seed, o.first, o.random_n, run, family, to_stderr);
  FILE* const text = o.common.json ? stderr : stdout;  // with --json, stdout carries the JSON alone
  std::fprintf(
      text,
      "random cubby problems (seed %llu, %d from #%d, plant %s): success %.1f%% (%d of %d)  contacts %d  "
      "limit violations %d  mean time %.2f s  min clearance %.3f m\n",
      o.seed, r.n, o.first, to_string(run.plant), 100 * r.success_rate(), r.successes, r.n, r.contacts,
      r.limit_violations, r.mean_time_s, r.min_clearance_m);
  Json failures = Json::array();
  const panda::CubbyScene names = panda::make_cubby_scene();
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    const PairResult& p = r.results[i];
    if (p.success) continue;
    const CubbyProblem& q = r.problems[i];
    std::fprintf(text, "  #%d base (%+.3f, %+.3f, %+.3f rad) %s -> %s: %s, error %.4f m\n", q.index,
                double(q.base.x), double(q.base.y), double(q.base.yaw), names.cubbies[q.start.cubby].name,
                names.cubbies[q.goal.cubby].name, p.note.c_str(), p.final_error_m);
    failures.push_back({{"index", q.index},
                        {"base", {{"x_m", double(q.base.x)}, {"y_m", double(q.base.y)}, {"yaw_rad", double(q.base.yaw)}}},
                        {"from", names.cubbies[q.start.cubby].name},
                        {"to", names.cubbies[q.goal.cubby].name},
                        {"start_m", vec3_json(q.start.target)},
                        {"target_m", vec3_json(q.goal.target)},
                        {"final_error_m", p.final_error_m},
                        {"time_to_target_s", p.time_to_target_s},
                        {"contacts", p.contacts},
                        {"limit_violation", p.limit_violation},
                        {"note", p.note}});
  }
  if (o.common.json) {
    Json fields{{"experiment", "cubbies-random"},
                {"plant", to_string(run.plant)},
                {"seed", o.seed},
                {"first", o.first},
                {"wall_clearance_m", o.wall_clearance_m},
                {"hand_clearance_m", o.hand_clearance_m}};
    int rejected = 0;
    for (const CubbyProblem& q : r.problems) rejected += q.points_rejected;
    fields["points_rejected"] = rejected;
    add_outcome_fields(fields, r.n, r.success_rate(), r.contacts, r.limit_violations, r.mean_time_s,
                       r.min_clearance_m);
    fields["successes"] = r.successes;
    fields["failures"] = failures;
    std::printf("%s\n", fields.dump().c_str());
  }
  return 0;
}

}  // namespace

int cubbies_command(int argc, char** argv) {
  CubbyOptions o;
  const auto print_help = [] {
    std::printf(
        "usage: loom-paper cubbies [--plant sim|ideal] [--bases all|NAME] [--pairs N] [--no-ablation]\n"
        "                          [--time-limit S] [--dwell S] [--out DIR] [--json]\n"
        "       loom-paper cubbies --pair FROM,TO [--plant sim|ideal] [--bases NAME] [--layers 1,2,3]\n"
        "                          [--out DIR]\n"
        "       loom-paper cubbies --random N [--seed S] [--first K] [--wall-clearance M] [--plant "
        "sim|ideal]\n"
        "                          [--json]\n"
        "       (all: [--set NAME=VALUE]... changes a fabric parameter for the run, as in loom-paper "
        "speeds)\n\n"
        "The paper's Franka cubby experiment: every ordered pair of the 10 reachable cubbies (90), the end\n"
        "effector reaching the first and then sent to the second. Success: within 1 cm of the target,\n"
        "inside the target cubby, within the time limit (default 10 s), no contact, no joint-limit\n"
        "violation.\n"
        "  --plant sim (default): loom-panda's controller brings up seven virtual CiA 402 drives and drives\n"
        "    sim's simulated arm (rigid-body dynamics, the drives' position loops) on the in-process "
        "virtual\n"
        "    bus in lockstep, exactly reproducible; judged on the arm's true state; contacts: the\n"
        "    simulator's check (sim/scene, Franka's collision capsules vs the shelf walls) and ours\n"
        "    (capsules vs walls and table); the target reached as the controller decides, then its dwell\n"
        "    (--dwell S, default 0.2 s as loom-panda), the second goal set after the first one's dwell.\n"
        "  --plant ideal: the motion generator's output is the arm's state (perfect tracking); the time\n"
        "    limit to reach the first cubby, then the time limit; contacts: our capsule check.\n"
        "Bases: nominal, rotated 30 deg counter-clockwise, and the\n"
        "perturbed (-0.1 m, +-0.1 m, +-pi/6) and (-0.1 m, +-0.1 m, 0). Then the layer ablation (layers 1,\n"
        "1-2, 1-3) on the nominal base. --pairs N runs only the first N pairs of each sweep (fixed order).\n"
        "--pair FROM,TO runs one pair (e.g. front-low-left,right-high) on each chosen base and, with --out,\n"
        "writes its trajectory (pair_<base>.csv: t, q1..q7, end effector x y z, speed) and its replay\n"
        "data (pair_<base>.replay.json; scripts/replay DIR makes one page of the runs in DIR);\n"
        "--layers 1,2,3 runs it with layer 1, layers 1-2 and layers 1-3 (default 3; "
        "pair_<base>_layers<L>.csv\n"
        "for fewer than 3). A sweep with --out writes cubby_pairs.csv (one row per pair), cubby_sweeps.csv\n"
        "(one row per base and ablation sweep) and ee_paths_<sweep>.csv (every pair's end-effector path,\n"
        "20 ms samples).\n"
        "--random N: N problems of the random family instead (problems K .. K+N-1 of seed S, default\n"
        "seed 1, K 0; the same problems on every run): the base at x, y uniform in +-0.1 m and yaw in\n"
        "+-35 deg, start and target uniform inside two different reachable cubbies, at least 3 cm from\n"
        "every wall and behind the opening (--wall-clearance M: M instead of 0.03 m); the arm settles at\n"
        "the start point, then goes to the target.\n"
        "Success as for the pairs. The tuning record (docs/tuning.md) names the training and validation\n"
        "seeds.\n"
        "Fabric parameters: robots/panda/include/loom/robots/panda/cubby_fabric.hpp "
        "(CubbyFabricParams).\n\n%s",
        common_options_help());
  };
  if (const int status = parse("cubbies", argc, argv, o, print_help); status >= 0) return status;
  std::vector<CubbyBase> bases;
  for (const CubbyBase& b : paper_bases())
    if (o.bases == "all" || o.bases == b.name) bases.push_back(b);
  if (bases.empty()) {
    std::fprintf(stderr, "loom-paper cubbies: unknown base '%s'; bases:", o.bases.c_str());
    for (const CubbyBase& b : paper_bases()) std::fprintf(stderr, " %s", b.name.c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }
  CubbyRunOptions run;
  run.time_limit_s = o.time_limit_s;
  run.plant = o.plant;
  run.dwell_s = o.dwell_s;
  run.fabric_params = o.fabric_params;
  if (!o.pair_from.empty()) return one_pair(o, bases, run);
  if (o.random_n > 0) return random_family(o, run);
  Json base_items = Json::array(), ablation_items = Json::array();
  std::vector<SweepSummary> sweeps;
  std::vector<SweepRow> sweep_rows;
  PathLog path_log(o.common.out_dir);
  if (!o.common.out_dir.empty())
    if (auto e = make_directories(o.common.out_dir); !e.empty()) {
      std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
      return 1;
    }
  std::printf("cubby pairs (layers 1-3, %.0f s per target, plant %s):\n", run.time_limit_s,
              to_string(run.plant));
  for (const CubbyBase& b : bases) {
    std::fprintf(stderr, "cubbies: base %s\n", b.name.c_str());
    sweeps.push_back(run_sweep(b, run, o.max_pairs, to_stderr, path_log.collect()));
    if (auto e = path_log.write(b.name); !e.empty()) {
      std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
      return 1;
    }
    sweep_rows.push_back({b.name, 3, sweeps.back()});
    print_summary(sweeps.back());
    base_items.push_back(base_json(sweeps.back()));
  }
  if (o.ablation) {
    std::printf("layer ablation (nominal base):\n");
    for (int layers = 1; layers <= 3; ++layers) {
      SweepSummary s;
      const std::string sweep = format("layers1-%d", layers);
      if (layers == 3 && !sweeps.empty() && sweeps.front().base == "nominal") {
        s = sweeps.front();
        if (auto e = path_log.copy("nominal", sweep); !e.empty()) {
          std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
          return 1;
        }
      } else {
        CubbyRunOptions r = run;
        r.layers = layers;
        std::fprintf(stderr, "cubbies: ablation, layers 1-%d\n", layers);
        s = run_sweep(paper_bases().front(), r, o.max_pairs, to_stderr, path_log.collect());
        if (auto e = path_log.write(sweep); !e.empty()) {
          std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
          return 1;
        }
      }
      sweep_rows.push_back({sweep, layers, s});
      std::printf("  layers 1-%d: %3d pairs  success %5.1f%%  pairs with contact %2d  min clearance %.3f m\n",
                  layers, s.n, 100 * s.success_rate(), s.contacts, s.min_clearance_m);
      ablation_items.push_back(
          {{"layers", layers}, {"n", s.n}, {"success", s.success_rate()}, {"contacts", s.contacts}});
    }
  }
  if (!o.common.out_dir.empty()) {
    if (auto e = make_directories(o.common.out_dir); !e.empty()) {
      std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
      return 1;
    }
    CsvTable table;
    table.columns = {"base",
                     "from",
                     "to",
                     "success",
                     "final_error_m",
                     "time_to_target_s",
                     "path_length_m",
                     "min_clearance_m",
                     "contacts"};
    for (std::size_t b = 0; b < sweeps.size(); ++b)
      for (const PairResult& r : sweeps[b].pairs)
        table.rows.push_back({double(b), double(r.from), double(r.to), r.success ? 1.0 : 0.0, r.final_error_m,
                              r.time_to_target_s, r.path_length_m, r.min_clearance_m, double(r.contacts)});
    if (auto e = write_csv(o.common.out_dir + "/cubby_pairs.csv", table); !e.empty()) {
      std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
      return 1;
    }
    if (auto e = write_sweeps_csv(o.common.out_dir + "/cubby_sweeps.csv", sweep_rows); !e.empty()) {
      std::fprintf(stderr, "loom-paper cubbies: %s\n", e.c_str());
      return 1;
    }
  }
  if (o.common.json) {
    Json fields{{"experiment", "cubbies"}, {"plant", to_string(run.plant)}, {"bases", base_items}};
    if (o.ablation) fields["ablation"] = ablation_items;
    std::printf("%s\n", fields.dump().c_str());
  }
  return 0;
}

int params_command(int argc, char** argv) {
  CommonOptions common;
  CLI::App app{"loom-paper params"};
  programs::configure(app);
  add_common_options(app, common);
  const auto print_help = [] {
    std::printf(
        "usage: loom-paper params [--json]\n\n"
        "The cubby fabric's parameters that --set NAME=VALUE changes (loom-paper cubbies and speeds,\n"
        "loom-panda), one 'NAME VALUE' line each with its default (CubbyFabricParams,\n"
        "robots/panda/include/loom/robots/panda/cubby_fabric.hpp). docs/tuning.md lists the same and\n"
        "records the runs behind the defaults.\n\n%s",
        common_options_help());
  };
  if (const int status = parse_command_line(app, argc, argv, print_help); status >= 0) return status;
  panda::CubbyFabricParams defaults;
  Json fields = Json::object();
  for (const panda::CubbyFabricParamField& f : panda::cubby_fabric_param_fields) {
    const double v = double(f.field(defaults));
    std::printf("%s %.15g\n", f.name, v);
    fields[f.name] = v;
  }
  if (common.json) std::printf("%s\n", Json{{"experiment", "params"}, {"defaults", fields}}.dump().c_str());
  return 0;
}

int speeds_command(int argc, char** argv) {
  CubbyOptions o;
  const auto print_help = [] {
    std::printf(
        "usage: loom-paper speeds [--plant ideal|sim|both] [--time-limit S] [--tour A,B,...]\n"
        "                         [--set NAME=VALUE]... [--out DIR] [--json]\n"
        "\n"
        "Path consistency (paper, \"Experiment Results\", Table config_path_diff): one task, a tour\n"
        "through targets in 7 cubbies, run at execution speeds 0.5, 0.75, 1.0, 1.5 and 2.0 m/s (the\n"
        "fabric's desired end-effector speed); the 5x5 table of the paper's average arc-length\n"
        "integrals in configuration space,\n"
        "  L = (sum_t |qd_t| dt)^-1 sum_t c(q_t, Q) |qd_t| dt,\n"
        "c(q_t, Q) the minimum distance from q_t to the other path Q (its polyline through 10 ms\n"
        "samples). L is not symmetric; each cell is the mean of both directions (the paper's table is\n"
        "symmetric). The paper's table ranges from 0.0268 to 0.1193. Also printed: the same table for\n"
        "the end-effector paths (m), and per speed the targets reached, path lengths and peak speeds.\n"
        "Each target is left where the arm stops there (within 1 cm, |qd| below 0.1 rad/s per m/s of\n"
        "the speed: the same point of every speed's path) and counts as reached if within 1 cm by the\n"
        "time limit (default 10 s; ideal plant: a leg runs on to twice that until the arm stops).\n"
        "  --plant ideal (default): the fabric's own integral curves, without the Panda's velocity,\n"
        "    acceleration and jerk limits (at 1.5-2 m/s the fabric asks for more than the arm has,\n"
        "    and limiting it changes the paths this table is about).\n"
        "  --plant sim: loom-panda's controller against the simulated arm in lockstep, with the\n"
        "    limits and the supervisor (see loom-paper cubbies --help); a run the supervisor stops is\n"
        "    compared as far as it went.\n"
        "  --plant both: the ideal plant's table, then the sim plant's beside it (JSON: \"sim\").\n"
        "Per speed also: peak |qd_i| / limit_i of every joint (the Panda's velocity limits; JSON\n"
        "peak_joint_speed_ratio, the largest of the seven, and _per_joint), and the table as a multiple\n"
        "of the paper's cells (JSON paper_table: the paper's).\n"
        "  --tour A,B,...: another task (cubby names; default the paper's 7: front-mid-left,\n"
        "    right-low, front-low-center, left-high, front-mid-right, left-low, front-low-left), from\n"
        "    rest in the default configuration nearest the first.\n"
        "  --set NAME=VALUE: change a fabric parameter (CubbyFabricParams,\n"
        "    robots/panda/cubby_fabric.hpp) for this run, e.g. --set boost_gain_scale=0; also in\n"
        "    loom-paper cubbies. Names: %s\n"
        "  --out DIR: per speed speed_<v>.csv (t, q1..q7, end effector x y z, speed; 10 ms rows) and\n"
        "    speed_<v>.replay.json, the replay data (scripts/replay DIR: one page, the speeds toggled).\n"
        "\n"
        "%s",
        fabric_param_names(), common_options_help());
  };
  if (const int status = parse("speeds", argc, argv, o, print_help); status >= 0) return status;
  if (o.both_plants && !o.common.out_dir.empty()) {
    std::fprintf(stderr,
                 "loom-paper speeds: --out writes one plant's paths; use --plant ideal or sim with it\n");
    return 2;
  }
  SpeedsOptions so;
  so.plant = o.plant_given ? o.plant : CubbyPlant::ideal;
  so.time_limit_s = o.time_limit_s;
  so.fabric_params = o.fabric_params;
  if (!o.tour.empty()) so.tour = o.tour;
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  for (const std::string& n : so.tour)
    if (model.scene.find(n.c_str()) < 0) {
      std::fprintf(stderr, "loom-paper speeds: no cubby called '%s'\n", n.c_str());
      return 2;
    }
  // With --json, stdout carries the JSON alone: the tables go to stderr then.
  FILE* const text = o.common.json ? stderr : stdout;
  const std::vector<double>& speeds = so.speeds_m_s;
  const bool paper_speeds = speeds.size() == 5;  // the paper's 0.5 .. 2.0 m/s
  auto print_table = [&](const char* title, const std::vector<std::vector<double>>& t) {
    std::fprintf(text, "%s\n  speed", title);
    for (double v : speeds) std::fprintf(text, "  %6.2f", v);
    std::fprintf(text, "\n");
    for (std::size_t i = 0; i < t.size(); ++i) {
      std::fprintf(text, "  %5.2f", speeds[i]);
      for (double l : t[i]) std::fprintf(text, "  %6.4f", l);
      std::fprintf(text, "\n");
    }
  };
  auto table_json = [](const std::vector<std::vector<double>>& t) { return Json(t); };
  // One plant: run, print, and its JSON fields.
  auto run_plant = [&](CubbyPlant plant, SpeedsResult& res) {
    SpeedsOptions po = so;
    po.plant = plant;
    std::fprintf(stderr, "speeds: tour through %zu cubbies, plant %s\n", po.tour.size(), to_string(plant));
    res = run_speeds(model, po, to_stderr);
    std::fprintf(text, "plant %s:\n", to_string(plant));
    for (const SpeedRun& r : res.runs) {
      std::fprintf(text, 
          "%.2f m/s: %d of %d targets reached, %.2f s, joint path %.2f rad, end-effector path %.2f m, peak "
          "end-effector speed %.2f m/s, peak joint speed %.2f rad/s, peak |qd_i| / limit_i",
          r.speed_m_s, r.reached, r.targets, r.duration_s, r.joint_path_rad, r.ee_path_m, r.peak_ee_speed_m_s,
          r.peak_joint_speed_rad_s);
      for (double x : r.peak_joint_speed_ratio) std::fprintf(text, " %.2f", x);
      std::fprintf(text, "\n");
    }
    print_table("average arc-length integral in configuration space (rad), mean of both directions:",
                res.table);
    if (paper_speeds) {
      std::vector<std::vector<double>> ratio(5, std::vector<double>(5, 0.0));
      for (std::size_t i = 0; i < 5; ++i)
        for (std::size_t j = 0; j < 5; ++j)
          if (i != j) ratio[i][j] = res.table[i][j] / paper_path_table[i][j];
      print_table("the same as a multiple of the paper's cell (its Table config_path_diff):", ratio);
    }
    print_table("the same for the end-effector paths (m):", res.ee_table);
    Json peak = Json::array(), peak_joints = Json::array(), reached = Json::array(), targets = Json::array(),
         peak_ee = Json::array(), joint_path = Json::array();
    for (const SpeedRun& r : res.runs) {
      peak.push_back(r.max_peak_joint_speed_ratio());
      peak_joints.push_back(Json(r.peak_joint_speed_ratio));
      reached.push_back(r.reached);
      targets.push_back(r.targets);
      peak_ee.push_back(r.peak_ee_speed_m_s);
      joint_path.push_back(r.joint_path_rad);
    }
    return Json{{"plant", to_string(plant)},
                {"table", table_json(res.table)},
                {"ee_table", table_json(res.ee_table)},
                {"reached", reached},
                {"targets", targets},
                {"peak_joint_speed_ratio", peak},
                {"peak_joint_speed_ratio_per_joint", peak_joints},
                {"peak_ee_speed_mps", peak_ee},
                {"joint_path_rad", joint_path}};
  };
  SpeedsResult res;
  Json fields = run_plant(so.plant, res);
  if (paper_speeds) std::fprintf(text, "paper (its Table config_path_diff): 0.0268 .. 0.1193\n");
  if (o.both_plants) {
    SpeedsResult sim_res;
    fields["sim"] = run_plant(CubbyPlant::sim, sim_res);
  }
  if (!o.common.out_dir.empty()) {
    if (auto e = make_directories(o.common.out_dir); !e.empty()) {
      std::fprintf(stderr, "loom-paper speeds: %s\n", e.c_str());
      return 1;
    }
    for (std::size_t i = 0; i < res.runs.size(); ++i) {
      const CubbyTrace& tr = res.runs[i].trace;
      CsvTable t;
      t.columns = {"t_s", "q1", "q2", "q3", "q4", "q5", "q6", "q7", "x_m", "y_m", "z_m", "speed_m_s"};
      for (std::size_t k = 0; k < tr.t.size(); k += 10) {
        std::vector<double> row{tr.t[k]};
        for (int j = 0; j < panda::dof; ++j) row.push_back(double(tr.q[k](j)));
        for (int a = 0; a < 3; ++a) row.push_back(double(tr.ee[k](a)));
        row.push_back(tr.speed[k]);
        t.rows.push_back(std::move(row));
      }
      const std::string csv = o.common.out_dir + format("/speed_%.2f.csv", speeds[i]);
      if (auto e = write_csv(csv, t); !e.empty()) {
        std::fprintf(stderr, "loom-paper speeds: %s\n", e.c_str());
        return 1;
      }
      const SpeedRun& r = res.runs[i];
      sim::replay::ReplayRunInfo info;
      info.label = format("%.2f m/s", speeds[i]);
      info.group = "speeds";
      info.order = static_cast<int>(i);
      info.program = format("loom-paper speeds --plant %s (v_d = %.2f m/s)", to_string(so.plant), speeds[i]);
      info.facts = {{"execution speed", format("%.2f m/s", speeds[i])},
                    {"targets reached", format("%d of %d", r.reached, r.targets)},
                    {"duration", format("%.2f s", r.duration_s)},
                    {"joint path", format("%.2f rad", r.joint_path_rad)},
                    {"end-effector path", format("%.2f m", r.ee_path_m)},
                    {"peak end-effector speed", format("%.2f m/s", r.peak_ee_speed_m_s)}};
      if (!r.note.empty()) info.facts.emplace_back("first failure", r.note);
      std::vector<int> tour;
      for (const std::string& n : so.tour) tour.push_back(model.scene.find(n.c_str()));
      if (auto e = write_replay(csv, model, tr, tour, info); !e.empty()) {
        std::fprintf(stderr, "loom-paper speeds: %s\n", e.c_str());
        return 1;
      }
    }
    std::string g = format(
        "set terminal pngcairo size 1200,500 font ',10'\nset output '%s/speeds_paths.png'\n"
        "set datafile separator ','\nset multiplot layout 1,2\nset key outside\n"
        "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset title 'end-effector path, top view'\nplot ",
        o.common.out_dir.c_str());
    for (std::size_t i = 0; i < res.runs.size(); ++i)
      g += format("%s'%s/speed_%.2f.csv' skip 1 using 9:10 with lines title '%.2f m/s'", i ? ", " : "",
                  o.common.out_dir.c_str(), speeds[i], speeds[i]);
    g += "\nset xlabel 't [s]'\nset ylabel 'speed [m/s]'\nset title 'end-effector speed'\nplot ";
    for (std::size_t i = 0; i < res.runs.size(); ++i)
      g += format("%s'%s/speed_%.2f.csv' skip 1 using 1:12 with lines title '%.2f m/s'", i ? ", " : "",
                  o.common.out_dir.c_str(), speeds[i], speeds[i]);
    g += "\nunset multiplot\n";
    if (auto e = run_gnuplot(o.common.out_dir + "/speeds_paths.gp", g); !e.empty())
      std::fprintf(stderr, "loom-paper speeds: %s\n", e.c_str());
  }
  if (o.common.json) {
    Json paper_rows = Json::array();
    for (const auto& row : paper_path_table) paper_rows.push_back(Json(row));
    Json all{{"experiment", "speeds"}, {"speeds_mps", speeds}};
    all.update(fields);  // after the two above, in the order run_plant gave them
    all["paper_table"] = paper_rows;
    std::printf("%s\n", all.dump().c_str());
  }
  return 0;
}

}  // namespace loom::sim::paper
