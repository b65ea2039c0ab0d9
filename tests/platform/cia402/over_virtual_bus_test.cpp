// The CiA 402 master subset end to end over the in-process virtual bus
// (platform/can): SDO start-up configuration, then SYNC-driven CSP enabling,
// against a minimal drive written with the slave-side codecs.
#include <doctest/doctest.h>

#include <array>
#include <cstdint>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "mini_drive.hpp"

using namespace loom;
using namespace loom::cia402;

namespace {
constexpr std::uint64_t us = 1'000;
constexpr std::uint64_t ms = 1'000'000;
}  // namespace

TEST_CASE(
    "over the virtual bus: SDO start-up writes all complete, then SYNC-driven CSP reaches operation "
    "enabled") {
  for (bool fd : {false, true}) {
    // Static: ~55 KiB of frame storage each; one fresh bus per case.
    static can::VirtualBus<2> classic_bus;
    static can::VirtualBus<2> fd_bus;
    can::VirtualBus<2>& bus = fd ? fd_bus : classic_bus;
    can::Bus& master = bus.node(0);
    can::Bus& drive_port = bus.node(1);
    DriveConfig cfg;
    cfg.node_id = 3;
    cfg.fd = fd;
    cfg.counts_per_rad = 10000;
    loom::test::MiniDrive drive{cfg};

    // Start-up configuration through the SDO client.
    canopen::SdoClient<1> client;
    client.add_node(cfg.node_id);
    canopen::SdoSequence<startup_write_capacity> seq(cfg.node_id, make_startup_writes(cfg), 10 * ms);
    std::uint64_t t = 0;
    std::array<can::Frame, 16> rx{};
    for (int step = 0; step < 200 && seq.status() != canopen::SdoSequenceStatus::done; ++step) {
      const std::size_t n = master.receive(rx);
      for (std::size_t i = 0; i < n; ++i) (void)client.on_frame(rx[i], t);  // seq.status() is checked below
      can::Frame out;
      if (seq.step(client, t, out) == canopen::SdoSequenceStatus::send)
        REQUIRE(master.send(out) == can::SendResult::sent);
      t += 250 * us;
      bus.advance_to(t);
      drive.handle(drive_port);
      bus.advance_to(t + 250 * us);
    }
    REQUIRE(seq.status() == canopen::SdoSequenceStatus::done);
    CHECK(drive.sdo_writes == make_startup_writes(cfg).count);
    CHECK(drive.mode_written == 8);

    // Cyclic operation: RPDO then SYNC each millisecond; feedback comes back after SYNC.
    DriveStateMachine machine(cfg.timeouts);
    canopen::SyncProducer sync;
    machine.request_enable(t);
    JointFeedback fb;
    const Scalar target = Scalar(0.25);
    int cycles = 0;
    for (; cycles < 20; ++cycles) {
      const std::size_t n = master.receive(rx);
      for (std::size_t i = 0; i < n; ++i)
        if (decode_feedback(cfg, rx[i], t, fb) == canopen::FrameStatus::ok && fb.has_status_position)
          machine.on_statusword(fb.statusword, t);
      if (machine.status() == DriveMachineStatus::reached && fb.position_counts == 2500) break;
      can::Frame cmd;
      REQUIRE(encode_command(cfg, machine.controlword(t), target, cmd) == ScaleStatus::ok);
      REQUIRE(master.send(cmd) == can::SendResult::sent);
      REQUIRE(master.send(sync.next()) == can::SendResult::sent);
      bus.advance_to(t + 400 * us);
      drive.handle(drive_port);
      t += ms;
      bus.advance_to(t);
    }
    CHECK(machine.status() == DriveMachineStatus::reached);
    CHECK(drive.state == DriveState::operation_enabled);
    CHECK(fb.position_counts == 2500);  // 0.25 rad * 10000 counts/rad
    CHECK(cycles <= 6);
    CHECK(master.counters().rejected == 0);
  }
}
