#pragma once
// Worst-case CAN frame times and the per-bus load of one control cycle.
//
// Classic frames (ISO 11898-1; worst-case stuffing as in Davis, Burns, Bril,
// Lukkien, "Controller Area Network (CAN) schedulability analysis: Refuted,
// revisited and revised", Real-Time Systems 35, 2007, eq. 1):
//   bits = g + 8n + 13 + floor((g + 8n - 1) / 4), g = 34 (11-bit ID) or 54 (29-bit ID)
// (so 8 data bytes take 111 bits without and 135 bits with worst-case stuffing).
//
// CAN FD frames (ISO 11898-1:2015 frame format):
//   nominal phase: SOF, ID, RRS, IDE, FDF, res, BRS (17 bits standard, 36 extended)
//                  + ACK, ACK delimiter, EOF (7), intermission (3) = 12 bits
//   data phase:    ESI, DLC (4), data (8n), stuff count (4), fixed stuff bits
//                  (one per 4 bits of stuff count + CRC: 6 for CRC-17, 7 for CRC-21),
//                  CRC (17 bits up to 16 bytes, 21 above), CRC delimiter
//   dynamic stuff bits: at most floor((L - 1) / 4) over the L bits from SOF to the
//   end of the data field, at most floor((a - 1) / 4) of them in the a nominal bits;
//   the bound charges that many at the (slower) nominal rate and the rest at the data rate.
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/busplan/joint_config.hpp"
#include "loom/platform/cia402/drive_config.hpp"

namespace loom::busplan {

/// Worst-case bits of a classic data frame with n (0..8) data bytes, stuffing included.
constexpr std::uint32_t classic_frame_bits_worst(std::uint8_t n, bool extended = false) {
  const std::uint32_t g = extended ? 54 : 34;
  const std::uint32_t body = g + 8u * n;
  return body + 13 + (body - 1) / 4;
}
/// Bits of a classic data frame without stuff bits.
constexpr std::uint32_t classic_frame_bits_unstuffed(std::uint8_t n, bool extended = false) {
  return (extended ? 54u : 34u) + 8u * n + 13;
}

struct FdFrameBits {
  std::uint32_t nominal = 0;  ///< bits at the nominal bit rate
  std::uint32_t data = 0;     ///< bits at the data bit rate (nominal too without BRS)
};

/// Worst-case bits of a CAN FD frame with n data bytes (n a valid FD length).
constexpr FdFrameBits fd_frame_bits_worst(std::uint8_t n, bool extended = false) {
  const std::uint32_t arbitration = extended ? 36 : 17;
  const std::uint32_t data_stuffable = 1 + 4 + 8u * n;  // ESI, DLC, data
  const std::uint32_t total_stuff = (arbitration + data_stuffable - 1) / 4;
  const std::uint32_t nominal_stuff = (arbitration - 1) / 4;
  const std::uint32_t crc = n <= 16 ? 17 : 21;
  const std::uint32_t fixed_stuff = (4 + crc + 3) / 4;
  FdFrameBits b;
  b.nominal = arbitration + nominal_stuff + 12;
  b.data = data_stuffable + (total_stuff - nominal_stuff) + 4 + fixed_stuff + crc + 1;
  return b;
}

constexpr std::uint64_t bits_to_ns(std::uint64_t bits, std::uint32_t bitrate) {
  return bitrate == 0 ? 0 : (bits * 1'000'000'000ull + bitrate - 1) / bitrate;
}

/// One frame a cycle puts on a bus.
struct FrameSpec {
  std::uint8_t len = 8;
  bool fd = false;
  bool brs = true;  ///< FD only: data phase at the data bit rate
};

/// Worst-case time of one frame on `bus`, ns.
constexpr std::uint64_t frame_time_ns(const FrameSpec& f, const BusConfig& bus) {
  if (!f.fd) return bits_to_ns(classic_frame_bits_worst(f.len), bus.bitrate);
  const FdFrameBits b = fd_frame_bits_worst(f.len);
  return bits_to_ns(b.nominal, bus.bitrate) + bits_to_ns(b.data, f.brs ? bus.data_bitrate : bus.bitrate);
}

/// Frames joint `j` puts on its bus per cycle (command first, then feedback).
/// Returns how many were written into `out` (at most 3).
constexpr std::size_t joint_frames(const JointBusConfig& j, std::array<FrameSpec, 3>& out) {
  if (j.protocol == Protocol::mit) {
    out[0] = FrameSpec{mit::command_length, false, false};
    out[1] = FrameSpec{8, false, false};  // reply with both vendor bytes: the worst case
    return 2;
  }
  const cia402::DriveConfig& d = j.drive;
  out[0] = FrameSpec{cia402::command_mapping(d).frame_length(), d.fd, true};
  out[1] = FrameSpec{cia402::feedback_mapping(d).frame_length(), d.fd, true};
  if (cia402::feedback_pdo_count(d) == 1) return 2;
  out[2] = FrameSpec{cia402::feedback2_mapping(d).frame_length(), d.fd, true};
  return 3;
}

enum class [[nodiscard]] PlanStatus : std::uint8_t {
  ok,
  over_limit,               ///< a bus is loaded above the limit (see offending_bus)
  no_buses,                 ///< the configuration has no bus
  joint_on_missing_bus,     ///< a joint names a bus index that does not exist (offending_joint)
  fd_joint_on_classic_bus,  ///< a joint uses FD PDOs on a classic bus (offending_joint)
  invalid_bitrate,          ///< a bus with bit rate 0 (offending_bus)
  invalid_cycle,            ///< cycle time 0
};

constexpr const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::ok:
      return "fits";
    case PlanStatus::over_limit:
      return "bus load above the limit";
    case PlanStatus::no_buses:
      return "no buses configured";
    case PlanStatus::joint_on_missing_bus:
      return "joint assigned to a bus that does not exist";
    case PlanStatus::fd_joint_on_classic_bus:
      return "joint uses CAN FD frames on a classic bus";
    case PlanStatus::invalid_bitrate:
      return "bus with bit rate 0";
    case PlanStatus::invalid_cycle:
      return "cycle time 0";
  }
  return "unknown";
}

