#pragma once
// Records the runs of a fault case (loom-faults --out): every harness the case
// builds while the recorder is installed, as the arm's true state per cycle
// (a CSV) and its replay page's data (sim/replay, docs/replay.md). It only
// reads what it sees, so a case runs the same with and without it. Host-only.
#include <memory>
#include <string>
#include <vector>

#include "loom/sim/faults/campaign.hpp"
#include "loom/sim/faults/harness.hpp"
#include "loom/sim/replay/replay_recorder.hpp"

namespace loom::sim::faults {

class CaseRecorder : public HarnessObserver {
 public:
  CaseRecorder();
  ~CaseRecorder() override;
  CaseRecorder(const CaseRecorder&) = delete;
  CaseRecorder& operator=(const CaseRecorder&) = delete;

  void on_created(FaultHarness& h) override;
  void on_step(FaultHarness& h) override;

  /// Writes `dir`/case_<id>.csv (t_s, q1..q7: the true arm, every cycle) and
  /// case_<id>.replay.json, one pair per harness the case built (the second as
  /// case_<id>-2.*, ...). Returns the JSON paths written, or an error in `error`.
  std::vector<std::string> write(const std::string& dir, const CaseResult& result, std::string& error) const;

 private:
  struct Run {
    const FaultHarness* harness = nullptr;
    /// The harness's model, copied: a case may build its harness on a model of its own (another
    /// speed), gone when the case returns and the run is written.
    std::unique_ptr<panda::CubbyFabricModel> model;
    std::unique_ptr<replay::ReplayRecorder> recorder;  ///< on `model`
    std::vector<double> t;
    std::vector<Vec<panda::dof>> q;
    int goal = -1;
    bool alive = true;
    std::uint32_t starts = 0;
  };
  std::vector<Run> runs_;
  HarnessObserver* before_ = nullptr;
};

}  // namespace loom::sim::faults
