// CiA 402 (SDO start-up + CSP enable) and MIT mode over a real kernel CAN
// stack: vcan0 from scripts/vcan. Skips (exit 77) where vcan0 cannot be opened.
// Virtual time drives the protocol state; the kernel only carries the frames,
// and waits on it are bounded, never asserted.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <cstdio>

#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/mit/mit.hpp"
#include "loom/platform/socketcan/socketcan_bus.hpp"
#include "mini_drive.hpp"

using namespace loom;
using namespace loom::cia402;
using socketcan::OpenStatus;
using socketcan::SocketCanBus;

namespace {
constexpr std::uint64_t ms = 1'000'000;
constexpr int wait_ms = 2000;  // bound on waiting for the kernel, not an asserted time

void run_cia402(bool fd) {
  SocketCanBus master, drive_port;
  REQUIRE(master.open("vcan0") == OpenStatus::ok);
  REQUIRE(drive_port.open("vcan0") == OpenStatus::ok);
  if (fd && !master.fd_enabled()) {
    MESSAGE("vcan0 has no CAN FD (MTU 16): FD case not run");
    return;
  }
  DriveConfig cfg;
  cfg.node_id = 9;
  cfg.fd = fd;
  cfg.counts_per_rad = 10000;
  test::MiniDrive drive{cfg};
  canopen::SdoClient<1> client;
  client.add_node(cfg.node_id);
  canopen::SdoSequence<startup_write_capacity> seq(cfg.node_id, make_startup_writes(cfg), 100 * ms);
  std::uint64_t t = 0;
  std::array<can::Frame, 16> rx{};
  for (int step = 0; step < 100 && seq.status() != canopen::SdoSequenceStatus::done; ++step) {
    can::Frame out;
    if (seq.step(client, t, out) == canopen::SdoSequenceStatus::send) {
      REQUIRE(master.send(out) == can::SendResult::sent);
      REQUIRE(drive_port.wait_readable(wait_ms));
      drive.handle(drive_port);
      REQUIRE(master.wait_readable(wait_ms));
      const std::size_t n = master.receive(rx);
      for (std::size_t i = 0; i < n; ++i) (void)client.on_frame(rx[i], t);  // seq.status() is checked below
    }
    t += ms;
  }
  REQUIRE(seq.status() == canopen::SdoSequenceStatus::done);
  CHECK(drive.mode_written == 8);
  CHECK(drive.sdo_writes == make_startup_writes(cfg).count);

  DriveStateMachine machine(cfg.timeouts);
  canopen::SyncProducer sync(4);
  machine.request_enable(t);
  JointFeedback fb;
  for (int cycle = 0;
       cycle < 10 && !(machine.status() == DriveMachineStatus::reached && fb.position_counts == -1234);
       ++cycle) {
    can::Frame cmd;
    REQUIRE(encode_command(cfg, machine.controlword(t), Scalar(-0.1234), cmd) == ScaleStatus::ok);
    REQUIRE(master.send(cmd) == can::SendResult::sent);
    REQUIRE(master.send(sync.next()) == can::SendResult::sent);
    const std::size_t syncs = drive.syncs;
    while (drive.syncs == syncs) {
      REQUIRE(drive_port.wait_readable(wait_ms));
      drive.handle(drive_port);
    }
    t += ms;
    unsigned got = 0;
    while (got < feedback_pdo_count(cfg)) {
      REQUIRE(master.wait_readable(wait_ms));
      const std::size_t n = master.receive(rx);
      for (std::size_t i = 0; i < n; ++i)
        if (decode_feedback(cfg, rx[i], t, fb) == canopen::FrameStatus::ok) {
          ++got;
          if (rx[i].id == canopen::tpdo_cob_id(1, cfg.node_id)) machine.on_statusword(fb.statusword, t);
        }
    }
  }
  CHECK(machine.status() == DriveMachineStatus::reached);
  CHECK(fb.position_counts == -1234);
  CHECK(drive.state == DriveState::operation_enabled);
}
}  // namespace

TEST_CASE("vcan: CiA 402 start-up over SDO and CSP enable with classic PDOs") {
  run_cia402(false);
}
TEST_CASE("vcan: CiA 402 start-up over SDO and CSP enable with CAN FD PDOs") {
  run_cia402(true);
}

TEST_CASE("vcan: MIT enter motor mode, command and reply round trip through the kernel") {
  SocketCanBus master, motor;
  REQUIRE(master.open("vcan0") == OpenStatus::ok);
  REQUIRE(motor.open("vcan0") == OpenStatus::ok);
  const mit::ModelRanges& r = mit::ranges(mit::Model::ak80_9);
  REQUIRE(master.send(mit::encode_special(5, mit::SpecialCommand::enter_motor_mode)) ==
          can::SendResult::sent);
  can::Frame cmd;
  REQUIRE(mit::encode_command(5, r, mit::Command{1.0, 2.0, 50.0, 1.0, 3.0}, cmd) == mit::EncodeStatus::ok);
  REQUIRE(master.send(cmd) == can::SendResult::sent);
  std::array<can::Frame, 4> rx{};
  std::size_t n = 0;
  while (n < 2) {
    REQUIRE(motor.wait_readable(wait_ms));
    n += motor.receive(std::span<can::Frame>(rx).subspan(n));
  }
  mit::CommandKind kind{};
  mit::Command c;
  REQUIRE(mit::decode_command(rx[0], 5, r, kind, c) == mit::FrameStatus::ok);
  CHECK(kind == mit::CommandKind::enter_motor_mode);
  REQUIRE(mit::decode_command(rx[1], 5, r, kind, c) == mit::FrameStatus::ok);
  CHECK(kind == mit::CommandKind::command);
  CHECK(c.position_rad == doctest::Approx(1.0).epsilon(1e-3));
  can::Frame reply;
  REQUIRE(mit::encode_reply(0, 5, r, mit::Reply{5, c.position_rad, c.velocity_rad_s, c.torque_Nm, 0, {}},
                            reply) == mit::EncodeStatus::ok);
  REQUIRE(motor.send(reply) == can::SendResult::sent);
  REQUIRE(master.wait_readable(wait_ms));
  REQUIRE(master.receive(rx) >= 1);
  mit::Reply back;
  REQUIRE(mit::decode_reply(rx[0], 0, 5, r, back) == mit::FrameStatus::ok);
  CHECK(back.position_rad == doctest::Approx(1.0).epsilon(1e-3));
  CHECK(back.torque_Nm == doctest::Approx(3.0).epsilon(1e-2));
}

int main(int argc, char** argv) {
  {
    SocketCanBus probe;
    if (probe.open("vcan0") != OpenStatus::ok) {
      std::printf("SKIP: vcan0 is not available: %s\n", probe.error_message());
      return 77;
    }
  }
  doctest::Context context(argc, argv);
  return context.run();
}
