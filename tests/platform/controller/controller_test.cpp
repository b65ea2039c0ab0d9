// PandaController in lockstep on the in-process virtual bus against ideal
// CiA 402 drives (ideal_drives.hpp): bring-up, a cubby tour within the Panda
// limits, start-up failures, stop requests, determinism.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "ideal_drives.hpp"
#include "loom/platform/controller/lockstep.hpp"

using namespace loom;
using namespace loom::controller;

namespace {

using Harness = Lockstep<test::IdealDrives, test::IdealDrivesConfig>;

const panda::CubbyFabricModel& shared_model() {
  static const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  return model;
}

test::IdealDrivesConfig drives_at_front(const panda::CubbyFabricModel& model) {
  test::IdealDrivesConfig c;
  for (int j = 0; j < 7; ++j) c.q0[static_cast<std::size_t>(j)] = model.default_configurations[2](j);
  return c;
}

std::vector<Target> tour(const panda::CubbyFabricModel& model, std::initializer_list<const char*> names) {
  std::vector<Target> t;
  for (const char* n : names) {
    Target x;
    REQUIRE(make_cubby_target(model.scene, n, x));
    t.push_back(x);
  }
  return t;
}

}  // namespace

TEST_CASE(
    "bring-up over the virtual bus: every drive configured by SDO and operation enabled, then running") {
  const auto& model = shared_model();
  ControllerOptions opt;
  opt.stop_after_last_target = false;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  h.start();
  int cycles = 0;
  while (h.controller().phase() != Phase::running && !h.controller().finished() && cycles < 3000) {
    h.step();
    ++cycles;
  }
  REQUIRE(h.controller().phase() == Phase::running);
  for (int j = 0; j < 7; ++j) {
    CHECK(h.drives().drive(j).state == cia402::DriveState::operation_enabled);
    CHECK(h.drives().drive(j).nmt == canopen::NmtState::operational);
    CHECK(
        h.drives().drive(j).sdo_writes ==
        cia402::make_startup_writes(controller::panda_default_config().joints[static_cast<std::size_t>(j)].drive)
            .count);
    CHECK(h.controller().drive(j).status() == cia402::DriveMachineStatus::reached);
    // The controller measures what the drive holds (one encoder count: 6e-6 rad).
    CHECK(std::fabs(h.controller().measured_position()(j) - model.default_configurations[2](j)) < 1e-5);
  }
  CHECK(h.controller().supervisor().state() == supervisor::State::running);
  CHECK(cycles < 200);  // virtual time: ~20 SDO round trips per drive plus the enable steps
  const ControllerReport& r = h.controller().report();
  for (std::size_t b = 0; b < r.bus_count; ++b) {
    CHECK(r.buses[b].unexpected == 0);
    CHECK(r.buses[b].send_failures == 0);
    CHECK(r.buses[b].counters.dropped == 0);
  }
}

namespace {
struct TourResult {
  ControllerReport report;
  std::vector<Scalar> trace;  ///< sent positions, every cycle
};

TourResult run_tour(std::initializer_list<const char*> names, std::uint64_t max_cycles) {
  const auto& model = shared_model();
  ControllerOptions opt;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  const std::vector<Target> targets = tour(model, names);
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  TourResult out;
  out.trace.reserve(static_cast<std::size_t>(max_cycles) * 7);
  for (std::uint64_t k = 0; k < max_cycles && !h.controller().finished(); ++k) {
    h.step();
    for (Scalar p : h.controller().sent_position()) out.trace.push_back(p);
  }
  out.report = h.controller().report();
  return out;
}
}  // namespace

TEST_CASE(
    "a tour of three cubbies reaches every target within 1 cm, inside the Panda limits, and stops the "
    "drives") {
  const TourResult t = run_tour({"front-mid-left", "left-high", "front-low-center"}, 80'000);
  const ControllerReport& r = t.report;
  INFO("outcome " << std::string(to_string(r.outcome)) << ", supervisor "
                  << std::string(supervisor::to_string(r.supervisor_reason)));
  REQUIRE(r.phase == Phase::finished);
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_reached == 3);
  CHECK(r.targets_missed == 0);
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("target " << std::string(r.targets[i].target.name.data()));
    CHECK(r.targets[i].outcome == TargetOutcome::reached);
    CHECK(r.targets[i].final_error_m < 0.01);
    CHECK(r.targets[i].min_clearance_m > 0.0);
    CHECK(r.targets[i].time_s > 0.1);
  }
  CHECK(r.min_clearance_m > 0.0);
  // The transmitted trajectory, judged by backward differences at 1 ms as the
  // supervisor judges it: inside the full limits (the generator uses 90 %).
  CHECK(r.max_velocity_ratio <= 1.0);
  CHECK(r.max_acceleration_ratio <= 1.0);
  CHECK(r.max_jerk_ratio <= 1.0);
  CHECK(r.max_velocity_ratio > 0.01);  // it did move
  CHECK(r.supervisor_reason == supervisor::Reason::none);
  CHECK(r.fabric_errors == 0);
  CHECK(r.drives_quick_stopped);
  for (std::size_t b = 0; b < r.bus_count; ++b) {
    CHECK(r.buses[b].feedback_missing == 0);
    CHECK(r.buses[b].unexpected == 0);
    CHECK(r.buses[b].send_failures == 0);
  }
}