struct BusLoad {
  BusConfig bus{};
  std::uint16_t joints = 0;
  std::uint16_t frames_per_cycle = 0;  ///< the cyclic frames (commands, feedback, SYNC)
  std::uint16_t heartbeat_producers = 0;  ///< CiA 402 drives with a producer heartbeat time 0x1017 > 0
  /// The heartbeats' worst-case bus time averaged over a cycle: one classic 1-byte frame per
  /// drive every 0x1017 ms, times cycle / heartbeat period (rounded up to whole ns).
  std::uint64_t heartbeat_ns = 0;
  std::uint64_t busy_ns = 0;  ///< worst-case bus time per cycle: the cyclic frames + heartbeat_ns
  /// A cycle in which every drive's heartbeat falls (drives powered on together beat in step):
  /// the cyclic frames plus one heartbeat frame per producer. Reported, not held to the limit.
  std::uint64_t peak_cycle_ns = 0;
  Scalar utilization = 0;  ///< busy_ns / cycle_ns
  bool fits = true;        ///< utilization <= limit
};

inline constexpr Scalar default_utilization_limit = Scalar(0.70);

template <std::size_t MaxBuses>
struct [[nodiscard]] Plan {
  std::array<BusLoad, MaxBuses> buses{};
  std::size_t bus_count = 0;
  std::uint64_t cycle_ns = 0;
  Scalar limit = default_utilization_limit;
  PlanStatus status = PlanStatus::ok;
  std::size_t offending_bus = 0;    ///< first bus over the limit / with a bad bit rate
  std::size_t offending_joint = 0;  ///< first joint with a bad assignment
  constexpr bool fits() const { return status == PlanStatus::ok; }
};

