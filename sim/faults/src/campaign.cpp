// The campaign's cases (see campaign.hpp). Each case: set up the harness, run
// to the start of motion, inject its fault, run to the end, and judge the
// outcome it states. Faults start 1 s after running began (mid-motion).
#include "loom/sim/faults/campaign.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/supervisor/trajectory_meter.hpp"

namespace loom::sim::faults {
namespace {

using controller::ControllerReport;
using controller::Outcome;
using controller::Target;
using controller::TargetRefusal;
using supervisor::Reason;

constexpr std::uint64_t fault_after_cycles = 1000;  ///< 1 s of motion at 1 kHz, then the fault
constexpr std::uint64_t max_cycles = 25'000;        ///< one tour: time limit 8 s per target + margin

std::string fmt(const char* f, double a) {
  char b[96];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
std::string num(std::uint64_t v) {
  return std::to_string(v);
}

std::vector<Target> cubbies(const panda::CubbyFabricModel& m, std::initializer_list<const char*> names) {
  std::vector<Target> t;
  for (const char* n : names) {
    Target x;
    if (controller::make_cubby_target(m.scene, n, x)) t.push_back(x);
  }
  return t;
}
/// The campaign's standard tour: one cubby on the left (about 3 s of motion from the front posture).
std::vector<Target> standard_tour(const panda::CubbyFabricModel& m) {
  return cubbies(m, {"left-high"});
}

struct BusTotals {
  std::uint64_t feedback_missing = 0, unexpected = 0, send_failures = 0, received = 0;
  std::uint64_t error_frames = 0, bus_off_events = 0, restarts = 0, rx_dropped = 0, duplicates = 0;
};
BusTotals totals(const ControllerReport& r) {
  BusTotals t;
  for (std::size_t b = 0; b < r.bus_count; ++b) {
    const controller::BusReport& br = r.buses[b];
    t.feedback_missing += br.feedback_missing;
    t.unexpected += br.unexpected;
    t.send_failures += br.send_failures;
    t.received += br.received;
    t.error_frames += br.counters.error_frames;
    t.bus_off_events += br.counters.bus_off_events;
    t.restarts += br.counters.restarts;
    t.rx_dropped += br.counters.dropped;
    t.duplicates += br.duplicates;
  }
  return t;
}

std::string outcome_text(const ControllerReport& r) {
  std::string s = controller::to_string(r.outcome);
  if (r.outcome == Outcome::supervisor_fault) {
    s = std::string("safe stop: ") + supervisor::to_string(r.supervisor_reason);
    if (r.supervisor_joint >= 0)
      s += " (joint " + num(static_cast<std::uint64_t>(r.supervisor_joint + 1)) + ")";
  } else if (r.outcome == Outcome::startup_failed) {
    s += std::string(": ") + controller::to_string(r.startup.error);
    if (r.startup.error == controller::StartupError::supervisor_refused) {
      s += std::string(" (") + supervisor::to_string(r.startup.supervisor_reason);
      if (r.startup.joint >= 0) s += ", joint " + num(static_cast<std::uint64_t>(r.startup.joint + 1));
      s += ")";
    }
  }
  s += ", " + num(r.targets_reached) + "/" + num(r.target_count) + " reached";
  return s;
}

/// Fill the parts of a result every case shares, from the last controller run.
void record(FaultHarness& h, CaseResult& r) {
  const ControllerReport& rep = h.controller().report();
  r.invariants = h.invariants();
  r.cycles = h.cycles();
  r.controller_outcome = rep.outcome;
  r.reason = rep.supervisor_reason;
  r.joint = rep.supervisor_joint;
  r.targets_reached = rep.targets_reached;
  r.targets_missed = rep.targets_missed;
  r.target_count = rep.target_count;
  r.outcome = outcome_text(rep);
}

bool completed_all(const CaseResult& r) {
  return r.controller_outcome == Outcome::completed && r.targets_reached == r.target_count &&
         r.target_count > 0;
}
bool safe_stop(const CaseResult& r) {
  return r.controller_outcome == Outcome::supervisor_fault;
}

/// Drives at the end: every drive quick-stopped or faulted (holding), none enabled.
bool drives_holding(FaultHarness& h) {
  for (int j = 0; j < controller::joint_count; ++j) {
    const cia402::DriveState s = h.arm().drive(j).state();
    if (s == cia402::DriveState::operation_enabled) return false;
  }
  return true;
}

/// Runs a standard case: bring-up, 1 s of motion, `inject`, then to the end.
template <class Inject>
std::unique_ptr<FaultHarness> run_standard(const panda::CubbyFabricModel& model, const HarnessConfig& cfg,
                                           const std::vector<Target>& targets, Inject inject,
                                           FaultHarness::Hook hook = nullptr, void* user = nullptr) {
  auto h = std::make_unique<FaultHarness>(model, cfg, targets);
  h->start();
  if (!h->run_until_running()) return h;
  h->run(fault_after_cycles);
  inject(*h);
  h->set_hook(hook, user);
  h->run(max_cycles);
  // A stopped controller goes on producing SYNC; let the arm settle a little in view of the invariants.
  for (int k = 0; k < 200; ++k) h->step();
  return h;
}

// ------------------------------------------------------------------ bus faults

CaseResult bus_clean(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "none (reference run)";
  r.expected = "task completes within the limits";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness&) {});
  record(*h, r);
  r.injected = "-";
  r.expected_met = completed_all(r);
  r.visible = true;
  r.visible_as = "-";
  return r;
}

CaseResult bus_loss(const panda::CubbyFabricModel& m, std::uint32_t ppm, const char* what,
                    bool must_complete) {
  CaseResult r;
  r.fault = std::string("bus: ") + what + " of all frames dropped (both buses, both directions)";
  r.expected = must_complete
                   ? "task completes within the limits; losses counted"
                   : "a safe stop (stale feedback or a drive's watchdog) within the limits; losses counted";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [ppm](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 101;
    f.drop_ppm = ppm;
    x.set_bus_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().dropped;
  r.injected = num(r.injections) + " frames dropped";
  const BusTotals t = totals(h->controller().report());
  r.visible = t.feedback_missing > 0;
  r.visible_as = num(t.feedback_missing) + " missing feedback PDOs";
  if (must_complete) {
    r.expected_met = completed_all(r);
  } else {
    r.expected_met = safe_stop(r) && supervisor::is_feedback_loss(r.reason) && drives_holding(*h);
  }
  return r;
}
CaseResult bus_drop_01(const panda::CubbyFabricModel& m) {
  return bus_loss(m, 1000, "0.1 %", true);
}
CaseResult bus_drop_1(const panda::CubbyFabricModel& m) {
  return bus_loss(m, 10'000, "1 %", true);
}
CaseResult bus_drop_10(const panda::CubbyFabricModel& m) {
  return bus_loss(m, 100'000, "10 %", false);
}

/// Set-points the drives dropped as late or out of order (sim/drives VirtualDrive::stale_setpoints).
std::uint64_t stale_setpoints(FaultHarness& h) {
  std::uint64_t n = 0;
  for (int j = 0; j < controller::joint_count; ++j) n += h.arm().drive(j).stale_setpoints();
  return n;
}

CaseResult bus_delay(const panda::CubbyFabricModel& m, std::uint64_t periods) {
  CaseResult r;
  r.fault = "bus: 1 % of frames delayed by " + num(periods) + (periods == 1 ? " cycle" : " cycles");
  r.expected = "task completes within the limits; late feedback counted as missing";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [periods](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 202;
    f.delay_ppm = 10'000;
    f.delay_ns = periods * x.period_ns();
    x.set_bus_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().delayed;
  r.injected = num(r.injections) + " frames delayed";
  const BusTotals t = totals(h->controller().report());
  r.visible = t.feedback_missing > 0;
  r.visible_as = num(t.feedback_missing) + " missing feedback PDOs, " + num(stale_setpoints(*h)) +
                 " late set-points dropped by the drives";
  r.expected_met = completed_all(r);
  return r;
}
CaseResult bus_delay_1(const panda::CubbyFabricModel& m) {
  return bus_delay(m, 1);
}

CaseResult bus_delay_5(const panda::CubbyFabricModel& m) {
  return bus_delay(m, 5);
}

/// The set-point reordering fault of bus-reorder: 1 % of the set-point frames (RPDO1, 0x200 +
/// node) held back by one period and 20 us, so that each arrives just after the next set-point of
/// its joint, which overtook it, and before the SYNC that applies that one (on the default plan
/// the SYNC follows the last set-point of its bus by one FD frame, about 55 us).
void overtake_setpoints(FaultHarness& x) {
  can::FaultConfig f;
  f.seed = 212;
  f.delay_ppm = 10'000;
  f.delay_ns = x.period_ns() + 20'000;
  f.id_mask = 0x780;  // the function code: RPDO1 of every node
  f.id_match = canopen::rpdo_cob_id(1, 0);
  f.sender = static_cast<int>(controller_node);
  x.set_bus_faults(f);
}

CaseResult bus_reorder(const panda::CubbyFabricModel&) {
  CaseResult r;
  r.fault =
      "bus: 1 % of the set-point frames (RPDO1) delayed by one cycle and 20 us, so each arrives after the "
      "next one of its joint (overtaken), at the fastest execution speed";
  r.expected =
      "task completes within the limits; every overtaken set-point dropped by its drive (it carries the "
      "counter of the SYNC it is for) and bridged as a lost one";
  // At the fastest execution speed the controller runs, so that the generator's velocity caps bind
  // (the standard tour stays near 0.7 of the velocity limit); left-high then takes 8.6 s.
  panda::CubbyFabricParams p;
  p.desired_speed_m_s = Scalar(controller::max_execution_speed_m_s);
  const panda::CubbyFabricModel fast = panda::make_cubby_fabric_model({}, p);
  HarnessConfig cfg = default_harness_config(fast);
  cfg.controller.target_time_limit_ns = 12'000'000'000ull;
  const std::vector<Target> tour = cubbies(fast, {"left-high", "right-high"});
  auto h = run_standard(fast, cfg, tour, overtake_setpoints);
  record(*h, r);
  r.injections = h->injected().delayed;
  r.injected = num(r.injections) + " set-points overtaken";
  const std::uint64_t dropped = stale_setpoints(*h);
  r.visible = r.injections > 0 && dropped == r.injections;
  r.visible_as = num(dropped) + " set-points dropped by the drives as out of order";
  r.expected_met = completed_all(r);
  // The same faults with plain CiA 402 set-points, which a drive cannot order: it takes the older
  // one, brakes for a period and catches up with a double step.
  HarnessConfig plain = cfg;
  plain.buses = busplan::without_setpoint_counter(cfg.buses);
  plain.arm.buses = plain.buses;
  auto ref = run_standard(fast, plain, tour, overtake_setpoints);
  r.note = "with plain set-points (no SYNC counter) the same faults drive the true arm to " +
           fmt("%.3f", ref->invariants().sim_velocity_ratio) + " of its velocity limit (here " +
           fmt("%.3f", h->invariants().sim_velocity_ratio) + ")";
  return r;
}

CaseResult bus_duplicate_drives(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: 1 % of the drives' frames received twice";
  r.expected = "task completes within the limits; every duplicate counted by the controller";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 303;
    f.duplicate_ppm = 10'000;
    f.sender = static_cast<int>(drive_node);
    x.set_bus_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().duplicated;
  r.injected = num(r.injections) + " frames duplicated";
  const BusTotals t = totals(h->controller().report());
  r.visible = r.injections > 0 && t.duplicates == r.injections;
  r.visible_as = num(t.duplicates) + " duplicates counted by the controller";
  r.note = "a duplicated CANopen frame carries the same data: counted and dropped";
  r.expected_met = completed_all(r);
  return r;
}

CaseResult bus_duplicate(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: 1 % of all frames received twice (both directions)";
  r.expected =
      "task completes within the limits; at least the duplicates of the drives' frames counted by the "
      "controller";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 303;
    f.duplicate_ppm = 10'000;
    x.set_bus_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().duplicated;
  // The controller sees the copies of what the drives sent. The copies of its own frames go to
  // the drives: a second SYNC makes every drive on that bus send its TPDO again (CiA 301, one
  // synchronous TPDO per SYNC), an identical repeat the controller also counts.
  std::uint64_t from_drives = 0;
  for (std::size_t b = 0; b < h->bus_count(); ++b) from_drives += h->bus(b).node(drive_node).duplicated();
  r.injected = num(r.injections) + " frames duplicated (" + num(from_drives) + " of them the drives')";
  const BusTotals t = totals(h->controller().report());
  r.visible = from_drives > 0 && t.duplicates >= from_drives;
  r.visible_as = num(t.duplicates) + " duplicates counted by the controller";
  r.note = "the rest: drives answering a duplicated SYNC twice";
  r.expected_met = completed_all(r);
  return r;
}

CaseResult bus_corrupt(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: 0.1 % of frames with one payload bit flipped that the CRC missed";
  r.expected = "completes, or a safe stop on implausible feedback; bounded motion";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 404;
    f.corrupt_ppm = 1000;
    x.set_bus_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().corrupted;
  r.injected = num(r.injections) + " frames corrupted";
  r.visible = r.injections > 0 && (completed_all(r) || safe_stop(r));
  r.visible_as = safe_stop(r) ? std::string("supervisor: ") + supervisor::to_string(r.reason)
                              : std::string("bus fault counters only");
  r.note = "an undetected bit error is invisible to CANopen by design (CRC-15/17/21 makes it rare)";
  r.expected_met = completed_all(r) || (safe_stop(r) && drives_holding(*h));
  return r;
}

CaseResult bus_error_frames(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: 1 % of transmissions destroyed by an error frame (retransmitted)";
  r.expected = "task completes within the limits; error frames counted";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 505;
    f.error_frame_ppm = 10'000;
    x.set_bus_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().error_frames;
  r.injected = num(r.injections) + " error frames";
  const BusTotals t = totals(h->controller().report());
  r.visible = t.error_frames > 0;
  r.visible_as = num(t.error_frames) + " error frames on the controller's ports";
  r.expected_met = completed_all(r);
  return r;
}

struct Babbler {
  std::uint64_t sent = 0;
};
void babble(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t, void* user) {
  if (where != FaultHarness::HookPoint::cycle_start) return;
  auto* b = static_cast<Babbler*>(user);
  // Identifier 0x001: above NMT (0x000), below SYNC and every PDO -- wins every arbitration.
  const can::Frame f = can::make_frame(0x001, {0xBA, 0xBB, 0x1E, 0x00, 0xBA, 0xBB, 0x1E, 0x00});
  for (int k = 0; k < 64; ++k)
    if (h.intruder(0).send(f) == can::SendResult::sent) ++b->sent;
}

CaseResult bus_babbling(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: a babbling node floods bus 1 with identifier 0x001";
  r.expected = "a safe stop within the limits (its frames win every arbitration); its frames counted";
  Babbler b;
  auto h = run_standard(
      m, default_harness_config(m), standard_tour(m), [](FaultHarness&) {}, babble, &b);
  record(*h, r);
  r.injections = h->bus(0).node(intruder_node).transmitted();
  r.injected = num(r.injections) + " frames on the bus";
  const BusTotals t = totals(h->controller().report());
  r.visible = t.unexpected > 0;
  r.visible_as = num(t.unexpected) + " unexpected frames, " + num(t.rx_dropped) + " lost on receive";
  r.expected_met = safe_stop(r) && supervisor::is_feedback_loss(r.reason) && drives_holding(*h);
  return r;
}

CaseResult bus_off(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: the controller's CAN controller on bus 1 goes bus-off (recovers after 128x11 bits)";
  r.expected = "a safe stop naming bus-off; the bus recovers (restart counted)";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m),
                        [](FaultHarness& x) { x.bus(0).force_bus_off(controller_node); });
  record(*h, r);
  r.injections = h->injected().bus_offs;
  r.injected = num(r.injections) + " bus-off";
  const BusTotals t = totals(h->controller().report());
  r.visible = t.bus_off_events > 0 && t.restarts > 0;
  r.visible_as = num(t.bus_off_events) + " bus-off, " + num(t.restarts) + " restart";
  r.expected_met = safe_stop(r) && h->latched_ever().has(Reason::bus_off) && drives_holding(*h);
  return r;
}

CaseResult bus_lost(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: bus 2 lost entirely (every frame dropped) mid-motion";
  r.expected = "a safe stop (stale feedback of a joint on bus 2); the drives there stop on their watchdog";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    can::FaultConfig f;
    f.seed = 606;
    f.drop_ppm = 1'000'000;
    x.bus(1).set_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().dropped;
  r.injected = num(r.injections) + " frames dropped";
  const BusTotals t = totals(h->controller().report());
  r.visible = t.feedback_missing > 0;
  r.visible_as = num(t.feedback_missing) + " missing feedback PDOs";
  const controller::PandaBusConfig& bc = h->config().buses;
  const bool joint_on_bus2 = r.joint >= 0 && bc.joints[static_cast<std::size_t>(r.joint)].bus == 1;
  r.expected_met = safe_stop(r) && r.reason == Reason::feedback_stale && joint_on_bus2 && drives_holding(*h);
  return r;
}

/// A bus fault active only while the controller configures the drives (Phase::configuring, the
/// SDO start-up writes), or, with `once`, only until it faulted its first frame.
struct StartupWindowFault {
  can::FaultConfig faults{};
  bool once = false;
  bool armed = false, done = false;
  std::uint64_t configuring_cycles = 0;  ///< cycles the fault was active
  static void hook(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t, void* user) {
    auto& w = *static_cast<StartupWindowFault*>(user);
    if (w.done || !h.controller_alive()) return;
    const bool configuring = h.controller().phase() == controller::Phase::configuring;
    if (!w.armed && configuring && where == FaultHarness::HookPoint::cycle_start) {
      h.set_bus_faults(w.faults);
      w.armed = true;
    }
    if (!w.armed) return;
    if (!configuring || (w.once && h.injected().total() > 0)) {
      h.set_bus_faults(can::FaultConfig{});
      w.done = true;
    } else if (where == FaultHarness::HookPoint::cycle_start) {
      ++w.configuring_cycles;
    }
  }
};

/// Bring-up with `window` faulting the start-up, then the standard tour on a clean bus.
std::unique_ptr<FaultHarness> run_startup_fault(const panda::CubbyFabricModel& model,
                                                StartupWindowFault& window) {
  auto h = std::make_unique<FaultHarness>(model, default_harness_config(model), standard_tour(model));
  h->set_hook(&StartupWindowFault::hook, &window);
  h->start();
  h->run(max_cycles);
  for (int k = 0; k < 200; ++k) h->step();
  return h;
}

std::string sdo_counts(const ControllerReport& rep) {
  return num(rep.sdo_retries) + (rep.sdo_retries == 1 ? " SDO request" : " SDO requests") + " retried, " +
         num(rep.sdo_stale_responses) + (rep.sdo_stale_responses == 1 ? " late answer" : " late answers") +
         " rejected";
}

CaseResult bus_drop_startup(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: 10 % of all frames dropped (both buses, both directions) during the SDO start-up";
  r.expected =
      "every lost SDO frame retried after its timeout, start-up succeeds, task completes; retries counted";
  StartupWindowFault w;
  w.faults.seed = 1010;
  w.faults.drop_ppm = 100'000;
  auto h = run_startup_fault(m, w);
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  r.injections = h->injected().dropped;
  r.injected = num(r.injections) + " frames dropped in " + num(w.configuring_cycles) + " cycles";
  r.visible = rep.sdo_retries > 0;
  r.visible_as = sdo_counts(rep);
  r.note =
      "one retry per transfer that lost its request or response; the other frames dropped were SYNC and "
      "heartbeats, which the start-up does not wait for";
  r.expected_met = completed_all(r) && w.done && rep.sdo_retries <= r.injections;
  return r;
}

/// The first SDO start-up answer of joint 3's drive (once), as a fault window
/// the caller gives its kind (drop or delay).
StartupWindowFault first_sdo_answer_of_joint3(const panda::CubbyFabricModel& m, std::uint64_t seed) {
  StartupWindowFault w;
  w.once = true;
  w.faults.seed = seed;
  w.faults.id_mask = 0x7FF;
  w.faults.id_match = canopen::sdo_response_cob_id(default_harness_config(m).buses.joints[2].drive.node_id);
  w.faults.sender = static_cast<int>(drive_node);
  return w;
}

CaseResult bus_sdo_response_lost(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "bus: the first SDO start-up response of joint 3's drive dropped";
  r.expected = "the write retried once after its 100 ms timeout, start-up succeeds, task completes";
  StartupWindowFault w = first_sdo_answer_of_joint3(m, 1111);
  w.faults.drop_ppm = 1'000'000;
  auto h = run_startup_fault(m, w);
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  r.injections = h->injected().dropped;
  r.injected = num(r.injections) + " frame dropped";
  r.visible = rep.sdo_retries == 1;
  r.visible_as = sdo_counts(rep);
  r.expected_met =
      completed_all(r) && r.injections == 1 && rep.sdo_retries == 1 && rep.sdo_stale_responses == 0;
  return r;
}

CaseResult bus_sdo_response_late(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault =
      "bus: the first SDO start-up response of joint 3's drive delayed by 150 ms (past its 100 ms timeout)";
  r.expected =
      "the write retried once, the late answer rejected (not taken for a later write's), start-up succeeds, "
      "task completes";
  StartupWindowFault w = first_sdo_answer_of_joint3(m, 1212);
  w.faults.delay_ppm = 1'000'000;
  w.faults.delay_ns = 150'000'000;
  auto h = run_startup_fault(m, w);
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  r.injections = h->injected().delayed;
  r.injected = num(r.injections) + " frame delayed";
  r.visible = rep.sdo_retries == 1 && rep.sdo_stale_responses == 1;
  r.visible_as = sdo_counts(rep);
  r.note = "the retry's answer confirmed the write; the delayed one came during later writes";
  r.expected_met =
      completed_all(r) && r.injections == 1 && rep.sdo_retries == 1 && rep.sdo_stale_responses == 1;
  return r;
}

/// One frame dropped on one bus during the NMT boot-up (Phase::booting): the first with
/// identifier `id` from `sender` after the controller started (FaultConfig::max_faults = 1: exactly
/// one, even where several such frames go out in one cycle, as the addressed NMT retries to the
/// drives of one bus do). Armed in the first cycle, so the drives' power-on boot-ups (delivered
/// while the harness started) are not the one dropped.
struct BootUpFrameLost {
  std::size_t bus = 0;
  can::FaultConfig faults{};
  bool armed = false, done = false;
  static void hook(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t, void* user) {
    auto& w = *static_cast<BootUpFrameLost*>(user);
    if (w.done || !h.controller_alive() || where != FaultHarness::HookPoint::cycle_start) return;
    if (!w.armed) {
      h.bus(w.bus).set_faults(w.faults);
      w.armed = true;
      return;
    }
    if (h.bus(w.bus).fault_counters().total() > 0 || h.controller().phase() != controller::Phase::booting) {
      h.bus(w.bus).set_faults(can::FaultConfig{});
      w.done = true;
    }
  }
};

std::string nmt_counts(const ControllerReport& rep) {
  return num(rep.nmt_retries) + (rep.nmt_retries == 1 ? " NMT reset" : " NMT resets") + " sent again, " +
         num(rep.sdo_retries) + (rep.sdo_retries == 1 ? " SDO request" : " SDO requests") + " retried";
}

/// The first frame `id` from `sender` on joint `joint`'s (0-based) bus lost during the boot-up, then
/// the standard tour; `retries`: the NMT resets that must be sent again.
CaseResult boot_up_frame_lost(const panda::CubbyFabricModel& m, int joint, std::uint32_t id, int sender,
                              std::uint64_t seed, std::uint32_t retries) {
  CaseResult r;
  BootUpFrameLost w;
  w.bus = default_harness_config(m).buses.joints[static_cast<std::size_t>(joint)].bus;
  w.faults.seed = seed;
  w.faults.drop_ppm = 1'000'000;
  w.faults.id_mask = 0x7FF;
  w.faults.id_match = id;
  w.faults.sender = sender;
  w.faults.max_faults = 1;
  auto h = std::make_unique<FaultHarness>(m, default_harness_config(m), standard_tour(m));
  h->set_hook(&BootUpFrameLost::hook, &w);
  h->start();
  h->run(max_cycles);
  for (int k = 0; k < 200; ++k) h->step();
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  r.injections = h->injected().dropped;
  r.injected = num(r.injections) + (r.injections == 1 ? " frame dropped" : " frames dropped");
  r.visible = rep.nmt_retries == retries;
  r.visible_as = nmt_counts(rep);
  r.expected_met =
      completed_all(r) && w.done && r.injections == 1 && rep.nmt_retries == retries && rep.sdo_retries == 0;
  return r;
}

CaseResult bus_nmt_reset_lost(const panda::CubbyFabricModel& m) {
  // The reset is one frame to all nodes on each bus (CiA 301 node 0): lost on bus 2, the three
  // drives there (joints 5-7) miss it.
  CaseResult r = boot_up_frame_lost(m, 4, canopen::cob::nmt, static_cast<int>(controller_node), 1313, 3);
  r.fault = "bus: the NMT reset communication (to all nodes) on bus 2 dropped: joints 5-7 miss it";
  r.expected =
      "the reset sent again to each of the three drives after the 300 ms boot-up timeout, start-up "
      "succeeds, task completes; the retries counted";
  r.note =
      "a frame lost on the bus is lost for every drive on it; the retries go to each drive, addressed; "
      "their power-on boot-ups, received before the reset, are not taken for its answers";
  return r;
}

CaseResult bus_boot_up_lost(const panda::CubbyFabricModel& m) {
  const std::uint8_t node = default_harness_config(m).buses.joints[2].drive.node_id;
  CaseResult r =
      boot_up_frame_lost(m, 2, canopen::heartbeat_cob_id(node), static_cast<int>(drive_node), 1414, 1);
  r.fault = "bus: joint 3's boot-up message after the NMT reset dropped";
  r.expected =
      "the reset sent again to joint 3's drive after its 300 ms boot-up timeout, start-up succeeds, task "
      "completes; the retry counted";
  r.note =
      "CiA 301: the NMT command and the boot-up message are unconfirmed and sent once; only the master's "
      "retry recovers";
  return r;
}

// ----------------------------------------------------------------- drive faults

/// After a stop, a new controller run on the same arm: the reset path (NMT reset
/// communication, CiA 402 fault reset, enable) once the cause is gone.
bool reset_completes(FaultHarness& h, std::string& note) {
  h.set_hook(nullptr, nullptr);
  h.restart_controller();
  h.run(max_cycles);
  const ControllerReport& rep = h.controller().report();
  note = "after the stop a new controller run: " + outcome_text(rep);
  return rep.outcome == Outcome::completed && rep.targets_reached == rep.target_count;
}

CaseResult drive_fault(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "drive: joint 3 faults mid-motion (EMCY 0xFF00)";
  r.expected = "a safe stop naming joint 3 (drive fault / EMCY); a reset then works";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m),
                        [](FaultHarness& x) { x.arm().drive(2).faults().fault_at_ns = x.arm().time_ns(); });
  record(*h, r);
  r.injections = 1;
  r.injected = "1 fault";
  r.visible = h->arm().drive(2).emcy_count() > 0 &&
              (r.reason == Reason::drive_fault || r.reason == Reason::emergency_message);
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  const bool stopped = safe_stop(r) && r.joint == 2 && drives_holding(*h);
  r.expected_met = stopped && reset_completes(*h, r.note);
  r.invariants = h->invariants();
  return r;
}

CaseResult drive_reboot(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "drive: joint 5 reboots mid-motion (boot-up heartbeat, pre-operational)";
  r.expected = "a safe stop naming joint 5 (its PDOs stop); a reset then works";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    const std::size_t b = x.config().buses.joints[4].bus;
    x.arm().drive(4).power_on(x.arm().time_ns(), x.drive_port(b), x.arm().state().q(4));
  });
  record(*h, r);
  r.injections = 1;
  r.injected = "1 reboot";
  r.visible = safe_stop(r) && r.joint == 4;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  r.expected_met = safe_stop(r) && r.joint == 4 && supervisor::is_feedback_loss(r.reason) &&
                   drives_holding(*h) && reset_completes(*h, r.note);
  r.invariants = h->invariants();
  return r;
}