TEST_CASE("two lockstep runs of the same tour are bit-identical") {
  const TourResult a = run_tour({"front-mid-left", "front-low-center"}, 4'000);
  const TourResult b = run_tour({"front-mid-left", "front-low-center"}, 4'000);
  REQUIRE(a.trace.size() == b.trace.size());
  REQUIRE(a.trace.size() > 7 * 3000);
  CHECK(std::memcmp(a.trace.data(), b.trace.data(), a.trace.size() * sizeof(Scalar)) == 0);
  CHECK(a.report.min_clearance_m == b.report.min_clearance_m);
  CHECK(a.report.buses[0].sent == b.report.buses[0].sent);
}

TEST_CASE("a drive that never answers gives a clear start-up failure naming it, and nothing is enabled") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.silent_joint = 4;  // panda_joint5, node 5 on bus 1
  ControllerOptions opt;
  opt.boot_timeout_ns = 200'000'000;
  Harness h(model, opt, controller::panda_default_config(), dc);
  h.start();
  const std::uint64_t cycles = h.run(5'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  // 1 + nmt_max_retries resets 200 ms apart, the last one's full 200 ms (1 ms cycles), then the failure.
  const std::uint64_t attempts = 1u + opt.nmt_max_retries;
  CHECK(cycles >= attempts * 200);
  CHECK(cycles < attempts * 200 + 20);
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::no_boot_up);
  CHECK(std::string(to_string(r.startup.error)) == "no boot-up message after every NMT reset retry");
  CHECK(r.startup.joint == 4);
  CHECK(r.startup.node == 5);
  CHECK(r.startup.bus == 1);
  CHECK(r.startup.attempts == attempts);
  CHECK(r.nmt_retries == opt.nmt_max_retries);  // only the silent drive was asked again
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state != cia402::DriveState::operation_enabled);
}

TEST_CASE(
    "an execution speed outside (0, 2.5] m/s is refused at start with a clear error, before any frame") {
  for (const double speed : {5.0, 2.6, 0.0, -1.0, std::nan("")}) {
    CAPTURE(speed);
    panda::CubbyFabricParams params;
    params.desired_speed_m_s = Scalar(speed);
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model({}, params);
    Harness h(model, ControllerOptions{}, controller::panda_default_config(), drives_at_front(model));
    REQUIRE(h.controller().set_targets(tour(model, {"left-high"})));
    CHECK(h.start() == StartupError::invalid_execution_speed);  // the refusal is start()'s result
    CHECK(h.controller().finished());                          // at once, before any cycle
    h.run(100);
    const ControllerReport& r = h.controller().report();
    REQUIRE(h.controller().finished());
    CHECK(r.outcome == Outcome::startup_failed);
    CHECK(r.startup.error == StartupError::invalid_execution_speed);
    CHECK(std::string(to_string(r.startup.error)) == "execution speed outside (0, 2.5] m/s");
    for (const BusReport& b : r.buses) CHECK(b.sent == 0);
  }
  // The limit itself is accepted: the start-up goes on to reset the drives.
  panda::CubbyFabricParams params;
  params.desired_speed_m_s = Scalar(max_execution_speed_m_s);
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model({}, params);
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), drives_at_front(model));
  REQUIRE(h.controller().set_targets(tour(model, {"left-high"})));
  CHECK(h.start() == StartupError::none);
  CHECK_FALSE(h.controller().finished());
  h.run(10);
  CHECK(h.controller().report().outcome == Outcome::none);
  CHECK(h.controller().report().buses[0].sent > 0);
}

TEST_CASE("start() returns its refusal of buses that do not match the configuration, and sends nothing") {
  const auto& model = shared_model();
  static LockstepBus bus;  // one bus where the configuration has two
  can::Bus* const one[] = {&bus.node(0)};
  PandaController c(std::span<can::Bus* const>(one, 1), model, ControllerOptions{},
                    controller::panda_default_config());
  CHECK(c.start(0) == StartupError::enable_failed);
  CHECK(c.finished());
  const ControllerReport& r = c.report();
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::enable_failed);
  CHECK(r.startup.drive_status == cia402::DriveMachineStatus::unknown_state);
  c.cycle(1'000'000);
  CHECK(c.report().buses[0].sent == 0);
  CHECK(bus.node(0).pending_tx() == 0);
}

