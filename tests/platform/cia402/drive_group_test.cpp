// The CiA 402 drive group alone, without the Panda controller: seven drives on
// two virtual buses brought from power-on to operation enabled and then moved,
// and the receive filter telling its own frames from the rest. The drives are
// the controller tests' ideal drives (slave-side codecs only, exact CSP).
#include "loom/platform/cia402/drive_group.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "ideal_drives.hpp"
#include "loom/platform/controller/panda_bus_plan.hpp"
#include "loom/platform/can/virtual_bus.hpp"

using namespace loom;
using namespace loom::cia402;

namespace {

constexpr std::uint64_t period_ns = 1'000'000;
using Group = DriveGroup<7, 4>;
/// Positions travel as whole encoder counts: a measured value is within half a count of the truth.
const Scalar half_count_rad = Scalar(0.5) / controller::panda_counts_per_rad * Scalar(1.000001);

struct Rig {
  controller::PandaBusConfig plan = controller::panda_default_config();
  can::VirtualBus<2> bus0, bus1;
  can::BusSet<4> buses;
  Group group;
  test::IdealDrives drives;
  std::array<Scalar, 7> q{}, qd{}, target{}, sent{};
  std::uint64_t now = 0;

  static test::IdealDrivesConfig drive_config() {
    test::IdealDrivesConfig c;
    c.q0 = {0.1, -0.5, 0.2, -2.0, 0.3, 1.6, 0.7};
    return c;
  }
  explicit Rig(const test::IdealDrivesConfig& dc = drive_config())
      : drives(dc, std::array<can::Bus*, 2>{&bus0.node(1), &bus1.node(1)}) {
    const std::array<can::Bus*, 2> ports{&bus0.node(0), &bus1.node(0)};
    REQUIRE(buses.assign(ports));
    DriveGroupOptions options;
    options.sync_counter_overflow = controller::panda_sync_counter_overflow;  // the plan's set-points carry it
    group.attach(buses, options);
    for (int j = 0; j < 7; ++j) {
      const auto& jc = plan.joints[static_cast<std::size_t>(j)];
      REQUIRE(group.add(GroupMember{jc.drive, jc.bus, j}));
    }
    drives.power_on();
    advance(period_ns / 2);
  }
  void advance(std::uint64_t t) {
    bus0.advance_to(t);
    bus1.advance_to(t);
  }
  /// One period of a master built from the group alone.
  BringUpStatus cycle() {
    group.begin_period();
    buses.receive([this](std::size_t b, const can::Frame& f) { return group.on_frame(b, f, now); });
    group.estimate(now, q, qd, group.phase() == GroupPhase::in_service);
    const BringUpStatus s = group.step_bring_up(now);
    (void)group.transmit(now, target, sent);
    group.sync();
    bus0.run_until_idle(now + period_ns);
    bus1.run_until_idle(now + period_ns);
    drives.step_cycle();
    now += period_ns;
    advance(now);
    return s;
  }
};

}  // namespace