/// Joint `joint`'s (0-based) drive reboots on its own in the SDO start-up: power_on (boot-up
/// message, defaults back) right after the drive answered the write that makes `answered` of its
/// writes, in the same cycle, so its boot-up follows that answer on the bus.
/// With `at_nmt_start`, instead: in the cycle the controller sent the NMT start (Phase::enabling),
/// right after the drive took it.
struct RebootDuringConfiguration {
  int joint = 0;
  std::size_t answered = 0;
  bool at_nmt_start = false;
  bool done = false;
  static void hook(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t, void* user) {
    auto& w = *static_cast<RebootDuringConfiguration*>(user);
    if (w.done || !h.controller_alive() || where != FaultHarness::HookPoint::after_drives) return;
    if (w.at_nmt_start) {
      if (h.controller().phase() != controller::Phase::enabling) return;
    } else {
      if (h.controller().phase() != controller::Phase::configuring) return;
      // The controller confirmed completed() writes and sent the next one this cycle; the drive
      // answered it in this cycle's step 3 (lockstep): completed() + 1 answered.
      if (h.controller().startup_writes(w.joint).completed() + 1 < w.answered) return;
    }
    const std::size_t b = h.config().buses.joints[static_cast<std::size_t>(w.joint)].bus;
    h.arm().drive(w.joint).power_on(h.arm().time_ns(), h.drive_port(b), h.arm().state().q(w.joint));
    w.done = true;
  }
};