TEST_CASE("a drive that aborts its start-up writes gives a start-up failure with the object and abort code") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.refuse_sdo_joint = 2;
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  h.start();
  h.run(5'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::sdo_write_failed);
  CHECK(r.startup.node == 3);
  CHECK(r.startup.abort_code == canopen::sdo_abort::object_does_not_exist);
  CHECK(r.startup.object.index == 0x1017);  // the first write: the producer heartbeat time
}

namespace {
/// Drops the first frame with identifier `id` sent by lockstep node `sender` (0 the controller,
/// 1 the drives) on bus `b` (only that one: max_faults), stepping until it is gone.
template <class H>
void lose_first_frame(H& h, std::size_t b, std::uint32_t id, int sender) {
  can::FaultConfig f;
  f.drop_ppm = 1'000'000;
  f.id_mask = 0x7FF;
  f.id_match = id;
  f.sender = sender;
  f.max_faults = 1;
  h.bus(b).set_faults(f);
  for (int k = 0; k < 3000 && h.bus(b).fault_counters().dropped == 0; ++k) h.step();
  REQUIRE(h.bus(b).fault_counters().dropped == 1);
  h.bus(b).set_faults(can::FaultConfig{});
}

/// Steps to the running phase; the cycles it took.
template <class H>
int run_to_running(H& h) {
  int cycles = 0;
  while (h.controller().phase() != Phase::running && !h.controller().finished() && cycles < 3000) {
    h.step();
    ++cycles;
  }
  return cycles;
}
}  // namespace

TEST_CASE("a lost NMT reset is sent again to each drive that missed it after the boot-up timeout") {
  // The reset goes out in the first cycle as one frame to all nodes on each bus: lost on bus 1,
  // joints 5-7 miss it. Their power-on boot-ups came before it and must not be taken for its
  // answers; each of the three is then reset again, addressed.
  const auto& model = shared_model();
  ControllerOptions opt;
  opt.stop_after_last_target = false;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  h.start();
  lose_first_frame(h, 1, canopen::cob::nmt, 0);
  run_to_running(h);
  REQUIRE(h.controller().phase() == Phase::running);
  const ControllerReport& r = h.controller().report();
  CHECK(r.nmt_retries == 3);
  CHECK(r.sdo_retries == 0);
  // The retry waited for its timeout.
  CHECK(h.now_ns() > opt.boot_timeout_ns);
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state == cia402::DriveState::operation_enabled);
}

TEST_CASE("a lost boot-up message gets its drive a second NMT reset: start-up succeeds, one retry counted") {
  const auto& model = shared_model();
  ControllerOptions opt;
  opt.stop_after_last_target = false;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  h.start();
  // The power-on boot-ups were delivered in start(); the next one of node 3 answers the reset.
  lose_first_frame(h, 0, canopen::heartbeat_cob_id(3), 1);
  run_to_running(h);
  REQUIRE(h.controller().phase() == Phase::running);
  const ControllerReport& r = h.controller().report();
  CHECK(r.nmt_retries == 1);
  CHECK(r.sdo_retries == 0);
  CHECK(h.now_ns() > opt.boot_timeout_ns);
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state == cia402::DriveState::operation_enabled);
}

namespace {
/// Drops the SDO responses of `node` (COB-ID 0x580 + node) sent by the drives' port (node 1 of the
/// lockstep bus): every one, or only the first (`once`).
template <class H>
void lose_sdo_responses(H& h, std::uint8_t node, bool once) {
  const std::size_t b = controller::panda_default_config().joints[node - 1u].bus;
  can::FaultConfig f;
  f.drop_ppm = 1'000'000;
  f.id_mask = 0x7FF;
  f.id_match = canopen::sdo_response_cob_id(node);
  f.sender = 1;
  h.bus(b).set_faults(f);
  if (!once) return;
  for (int k = 0; k < 3000 && h.bus(b).fault_counters().dropped == 0; ++k) h.step();
  REQUIRE(h.bus(b).fault_counters().dropped == 1);
  h.bus(b).set_faults(can::FaultConfig{});
}
}  // namespace

TEST_CASE("a lost SDO start-up response is retried after the timeout: start-up succeeds, one retry counted") {
  const auto& model = shared_model();
  ControllerOptions opt;
  opt.stop_after_last_target = false;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  h.start();
  lose_sdo_responses(h, 3, true);
  int cycles = 0;
  while (h.controller().phase() != Phase::running && !h.controller().finished() && cycles < 3000) {
    h.step();
    ++cycles;
  }
  REQUIRE(h.controller().phase() == Phase::running);
  const ControllerReport& r = h.controller().report();
  CHECK(r.sdo_retries == 1);
  CHECK(r.sdo_stale_responses == 0);
  // The drive got its first request -- the read of 0x1000 -- twice (the retry of the one whose
  // answer was lost), every other once: three identity reads (0x1000, 0x1018:01, :02), the writes.
  const auto writes = static_cast<std::uint32_t>(cia402::make_startup_writes(h.drives().drive(0).cfg).count);
  CHECK(h.drives().drive(2).sdo_reads == 3 + 1);
  CHECK(h.drives().drive(2).sdo_writes == writes);
  CHECK(h.drives().drive(3).sdo_reads == 3);
  CHECK(h.drives().drive(3).sdo_writes == writes);
  // The retry waited for the timeout: the bring-up took at least sdo_timeout_ns longer.
  CHECK(h.now_ns() > opt.sdo_timeout_ns);
}

