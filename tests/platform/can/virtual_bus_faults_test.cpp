// Seeded fault injection on the virtual bus: each fault kind is observed by
// the receivers, counted by the injector, and the two agree exactly.
#include <doctest/doctest.h>

#include <cstdint>
#include <vector>

#include "loom/platform/can/virtual_bus.hpp"

using namespace loom::can;

namespace {

constexpr std::uint32_t frames_per_run = 2000;
constexpr std::uint64_t spacing_ns = 1'000'000;  // one frame per 1 ms cycle: no queueing

// Payload: 2-byte sequence number, then a fixed pattern the receiver checks.
Frame numbered(std::uint32_t seq) {
  return make_frame(0x181, {static_cast<std::uint8_t>(seq >> 8), static_cast<std::uint8_t>(seq), 0xC3, 0x3C,
                            0x96, 0x69, 0x0F, 0xF0});
}
std::uint32_t seq_of(const Frame& f) {
  return (std::uint32_t{f.data[0]} << 8) | f.data[1];
}

struct Received {
  std::uint32_t seq;
  std::uint64_t latency_ns;  ///< receive timestamp minus the time the frame was queued
  Frame frame;
};

struct Run {
  std::vector<Received> got;
  FaultCounters injected;
  BusCounters sender;
  BusCounters receiver;
  std::uint32_t refused_bus_off = 0;
  std::uint64_t sender_duplicated = 0, receiver_duplicated = 0;  ///< VirtualBusNode::duplicated
};

Run run_with(const FaultConfig& faults, VirtualBusConfig config = {}) {
  VirtualBus<2, 8, 64, 8> bus{config};
  bus.set_faults(faults);
  Run run;
  std::vector<std::uint64_t> queued_at(frames_per_run, 0);
  Frame out[64];
  for (std::uint32_t seq = 0; seq < frames_per_run; ++seq) {
    bus.advance_to(seq * spacing_ns);
    queued_at[seq] = bus.now_ns();
    const SendResult r = bus.node(0).send(numbered(seq));
    if (r == SendResult::bus_off) ++run.refused_bus_off;
    bus.advance_to(seq * spacing_ns + spacing_ns - 1);
    const std::size_t n = bus.node(1).receive(out);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t s = seq_of(out[i]) % frames_per_run;
      run.got.push_back({seq_of(out[i]), out[i].timestamp_ns - queued_at[s], out[i]});
    }
  }
  bus.run_until_idle();
  const std::size_t n = bus.node(1).receive(out);
  for (std::size_t i = 0; i < n; ++i)
    run.got.push_back(
        {seq_of(out[i]), out[i].timestamp_ns - queued_at[seq_of(out[i]) % frames_per_run], out[i]});
  run.injected = bus.fault_counters();
  run.sender = bus.node(0).counters();
  run.receiver = bus.node(1).counters();
  run.sender_duplicated = bus.node(0).duplicated();
  run.receiver_duplicated = bus.node(1).duplicated();
  return run;
}

FaultConfig only(std::uint32_t FaultConfig::*which, std::uint32_t ppm) {
  FaultConfig f;
  f.seed = 2024;
  f.*which = ppm;
  return f;
}

bool pattern_intact(const Frame& f) {
  const Frame ref = numbered(seq_of(f));
  return same_on_wire(f, ref);
}

int bit_errors(const Frame& a, const Frame& b) {
  int n = 0;
  for (std::uint8_t i = 0; i < a.len; ++i)
    for (std::uint8_t x = static_cast<std::uint8_t>(a.data[i] ^ b.data[i]); x;
         x &= static_cast<std::uint8_t>(x - 1))
      ++n;
  return n;
}

}  // namespace

TEST_CASE("without faults every frame arrives once, intact, and nothing is counted as injected") {
  const Run run = run_with(FaultConfig{});
  CHECK(run.got.size() == frames_per_run);
  CHECK(run.injected.total() == 0);
  for (const Received& r : run.got) CHECK(pattern_intact(r.frame));
}