TEST_CASE("a drive group alone brings seven drives on two buses from power-on to operation enabled") {
  static Rig rig;  // (static: the buses hold ~55 KiB of frames each)
  rig.group.start();
  CHECK(rig.group.phase() == GroupPhase::booting);
  BringUpStatus s = BringUpStatus::in_progress;
  int cycles = 0;
  bool saw_configuring = false, saw_enabling = false;
  for (; cycles < 2000 && s != BringUpStatus::enabled; ++cycles) {
    rig.target = rig.q;  // hold where the drives are
    s = rig.cycle();
    saw_configuring = saw_configuring || rig.group.phase() == GroupPhase::configuring;
    saw_enabling = saw_enabling || rig.group.phase() == GroupPhase::enabling;
    REQUIRE(s != BringUpStatus::failed);
  }
  REQUIRE(s == BringUpStatus::enabled);
  CHECK(saw_configuring);
  CHECK(saw_enabling);
  CHECK(rig.group.started());
  for (std::size_t i = 0; i < 7; ++i) {
    CHECK(rig.group.machine(i).drive_state() == DriveState::operation_enabled);
    // Every start-up access of the drive was answered: its identity checks and the writes for its
    // PDO layout, in full.
    CHECK(rig.group.startup_writes(i).completed() == make_startup_sequence(rig.group.member(i).drive).count);
    CHECK(rig.group.startup_writes(i).list().writes[0].address == canopen::ObjectAddress{0x1000, 0});
    CHECK(std::fabs(rig.q[i] - Rig::drive_config().q0[i]) <= half_count_rad);
  }
  CHECK(rig.group.nmt_retries() == 0);
  CHECK(rig.group.sdo_retries() == 0);
  for (std::size_t b = 0; b < 2; ++b) {
    CHECK(rig.buses.traffic(b).unexpected == 0);
    CHECK(rig.buses.traffic(b).send_failures == 0);
    CHECK(rig.buses.traffic(b).conflicts == 0);  // one TPDO per SYNC from each drive, none before NMT start
  }

  // In service: the measured position one period after a target is that target (exact CSP,
  // latched at the SYNC that follows the RPDO), on every joint.
  // (A cycle reads the feedback before it sends: what it reads answers the previous period's SYNC.)
  rig.group.hand_over();
  std::array<Scalar, 7> previous = rig.target;
  for (int k = 1; k <= 20; ++k) {
    for (int j = 0; j < 7; ++j) rig.target[j] = Rig::drive_config().q0[j] + Scalar(1e-4) * Scalar(k);
    (void)rig.cycle();
    for (int j = 0; j < 7; ++j) CHECK(std::fabs(rig.q[j] - previous[j]) <= half_count_rad);
    CHECK(rig.sent == rig.target);
    previous = rig.target;
  }
  CHECK(rig.buses.traffic(0).feedback_missing == 0);

  // The stop: every drive reaches quick stop active.
  rig.group.request_quick_stop(rig.now);
  for (int k = 0; k < 50 && !rig.group.settled(); ++k) (void)rig.cycle();
  CHECK(rig.group.settled());
  for (std::size_t i = 0; i < 7; ++i) CHECK(rig.group.machine(i).drive_state() == DriveState::quick_stop_active);
}

TEST_CASE(
    "a group names every drive that fails its identity check or configuration, keeps the bring-up's EMCYs, "
    "and sends every drive to pre-operational when the start is abandoned") {
  test::IdealDrivesConfig dc = Rig::drive_config();
  dc.other_device_joint = 2;  // node 3 answers 0x1000 = 0x00000191 (CiA 401)
  dc.lacking_joint = 5;       // node 6 has no statusword: its TPDO1 mapping is refused
  dc.lacking_object = 0x6041;
  dc.emcy_joint = 0;  // node 1 sends EMCY 0x4210 (temperature) after its second write
  dc.emcy_code = 0x4210;
  dc.emcy_after_writes = 2;
  dc.self_starting = true;  // they go operational on their own after the boot-up
  static Rig rig(dc);
  rig.group.start();
  BringUpStatus s = BringUpStatus::in_progress;
  for (int k = 0; k < 3000 && s != BringUpStatus::failed; ++k) s = rig.cycle();
  REQUIRE(s == BringUpStatus::failed);
  REQUIRE(rig.group.failures().size() == 2);
  bool device_type = false, mapping = false;
  for (const BringUpFailure& f : rig.group.failures()) {
    if (f.node == 3) {
      device_type = f.error == BringUpError::wrong_device_type && f.value == 0x00020192 && f.read_value == 0x00000191 &&
                    f.object == canopen::ObjectAddress{0x1000, 0};
      CHECK(rig.drives.drive(2).sdo_writes == 0);  // checked before anything is written
    }
    if (f.node == 6)
      mapping = f.error == BringUpError::sdo_write_failed && f.object == canopen::ObjectAddress{0x1A00, 1} &&
                f.maps_object && f.mapped_object == canopen::ObjectAddress{0x6041, 0} &&
                f.abort_code == canopen::sdo_abort::object_does_not_exist;
  }
  CHECK(device_type);
  CHECK(mapping);
  CHECK(rig.group.failure().node == rig.group.failures()[0].node);
  REQUIRE(rig.group.startup_emcys().size() == 1);
  CHECK(rig.group.startup_emcys()[0].node == 1);
  CHECK(rig.group.startup_emcys()[0].error_code == 0x4210);
  CHECK(rig.group.startup_emcys()[0].phase == GroupPhase::configuring);
  // None is left operational: abandoned, the group sends each to pre-operational.
  for (int j = 0; j < 7; ++j) CHECK(rig.drives.drive(j).nmt == canopen::NmtState::operational);
  rig.group.abandon_start(rig.now);
  CHECK_FALSE(rig.group.sent_to_pre_operational());
  (void)rig.cycle();  // the NMT commands go out behind the SYNC ...
  (void)rig.cycle();  // ... and reach the drives
  CHECK(rig.group.sent_to_pre_operational());
  for (int j = 0; j < 7; ++j) CHECK(rig.drives.drive(j).nmt == canopen::NmtState::pre_operational);
}