/// The standard tour with `w` rebooting a drive in the start-up; passes if the start-up configured it
/// again once, without an SDO or NMT retry (at most the answer in flight rejected), and the tour
/// completed.
CaseResult reboot_during_startup(const panda::CubbyFabricModel& m, RebootDuringConfiguration& w) {
  CaseResult r;
  auto h = std::make_unique<FaultHarness>(m, default_harness_config(m), standard_tour(m));
  h->set_hook(&RebootDuringConfiguration::hook, &w);
  h->start();
  h->run(max_cycles);
  for (int k = 0; k < 200; ++k) h->step();
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  r.injections = w.done ? 1 : 0;
  r.injected = num(r.injections) + (r.injections == 1 ? " reboot" : " reboots");
  r.visible = rep.sdo_reconfigurations == 1;
  r.visible_as =
      num(rep.sdo_reconfigurations) +
      (rep.sdo_reconfigurations == 1 ? " drive configured again, " : " drives configured again, ") +
      sdo_counts(rep);
  // At most one late answer: the rebooted drive may still answer the request the master sent
  // before its boot-up reached it; the master, begun again from the first write, rejects it.
  r.expected_met = completed_all(r) && r.injections == 1 && rep.sdo_reconfigurations == 1 &&
                   rep.sdo_retries == 0 && rep.sdo_stale_responses <= 1 && rep.nmt_retries == 0;
  return r;
}

CaseResult drive_reboot_during_sdo(const panda::CubbyFabricModel& m) {
  RebootDuringConfiguration w;
  w.joint = 3;
  w.answered = 10;
  CaseResult r = reboot_during_startup(m, w);
  r.fault = "drive: joint 4 reboots on its own during its SDO start-up, after 10 of its writes answered";
  r.expected =
      "its boot-up taken as lost configuration: its writes begun again from the first, start-up succeeds, "
      "task completes; the re-configuration counted";
  r.note =
      "CiA 301: a boot-up message means the drive left Initialisation, its PDOs back at their defaults; "
      "before, it was ignored and the start-up failed: the drive refused a later mapping write, to a PDO "
      "valid again (CiA 301 7.4.8.8)";
  return r;
}

