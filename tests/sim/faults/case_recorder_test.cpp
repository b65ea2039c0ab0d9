// sim::faults::CaseRecorder (loom-faults --out): a case that builds its harness on a model of its own
// (command-speed at 5 m/s, command-limits at 2.5 m/s, both local to the case) is written after
// the case returned, when that model is gone; its replay data must describe the same scene as
// the reference run's, and writing it must not touch freed memory (under ASan it would stop).
#include "loom/sim/faults/case_recorder.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace loom;

namespace {
const panda::CubbyFabricModel& model() {
  static const panda::CubbyFabricModel m = panda::make_cubby_fabric_model();
  return m;
}

/// Runs case `id` with a recorder installed, writes it into `dir`; returns the replay JSON's text.
std::string recorded(const char* id, const std::string& dir) {
  const sim::faults::CaseInfo* c = sim::faults::find_case(id);
  REQUIRE(c != nullptr);
  sim::faults::CaseRecorder recorder;
  sim::faults::CaseResult r = c->run(model());
  r.id = id;
  std::string error;
  const std::vector<std::string> written = recorder.write(dir, r, error);
  REQUIRE(error.empty());
  REQUIRE(written.size() == 1);
  std::ifstream in(written[0]);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The scene part of a replay JSON: from the robot's collision geometry to the cubbies (the
/// model's, independent of the speed and the run).
std::string scene_of(const std::string& json) {
  const std::size_t from = json.find("\"capsules\":");
  const std::size_t to = json.find("\"targets\":");
  REQUIRE(from != std::string::npos);
  REQUIRE(to != std::string::npos);
  REQUIRE(from < to);
  return json.substr(from, to - from);
}
}  // namespace

TEST_CASE("cases on a model of their own are recorded with that model's scene, after it is gone") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "loom_case_recorder_test";
  std::filesystem::create_directories(dir);
  const std::string reference = scene_of(recorded("bus-clean", dir.string()));
  for (const char* id : {"command-speed", "command-limits"}) {
    CAPTURE(id);
    const std::string json = recorded(id, dir.string());
    CHECK(json.find("nan") == std::string::npos);
    CHECK(scene_of(json) == reference);
  }
  std::filesystem::remove_all(dir);
}