TEST_CASE("a drive whose SDO answers are all lost fails the start-up after 1 + sdo_max_retries attempts") {
  const auto& model = shared_model();
  ControllerOptions opt;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  h.start();
  lose_sdo_responses(h, 3, false);
  const std::uint64_t cycles = h.run(5'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::sdo_write_unanswered);
  CHECK(std::string(to_string(r.startup.error)) == "SDO start-up write unanswered after every retry");
  CHECK(r.startup.node == 3);
  CHECK(r.startup.joint == 2);
  CHECK(r.startup.object.index == 0x1000);  // the first access: the device type, read
  CHECK(r.startup.object.sub == 0);
  CHECK(r.startup.attempts == 1 + canopen::sdo_max_retries);
  CHECK(r.startup.abort_code == canopen::sdo_abort::protocol_timed_out);
  CHECK(r.sdo_retries == canopen::sdo_max_retries);
  // Not before every attempt had its full timeout (1 ms cycles).
  CHECK(cycles * opt.period_ns > (1u + canopen::sdo_max_retries) * opt.sdo_timeout_ns);
  CHECK(h.drives().drive(2).sdo_reads == 1 + canopen::sdo_max_retries);
  CHECK(h.drives().drive(2).sdo_writes == 0);
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state != cia402::DriveState::operation_enabled);
}

TEST_CASE(
    "a drive that reboots during its SDO configuration is configured again from its first write, one "
    "re-configuration counted") {
  const auto& model = shared_model();
  const auto writes = static_cast<std::uint32_t>(
      cia402::make_startup_writes(controller::panda_default_config().joints[3].drive).count);
  for (const std::uint32_t k : {1u, 7u, writes - 1, writes}) {
    CAPTURE(k);
    test::IdealDrivesConfig dc = drives_at_front(model);
    dc.reboot_joint = 3;  // panda_joint4, node 4 on bus 0
    dc.reboot_after_writes = k;
    ControllerOptions opt;
    opt.stop_after_last_target = false;
    Harness h(model, opt, controller::panda_default_config(), dc);
    h.start();
    run_to_running(h);
    const ControllerReport& r = h.controller().report();
    INFO("outcome " << std::string(to_string(r.outcome)) << ", start-up error "
                    << std::string(to_string(r.startup.error)));
    REQUIRE(h.controller().phase() == Phase::running);
    REQUIRE(h.drives().drive(3).own_reboots == 1);
    // Every write after the reboot: the drive holds its whole configuration (before, the boot-up
    // was ignored and the drive kept only the writes after it). The request in flight when the
    // drive rebooted may reach the rebooted drive before its boot-up reaches the master: the drive
    // then takes it (one write more since boot) and its answer comes late, rejected as stale.
    const std::uint32_t in_flight = h.drives().drive(3).writes_since_boot - writes;
    CHECK(in_flight <= 1u);
    CHECK(h.drives().drive(3).sdo_writes == k + writes + in_flight);
    CHECK(r.sdo_reconfigurations == 1);
    CHECK(r.sdo_retries == 0);
    CHECK(r.sdo_stale_responses == in_flight);
    CHECK(r.nmt_retries == 0);
    for (int j = 0; j < 7; ++j) {
      CHECK(h.drives().drive(j).state == cia402::DriveState::operation_enabled);
      if (j != 3) CHECK(h.drives().drive(j).sdo_writes == writes);
    }
  }
}

TEST_CASE("a drive that keeps rebooting during its SDO configuration fails the start-up, named") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.reboot_joint = 5;  // panda_joint6, node 6 on bus 1
  dc.reboot_after_writes = 2;
  dc.reboots = 100;
  ControllerOptions opt;
  Harness h(model, opt, controller::panda_default_config(), dc);
  h.start();
  h.run(5'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::rebooted_while_configuring);
  CHECK(std::string(to_string(r.startup.error)) ==
        "drive rebooted during its SDO configuration after every re-configuration");
  CHECK(r.startup.joint == 5);
  CHECK(r.startup.node == 6);
  CHECK(r.startup.bus == 1);
  CHECK(r.startup.attempts == 1 + canopen::sdo_max_reconfigurations);
  CHECK(r.sdo_reconfigurations == canopen::sdo_max_reconfigurations);
  CHECK(h.drives().drive(5).own_reboots == 1 + canopen::sdo_max_reconfigurations);
  // The boot-up beyond the limit fails it at once: no further write to the drive.
  CHECK(h.drives().drive(5).sdo_writes == 2u * (1 + canopen::sdo_max_reconfigurations));
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state != cia402::DriveState::operation_enabled);
}