CaseResult drive_reboot_at_nmt_start(const panda::CubbyFabricModel& m) {
  RebootDuringConfiguration w;
  w.joint = 1;
  w.at_nmt_start = true;
  CaseResult r = reboot_during_startup(m, w);
  r.fault = "drive: joint 2 reboots on its own right after its NMT start, while the drives enable";
  r.expected =
      "its writes again from the first, then its own NMT start and enable, the others holding; start-up "
      "succeeds, task completes; the re-configuration counted";
  r.note =
      "before, the boot-up was ignored and the start-up failed (CiA 402 enable failed): the drive, "
      "pre-operational again, was never started";
  return r;
}

CaseResult drive_silent(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "drive: joint 6 stops answering (disconnected: nothing to or from its node)";
  r.expected = "a safe stop naming joint 6 (stale feedback); its own watchdog stops it";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    const busplan::JointBusConfig& jc = x.config().buses.joints[5];
    can::FaultConfig f;
    f.seed = 707;
    f.drop_ppm = 1'000'000;
    f.id_mask = 0x7F;  // the node-ID bits of every CANopen identifier
    f.id_match = jc.drive.node_id;
    x.bus(jc.bus).set_faults(f);
  });
  record(*h, r);
  r.injections = h->injected().dropped;
  r.injected = num(r.injections) + " frames dropped";
  r.visible = r.reason == Reason::feedback_stale && r.joint == 5;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  r.expected_met = safe_stop(r) && r.reason == Reason::feedback_stale && r.joint == 5 && drives_holding(*h);
  return r;
}

CaseResult drive_freeze(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "drive: joint 2's reported position freezes mid-motion";
  r.expected = "a safe stop naming joint 2 (measured position far from the command)";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m),
                        [](FaultHarness& x) { x.arm().drive(1).faults().freeze_at_ns = x.arm().time_ns(); });
  record(*h, r);
  r.injections = 1;
  r.injected = "1 freeze";
  r.visible = safe_stop(r) && r.joint == 1;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  r.expected_met = safe_stop(r) && r.reason == Reason::tracking_error && r.joint == 1 && drives_holding(*h);
  return r;
}

CaseResult drive_jump(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "drive: joint 4's reported position jumps by 0.3 rad mid-motion";
  r.expected = "a safe stop naming joint 4 (measured position far from the command)";
  // The drive's own encoder value jumps: its TPDOs report 0.3 rad more from then on.
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    x.arm().drive(3).faults().jump_at_ns = x.arm().time_ns();
    x.arm().drive(3).faults().jump_rad = Scalar(0.3);
  });
  record(*h, r);
  r.injections = 1;
  r.injected = "1 encoder jump";
  r.visible = safe_stop(r) && r.joint == 3;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  r.expected_met = safe_stop(r) && r.reason == Reason::tracking_error && r.joint == 3 && drives_holding(*h);
  return r;
}

CaseResult drive_emcy(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "drive: joint 4 sends an EMCY (0x4210, temperature) mid-motion without faulting";
  r.expected = "a safe stop naming joint 4 (EMCY received); after the error reset EMCY a reset works";
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness& x) {
    const busplan::JointBusConfig& jc = x.config().buses.joints[3];
    canopen::EmcyMessage e;
    e.node = jc.drive.node_id;
    e.error_code = 0x4210;
    e.error_register = 0x09;  // generic + temperature (CiA 301 object 0x1001)
    x.drive_port(jc.bus).send(canopen::encode_emcy(e));
  });
  record(*h, r);
  r.injections = 1;
  r.injected = "1 EMCY";
  r.visible = r.reason == Reason::emergency_message && r.joint == 3;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  const bool stopped = safe_stop(r) && r.visible && drives_holding(*h);
  // The cause goes away: the drive sends the error-reset EMCY (code 0).
  const busplan::JointBusConfig& jc = h->config().buses.joints[3];
  canopen::EmcyMessage ok;
  ok.node = jc.drive.node_id;
  h->drive_port(jc.bus).send(canopen::encode_emcy(ok));
  for (int k = 0; k < 5; ++k) h->step();
  r.expected_met = stopped && reset_completes(*h, r.note);
  r.invariants = h->invariants();
  return r;
}

// --------------------------------------------------------------- hostile input

struct Hostile {
  int kind = 0;
  bool armed = false;
  std::uint64_t sent = 0;
};
enum HostileKind { unexpected_ids, wrong_lengths, rtr, fd_where_classic, unsolicited_sdo, impersonation };

void send_hostile(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t cycle, void* user) {
  auto* s = static_cast<Hostile*>(user);
  if (where != FaultHarness::HookPoint::cycle_start || !s->armed) return;
  const controller::PandaBusConfig& bc = h.config().buses;
  const auto j = static_cast<std::size_t>(cycle % controller::joint_count);
  const busplan::JointBusConfig& jc = bc.joints[j];
  const std::uint8_t node = jc.drive.node_id;
  can::Frame f;
  std::size_t bus = jc.bus;
  switch (s->kind) {
    case unexpected_ids: {
      // Identifiers no node of ours uses: a node ID nobody has, a LSS-range id, an extended id.
      const std::uint32_t ids[] = {0x1FF, 0x7E5, 0x5F0, 0x3FF};
      f = can::make_frame(ids[cycle % 4], {1, 2, 3, 4, 5, 6, 7, 8});
      if (cycle % 5 == 0) {
        f = can::make_frame(0x18FF0000u | node, {1, 2, 3, 4}, true);
      }
      bus = cycle % bc.bus_count;
      break;
    }
    case wrong_lengths:
      // Our joint's own TPDO1 identifier with a payload too short for its mapping.
      f = can::make_frame(canopen::tpdo_cob_id(1, node), {0x37, 0x02, 0x00});
      break;
    case rtr:
      f = can::make_frame(canopen::tpdo_cob_id(1, node), {});
      f.rtr = true;
      f.len = 8;
      break;
    case fd_where_classic:
      // Heartbeats and EMCY are classic frames (CiA 301): here as CAN FD frames.
      f = cycle % 2
              ? can::make_fd_frame(canopen::heartbeat_cob_id(node), {0x05})
              : can::make_fd_frame(canopen::emcy_cob_id(node), {0x10, 0x42, 0x09, 0, 0, 0, 0, 0, 0, 0, 0, 0});
      break;
    case unsolicited_sdo:
      f = canopen::encode_sdo_download_response(node, {0x6060, 0});
      break;
    case impersonation: {
      // PDOs with the node ID of a joint on the other bus: an impersonator on the wrong bus.
      std::array<can::Frame, 2> out{};
      cia402::encode_feedback(jc.drive, 0x0637, 12345, 0, 0, out);
      f = out[0];
      f.brs = f.fd;
      bus = jc.bus == 0 ? 1 : 0;
      break;
    }
    default:
      return;
  }
  if (bus < h.bus_count() && h.intruder(bus).send(f) == can::SendResult::sent) ++s->sent;
}

std::uint64_t clean_hash(const panda::CubbyFabricModel& m) {
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [](FaultHarness&) {});
  return h->command_hash();
}

/// The verdict of a hostile-traffic run: every frame the intruder put on the
/// wire is counted as unexpected by the controller (or still waits in its
/// receive queue, sent in the last cycles), the tour completes, and the commanded
/// trajectory hashes to `reference_hash` (a run without the intruder).
void judge_hostile(FaultHarness& h, std::uint64_t reference_hash, const char* same_note, CaseResult& r) {
  record(h, r);
  std::uint64_t on_wire = 0, unread = 0;
  for (std::size_t b = 0; b < h.bus_count(); ++b) {
    on_wire += h.bus(b).node(intruder_node).transmitted();
    unread += h.bus(b).node(controller_node).pending_rx();
  }
  r.injections = on_wire;
  r.injected = num(on_wire) + " frames";
  const BusTotals t = totals(h.controller().report());
  r.visible = t.unexpected + unread >= on_wire && on_wire > 0;
  r.visible_as = num(t.unexpected) + " unexpected frames counted";
  const bool same = h.command_hash() == reference_hash;
  r.note = same ? same_note : "trajectory differs from the reference";
  r.expected_met = completed_all(r) && same;
}

CaseResult hostile(const panda::CubbyFabricModel& m, int kind, const char* what) {
  CaseResult r;
  r.fault = std::string("hostile: ") + what + ", one every cycle from 1 s of motion on";
  r.expected = "rejected and counted; the commanded trajectory identical to the reference run";
  Hostile s;
  s.kind = kind;
  auto h = run_standard(
      m, default_harness_config(m), standard_tour(m), [&s](FaultHarness&) { s.armed = true; }, send_hostile,
      &s);
  s.armed = false;
  judge_hostile(*h, clean_hash(m), "trajectory bit-identical to the reference", r);
  return r;
}
CaseResult hostile_ids(const panda::CubbyFabricModel& m) {
  return hostile(m, unexpected_ids, "frames with identifiers of no node of ours (standard and extended)");
}
CaseResult hostile_lengths(const panda::CubbyFabricModel& m) {
  return hostile(m, wrong_lengths, "a joint's TPDO1 identifier with a 3-byte payload");
}
CaseResult hostile_rtr(const panda::CubbyFabricModel& m) {
  return hostile(m, rtr, "remote frames (RTR) on a joint's TPDO1 identifier");
}
CaseResult hostile_fd(const panda::CubbyFabricModel& m) {
  return hostile(m, fd_where_classic, "CAN FD frames where CiA 301 sends classic ones (heartbeat, EMCY)");
}
CaseResult hostile_sdo(const panda::CubbyFabricModel& m) {
  return hostile(m, unsolicited_sdo, "SDO download responses for transfers never requested");
}
CaseResult hostile_impersonation(const panda::CubbyFabricModel& m) {
  return hostile(m, impersonation, "feedback PDOs with the node ID of a joint on the other bus");
}

CaseResult hostile_nmt(const panda::CubbyFabricModel& m) {
  // Another master on the buses sends NMT "stop remote node" to every node (node 0). The drives
  // obey it (CiA 301: NMT has no sender to check): stopped, they send no PDOs and take no
  // set-points, and their RPDO watchdog quick-stops the joints; the controller sees their
  // feedback stop.
  CaseResult r;
  r.fault = "hostile: another master sends NMT stop (all nodes) on both buses, once, mid-motion";
  r.expected =
      "a safe stop for lost feedback, the drives holding; the foreign NMT command counted as unexpected";
  std::uint64_t sent = 0;
  auto h = run_standard(m, default_harness_config(m), standard_tour(m), [&sent](FaultHarness& x) {
    for (std::size_t b = 0; b < x.bus_count(); ++b)
      if (x.intruder(b).send(canopen::encode_nmt(canopen::NmtCommand::stop_remote_node,
                                                 canopen::nmt_all_nodes)) == can::SendResult::sent)
        ++sent;
  });
  record(*h, r);
  r.injections = sent;
  r.injected = num(sent) + " NMT commands";
  const BusTotals t = totals(h->controller().report());
  std::uint32_t stopped = 0;
  for (int j = 0; j < controller::joint_count; ++j)
    if (h->arm().drive(j).nmt_state() == canopen::NmtState::stopped) ++stopped;
  r.visible = sent == h->bus_count() && t.unexpected >= sent;
  r.visible_as = num(t.unexpected) + " unexpected frames counted, supervisor: " +
                 supervisor::to_string(r.reason) + "; " + num(stopped) + " drives NMT-stopped";
  r.expected_met = safe_stop(r) && supervisor::is_feedback_loss(r.reason) && stopped == 7 && drives_holding(*h);
  return r;
}