TEST_CASE("the receive filter: another node, the wrong bus, an RTR, a malformed TPDO and a repeat are told apart") {
  static can::VirtualBus<2> bus;
  can::BusSet<4> buses;
  const std::array<can::Bus*, 1> ports{&bus.node(0)};
  REQUIRE(buses.assign(ports));
  Group group;
  group.attach(buses);
  DriveConfig d;
  d.node_id = 5;
  d.fd = true;
  d.counts_per_rad = 1000;
  REQUIRE(group.add(GroupMember{d, 0, 3}));
  CHECK_FALSE(group.add(GroupMember{d, 0, 4}));  // node 5 is taken
  DriveConfig other = d;
  other.node_id = 6;
  CHECK_FALSE(group.add(GroupMember{other, 1, 4}));  // no bus 1 in the set

  std::array<can::Frame, 2> tpdo{};
  REQUIRE(encode_feedback(d, 0x0237, 1500, 0, 0, tpdo) == 1);
  group.sync();  // the SYNC the drive answers with its TPDO
  group.begin_period();
  CHECK(group.on_frame(0, tpdo[0], 10) == can::FrameUse::taken);
  CHECK(group.on_frame(0, tpdo[0], 11) == can::FrameUse::duplicate);  // the same frame again
  CHECK(group.on_frame(1, tpdo[0], 11) == can::FrameUse::not_ours);   // our node on another bus
  can::Frame rtr = tpdo[0];
  rtr.rtr = true;
  CHECK(group.on_frame(0, rtr, 11) == can::FrameUse::not_ours);
  can::Frame short_tpdo = tpdo[0];
  short_tpdo.len = 4;
  CHECK(group.on_frame(0, short_tpdo, 11) == can::FrameUse::rejected);  // ours, but not its layout
  std::array<can::Frame, 2> stranger{};
  REQUIRE(encode_feedback(other, 0x0237, 1500, 0, 0, stranger) == 1);
  CHECK(group.on_frame(0, stranger[0], 11) == can::FrameUse::not_ours);
  can::Frame rpdo;
  REQUIRE(encode_command(d, 0x000F, Scalar(1), rpdo) == ScaleStatus::ok);  // master -> drive: not a drive's
  CHECK(group.on_frame(0, rpdo, 11) == can::FrameUse::rejected);
  // A new period, a new SYNC: what was seen is forgotten, the same sample is taken again.
  group.sync();
  group.begin_period();
  CHECK(group.on_frame(0, tpdo[0], 1'000'010) == can::FrameUse::taken);
  std::array<Scalar, 7> q{}, qd{};
  group.estimate(1'000'010, q, qd, true);
  CHECK(q[3] == doctest::Approx(1.5));  // 1500 counts at 1000 counts/rad, written at its joint
  CHECK(buses.traffic(0).feedback_missing == 0);
}

TEST_CASE("a drive whose set-points carry a SYNC counter the group's SYNC does not run is refused") {
  static can::VirtualBus<2> bus;
  can::BusSet<4> buses;
  REQUIRE(buses.assign(std::array<can::Bus*, 1>{&bus.node(0)}));
  DriveConfig d;
  d.node_id = 1;
  d.sync_counter_overflow = 240;
  Group plain;
  plain.attach(buses);  // SYNC without counter
  CHECK_FALSE(plain.add(GroupMember{d, 0, 0}));
  DriveGroupOptions other;
  other.sync_counter_overflow = 16;
  Group mismatched;
  mismatched.attach(buses, other);
  CHECK_FALSE(mismatched.add(GroupMember{d, 0, 0}));
  DriveGroupOptions same;
  same.sync_counter_overflow = 240;
  Group matching;
  matching.attach(buses, same);
  CHECK(matching.add(GroupMember{d, 0, 0}));
  // Plain set-points go with any SYNC.
  d.sync_counter_overflow = 0;
  CHECK(mismatched.add(GroupMember{d, 0, 0}));
}

namespace {

/// One drive (node 2, joint 1) on one bus, fed frames by hand: a SYNC, then the frames of the
/// period's receive window in the order they arrive.
struct OneDrive {
  static can::VirtualBus<2>& bus() {
    static can::VirtualBus<2> b;  // (static: ~55 KiB of frames; nothing is sent on it)
    return b;
  }
  can::BusSet<4> buses;
  Group group;
  DriveConfig d;
  std::array<Scalar, 7> q{}, qd{};
  supervisor::SupervisorInputs<7> in;
  std::uint64_t now = 0;