TEST_CASE("a drive that reboots on its NMT start, while the drives enable, is configured and started again") {
  const auto& model = shared_model();
  const auto writes = static_cast<std::uint32_t>(
      cia402::make_startup_writes(controller::panda_default_config().joints[1].drive).count);
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.reboot_joint = 1;  // panda_joint2, node 2 on bus 0
  dc.reboot_at_nmt_start = true;
  ControllerOptions opt;
  opt.stop_after_last_target = false;
  Harness h(model, opt, controller::panda_default_config(), dc);
  h.start();
  run_to_running(h);
  const ControllerReport& r = h.controller().report();
  INFO("outcome " << std::string(to_string(r.outcome)) << ", start-up error "
                  << std::string(to_string(r.startup.error)));
  REQUIRE(h.controller().phase() == Phase::running);
  CHECK(h.drives().drive(1).own_reboots == 1);
  CHECK(h.drives().drive(1).writes_since_boot == writes);
  CHECK(h.drives().drive(1).sdo_writes == 2 * writes);
  CHECK(r.sdo_reconfigurations == 1);
  for (int j = 0; j < 7; ++j) {
    CHECK(h.drives().drive(j).nmt == canopen::NmtState::operational);
    CHECK(h.drives().drive(j).state == cia402::DriveState::operation_enabled);
    CHECK(h.controller().drive(j).status() == cia402::DriveMachineStatus::reached);
  }

  // Rebooting on every start: named failure after sdo_max_reconfigurations, the others quick-stopped.
  dc.reboots = 100;
  Harness g(model, opt, controller::panda_default_config(), dc);
  g.start();
  g.run(5'000);
  const ControllerReport& f = g.controller().report();
  REQUIRE(g.controller().finished());
  CHECK(f.outcome == Outcome::startup_failed);
  CHECK(f.startup.error == StartupError::rebooted_while_configuring);
  CHECK(f.startup.joint == 1);
  CHECK(f.sdo_reconfigurations == canopen::sdo_max_reconfigurations);
  CHECK(g.drives().drive(1).own_reboots == 1 + canopen::sdo_max_reconfigurations);
  for (int j = 0; j < 7; ++j) CHECK(g.drives().drive(j).state != cia402::DriveState::operation_enabled);
}

TEST_CASE("a stop request while moving decelerates within the limits and quick-stops every drive") {
  const auto& model = shared_model();
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), drives_at_front(model));
  const std::vector<Target> targets = tour(model, {"left-high"});
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  // Run until the arm moves fast, then ask for the stop (what SIGINT does in loom-panda).
  int k = 0;
  for (; k < 20'000; ++k) {
    h.step();
    if (h.controller().phase() == Phase::running && h.controller().generator().velocity().norm() > 0.3) break;
  }
  REQUIRE(h.controller().generator().velocity().norm() > 0.3);
  h.controller().request_stop();
  h.run(5'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::stopped_on_request);
  CHECK(r.supervisor_reason == supervisor::Reason::none);  // a requested stop is no fault
  CHECK(r.drives_quick_stopped);
  for (int j = 0; j < 7; ++j) {
    CHECK(h.drives().drive(j).state == cia402::DriveState::quick_stop_active);
    CHECK(h.drives().drive(j).quick_stops == 1);
  }
  CHECK(r.max_acceleration_ratio <= 1.0);
  CHECK(r.max_jerk_ratio <= 1.0);
  // Events: stop_requested then finished were reported.
  bool saw_stop = false, saw_finished = false;
  ControllerEvent e;
  while (h.controller().poll_event(e)) {
    saw_stop = saw_stop || e.kind == EventKind::stop_requested;
    saw_finished = saw_finished || e.kind == EventKind::finished;
  }
  CHECK(saw_stop);
  CHECK(saw_finished);
}

TEST_CASE("a stop request during bring-up finishes without enabling any drive") {
  const auto& model = shared_model();
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), drives_at_front(model));
  h.start();
  for (int k = 0; k < 5; ++k) h.step();
  REQUIRE(h.controller().phase() == Phase::configuring);
  h.controller().request_stop();
  h.run(1'000);
  REQUIRE(h.controller().finished());
  CHECK(h.controller().report().outcome == Outcome::stopped_on_request);
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state != cia402::DriveState::operation_enabled);
}

