#pragma once
// The whole control cycle as firmware runs it, the same on every target: the
// composed Panda controller (platform/controller) on two in-process CAN FD
// buses (platform/can VirtualBus) against seven ideal CiA 402 drives
// (tests/platform/controller ideal_drives.hpp: exact CSP, slave-side codecs
// only), in lockstep, with static storage only (no heap, no OS, no stdio):
// start-up (NMT, SDO writes), enable, a tour to one cubby (front-mid-left at
// 0.6 m/s, the default speed), the safe stop and the drives' quick stop.
//
// Every cycle leaves a record of what the controller put on the buses
// (ControllerCycleRecord): a hash of every frame it sent (bus, identifier,
// flags, length, payload) with the RPDOs' target positions taken out, and those
// targets in encoder counts. The host records the run once
// (record_controller_reference -> controller_reference.bin); the Cortex-M7 image
// and the aarch64 test run it again and compare, cycle by cycle:
//   every frame byte for byte equal, and every target within
//   controller_count_tolerance = 0 encoder counts: bit for bit the host's run.
// That holds because nothing differs in the arithmetic: aarch64 is built
// without fused multiply-adds (-ffp-contract=off, the top-level CMakeLists.txt:
// with them the run left the host's by up to 312 counts, 1.9 mrad, and ended a
// cycle early); the Cortex-M7 image matches with GCC's default contraction.
// Should a change make a target differ, the comparison says by how many counts.
// Float builds (cortex-m4f) run the same cycle in float: the run is checked for
// its outcome, and the count differences only reported.
#include <array>
#include <cstddef>
#include <cstdint>

#include "ideal_drives.hpp"
#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/controller/controller.hpp"

namespace loom::firmware {

/// What the controller put on the buses in one cycle (40 bytes, the reference file's record).
struct ControllerCycleRecord {
  std::uint64_t frames_hash = 0;  ///< FNV-1a of every frame sent, RPDO target bytes zeroed
  std::array<std::int32_t, 7> target_counts{};  ///< each joint's RPDO target (0: none sent)
  std::uint16_t frames_sent = 0;
  std::uint16_t phase = 0;  ///< controller::Phase at the end of the cycle
};
static_assert(sizeof(ControllerCycleRecord) == 40, "the reference file's record layout");

/// Encoder counts a joint target may differ by (1 count = 2 pi / 2^20 rad = 6.0 urad): none.
inline constexpr std::int32_t controller_count_tolerance = 0;

/// How two runs compare, cycle by cycle.
struct RunComparison {
  std::size_t cycles = 0;              ///< cycles compared (the shorter run)
  std::size_t frame_mismatches = 0;    ///< cycles whose frames differ beyond the target positions
  std::size_t count_differences = 0;   ///< joint targets that differ at all
  std::int32_t max_count_difference = 0;
  bool same_length = true;
  bool within_tolerance() const {
    return same_length && frame_mismatches == 0 && max_count_difference <= controller_count_tolerance;
  }
};

inline void compare_cycle(const ControllerCycleRecord& a, const ControllerCycleRecord& b, RunComparison& c) {
  ++c.cycles;
  if (a.frames_hash != b.frames_hash || a.frames_sent != b.frames_sent || a.phase != b.phase)
    ++c.frame_mismatches;
  for (std::size_t j = 0; j < a.target_counts.size(); ++j) {
    const std::int64_t d = static_cast<std::int64_t>(a.target_counts[j]) - b.target_counts[j];
    const auto m = static_cast<std::int32_t>(d < 0 ? -d : d);
    if (m != 0) ++c.count_differences;
    if (m > c.max_count_difference) c.max_count_difference = m;
  }
}

/// The whole-cycle run (one static instance: ~0.3 MB of buses, model and controller).
class WholeCycleRun {
 public:
  using Bus = can::VirtualBus<2, 64, 256, 32>;
  /// Called with 0 before the controller's receive phase, k = 1..6 before each following phase
  /// (transmit, sync, estimate, supervise_pre, compute, supervise_post) and 7 after supervise_post.
  using PhaseHook = void (*)(void* user, int boundary);
  static constexpr int phase_count = 7;
  static const char* phase_name(int phase);

  WholeCycleRun();
  WholeCycleRun(const WholeCycleRun&) = delete;
  WholeCycleRun& operator=(const WholeCycleRun&) = delete;

  /// Power the drives on, start the controller (t = period / 2 on the buses); the controller's
  /// start() status.
  [[nodiscard]] controller::StartupError start();
  /// One period: the controller's cycle (phases timed through `hook`), the buses, the drives.
  void step(ControllerCycleRecord& record, PhaseHook hook = nullptr, void* user = nullptr);
  bool finished() const { return controller_.finished(); }
  controller::PandaController& controller() { return controller_; }
  std::uint64_t now_ns() const { return now_ns_; }

  /// A bus port of the controller that records what it sends into the current cycle's record.
  class RecordingPort final : public can::Bus {
   public:
    void attach(can::Bus* port, std::uint8_t bus_index) {
      port_ = port;
      bus_ = bus_index;
    }
    void begin(ControllerCycleRecord* r) { record_ = r; }
    /// Count the ticks spent in send()/receive() (the test bench: the recording and the virtual
    /// bus's own work) with `clock` into `*ticks` (null: not counted).
    void time_with(std::uint64_t (*clock)(), std::uint64_t* ticks) {
      clock_ = clock;
      ticks_ = ticks;
    }
    can::SendResult send(const can::Frame& frame) override;
    std::size_t receive(std::span<can::Frame> out) override;
    can::BusState state() const override { return port_->state(); }
    can::BusCounters counters() const override { return port_->counters(); }
    bool fd_enabled() const override { return port_->fd_enabled(); }

   private:
    can::Bus* port_ = nullptr;
    std::uint8_t bus_ = 0;
    ControllerCycleRecord* record_ = nullptr;
    std::uint64_t (*clock_)() = nullptr;
    std::uint64_t* ticks_ = nullptr;
  };
  /// Time the test bench's part of the controller's cycle (see RecordingPort::time_with).
  void time_bench_with(std::uint64_t (*clock)(), std::uint64_t* ticks) {
    for (RecordingPort& p : ports_) p.time_with(clock, ticks);
  }

 private:
  static const controller::BusConfig& plan();
  std::array<Bus, 2> buses_;
  std::array<RecordingPort, 2> ports_{};
  std::array<can::Bus*, 2> controller_ports_{};
  std::array<can::Bus*, 2> drive_ports_{};
  panda::CubbyFabricModel model_;
  controller::PandaController controller_;
  test::IdealDrives drives_;
  std::uint64_t now_ns_ = 0;
};

}  // namespace loom::firmware

/// The controller's cycle alone (receive .. supervise_post), as a real function with a symbol: the image
/// times its phases through `hook`, and scripts/measure-target counts its instructions in a trace.
extern "C" void loom_firmware_controller_cycle(loom::controller::PandaController& c, std::uint64_t now_ns,
                                               loom::firmware::WholeCycleRun::PhaseHook hook, void* user);