TEST_CASE("drop fault: exactly the injected number of frames never arrive") {
  const Run run = run_with(only(&FaultConfig::drop_ppm, 100'000));
  CHECK(run.injected.dropped > 100);  // 10 % of 2000, well above zero
  CHECK(run.injected.total() == run.injected.dropped);
  CHECK(run.got.size() + run.injected.dropped == frames_per_run);
  CHECK(run.sender.sent == frames_per_run);  // the sender cannot tell
  std::uint32_t previous = 0;
  bool increasing = true;
  for (std::size_t i = 0; i < run.got.size(); ++i) {
    if (i > 0) increasing = increasing && run.got[i].seq > previous;
    previous = run.got[i].seq;
  }
  CHECK(increasing);
}

TEST_CASE("delay fault: exactly the injected frames arrive delay_ns late") {
  FaultConfig f = only(&FaultConfig::delay_ppm, 100'000);
  f.delay_ns = 300'000;
  VirtualBusConfig worst;  // every frame the same length, whatever its sequence bytes
  worst.stuffing = Stuffing::worst_case;
  const Run run = run_with(f, worst);
  REQUIRE(run.got.size() == frames_per_run);
  std::uint64_t late = 0;
  const std::uint64_t on_time_ns = 135'000 - 3'000;  // 135 bits at 1 Mbit/s, minus the intermission
  for (const Received& r : run.got) {
    if (r.latency_ns == on_time_ns + f.delay_ns) {
      ++late;
    } else {
      CHECK(r.latency_ns == on_time_ns);
    }
  }
  CHECK(run.injected.delayed > 100);
  CHECK(late == run.injected.delayed);
}

TEST_CASE("delay fault longer than the frame spacing reorders frames") {
  FaultConfig f = only(&FaultConfig::delay_ppm, 100'000);
  f.delay_ns = 2'500'000;
  const Run run = run_with(f);
  REQUIRE(run.got.size() == frames_per_run);
  std::uint64_t overtaken = 0;
  for (std::size_t i = 1; i < run.got.size(); ++i)
    if (run.got[i].seq < run.got[i - 1].seq) ++overtaken;
  CHECK(overtaken > 0);
  CHECK(overtaken <= run.injected.delayed);
}

TEST_CASE("duplicate fault: each injected duplicate is an identical second copy right after the first") {
  const Run run = run_with(only(&FaultConfig::duplicate_ppm, 100'000));
  CHECK(run.injected.duplicated > 100);
  CHECK(run.got.size() == frames_per_run + run.injected.duplicated);
  std::uint64_t copies = 0;
  for (std::size_t i = 1; i < run.got.size(); ++i)
    if (run.got[i].seq == run.got[i - 1].seq && same_on_wire(run.got[i].frame, run.got[i - 1].frame))
      ++copies;
  CHECK(copies == run.injected.duplicated);
  // Counted per sending node too: all of them node 0's.
  CHECK(run.sender_duplicated == run.injected.duplicated);
  CHECK(run.receiver_duplicated == 0);
}

TEST_CASE("sender filter: only the named node's frames are faulted") {
  FaultConfig f = only(&FaultConfig::drop_ppm, 1'000'000);
  f.sender = 1;  // the receiver: the sender's frames are never faulted
  const Run kept = run_with(f);
  CHECK(kept.injected.total() == 0);
  CHECK(kept.got.size() == frames_per_run);
  f.sender = 0;
  const Run lost = run_with(f);
  CHECK(lost.injected.dropped == frames_per_run);
  CHECK(lost.got.empty());
}

TEST_CASE("max_faults: only the first eligible frames are faulted, the rest arrive") {
  FaultConfig f = only(&FaultConfig::drop_ppm, 1'000'000);
  f.max_faults = 1;
  const Run one = run_with(f);
  CHECK(one.injected.dropped == 1);
  REQUIRE(one.got.size() == frames_per_run - 1);
  CHECK(one.got.front().seq == 1);  // the first frame was the one lost
  f.max_faults = 3;
  CHECK(run_with(f).injected.dropped == 3);
}

TEST_CASE("corrupt fault: exactly the injected frames carry one flipped payload bit") {
  const Run run = run_with(only(&FaultConfig::corrupt_ppm, 100'000));
  REQUIRE(run.got.size() == frames_per_run);
  CHECK(run.injected.corrupted > 100);
  std::uint64_t corrupted = 0;
  for (std::size_t i = 0; i < run.got.size(); ++i) {
    // The sequence bytes may be hit too, so compare with the frame sent in slot i.
    const int errors = bit_errors(run.got[i].frame, numbered(static_cast<std::uint32_t>(i)));
    CHECK(errors <= 1);
    if (errors == 1) ++corrupted;
  }
  CHECK(corrupted == run.injected.corrupted);
}

TEST_CASE("error-frame fault: every receiver counts each error frame and the retransmission still arrives") {
  const Run run = run_with(only(&FaultConfig::error_frame_ppm, 100'000));
  CHECK(run.injected.error_frames > 100);
  CHECK(run.receiver.error_frames == run.injected.error_frames);
  CHECK(run.sender.error_frames == run.injected.error_frames);
  CHECK(run.got.size() == frames_per_run);  // automatic retransmission
  for (const Received& r : run.got) CHECK(pattern_intact(r.frame));
}

TEST_CASE("error frames raise the transmit error counter by 8: passive after 16, bus-off after 32") {
  VirtualBusConfig config;
  config.auto_restart = false;
  VirtualBus<2> bus{config};
  FaultConfig f;
  f.error_frame_ppm = 1'000'000;  // every attempt fails
  bus.set_faults(f);
  REQUIRE(bus.node(0).send(make_frame(0x10, {1})) == SendResult::sent);
  REQUIRE(bus.node(0).send(make_frame(0x11, {1})) == SendResult::sent);
  // Step attempt by attempt: each attempt takes the frame plus an error frame.
  std::uint64_t attempts = 0;
  BusState seen_at_16 = BusState::down;
  BusState seen_at_12 = BusState::down;
  while (bus.node(0).state() != BusState::bus_off && attempts < 100) {
    bus.advance_to(bus.next_event_ns());
    attempts = bus.fault_counters().error_frames;
    if (attempts == 12) seen_at_12 = bus.node(0).state();
    if (attempts == 16) seen_at_16 = bus.node(0).state();
  }
  CHECK(seen_at_12 == BusState::error_warning);  // 96
  CHECK(seen_at_16 == BusState::error_passive);  // 128
  CHECK(attempts == 32);                         // 256: bus-off
  CHECK(bus.node(0).state() == BusState::bus_off);
  const BusCounters c = bus.node(0).counters();
  CHECK(c.error_warning_events == 1);
  CHECK(c.error_passive_events == 1);
  CHECK(c.bus_off_events == 1);
  CHECK(c.tx_aborted == 2);  // both queued frames flushed
  CHECK(bus.node(1).receive_error_count() == 32);
  CHECK(bus.node(1).state() == BusState::error_active);  // REC 32 < 96
}

TEST_CASE("bus-off fault: the node leaves the bus, refuses sends, and rejoins after 128 x 11 bit times") {
  FaultConfig f = only(&FaultConfig::bus_off_ppm, 20'000);
  const Run run = run_with(f);
  CHECK(run.injected.bus_offs > 10);
  CHECK(run.sender.bus_off_events == run.injected.bus_offs);
  CHECK(run.sender.restarts == run.injected.bus_offs);  // 1.408 ms recovery < run length
  // Every frame is either received, flushed at bus-off, or refused while bus-off.
  CHECK(run.got.size() + run.sender.tx_aborted + run.refused_bus_off == frames_per_run);
  CHECK(run.refused_bus_off > 0);  // the next 1 ms send falls inside the 1.408 ms recovery
}

TEST_CASE("forced bus-off without automatic restart lasts until restart()") {
  VirtualBusConfig config;
  config.auto_restart = false;
  VirtualBus<2> bus{config};
  bus.force_bus_off(0);
  CHECK(bus.fault_counters().bus_offs == 1);
  CHECK(bus.node(0).state() == BusState::bus_off);
  CHECK(bus.node(0).send(make_frame(1, {})) == SendResult::bus_off);
  bus.advance_by(1'000'000'000);
  CHECK(bus.node(0).state() == BusState::bus_off);
  // A bus-off node receives nothing either.
  REQUIRE(bus.node(1).send(make_frame(2, {})) == SendResult::sent);
  bus.run_until_idle();
  Frame out[1];
  CHECK(bus.node(0).receive(out) == 0);
  bus.node(0).restart();
  CHECK(bus.node(0).state() == BusState::error_active);
  CHECK(bus.node(0).counters().restarts == 1);
  CHECK(bus.node(0).send(make_frame(1, {})) == SendResult::sent);
}

TEST_CASE("faults hit only frames selected by id_mask / id_match") {
  VirtualBus<2, 8, 64> bus;
  FaultConfig f;
  f.drop_ppm = 1'000'000;
  f.id_mask = 0x7FF;
  f.id_match = 0x100;
  bus.set_faults(f);
  REQUIRE(bus.node(0).send(make_frame(0x100, {})) == SendResult::sent);
  REQUIRE(bus.node(0).send(make_frame(0x101, {})) == SendResult::sent);
  bus.run_until_idle();
  Frame out[4];
  REQUIRE(bus.node(1).receive(out) == 1);
  CHECK(out[0].id == 0x101);
  CHECK(bus.fault_counters().dropped == 1);
}