TEST_CASE("unexpected frames are counted per bus and change nothing: the tour completes as without them") {
  const auto& model = shared_model();
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), drives_at_front(model));
  const std::vector<Target> targets = tour(model, {"front-mid-left"});
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  std::uint64_t injected = 0;
  for (int k = 0; k < 20'000 && !h.controller().finished(); ++k) {
    if (k % 100 == 50) {
      can::Bus& port = h.bus(0).node(1);
      // Another master's RPDO, a TPDO of a node that is not ours, an extended frame, a
      // heartbeat of a joint on the other bus, an SDO response nobody asked for.
      const can::Frame frames[] = {
          can::make_frame(canopen::rpdo_cob_id(1, 2), {0x0F, 0, 1, 2, 3, 4}),
          can::make_frame(canopen::tpdo_cob_id(1, 42), {0x27, 0, 0, 0, 0, 0}),
          can::make_frame(0x1234567, {1, 2, 3}, true),
          canopen::encode_heartbeat(6, canopen::NmtState::operational),
          canopen::encode_sdo_download_response(1, cia402::object::modes_of_operation),
      };
      for (const can::Frame& f : frames) REQUIRE(port.send(f) == can::SendResult::sent);
      injected += 5;
    }
    h.step();
  }
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_reached == 1);
  CHECK(r.buses[0].unexpected == injected);
  CHECK(r.buses[1].unexpected == 0);
  CHECK(r.supervisor_reason == supervisor::Reason::none);
}

TEST_CASE("duplicated frames of a drive are counted as duplicates, dropped, and change nothing") {
  // Every TPDO1 of node 3 (joint 3, bus 1) arrives twice. The controller must count each
  // second copy (same COB-ID and payload in the same receive phase) and act as without
  // them: the tour completes with the same trajectory.
  const auto& model = shared_model();
  const std::vector<Target> targets = tour(model, {"front-mid-left"});
  auto run = [&](bool duplicate, std::uint64_t& injected, std::array<Scalar, 7>& q_end) {
    Harness h(model, ControllerOptions{}, controller::panda_default_config(), drives_at_front(model));
    REQUIRE(h.controller().set_targets(targets));
    if (duplicate) {
      can::FaultConfig f;
      f.duplicate_ppm = 1'000'000;
      f.id_mask = 0x7FF;
      f.id_match = canopen::tpdo_cob_id(1, 3);
      h.bus(0).set_faults(f);
    }
    h.start();
    for (int k = 0; k < 20'000 && !h.controller().finished(); ++k) {
      // Node 1 of a lockstep bus is the drives' port. Counted before the step: the copies
      // made in the step's bus run reach the controller's receive in the next one.
      injected = h.bus(0).node(1).duplicated();
      h.step();
    }
    REQUIRE(h.controller().finished());
    q_end = h.controller().sent_position();
    return h.controller().report();
  };
  std::uint64_t injected = 0, none = 0;
  std::array<Scalar, 7> q_dup{}, q_ref{};
  const ControllerReport r = run(true, injected, q_dup);
  const ControllerReport ref = run(false, none, q_ref);
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_reached == 1);
  CHECK(injected > 1000);  // a TPDO1 every cycle from enabling on
  CHECK(r.buses[0].duplicates == injected);
  CHECK(r.buses[0].unexpected == 0);
  CHECK(r.buses[1].duplicates == 0);
  CHECK(ref.buses[0].duplicates == 0);
  CHECK(r.cycles == ref.cycles);
  CHECK(std::memcmp(q_dup.data(), q_ref.data(), sizeof q_dup) == 0);
}

TEST_CASE(
    "a drive that will not enable fails the start-up by its state machine and leaves no drive enabled") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.stuck_joint = 6;  // panda_joint7 ignores its controlwords
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  h.start();
  h.run(5'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::enable_failed);
  CHECK(r.startup.joint == 6);
  CHECK(r.startup.drive_status == cia402::DriveMachineStatus::timed_out);
  // The six that did enable were quick-stopped in the finishing cycle; run the drives once more to apply it.
  h.step();
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state != cia402::DriveState::operation_enabled);
}

TEST_CASE(
    "targets no motion can reach (beyond the arm's reach, NaN, no such cubby) are refused at once, the arm "
    "holds, and the next target is reached") {
  const auto& model = shared_model();
  ControllerOptions opt;
  Harness h(model, opt, controller::panda_default_config(), drives_at_front(model));
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  std::vector<Target> targets;
  targets.push_back(make_point_target(model.scene, Vec<3>(1.5, 0, 0.5)));  // 1.51 m from the shoulder
  targets.push_back(make_point_target(model.scene, Vec<3>(nan, 0, 0.5)));
  Target no_cubby = tour(model, {"front-mid-left"})[0];
  no_cubby.goal.cubby = static_cast<int>(model.scene.cubbies.size());
  targets.push_back(no_cubby);
  targets.push_back(tour(model, {"front-mid-left"})[0]);
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  std::uint64_t motion_cycles_at_first_goal = 0;
  for (int k = 0; k < 30'000 && !h.controller().finished(); ++k) {
    h.step();
    const ControllerReport& r = h.controller().report();
    if (motion_cycles_at_first_goal == 0 && r.targets[3].outcome == TargetOutcome::active)
      motion_cycles_at_first_goal = r.motion_cycles;
  }
  const ControllerReport& r = h.controller().report();
  REQUIRE(r.phase == Phase::finished);
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_refused == 3);
  CHECK(r.targets_missed == 3);
  CHECK(r.targets_reached == 1);
  CHECK(r.targets[0].refusal == TargetRefusal::beyond_reach);
  CHECK(r.targets[1].refusal == TargetRefusal::not_finite);
  CHECK(r.targets[2].refusal == TargetRefusal::unknown_cubby);
  for (int i = 0; i < 3; ++i) {
    CHECK(r.targets[i].outcome == TargetOutcome::missed);
    CHECK(r.targets[i].time_s == 0);         // given up at once, not after the time limit
    CHECK(r.targets[i].path_length_m == 0);  // no motion toward it
  }
  CHECK(r.targets[3].refusal == TargetRefusal::none);
  CHECK(r.targets[3].outcome == TargetOutcome::reached);
  CHECK(motion_cycles_at_first_goal <= 1);  // the cubby became the goal in the first running cycle
  CHECK(r.fabric_errors == 0);              // the NaN goal never reached the fabric
  CHECK(r.supervisor_reason == supervisor::Reason::none);
}