  /// `max_speed_rad_s`: the joint's velocity limit given to the group (0: none).
  explicit OneDrive(Scalar max_speed_rad_s = 0) {
    const std::array<can::Bus*, 1> ports{&bus().node(0)};
    REQUIRE(buses.assign(ports));
    group.attach(buses);
    d.node_id = 2;
    d.fd = true;
    d.counts_per_rad = 1000;
    GroupMember m{d, 0, 1};
    m.max_speed_rad_s = max_speed_rad_s;
    REQUIRE(group.add(m));
  }
  /// The TPDO1 of a drive at `counts`.
  can::Frame tpdo(std::int32_t counts) const {
    std::array<can::Frame, 2> f{};
    REQUIRE(encode_feedback(d, 0x0237, counts, 0, 0, f) == 1);
    return f[0];
  }
  /// A SYNC, then a receive window with `frames`; returns what each was taken as.
  template <std::size_t K>
  std::array<can::FrameUse, K> period(const std::array<can::Frame, K>& frames) {
    group.sync();
    now += period_ns;
    group.begin_period();
    std::array<can::FrameUse, K> use{};
    for (std::size_t k = 0; k < K; ++k) use[k] = group.on_frame(0, frames[k], now + k);
    group.estimate(now, q, qd, true);
    group.report_to(in);
    return use;
  }
  std::array<can::FrameUse, 0> silent_period() { return period(std::array<can::Frame, 0>{}); }
};

constexpr auto taken = can::FrameUse::taken;
constexpr auto conflict = can::FrameUse::conflict;

}  // namespace

TEST_CASE("a spoofed TPDO after the drive's own is a conflict: not taken, the period's feedback unused, reported") {
  OneDrive r;
  CHECK(r.period(std::array{r.tpdo(1000)}) == std::array{taken});
  CHECK(r.q[1] == Scalar(1));
  CHECK_FALSE(r.in.feedback_conflict[1]);
  CHECK(r.period(std::array{r.tpdo(1010), r.tpdo(4000)}) == std::array{taken, conflict});
  CHECK(r.q[1] == Scalar(1));  // neither 1.01 (which one was the drive's cannot be told) nor 4
  CHECK(r.in.feedback_conflict[1]);
  // The next period without one: the drive's own taken, nothing to report.
  CHECK(r.period(std::array{r.tpdo(1020)}) == std::array{taken});
  CHECK(r.q[1] == doctest::Approx(1.02));
  CHECK_FALSE(r.in.feedback_conflict[1]);
}

TEST_CASE("a spoofed TPDO before the drive's own: the drive's own is the conflict, the spoofed value not kept") {
  OneDrive r;
  CHECK(r.period(std::array{r.tpdo(1000)}) == std::array{taken});
  CHECK(r.period(std::array{r.tpdo(4000), r.tpdo(1010)}) == std::array{taken, conflict});
  CHECK(r.q[1] == Scalar(1));  // the spoofed 4 rad is not the period's feedback
  CHECK(r.in.feedback_conflict[1]);
  CHECK(r.buses.traffic(0).feedback_missing == 1);  // the period counts as without feedback
}

TEST_CASE("the same TPDO again in a period is a duplicate, never a conflict, however often it repeats") {
  OneDrive r;
  const can::Frame f = r.tpdo(1000);
  CHECK(r.period(std::array{f, f, f}) == std::array{taken, can::FrameUse::duplicate, can::FrameUse::duplicate});
  CHECK_FALSE(r.in.feedback_conflict[1]);
  CHECK(r.q[1] == Scalar(1));
  // The same sample in the next period is that period's answer (a drive at rest repeats itself).
  CHECK(r.period(std::array{f}) == std::array{taken});
  CHECK_FALSE(r.in.feedback_conflict[1]);
}

