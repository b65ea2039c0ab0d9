// loom-replay: the replay data of a Panda run (sim/replay, docs/replay.md) from a trajectory
// CSV alone -- loom-sim --log over vcan, where the controller is another process and neither
// program sees both the arm and the tour. Host program.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "loom/sim/replay/replay_recorder.hpp"

using namespace loom;

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: loom-replay TRAJECTORY.csv [--targets LIST] [--base x,y,yaw] [--label TEXT]\n"
               "                   [--out FILE.replay.json] [--help]\n"
               "\n"
               "Writes the replay data of a Panda run (docs/replay.md; scripts/replay makes the page) from\n"
               "a CSV with a header naming the columns t_s and q1..q7 (rad; loom-sim --log, loom-panda\n"
               "--log, loom-paper's pair and speed CSVs, loom-faults' case CSVs). The CSV holds no\n"
               "command, so the limit ratios are left out (null); the goal is inferred: the next target\n"
               "once the end effector came within 1 cm of the current one.\n"
               "\n"
               "  --targets LIST  the tour, cubby names separated by ','\n"
               "  --base x,y,yaw  the robot's base in the cubby world (m, m, rad; default 0,0,0)\n"
               "  --label TEXT    the run's name on the page (default: the CSV's file name)\n"
               "  --out FILE      where to write (default: the CSV's name with .replay.json)\n"
               "exit status: 0 written, 1 the CSV cannot be read or the file written, 2 bad arguments.\n");
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

bool parse_number(const std::string& s, double& x) {
  char* end = nullptr;
  errno = 0;
  x = std::strtod(s.c_str(), &end);
  return !s.empty() && errno == 0 && end != nullptr && *end == '\0' && std::isfinite(x);
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv, targets, label, out;
  double base[3] = {0, 0, 0};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "loom-replay: %s needs a value (see --help)\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--targets") {
      targets = value();
    } else if (a == "--base") {
      const std::vector<std::string> p = split(value(), ',');
      if (p.size() != 3 || !parse_number(p[0], base[0]) || !parse_number(p[1], base[1]) ||
          !parse_number(p[2], base[2])) {
        std::fprintf(stderr, "loom-replay: --base wants x,y,yaw\n");
        return 2;
      }
    } else if (a == "--label") {
      label = value();
    } else if (a == "--out") {
      out = value();
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "loom-replay: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    } else if (csv.empty()) {
      csv = a;
    } else {
      std::fprintf(stderr, "loom-replay: one CSV at a time (got '%s' and '%s')\n", csv.c_str(), a.c_str());
      return 2;
    }
  }
  if (csv.empty()) {
    usage(stderr);
    return 2;
  }
  const panda::CubbyFabricModel model =
      panda::make_cubby_fabric_model({Scalar(base[0]), Scalar(base[1]), Scalar(base[2])});
  sim::replay::ReplayRecorder rec(model);
  std::vector<Vec<3>> tour;
  std::vector<std::string> names;
  for (const std::string& name : split(targets, ',')) {
    if (name.empty()) continue;
    names.push_back(name);
    const int c = model.scene.find(name.c_str());
    if (c < 0) {
      std::fprintf(stderr, "loom-replay: no cubby called '%s'\n", name.c_str());
      return 2;
    }
    rec.add_cubby_target(c);
    tour.push_back(model.scene.cubbies[std::size_t(c)].target);
  }

  std::ifstream in(csv);
  std::string line;
  if (!in || !std::getline(in, line)) {
    std::fprintf(stderr, "loom-replay: cannot read %s\n", csv.c_str());
    return 1;
  }
  const std::vector<std::string> header = split(line, ',');
  int t_col = -1, q_col[7] = {-1, -1, -1, -1, -1, -1, -1};
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "t_s") t_col = int(k);
    for (int j = 0; j < 7; ++j)
      if (header[k].size() == 2 && header[k][0] == 'q' && header[k][1] == char('1' + j)) q_col[j] = int(k);
  }
  for (int j = 0; j < 7; ++j)
    if (t_col < 0 || q_col[j] < 0) {
      std::fprintf(stderr, "loom-replay: %s has no columns t_s and q1..q7 in its header\n", csv.c_str());
      return 1;
    }
  supervisor::TrajectoryRatios unknown;
  unknown.velocity_ratio = unknown.acceleration_ratio = unknown.jerk_ratio =
      std::numeric_limits<Scalar>::quiet_NaN();
  panda::PandaKinematicsData<Scalar> kin;
  std::size_t goal = 0, rows = 0;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line, ',');
    double t = 0;
    Vec<7> q;
    bool ok = int(cells.size()) > t_col && parse_number(cells[std::size_t(t_col)], t);
    for (int j = 0; j < 7 && ok; ++j) {
      double x = 0;
      ok = int(cells.size()) > q_col[j] && parse_number(cells[std::size_t(q_col[j])], x);
      q(j) = Scalar(x);
    }
    if (!ok) {
      std::fprintf(stderr, "loom-replay: %s:%d: not a row of numbers\n", csv.c_str(), line_no);
      return 1;
    }
    if (panda::forward_kinematics(model.kinematics, kin, q) != Status::ok) {
      std::fprintf(stderr, "loom-replay: %s:%d: a joint position is not finite\n", csv.c_str(), line_no);
      return 1;
    }
    const Vec<3> ee = panda::point_position(kin, model.end_effector);
    while (goal + 1 < tour.size() && double((ee - tour[goal]).norm()) < 0.01) {
      ++goal;
      rec.add_event(t, "goal " + names[goal]);
    }
    rec.record(t, q, tour.empty() ? -1 : int(goal), unknown);
    ++rows;
  }
  if (rows == 0) {
    std::fprintf(stderr, "loom-replay: %s has no rows\n", csv.c_str());
    return 1;
  }
  sim::replay::ReplayRunInfo info;
  info.label = label.empty() ? csv.substr(csv.find_last_of('/') + 1) : label;
  info.program = "loom-replay " + csv;
  info.csv = csv.substr(csv.find_last_of('/') + 1);
  info.facts = {{"limit ratios", "not in the CSV"}, {"goal", "inferred from the path (1 cm)"}};
  rec.set_info(info);
  if (out.empty()) out = sim::replay::replay_path_for(csv);
  if (const std::string e = rec.write(out); !e.empty()) {
    std::fprintf(stderr, "loom-replay: %s\n", e.c_str());
    return 1;
  }
  std::printf("replay data: %s (%zu rows, %zu samples)\n", out.c_str(), rows, rec.sample_count());
  return 0;
}