TEST_CASE("a target just inside the reach bound is not refused, one just beyond it is") {
  const auto& model = shared_model();
  const ControllerOptions opt;
  const Vec<3> shoulder(0, 0, Scalar(panda::PandaModel::shoulder_height_m));
  const Vec<3> out = Vec<3>(1, 1, 0).normalized();
  const Scalar bound = Scalar(panda::PandaModel::tcp_reach_bound_m) + opt.reached_distance_m;
  const panda::CubbyGoal inside{shoulder + (bound - Scalar(1e-6)) * out, -1};
  const panda::CubbyGoal beyond{shoulder + (bound + Scalar(1e-6)) * out, -1};
  CHECK(refusal_of(model.scene, inside, opt.reached_distance_m) == TargetRefusal::none);
  CHECK(refusal_of(model.scene, beyond, opt.reached_distance_m) == TargetRefusal::beyond_reach);
}

TEST_CASE(
    "a point target is given in the world and turned into the robot's frame with the scene's base pose") {
  const panda::BasePose base{Scalar(-0.1), Scalar(0.1), Scalar(0.5)};
  const panda::CubbyFabricModel moved = panda::make_cubby_fabric_model(base);
  const Vec<3> world(0.4, 0.2, 0.5);
  const Target t = make_point_target(moved.scene, world);
  // The planar transform of BasePose, written out here.
  const Scalar c = std::cos(base.yaw), s = std::sin(base.yaw);
  const Vec<3> expected(c * (world.x() - base.x) + s * (world.y() - base.y),
                        -s * (world.x() - base.x) + c * (world.y() - base.y), world.z());
  CHECK((t.goal.target - expected).norm() < 1e-12);
  // And the same transform as the scene's: a cubby's target in the world (the nominal scene,
  // base at the origin) lands where the moved scene puts that cubby.
  const int cubby = moved.scene.find("front-mid-left");
  const Target on_cubby = make_point_target(moved.scene, shared_model().scene.cubbies[cubby].target);
  CHECK((on_cubby.goal.target - moved.scene.cubbies[cubby].target).norm() < 1e-9);
}

// ---------------------------------------- start-up against drives that are not what is expected

namespace {
/// A start-up against `dc`, run until the controller finished (at most 5 s).
const ControllerReport& failed_startup(Harness& h) {
  h.start();
  h.run(5'000);
  REQUIRE(h.controller().finished());
  return h.controller().report();
}
}  // namespace

TEST_CASE("0x1000 is read first; another device type is a named start-up error before any write") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.other_device_joint = 3;  // reports 0x00000191: a CiA 401 I/O device
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  const ControllerReport& r = failed_startup(h);
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::wrong_device_type);
  CHECK(std::string(to_string(r.startup.error)) == "device type 0x1000 is not the expected one");
  CHECK(r.startup.node == 4);
  CHECK(r.startup.object == canopen::ObjectAddress{0x1000, 0});
  CHECK(r.startup.value == 0x00020192);
  CHECK(r.startup.read_value == 0x00000191);
  CHECK(r.startup_failure_count == 1);
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).identity_read_first);
  CHECK(h.drives().drive(3).sdo_writes == 0);  // nothing written to a device that is not the one expected
}

TEST_CASE("another vendor-ID in 0x1018 is a named start-up error naming the field, for every such drive") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.other_vendor_joint = -2;  // all seven
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  const ControllerReport& r = failed_startup(h);
  CHECK(r.startup.error == StartupError::wrong_identity);
  CHECK(r.startup.object == canopen::ObjectAddress{0x1018, 1});
  CHECK(std::string(canopen::identity_field_name(r.startup.object)) == "vendor-ID");
  CHECK(r.startup.value == controller::panda_drive_identity.vendor_id);
  CHECK(r.startup.read_value == 0x9A);
  REQUIRE(r.startup_failure_count == 7);
  std::vector<int> nodes;  // in the order they failed
  for (std::size_t i = 0; i < 7; ++i) nodes.push_back(r.startup_failures[i].node);
  std::sort(nodes.begin(), nodes.end());
  CHECK(nodes == std::vector<int>{1, 2, 3, 4, 5, 6, 7});
}