/// A spoofed feedback PDO: another node sends joint 3's TPDO1 (its statusword, a position 0.5 rad
/// from the true one) every cycle, after the drive's own (`after`, sent once the drives answered:
/// the spoof would be taken) or before it (sent at the cycle's start, it is on the bus ahead of
/// the SYNC and reaches the controller's next receive window before the drive's answer to it:
/// the drive's own would be taken over it).
struct Spoof {
  bool after = true;
  bool armed = false;
  std::uint64_t sent = 0;
};
void send_spoof(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t, void* user) {
  auto* s = static_cast<Spoof*>(user);
  const FaultHarness::HookPoint when = s->after ? FaultHarness::HookPoint::after_drives : FaultHarness::HookPoint::cycle_start;
  if (where != when || !s->armed) return;
  const busplan::JointBusConfig& jc = h.config().buses.joints[2];
  const Scalar q = h.arm().state().q(2) + Scalar(0.5);
  std::array<can::Frame, 2> out{};
  cia402::encode_feedback(jc.drive, h.arm().drive(2).statusword(),
                          static_cast<std::int32_t>(std::lround(q * jc.drive.counts_per_rad)), 0, 0, out);
  out[0].brs = out[0].fd;
  if (h.intruder(jc.bus).send(out[0]) == can::SendResult::sent) ++s->sent;
}

CaseResult hostile_spoof(const panda::CubbyFabricModel& m, bool after) {
  CaseResult r;
  r.fault = std::string("hostile: joint 3's feedback PDO spoofed by another node (0.5 rad off), every cycle ") +
            (after ? "after" : "before") + " the drive's own, from 1 s of motion on";
  r.expected =
      "a safe stop naming joint 3 at the first spoofed frame (two feedback PDOs of one drive in one period); "
      "the spoofed position never taken";
  Spoof s;
  s.after = after;
  auto h = run_standard(
      m, default_harness_config(m), standard_tour(m), [&s](FaultHarness&) { s.armed = true; }, send_spoof, &s);
  s.armed = false;
  record(*h, r);
  r.injections = s.sent;
  r.injected = num(s.sent) + " spoofed PDOs";
  const ControllerReport& rep = h->controller().report();
  std::uint64_t conflicts = 0;
  for (std::size_t b = 0; b < rep.bus_count; ++b) conflicts += rep.buses[b].conflicts;
  r.visible = r.reason == Reason::feedback_conflict && r.joint == 2 && conflicts > 0;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason) + ", " + num(conflicts) +
                 " conflicting PDOs counted";
  // Never taken: the measured position of joint 3 stayed with the true arm, not 0.5 rad off.
  const Scalar off = std::fabs(h->controller().measured_position()(2) - h->arm().state().q(2));
  r.note = "measured joint 3 " + fmt("%.4f", double(off)) + " rad from the true arm at the end";
  r.expected_met = safe_stop(r) && r.visible && off < Scalar(0.01) && drives_holding(*h);
  return r;
}
CaseResult hostile_spoof_after(const panda::CubbyFabricModel& m) {
  return hostile_spoof(m, true);
}
CaseResult hostile_spoof_before(const panda::CubbyFabricModel& m) {
  return hostile_spoof(m, false);
}

/// The classic plan the FD-on-classic case runs: the default Panda plan does not fit one or
/// two classic buses at 1 kHz (panda_bus_plan.hpp), four do (two joints each, the last one).
HarnessConfig classic_harness_config(const panda::CubbyFabricModel& m) {
  HarnessConfig c = default_harness_config(m);
  c.buses = controller::make_panda_config(4, false);
  c.arm.buses = c.buses;
  c.fd_capable_buses = true;
  return c;
}

/// FD copies of the classic frames the controller takes on a classic plan: a joint's TPDO1
/// (statusword and a position far from the true one), its heartbeat, an EMCY.
void send_fd_on_classic(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t cycle, void* user) {
  auto* s = static_cast<Hostile*>(user);
  if (where != FaultHarness::HookPoint::cycle_start || !s->armed) return;
  const controller::PandaBusConfig& bc = h.config().buses;
  const busplan::JointBusConfig& jc = bc.joints[static_cast<std::size_t>(cycle % controller::joint_count)];
  const std::uint8_t node = jc.drive.node_id;
  can::Frame f;
  switch (cycle % 3) {
    case 0: {
      std::array<can::Frame, 2> out{};
      cia402::encode_feedback(jc.drive, 0x0637, 123456, 0, 0, out);
      f = out[0];   // the classic TPDO1 layout ...
      f.fd = true;  // ... as an FD frame
      break;
    }
    case 1:
      f = can::make_fd_frame(canopen::heartbeat_cob_id(node), {0x05});
      break;
    default:
      f = can::make_fd_frame(canopen::emcy_cob_id(node), {0x10, 0x42, 0x09, 0, 0, 0, 0, 0});
      break;
  }
  if (jc.bus < h.bus_count() && h.intruder(jc.bus).send(f) == can::SendResult::sent) ++s->sent;
}

CaseResult hostile_fd_on_classic(const panda::CubbyFabricModel& m) {
  // A classic-only bus refuses FD frames at the sender (as a classic SocketCAN interface does):
  // they never reach the wire (tests/platform/can virtual_bus_timing_test.cpp). Here the buses take FD frames
  // while the controller runs a classic plan, so they do reach it, and its decoders (CiA 301 frames and the
  // classic PDO mappings: check_basic without allow_fd) must reject them.
  CaseResult r;
  r.fault =
      "hostile: CAN FD copies of classic frames (TPDO1, heartbeat, EMCY) reaching a controller on a classic "
      "plan (4 buses), one every cycle from 1 s of motion on";
  r.expected = "rejected and counted; the commanded trajectory identical to the classic plan's reference run";
  Hostile s;
  auto h = run_standard(
      m, classic_harness_config(m), standard_tour(m), [&s](FaultHarness&) { s.armed = true; },
      send_fd_on_classic, &s);
  s.armed = false;
  auto ref = run_standard(m, classic_harness_config(m), standard_tour(m), [](FaultHarness&) {});
  judge_hostile(*h, ref->command_hash(), "trajectory bit-identical to the reference on the same classic plan",
                r);
  return r;
}

// ---------------------------------------------------------------- bad commands

/// `refusal`: how the controller should give the bad target up (none: after its time limit).
CaseResult command_case(const panda::CubbyFabricModel& m, const char* what, const Target& bad,
                        const char* expected, TargetRefusal refusal = TargetRefusal::none) {
  CaseResult r;
  r.fault = std::string("command: ") + what;
  r.expected = expected;
  std::vector<Target> tour{bad};
  for (const Target& t : standard_tour(m)) tour.push_back(t);
  auto h = run_standard(m, default_harness_config(m), tour, [](FaultHarness&) {});
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  r.injections = 1;
  r.injected = "1 target";
  const controller::TargetResult& first = rep.targets[0];
  r.visible = first.outcome == controller::TargetOutcome::missed;
  r.visible_as =
      std::string("target 1 ") +
      (first.refusal != TargetRefusal::none ? std::string("refused (") + to_string(first.refusal) + ")"
       : r.visible                          ? std::string("missed")
                                            : std::string("not missed")) +
      ", " + num(rep.fabric_errors) + " fabric errors, " + num(rep.limited_cycles) + " limited cycles";
  r.expected_met = rep.outcome == Outcome::completed && rep.targets_missed == 1 && rep.targets_reached == 1 &&
                   first.refusal == refusal;
  // A refused target costs no motion and never reaches the fabric.
  if (refusal != TargetRefusal::none)
    r.expected_met =
        r.expected_met && first.time_s == 0 && first.path_length_m == 0 && rep.fabric_errors == 0;
  return r;
}
CaseResult command_outside(const panda::CubbyFabricModel& m) {
  return command_case(
      m, "a target outside the workspace (1.5, 0, 0.5) m, then a cubby",
      controller::make_point_target(m.scene, Vec<3>(1.5, 0, 0.5)),
      "the target is refused at once (beyond the arm's reach), no motion toward it, then the next "
      "one reached",
      TargetRefusal::beyond_reach);
}
CaseResult command_obstacle(const panda::CubbyFabricModel& m) {
  return command_case(m, "a target inside a cubby wall, then a cubby",
                      controller::make_point_target(m.scene, m.scene.walls[0].center),
                      "the target is missed (the arm stays out of the wall), then the next one reached");
}
CaseResult command_nan(const panda::CubbyFabricModel& m) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  return command_case(
      m, "a NaN target, then a cubby", controller::make_point_target(m.scene, Vec<3>(nan, 0, 0.5)),
      "the target is refused at once (not a finite point), no NaN commanded, then the next one reached",
      TargetRefusal::not_finite);
}

