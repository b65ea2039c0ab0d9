// No heap in the cyclic path: 1000 control cycles over the virtual bus (CiA 402
// master + drive, SYNC, heartbeat and EMCY consumers, MIT encode/decode) make
// zero allocations, counted by the malloc/new-replacing loom_alloc_counter.
#include <doctest/doctest.h>

#include <array>
#include <cstdint>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/mit/mit.hpp"
#include "loom/test/alloc_counter.hpp"
#include "mini_drive.hpp"

using namespace loom;
using namespace loom::cia402;

TEST_CASE("1000 protocol cycles over the virtual bus allocate nothing") {
  static can::VirtualBus<2> bus;
  can::Bus& master = bus.node(0);
  can::Bus& drive_port = bus.node(1);
  DriveConfig cfg;
  cfg.node_id = 2;
  cfg.counts_per_rad = 1000;
  test::MiniDrive drive{cfg};
  DriveStateMachine machine;
  canopen::SyncProducer sync(10);
  canopen::HeartbeatConsumer<2> heartbeats;
  canopen::EmcyConsumer<2> emcy;
  heartbeats.add_node(2, 100'000'000, 0);
  emcy.add_node(2);
  JointFeedback fb;
  std::array<can::Frame, 16> rx{};
  std::uint64_t t = 0;
  const mit::ModelRanges& r = mit::ranges(mit::Model::ak80_9);
  machine.request_enable(t);
  std::uint64_t sent = 0;
  loom::test::AllocationWindow window;
  for (int cycle = 0; cycle < 1000; ++cycle) {
    const std::size_t n = master.receive(rx);
    for (std::size_t i = 0; i < n; ++i) {
      if (decode_feedback(cfg, rx[i], t, fb) == canopen::FrameStatus::ok && fb.has_status_position)
        machine.on_statusword(fb.statusword, t);
      // Each frame is one of the consumers' or not: their states are checked below, allocations here.
      (void)heartbeats.on_frame(rx[i], t);
      (void)emcy.on_frame(rx[i], t);
    }
    heartbeats.update(t);
    can::Frame cmd;
    if (encode_command(cfg, machine.controlword(t), Scalar(0.001) * cycle, cmd) == ScaleStatus::ok)
      sent += master.send(cmd) == can::SendResult::sent;
    sent += master.send(sync.next()) == can::SendResult::sent;
    if (cycle % 20 == 0) drive_port.send(canopen::encode_heartbeat(2, canopen::NmtState::operational));
    can::Frame m;
    // The MIT round trip is checked in tests/platform/mit; here its allocations are counted.
    (void)mit::encode_command(1, r, mit::Command{0.1, 0, 10, 1, 0}, m);
    mit::CommandKind k{};
    mit::Command back;
    (void)mit::decode_command(m, 1, r, k, back);
    bus.advance_to(t + 400'000);
    drive.handle(drive_port);
    t += 1'000'000;
    bus.advance_to(t);
  }
  CHECK(window.allocations() == 0);
  CHECK(sent == 2000);
  CHECK(machine.status() == DriveMachineStatus::reached);
  CHECK(heartbeats.all_alive());
}