TEST_CASE("drives lacking 0x6040: every one is named, by the object its mapping entry maps") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.lacking_joint = -2;
  dc.lacking_object = 0x6040;
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  const ControllerReport& r = failed_startup(h);
  REQUIRE(r.startup_failure_count == 7);
  std::vector<int> nodes;
  for (std::size_t i = 0; i < 7; ++i) {
    const StartupFailure& f = r.startup_failures[i];
    CAPTURE(i);
    CHECK(f.error == StartupError::sdo_write_failed);
    nodes.push_back(f.node);
    CHECK(f.object == canopen::ObjectAddress{0x1600, 1});  // the write refused ...
    CHECK(f.value == 0x60400010);
    CHECK(f.maps_object);
    CHECK(f.mapped_object == canopen::ObjectAddress{0x6040, 0});  // ... and what it maps
    CHECK(f.abort_code == canopen::sdo_abort::object_does_not_exist);
  }
  std::sort(nodes.begin(), nodes.end());
  CHECK(nodes == std::vector<int>{1, 2, 3, 4, 5, 6, 7});
  // A drive lacking the identity object is no CiA 301 device: named as such.
  test::IdealDrivesConfig dl = drives_at_front(model);
  dl.lacking_joint = 6;
  dl.lacking_object = 0x1018;
  Harness g(model, ControllerOptions{}, controller::panda_default_config(), dl);
  const ControllerReport& q = failed_startup(g);
  CHECK(q.startup.error == StartupError::identity_unreadable);
  CHECK(q.startup.node == 7);
  CHECK(q.startup.abort_code == canopen::sdo_abort::object_does_not_exist);
}

TEST_CASE("after a failed start-up every node is sent to pre-operational, and the report says no drive ran") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.lacking_joint = 5;
  dc.lacking_object = 0x607A;
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  const ControllerReport& r = failed_startup(h);
  REQUIRE(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.mapped_object == canopen::ObjectAddress{0x607A, 0});
  h.run(2);  // the NMT frames reach the drives
  CHECK(r.nodes_sent_to_pre_operational);
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).nmt == canopen::NmtState::pre_operational);
  const ControllerReport& now = h.controller().report();
  CHECK_FALSE(now.drives_enabled);
  CHECK_FALSE(now.drives_quick_stopped);  // none was ever enabled, so none was quick-stopped
}

TEST_CASE("a failure while the drives enable: they are quick-stopped first, then sent to pre-operational") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.stuck_joint = 2;  // ignores its controlwords: the enable times out
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  h.start();
  h.run(20'000);
  REQUIRE(h.controller().finished());
  const ControllerReport& r = h.controller().report();
  CHECK(r.startup.error == StartupError::enable_failed);
  h.run(2);
  CHECK(r.nodes_sent_to_pre_operational);
  for (int j = 0; j < 7; ++j) {
    CAPTURE(j);
    CHECK(h.drives().drive(j).nmt == canopen::NmtState::pre_operational);
    // The enabled ones took the quick stop at the SYNC before the NMT command.
    if (j != 2) CHECK(h.drives().drive(j).state == cia402::DriveState::quick_stop_active);
  }
}

TEST_CASE("an EMCY during the start-up is in the report and announced, and the enable is refused") {
  const auto& model = shared_model();
  test::IdealDrivesConfig dc = drives_at_front(model);
  dc.emcy_joint = 1;
  dc.emcy_code = 0x5000;  // device hardware
  dc.emcy_after_writes = 3;
  Harness h(model, ControllerOptions{}, controller::panda_default_config(), dc);
  h.start();
  h.run(5'000);
  REQUIRE(h.controller().finished());
  const ControllerReport& r = h.controller().report();
  REQUIRE(r.startup_emcy_count == 1);
  CHECK(r.startup_emcys[0].joint == 1);
  CHECK(r.startup_emcys[0].node == 2);
  CHECK(r.startup_emcys[0].error_code == 0x5000);
  CHECK(r.startup_emcys[0].error_register == 0x01);
  CHECK(r.startup_emcys[0].phase == cia402::GroupPhase::configuring);
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::supervisor_refused);
  CHECK(r.startup.supervisor_reason == supervisor::Reason::emergency_message);
  bool announced = false;
  for (ControllerEvent e; h.controller().poll_event(e);)
    announced = announced || (e.kind == EventKind::startup_emcy && e.joint == 1 && e.emcy_code == 0x5000);
  CHECK(announced);
}