CaseResult command_goal_every_cycle(const panda::CubbyFabricModel& m) {
  // The controller changes goals only between targets, so this drives the
  // motion generator (what turns goals into motion) directly, with the
  // supervisor judging every command as in the controller.
  CaseResult r;
  r.fault = "command: the goal changes every cycle (two cubbies, alternating, 5 s)";
  r.expected = "bounded motion: every command accepted by the supervisor, within the limits";
  panda::CubbyMotionGenerator gen(m);
  Vec<panda::dof> q0 = m.default_configurations[2];
  gen.reset(q0);
  const std::vector<Target> goals = cubbies(m, {"left-high", "right-high"});
  const supervisor::JointLimits<controller::joint_count> lim = controller::panda_joint_limits();
  supervisor::Supervisor<controller::joint_count> sup(lim);
  supervisor::SupervisorInputs<controller::joint_count> in;
  for (int j = 0; j < controller::joint_count; ++j) {
    in.position[j] = q0(j);
    in.drive_enabled[j] = true;
  }
  sup.request_enable();
  Invariants inv;
  supervisor::TrajectoryMeter<controller::joint_count> meter(lim, Scalar(1e-3));
  std::array<Scalar, controller::joint_count> at_rest{};
  for (int j = 0; j < controller::joint_count; ++j) at_rest[j] = q0(j);
  meter.rest_at(at_rest);
  std::uint64_t rejected = 0, fabric_errors = 0;
  const int steps = 5000;
  for (int k = 0; k < steps; ++k) {
    const std::uint64_t t = static_cast<std::uint64_t>(k) * 1'000'000;
    in.now_ns = t;
    for (int j = 0; j < 7; ++j) {
      in.feedback_stamp_ns[j] = t;
      in.heartbeat_stamp_ns[j] = t;
    }
    sup.check_feedback(in);
    gen.set_goal(goals[static_cast<std::size_t>(k % 2)].goal);
    if (!is_usable(gen.step(Scalar(1e-3)))) ++fabric_errors;  // the generator braked instead
    supervisor::JointCommand<7> cmd;
    for (int j = 0; j < 7; ++j) {
      cmd.position[j] = gen.position()(j);
      cmd.velocity[j] = gen.velocity()(j);
    }
    const auto& out = sup.check_command(cmd);
    if (sup.state() != supervisor::State::running) ++rejected;
    (void)meter.sample(out.position, t);
    for (int j = 0; j < 7; ++j)
      if (std::isfinite(out.position[j])) in.position[j] = out.position[j];  // ideal tracking
    // (Only a negative clearance is a depth: fmax(0, -0) may keep either zero.)
    if (const Scalar c = gen.fabric().min_clearance_m; c < 0) inv.contact_depth_m = std::fmax(inv.contact_depth_m, -c);
    ++inv.judged_cycles;
  }
  const supervisor::TrajectoryExtremes& x = meter.extremes();
  inv.command_position_margin_rad = x.position_margin_rad;
  inv.command_velocity_ratio = x.velocity_ratio;
  inv.command_acceleration_ratio = x.acceleration_ratio;
  inv.command_jerk_ratio = x.jerk_ratio;
  inv.non_finite = x.non_finite;
  inv.sim_position_margin_rad = inv.command_position_margin_rad;  // ideal tracking: the arm is the command
  inv.sim_velocity_ratio = inv.command_velocity_ratio;
  r.invariants = inv;
  r.cycles = steps;
  r.injections = steps;
  r.injected = num(steps) + " goal changes";
  r.outcome = rejected != 0        ? "supervisor stopped"
              : fabric_errors != 0 ? num(fabric_errors) + " fabric errors (the generator braked)"
                                   : "every command accepted, arm moving between the goals";
  r.visible = true;
  r.visible_as = "generator limit flags";
  r.note =
      "motion generator + supervisor without the bus (the controller changes goals only between targets); "
      "contact from the fabric's collision spheres";
  r.expected_met = rejected == 0 && fabric_errors == 0 && inv.contact_depth_m == 0;
  if (inv.contact_depth_m > 0) r.invariants.contacts = 1;
  return r;
}

CaseResult command_speed(const panda::CubbyFabricModel&) {
  CaseResult r;
  r.fault = "command: execution speed 5 m/s (the controller runs at most 2.5 m/s)";
  r.expected = "refused at start-up with a clear error, before any frame is sent; the arm stays at rest";
  panda::CubbyFabricParams p;
  p.desired_speed_m_s = Scalar(5);
  const panda::CubbyFabricModel fast = panda::make_cubby_fabric_model({}, p);
  auto h = run_standard(fast, default_harness_config(fast), standard_tour(fast), [](FaultHarness&) {});
  record(*h, r);
  const ControllerReport& rep = h->controller().report();
  std::uint64_t sent = 0;
  for (std::size_t b = 0; b < rep.bus_count; ++b) sent += rep.buses[b].sent;
  r.injections = 1;
  r.injected = "1 speed request";
  r.visible = rep.startup.error == controller::StartupError::invalid_execution_speed;
  r.visible_as = std::string("start-up error: ") + controller::to_string(rep.startup.error);
  r.note = num(sent) +
           " frames sent (PandaController::start checks the model's speed against "
           "controller::max_execution_speed_m_s; before, the tour ran and missed its target in 8 s)";
  r.expected_met = rep.outcome == controller::Outcome::startup_failed && r.visible && sent == 0;
  return r;
}

CaseResult command_limits(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "command: the motion generator allowed 150 % of the joint limits";
  r.expected = "the supervisor refuses the first command beyond a limit: a safe stop within the limits";
  HarnessConfig cfg = default_harness_config(m);
  cfg.controller.motion_limit_fraction = Scalar(1.5);
  panda::CubbyFabricParams p;
  p.desired_speed_m_s = Scalar(controller::max_execution_speed_m_s);  // the fastest the controller runs
  const panda::CubbyFabricModel fast = panda::make_cubby_fabric_model({}, p);
  auto h = run_standard(fast, cfg, standard_tour(fast), [](FaultHarness&) {});
  record(*h, r);
  r.injections = 1;
  r.injected = "1 configuration";
  const bool rate = r.reason == Reason::command_velocity_limit ||
                    r.reason == Reason::command_acceleration_limit || r.reason == Reason::command_jerk_limit;
  r.visible = rate;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  r.expected_met = safe_stop(r) && rate;
  return r;
}

// -------------------------------------------------------------- process faults

CaseResult process_restart(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "process: the controller is killed mid-motion and restarted 0.2 s later";
  r.expected =
      "the drives' watchdogs stop the arm; the new controller comes up from the true state and completes";
  auto h = std::make_unique<FaultHarness>(m, default_harness_config(m), standard_tour(m));
  h->start();
  h->run_until_running();
  h->run(1500);
  h->kill_controller();
  for (int k = 0; k < 200; ++k) h->step();
  std::uint32_t watchdog_faults = 0;
  for (int j = 0; j < 7; ++j)
    if (h->arm().drive(j).last_emcy() == sim::drives::emcy_code::sync_lost) ++watchdog_faults;
  Scalar speed = 0;
  for (int j = 0; j < 7; ++j) speed = std::fmax(speed, std::fabs(h->arm().state().qd(j)));
  h->restart_controller();
  h->run(max_cycles);
  record(*h, r);
  r.injections = 1;
  r.injected = "1 kill";
  r.visible = watchdog_faults == 7;
  r.visible_as = num(watchdog_faults) + " drives faulted on lost SYNC (EMCY 0x8700)";
  r.note = "arm speed 0.2 s after the kill: " + fmt("%.4f rad/s", speed);
  r.expected_met = completed_all(r) && speed < Scalar(1e-3) && h->controller_starts() == 2;
  return r;
}

struct Pause {
  std::uint64_t from = 0, cycles = 0;
  bool armed = false;
};
void pause_sim(FaultHarness& h, FaultHarness::HookPoint where, std::uint64_t cycle, void* user) {
  auto* p = static_cast<Pause*>(user);
  if (where != FaultHarness::HookPoint::cycle_start) return;
  if (!p->armed) {
    p->armed = true;
    p->from = cycle;
  }
  h.set_paused(cycle - p->from < p->cycles);
}

CaseResult process_pause(const panda::CubbyFabricModel& m) {
  CaseResult r;
  r.fault = "process: the simulator pauses for 50 ms mid-motion";
  r.expected = "a safe stop (stale feedback); the arm, paused with the simulator, stops when it resumes";
  Pause p;
  p.cycles = 50;
  auto h = run_standard(
      m, default_harness_config(m), standard_tour(m), [](FaultHarness&) {}, pause_sim, &p);
  record(*h, r);
  r.injections = 1;
  r.injected = "1 pause of 50 cycles";
  r.visible = r.reason == Reason::feedback_stale;
  r.visible_as = std::string("supervisor: ") + supervisor::to_string(r.reason);
  r.expected_met = safe_stop(r) && supervisor::is_feedback_loss(r.reason) && drives_holding(*h);
  return r;
}

constexpr CaseInfo cases[] = {
    {"bus-clean", "bus", bus_clean},
    {"bus-drop-0.1", "bus", bus_drop_01},
    {"bus-drop-1", "bus", bus_drop_1},
    {"bus-drop-10", "bus", bus_drop_10},
    {"bus-delay-1", "bus", bus_delay_1},
    {"bus-delay-5", "bus", bus_delay_5},
    {"bus-reorder", "bus", bus_reorder},
    {"bus-duplicate", "bus", bus_duplicate},
    {"bus-duplicate-drives", "bus", bus_duplicate_drives},
    {"bus-corrupt", "bus", bus_corrupt},
    {"bus-error-frames", "bus", bus_error_frames},
    {"bus-babbling", "bus", bus_babbling},
    {"bus-off", "bus", bus_off},
    {"bus-lost", "bus", bus_lost},
    {"bus-drop-startup-10", "bus", bus_drop_startup},
    {"bus-sdo-response-lost", "bus", bus_sdo_response_lost},
    {"bus-sdo-response-late", "bus", bus_sdo_response_late},
    {"bus-nmt-reset-lost", "bus", bus_nmt_reset_lost},
    {"bus-boot-up-lost", "bus", bus_boot_up_lost},
    {"drive-fault", "drive", drive_fault},
    {"drive-reboot", "drive", drive_reboot},
    {"drive-reboot-during-sdo", "drive", drive_reboot_during_sdo},
    {"drive-reboot-at-nmt-start", "drive", drive_reboot_at_nmt_start},
    {"drive-silent", "drive", drive_silent},
    {"drive-freeze", "drive", drive_freeze},
    {"drive-jump", "drive", drive_jump},
    {"drive-emcy", "drive", drive_emcy},
    {"hostile-ids", "hostile", hostile_ids},
    {"hostile-length", "hostile", hostile_lengths},
    {"hostile-rtr", "hostile", hostile_rtr},
    {"hostile-fd", "hostile", hostile_fd},
    {"hostile-fd-classic-bus", "hostile", hostile_fd_on_classic},
    {"hostile-sdo", "hostile", hostile_sdo},
    {"hostile-impersonation", "hostile", hostile_impersonation},
    {"hostile-nmt", "hostile", hostile_nmt},
    {"hostile-spoof-after", "hostile", hostile_spoof_after},
    {"hostile-spoof-before", "hostile", hostile_spoof_before},
    {"command-outside", "command", command_outside},
    {"command-obstacle", "command", command_obstacle},
    {"command-nan", "command", command_nan},
    {"command-goal-every-cycle", "command", command_goal_every_cycle},
    {"command-speed", "command", command_speed},
    {"command-limits", "command", command_limits},
    {"process-restart", "process", process_restart},
    {"process-pause", "process", process_pause},
};

}  // namespace

std::span<const CaseInfo> campaign_cases() {
  return cases;
}

const CaseInfo* find_case(const char* id) {
  for (const CaseInfo& c : cases)
    if (std::string(c.id) == id) return &c;
  return nullptr;
}

// ------------------------------------------------------------------------ soak

namespace {
struct SoakState {
  std::uint64_t seed = 0;
};
}  // namespace