/// Bus time of one heartbeat (CiA 301 7.2.8.3: a classic frame, 1 byte, the NMT state)
/// averaged over one cycle of `cycle_ns`, for a producer heartbeat time of `heartbeat_ms`
/// (0: no heartbeat). Rounded up to whole ns.
constexpr std::uint64_t heartbeat_ns_per_cycle(std::uint16_t heartbeat_ms, std::uint64_t cycle_ns,
                                               const BusConfig& bus) {
  if (heartbeat_ms == 0) return 0;
  const std::uint64_t frame = frame_time_ns(FrameSpec{1, false, false}, bus);
  const std::uint64_t period_ns = std::uint64_t{heartbeat_ms} * 1'000'000;
  return (frame * cycle_ns + period_ns - 1) / period_ns;
}

/// Load of every bus for one cycle of `cfg`: every joint's command and feedback
/// frames plus one SYNC (classic; 1 byte with the counter: cfg.sync_counter, or a joint on
/// that bus whose set-points carry it) on each bus that has a CiA 402 joint, plus the CiA 402 drives' heartbeats (0x1017) averaged over the cycle.
/// Refuses (status over_limit) if any bus exceeds `limit`.
template <std::size_t J, std::size_t B>
constexpr Plan<B> compute_plan(const RobotBusConfig<J, B>& cfg, Scalar limit = default_utilization_limit) {
  Plan<B> p;
  p.bus_count = cfg.bus_count;
  p.cycle_ns = cfg.cycle_ns;
  p.limit = limit;
  if (cfg.bus_count == 0) {
    p.status = PlanStatus::no_buses;
    return p;
  }
  if (cfg.cycle_ns == 0) {
    p.status = PlanStatus::invalid_cycle;
    return p;
  }
  std::array<bool, B> has_sync{}, sync_counted{};
  for (std::size_t b = 0; b < cfg.bus_count; ++b) {
    p.buses[b].bus = cfg.buses[b];
    if (cfg.buses[b].bitrate == 0 || (cfg.buses[b].fd && cfg.buses[b].data_bitrate == 0)) {
      p.status = PlanStatus::invalid_bitrate;
      p.offending_bus = b;
      return p;
    }
  }
  for (std::size_t j = 0; j < cfg.joint_count; ++j) {
    const JointBusConfig& joint = cfg.joints[j];
    if (joint.bus >= cfg.bus_count) {
      p.status = PlanStatus::joint_on_missing_bus;
      p.offending_joint = j;
      return p;
    }
    BusLoad& load = p.buses[joint.bus];
    std::array<FrameSpec, 3> frames{};
    const std::size_t n = joint_frames(joint, frames);
    for (std::size_t k = 0; k < n; ++k) {
      if (frames[k].fd && !load.bus.fd) {
        p.status = PlanStatus::fd_joint_on_classic_bus;
        p.offending_joint = j;
        return p;
      }
      load.busy_ns += frame_time_ns(frames[k], load.bus);
      ++load.frames_per_cycle;
    }
    ++load.joints;
    if (joint.protocol == Protocol::cia402) {
      has_sync[joint.bus] = true;
      if (cia402::mirrors_sync_counter(joint.drive)) sync_counted[joint.bus] = true;
      if (joint.drive.heartbeat_ms > 0) {
        ++load.heartbeat_producers;
        load.heartbeat_ns += heartbeat_ns_per_cycle(joint.drive.heartbeat_ms, cfg.cycle_ns, load.bus);
        load.peak_cycle_ns += frame_time_ns(FrameSpec{1, false, false}, load.bus);
      }
    }
  }
  for (std::size_t b = 0; b < cfg.bus_count; ++b) {
    BusLoad& load = p.buses[b];
    if (has_sync[b]) {
      load.busy_ns += frame_time_ns(
          FrameSpec{static_cast<std::uint8_t>(cfg.sync_counter || sync_counted[b] ? 1 : 0), false, false},
          load.bus);
      ++load.frames_per_cycle;
    }
    load.peak_cycle_ns += load.busy_ns;  // (the heartbeat frames were added to it above)
    load.busy_ns += load.heartbeat_ns;
    load.utilization = static_cast<Scalar>(load.busy_ns) / static_cast<Scalar>(cfg.cycle_ns);
    load.fits = load.utilization <= limit;
    if (!load.fits && p.status == PlanStatus::ok) {
      p.status = PlanStatus::over_limit;
      p.offending_bus = b;
    }
  }
  return p;
}

}  // namespace loom::busplan