TEST_CASE("a TPDO received twice a period apart is a repeat, never a conflict, before or after the next answer") {
  // The bus delivers one TPDO twice: a copy in its own period and one a period later (a gateway
  // repeating it late; the soak's duplicate and delay on one frame: seed 2, cycle ~686,659, node 7).
  // No SYNC is left open for the second copy; it carries no new data.
  OneDrive r(Scalar(2.61));
  CHECK(r.period(std::array{r.tpdo(1000)}) == std::array{taken});
  CHECK(r.period(std::array{r.tpdo(1001)}) == std::array{taken});
  // The repeat after the next answer: a duplicate.
  CHECK(r.period(std::array{r.tpdo(1002), r.tpdo(1001)}) == std::array{taken, can::FrameUse::duplicate});
  CHECK_FALSE(r.in.feedback_conflict[1]);
  CHECK(r.q[1] == doctest::Approx(1.002));
  // The repeat before the next answer: taken first (a drive at rest repeats itself), then the
  // answer within the joint's reach is taken as the one that period's SYNC was waiting for.
  CHECK(r.period(std::array{r.tpdo(1002), r.tpdo(1003)}) == std::array{taken, taken});
  CHECK_FALSE(r.in.feedback_conflict[1]);
  CHECK(r.q[1] == doctest::Approx(1.003));
  CHECK(r.buses.traffic(0).conflicts == 0);
  // A spoof beside a repeat is still one when the joint cannot reach it (0.5 rad off).
  CHECK(r.period(std::array{r.tpdo(1003), r.tpdo(1503)}) == std::array{taken, conflict});
  CHECK(r.in.feedback_conflict[1]);
  CHECK(r.q[1] == doctest::Approx(1.003));
}

TEST_CASE("a late TPDO of an earlier SYNC is taken beside the current one (up to 15 SYNCs late), a third is not") {
  OneDrive r;
  // The answer to the first SYNC comes one period late, with the second's.
  (void)r.silent_period();
  CHECK(r.period(std::array{r.tpdo(900), r.tpdo(1000)}) == std::array{taken, taken});
  CHECK_FALSE(r.in.feedback_conflict[1]);
  CHECK(r.q[1] == Scalar(1));  // the last one taken
  CHECK(r.period(std::array{r.tpdo(1010), r.tpdo(4000)}) == std::array{taken, conflict});  // no SYNC left for it
  // An answer 15 SYNCs late (a delayed SYNC answered late, its answer delayed too) is still one
  // of the window's.
  (void)r.silent_period();
  for (int k = 0; k < 14; ++k) CHECK(r.period(std::array{r.tpdo(1100 + k)}) == std::array{taken});
  CHECK(r.period(std::array{r.tpdo(1114), r.tpdo(1050)}) == std::array{taken, taken});
  CHECK_FALSE(r.in.feedback_conflict[1]);
}

TEST_CASE("a SYNC whose answer was lost stops counting after the window: an extra TPDO then is a conflict") {
  static_assert(Group::feedback_answer_window == 16);
  OneDrive r;
  (void)r.silent_period();  // this SYNC's answer is lost
  for (int k = 0; k < 15; ++k) CHECK(r.period(std::array{r.tpdo(1000 + k)}) == std::array{taken});
  // 16 SYNCs later the lost one left the window: another TPDO beside the drive's own is a conflict.
  CHECK(r.period(std::array{r.tpdo(1015), r.tpdo(4000)}) == std::array{taken, conflict});
  CHECK(r.in.feedback_conflict[1]);
}

TEST_CASE("after a lost answer, a spoofed TPDO beside the drive's own is a conflict: no late answer lies that far") {
  // 2 rad/s at a 1 ms period: a late answer (at most 15 SYNCs late) lies within 2 x 16 ms = 32 mrad
  // of the drive's current sample; the spoof is 0.5 rad off.
  OneDrive r(Scalar(2));
  CHECK(r.period(std::array{r.tpdo(1000)}) == std::array{taken});
  (void)r.silent_period();  // this SYNC's answer is lost: one SYNC of the window stays unanswered
  for (int k = 1; k < 5; ++k) CHECK(r.period(std::array{r.tpdo(1000 + k)}) == std::array{taken});
  // The spoof after the drive's own: not taken, the period's feedback unused, reported.
  CHECK(r.period(std::array{r.tpdo(1005), r.tpdo(1505)}) == std::array{taken, conflict});
  CHECK(r.q[1] == doctest::Approx(1.004));
  CHECK(r.in.feedback_conflict[1]);
  // Another lost answer, then the spoof before the drive's own: the spoofed value is not kept.
  (void)r.silent_period();
  CHECK(r.period(std::array{r.tpdo(1007)}) == std::array{taken});
  CHECK(r.period(std::array{r.tpdo(1508), r.tpdo(1008)}) == std::array{taken, conflict});
  CHECK(r.q[1] == doctest::Approx(1.007));
  CHECK(r.in.feedback_conflict[1]);
  // A late answer within the joint's reach is still one: taken beside the current one.
  (void)r.silent_period();
  CHECK(r.period(std::array{r.tpdo(1010)}) == std::array{taken});
  CHECK(r.period(std::array{r.tpdo(1011), r.tpdo(1009)}) == std::array{taken, taken});
  CHECK_FALSE(r.in.feedback_conflict[1]);
}