bool startup_failure_explained_by_frame_loss(const controller::StartupFailure& f) {
  switch (f.error) {
    case controller::StartupError::no_boot_up:            // every reset of a drive or its boot-ups lost
    case controller::StartupError::sdo_write_unanswered:  // every request or answer of one write lost
      return true;
    case controller::StartupError::supervisor_refused:
      return supervisor::is_feedback_loss(f.supervisor_reason);
    default:  // a drive's abort, a CiA 402 enable failure: not what the soak injects
      return false;
  }
}

void account_soak_tour(SoakResult& s, const ControllerReport& rep, bool ended) {
  s.targets_reached += rep.targets_reached;
  s.targets_missed += rep.targets_missed;
  const BusTotals t = totals(rep);
  s.feedback_missing += t.feedback_missing;
  s.unexpected += t.unexpected;
  s.send_failures += t.send_failures;
  s.duplicates_seen += t.duplicates;
  s.nmt_retries += rep.nmt_retries;
  s.sdo_retries += rep.sdo_retries;
  s.sdo_stale_responses += rep.sdo_stale_responses;
  s.sdo_reconfigurations += rep.sdo_reconfigurations;
  s.error_frames_seen = t.error_frames;  // the bus node's own counter: cumulative over sessions
  // No strings here: this runs inside the allocation-free window.
  if (rep.outcome == Outcome::supervisor_fault) {
    ++s.supervisor_stops;
    // Random frame loss, delay and error frames explain feedback loss only.
    // (No node in the soak sends with a drive's identifier: a feedback conflict is never explained.)
    if (!supervisor::is_feedback_loss(rep.supervisor_reason) ||
        rep.supervisor_reason == supervisor::Reason::feedback_conflict)
      ++s.unexplained_stops;
    const auto i = static_cast<std::size_t>(rep.supervisor_reason);
    if (i < s.stops_by_reason.size()) ++s.stops_by_reason[i];
  } else if (rep.outcome == Outcome::startup_failed) {
    ++s.startup_failures;
    const auto i = static_cast<std::size_t>(rep.startup.error);
    if (i < s.startup_failures_by_error.size()) ++s.startup_failures_by_error[i];
    if (!startup_failure_explained_by_frame_loss(rep.startup)) ++s.unexplained_stops;
  } else if (ended && rep.outcome != Outcome::completed) {
    ++s.unexplained_stops;
    ++s.other_ends;
  }
}

SoakResult run_soak(const panda::CubbyFabricModel& m, std::uint64_t cycles, std::uint64_t seed,
                    void (*progress)(std::uint64_t, std::uint64_t), std::size_t tour_targets,
                    std::uint64_t (*allocation_count)()) {
  SoakResult s;
  // Every reachable cubby, in scene order: a tour of about a minute of robot time.
  std::vector<Target> tour;
  for (const panda::Cubby& c : m.scene.cubbies) {
    if (!c.reachable) continue;
    Target t;
    if (controller::make_cubby_target(m.scene, c.name, t)) tour.push_back(t);
  }
  if (tour_targets > 0 && tour_targets < tour.size()) tour.resize(tour_targets);
  FaultHarness h(m, default_harness_config(m), tour);
  can::FaultConfig f;
  f.seed = seed;
  f.drop_ppm = 100;  // 1e-4: a stale-feedback stop needs four losses in a row of one joint
  f.duplicate_ppm = 100;
  f.delay_ppm = 100;
  f.delay_ns = h.period_ns();
  f.error_frame_ppm = 50;
  f.corrupt_ppm = 0;  // undetected corruption is a case of its own, not soak background
  h.set_bus_faults(f);
  h.start();
  s.sessions = 1;
  // The window opens after the first cycle: the simulator's contact monitor
  // (sim/scene, host-only) sizes its bookkeeping on its first check.
  h.step();
  const std::uint64_t allocations_at_start = allocation_count ? allocation_count() : 0;
  std::uint64_t next_report = cycles / 10;
  std::uint64_t tour_start = h.cycles();
  std::array<Scalar, controller::joint_count> tour_start_q{};
  auto note_tour_start = [&h, &tour_start, &tour_start_q]() {
    tour_start = h.cycles();
    for (int j = 0; j < controller::joint_count; ++j) tour_start_q[j] = h.arm().state().q(j);
  };
  note_tour_start();
  auto log_tour = [&s, &h, &tour_start, &tour_start_q](const ControllerReport& rep) {
    if (s.tour_count >= s.tours.size()) return;
    SoakTour& t = s.tours[s.tour_count++];
    t.start_q = tour_start_q;
    t.start_cycle = tour_start;
    t.end_cycle = h.cycles();
    t.outcome = rep.outcome;
    t.startup_error = rep.startup.error;
    t.startup_joint = rep.startup.joint;
    t.reason = rep.supervisor_reason;
    t.reached = rep.targets_reached;
    t.missed = rep.targets_missed;
  };
  std::uint64_t contacts_seen = h.invariants().contacts;
  auto log_contacts = [&s, &h, &contacts_seen]() {
    const sim::scene::ContactMonitor* mon = h.arm().contacts();
    if (mon == nullptr) return;
    while (contacts_seen < mon->events().size()) {
      const sim::scene::ContactEvent& e = mon->events()[contacts_seen++];
      if (s.contact_count >= s.contact_log.size()) continue;
      SoakContact& c = s.contact_log[s.contact_count++];
      c.cycle = h.cycles();
      c.link = e.link;
      c.box = e.box;
      c.onset_depth_m = e.depth_m;
      c.tour = s.sessions - 1;
      c.target = h.controller().current_target();
      c.phase = h.controller().phase();
      const panda::CubbyMotionGenerator& g = h.controller().generator();
      c.fabric_clearance_m = g.fabric().min_clearance_m;
      c.fitted_clearance_m = g.fabric().min_fitted_clearance_m;
      c.closest_point = g.fabric().closest_point;
      c.time_scale = g.time_scale();
      c.limited = g.limited();
    }
  };
  auto account = [&s](const ControllerReport& rep, bool ended) { account_soak_tour(s, rep, ended); };
  while (h.cycles() < cycles) {
    h.step();
    log_contacts();
    if (h.controller().finished()) {
      account(h.controller().report(), true);
      log_tour(h.controller().report());
      note_tour_start();
      h.restart_controller();  // a new tour from where the arm is
      ++s.sessions;
    }
    if (progress && h.cycles() >= next_report) {
      progress(h.cycles(), cycles);
      next_report += cycles / 10;
    }
  }
  account(h.controller().report(), false);  // the tour in progress
  log_tour(h.controller().report());
  if (allocation_count) s.allocations_after_start = allocation_count() - allocations_at_start;
  s.seed = seed;
  s.stale_setpoints = stale_setpoints(h);
  s.cycles = h.cycles();
  s.injected = h.injected();
  s.invariants = h.invariants();
  return s;
}

// ---------------------------------------------------------------------- output

std::string describe(const CaseResult& r) {
  std::string s = std::string(r.pass() ? "PASS " : "FAIL ") + r.id + ": " + r.outcome + " | injected " +
                  r.injected + " | visible: " + r.visible_as;
  const Invariants& i = r.invariants;
  s += fmt(" | cmd v %.3f", i.command_velocity_ratio) + fmt(" a %.3f", i.command_acceleration_ratio) +
       fmt(" j %.3f", i.command_jerk_ratio) + fmt(" | sim v %.3f", i.sim_velocity_ratio) +
       fmt(" | margin cmd %.3f", i.command_position_margin_rad) +
       fmt(" sim %.3f rad", i.sim_position_margin_rad) + fmt(" | contact %.4f m", i.contact_depth_m) +
       " | NaN " + num(i.non_finite);
  if (!i.hold()) s += " | VIOLATED: " + describe(i.violated());
  if (!r.expected_met) s += " | EXPECTED: " + r.expected;
  if (!r.visible) s += " | NOT VISIBLE";
  if (!r.note.empty()) s += " | " + r.note;
  return s;
}

std::string worst_invariant_text(const Invariants& i, bool judged) {
  if (!judged) return "-";
  struct Item {
    const char* name;
    Scalar v;
  };
  const Item items[] = {{"cmd velocity", i.command_velocity_ratio},
                        {"cmd acceleration", i.command_acceleration_ratio},
                        {"cmd jerk", i.command_jerk_ratio},
                        {"arm velocity", i.sim_velocity_ratio}};
  const Item* w = &items[0];
  for (const Item& it : items)
    if (it.v > w->v) w = &it;
  std::string s = fmt("%.2f", w->v) + " of the limit (" + w->name + ")";
  s += fmt("; %.3f rad inside the position limits",
           std::fmin(i.command_position_margin_rad, i.sim_position_margin_rad));
  if (i.contacts > 0) s += fmt("; CONTACT %.4f m", i.contact_depth_m);
  if (i.non_finite > 0) s += "; NaN in " + num(i.non_finite) + " cycles";
  if (!i.hold()) s += "; VIOLATED: " + describe(i.violated());
  return s;
}

std::string format_table(const std::vector<CaseResult>& results) {
  std::string t =
      "| fault | injected | expected | outcome | worst invariant | result |\n|---|---|---|---|---|---|\n";
  for (const CaseResult& r : results) {
    const bool judged = r.invariants.judged_cycles > 0;
    std::string outcome = r.outcome;
    if (!r.note.empty()) outcome += " (" + r.note + ")";
    t += "| " + r.fault + " | " + r.injected + " | " + r.expected + " | " + outcome +
         "; seen as: " + r.visible_as + " | " + worst_invariant_text(r.invariants, judged) + " | " +
         (r.pass() ? "pass" : "**FAIL**") + " |\n";
  }
  return t;
}

std::string format_soak_details(const SoakResult& s, const sim::scene::Scene& scene) {
  std::string t;
  for (std::size_t i = 0; i < s.tour_count; ++i) {
    const SoakTour& r = s.tours[i];
    t += "tour " + num(i) + ": cycles " + num(r.start_cycle) + "-" + num(r.end_cycle) + ", " +
         controller::to_string(r.outcome) + ", " + num(r.reached) + " reached, " + num(r.missed) + " missed";
    if (r.startup_error != controller::StartupError::none)
      t += std::string(", start-up: ") + controller::to_string(r.startup_error) + " (joint " +
           num(r.startup_joint + 1) + ")";
    if (r.reason != Reason::none) t += std::string(", supervisor: ") + supervisor::to_string(r.reason);
    t += ", from q =";
    for (const Scalar q : r.start_q) t += fmt(" %.4f", q);
    t += "\n";
  }
  for (std::size_t i = 0; i < s.contact_count; ++i) {
    const SoakContact& c = s.contact_log[i];
    const std::size_t box = static_cast<std::size_t>(c.box);
    t += "contact " + num(i) + ": cycle " + num(c.cycle) + ", tour " + num(c.tour) + ", target " +
         num(c.target) + " (" + controller::to_string(c.phase) + "), " + sim::scene::panda_link_name(c.link) +
         " on " + (box < scene.boxes.size() ? scene.boxes[box].name : std::string("?")) +
         fmt(", %.5f m deep at the onset", c.onset_depth_m) +
         fmt(", fabric clearance: covering %.5f m", c.fabric_clearance_m) + " (point " +
         num(c.closest_point) + ")" + fmt(", fitted %.5f m", c.fitted_clearance_m) +
         fmt(", time scale %.3f", c.time_scale) + ", limit flags " + num(c.limited) + "\n";
  }
  return t;
}

std::string format_soak(const SoakResult& s) {
  std::string t;
  t += "soak: " + num(s.cycles) + " cycles (" + fmt("%.0f s", double(s.cycles) * 1e-3) + " of robot time), " +
       num(s.sessions) + " tours, " + num(s.targets_reached) + " targets reached, " + num(s.targets_missed) +
       " missed, " + num(s.supervisor_stops) + " supervisor stops";
  std::string reasons;
  for (std::size_t i = 0; i < s.stops_by_reason.size(); ++i)
    if (s.stops_by_reason[i] > 0)
      reasons += std::string(reasons.empty() ? "" : ", ") + supervisor::to_string(static_cast<Reason>(i)) +
                 " x" + num(s.stops_by_reason[i]);
  if (!reasons.empty()) t += " (" + reasons + ")";
  t += ", " + num(s.startup_failures) + " failed start-ups";
  std::string errors;
  for (std::size_t i = 0; i < s.startup_failures_by_error.size(); ++i)
    if (s.startup_failures_by_error[i] > 0)
      errors += std::string(errors.empty() ? "" : ", ") +
                controller::to_string(static_cast<controller::StartupError>(i)) + " x" +
                num(s.startup_failures_by_error[i]);
  if (!errors.empty()) t += " (" + errors + ")";
  if (s.other_ends > 0) t += ", " + num(s.other_ends) + " other ends";
  if (s.unexplained_stops > 0) t += ", " + num(s.unexplained_stops) + " UNEXPLAINED";
  t += "; injected: " + num(s.injected.dropped) + " dropped, " + num(s.injected.duplicated) +
       " duplicated, " + num(s.injected.delayed) + " delayed, " + num(s.injected.error_frames) +
       " error frames; seen: " + num(s.feedback_missing) + " missing feedback PDOs, " +
       num(s.error_frames_seen) + " error frames, " + num(s.duplicates_seen) + " duplicates, " +
       num(s.nmt_retries) + " NMT reset retries, " + num(s.sdo_retries) + " SDO retries, " +
       num(s.sdo_stale_responses) + " late SDO answers, " + num(s.sdo_reconfigurations) +
       " re-configurations after a reboot, " + num(s.stale_setpoints) +
       " late or overtaken set-points dropped by the drives; " + worst_invariant_text(s.invariants, true) + "; " +
       (s.pass() ? "pass" : "FAIL");
  return t;
}

// ------------------------------------------------------------ several soaks, JSON

namespace {
/// Every bounded invariant once: its JSON key, its name in the table, where it is in Invariants and
/// InvariantExtremes, and which way is worse.
struct InvariantField {
  const char* key;
  const char* label;
  const char* format;
  Scalar Invariants::*value;
  InvariantExtremes::Worst InvariantExtremes::*worst;
  bool higher_is_worse;
};
constexpr InvariantField invariant_fields[] = {
    {"command_velocity_ratio", "commanded velocity / limit", "%.4f", &Invariants::command_velocity_ratio,
     &InvariantExtremes::command_velocity_ratio, true},
    {"command_acceleration_ratio", "commanded acceleration / limit", "%.4f",
     &Invariants::command_acceleration_ratio, &InvariantExtremes::command_acceleration_ratio, true},
    {"command_jerk_ratio", "commanded jerk / limit", "%.4f", &Invariants::command_jerk_ratio,
     &InvariantExtremes::command_jerk_ratio, true},
    {"sim_velocity_ratio", "true arm velocity / limit", "%.4f", &Invariants::sim_velocity_ratio,
     &InvariantExtremes::sim_velocity_ratio, true},
    {"command_position_margin_rad", "commanded position inside the limits (rad)", "%.4f",
     &Invariants::command_position_margin_rad, &InvariantExtremes::command_position_margin_rad, false},
    {"sim_position_margin_rad", "true position inside the limits (rad)", "%.4f",
     &Invariants::sim_position_margin_rad, &InvariantExtremes::sim_position_margin_rad, false},
    {"contact_depth_m", "deepest contact (m)", "%.5f", &Invariants::contact_depth_m,
     &InvariantExtremes::contact_depth_m, true},
};
}  // namespace

void InvariantExtremes::add(const Invariants& i, std::uint64_t seed) {
  for (const InvariantField& f : invariant_fields) {
    Worst& w = this->*f.worst;
    const Scalar v = i.*f.value;
    if (runs == 0 || (f.higher_is_worse ? v > w.value : v < w.value)) w = {v, seed};
  }
  contacts += i.contacts;
  non_finite += i.non_finite;
  judged_cycles += i.judged_cycles;
  ++runs;
}

InvariantExtremes worst_over(const std::vector<SoakResult>& soaks) {
  InvariantExtremes w;
  for (const SoakResult& s : soaks) w.add(s.invariants, s.seed);
  return w;
}

std::string format_soak_worst(const std::vector<SoakResult>& soaks) {
  const InvariantExtremes w = worst_over(soaks);
  std::string seeds;
  bool all_pass = true;
  for (const SoakResult& s : soaks) {
    seeds += (seeds.empty() ? "" : ", ") + num(s.seed);
    all_pass = all_pass && s.pass();
  }
  std::string t = "soaks: " + num(soaks.size()) + " seeds (" + seeds + "), " +
                  num(soaks.empty() ? 0 : soaks.front().cycles) + " cycles each; " +
                  (all_pass ? "every seed passed" : "NOT every seed passed") + "\n\n";
  t += "| limit | worst over the seeds | seed |\n|---|---|---|\n";
  for (const InvariantField& f : invariant_fields) {
    const InvariantExtremes::Worst& x = w.*f.worst;
    t += std::string("| ") + f.label + " | " + fmt(f.format, x.value) + " | " + num(x.seed) + " |\n";
  }
  t += "| contacts, NaN cycles (sum) | " + num(w.contacts) + ", " + num(w.non_finite) + " | - |\n";
  return t;
}

namespace {
std::string json_string(const std::string& v) {
  std::string o = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
const char* json_bool(bool b) {
  return b ? "true" : "false";
}
std::string invariants_json(const Invariants& i) {
  std::string j = "{";
  for (const InvariantField& f : invariant_fields) j += std::string("\"") + f.key + "\":" + json_number(i.*f.value) + ",";
  return j + "\"contacts\":" + num(i.contacts) + ",\"non_finite\":" + num(i.non_finite) +
         ",\"judged_cycles\":" + num(i.judged_cycles) + ",\"tracking_gap_rad\":" + json_number(i.tracking_gap_rad) +
         ",\"violated\":" + json_string(describe(i.violated())) + "}";
}
std::string case_json(const CaseResult& r) {
  const CaseInfo* info = find_case(r.id.c_str());
  return "{\"id\":" + json_string(r.id) + ",\"group\":" + json_string(info != nullptr ? info->group : "") +
         ",\"fault\":" + json_string(r.fault) + ",\"injected\":" + json_string(r.injected) +
         ",\"expected\":" + json_string(r.expected) + ",\"outcome\":" + json_string(r.outcome) +
         ",\"note\":" + json_string(r.note) + ",\"seen_as\":" + json_string(r.visible_as) +
         ",\"worst\":" + json_string(worst_invariant_text(r.invariants, r.invariants.judged_cycles > 0)) +
         ",\"expected_met\":" + json_bool(r.expected_met) + ",\"visible\":" + json_bool(r.visible) +
         ",\"pass\":" + json_bool(r.pass()) + ",\"cycles\":" + num(r.cycles) +
         ",\"invariants\":" + invariants_json(r.invariants) + "}";
}
std::string soak_json(const SoakResult& s, bool allocations_counted) {
  return "{\"cycles\":" + num(s.cycles) + ",\"seed\":" + num(s.seed) + ",\"pass\":" + json_bool(s.pass()) +
         ",\"summary\":" + json_string(format_soak(s)) + ",\"tours\":" + num(s.sessions) +
         ",\"targets_reached\":" + num(s.targets_reached) + ",\"targets_missed\":" + num(s.targets_missed) +
         ",\"supervisor_stops\":" + num(s.supervisor_stops) + ",\"startup_failures\":" + num(s.startup_failures) +
         ",\"unexplained_stops\":" + num(s.unexplained_stops) + ",\"injected\":{\"dropped\":" +
         num(s.injected.dropped) + ",\"duplicated\":" + num(s.injected.duplicated) +
         ",\"delayed\":" + num(s.injected.delayed) + ",\"error_frames\":" + num(s.injected.error_frames) + "}" +
         ",\"stale_setpoints_dropped\":" + num(s.stale_setpoints) +
         (allocations_counted ? ",\"allocations_after_start\":" + num(s.allocations_after_start) : std::string()) +
         ",\"invariants\":" + invariants_json(s.invariants) + "}";
}
std::string worst_json(const InvariantExtremes& w) {
  std::string j = "{";
  for (const InvariantField& f : invariant_fields) {
    const InvariantExtremes::Worst& x = w.*f.worst;
    j += std::string("\"") + f.key + "\":{\"value\":" + json_number(x.value) + ",\"seed\":" + num(x.seed) + "},";
  }
  return j + "\"contacts\":" + num(w.contacts) + ",\"non_finite\":" + num(w.non_finite) + "}";
}
}  // namespace

std::string results_json(const std::vector<CaseResult>& cases, const std::vector<SoakResult>& soaks,
                         bool allocations_counted) {
  std::string j = "{\"cases\":[";
  std::size_t passed = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    passed += cases[k].pass() ? 1 : 0;
    j += std::string(k ? "," : "") + case_json(cases[k]);
  }
  j += "],\"passed\":" + num(passed) + ",\"failed\":" + num(cases.size() - passed);
  bool all = passed == cases.size();
  std::string runs;
  for (const SoakResult& s : soaks) {
    all = all && s.pass();
    if (!runs.empty()) runs += ',';
    runs += soak_json(s, allocations_counted);
  }
  j += ",\"soak\":" + (soaks.size() == 1 ? soak_json(soaks.front(), allocations_counted) : std::string("null"));
  if (!soaks.empty()) j += ",\"soaks\":[" + runs + "],\"soak_worst\":" + worst_json(worst_over(soaks));
  j += std::string(",\"pass\":") + json_bool(all) + "}";
  return j;
}

}  // namespace loom::sim::faults
