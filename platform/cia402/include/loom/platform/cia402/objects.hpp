#pragma once
// CiA 402 / CiA 301 object dictionary addresses used by the master.
#include <cstdint>

#include "loom/platform/canopen/sdo.hpp"

namespace loom::cia402::object {
using canopen::ObjectAddress;
inline constexpr ObjectAddress device_type{0x1000, 0};                    ///< u32
inline constexpr ObjectAddress communication_cycle_period{0x1006, 0};     ///< u32, us
inline constexpr ObjectAddress producer_heartbeat_time{0x1017, 0};        ///< u16, ms
inline constexpr ObjectAddress sync_counter_overflow{0x1019, 0};          ///< u8, 0 or 2..240
inline constexpr ObjectAddress rpdo1_event_timer{0x1400, 5};              ///< u16, ms (deadline)
inline constexpr ObjectAddress abort_connection_option_code{0x6007, 0};   ///< i16
inline constexpr ObjectAddress controlword{0x6040, 0};                    ///< u16
inline constexpr ObjectAddress statusword{0x6041, 0};                     ///< u16
inline constexpr ObjectAddress quick_stop_option_code{0x605A, 0};         ///< i16
inline constexpr ObjectAddress modes_of_operation{0x6060, 0};             ///< i8
inline constexpr ObjectAddress modes_of_operation_display{0x6061, 0};     ///< i8
inline constexpr ObjectAddress position_actual{0x6064, 0};                ///< i32, counts
inline constexpr ObjectAddress velocity_actual{0x606C, 0};                ///< i32, counts/s
inline constexpr ObjectAddress target_torque{0x6071, 0};                  ///< i16, 0.1 % of rated torque
inline constexpr ObjectAddress motor_rated_torque{0x6076, 0};             ///< u32, mNm
inline constexpr ObjectAddress torque_actual{0x6077, 0};                  ///< i16, 0.1 % of rated torque
inline constexpr ObjectAddress target_position{0x607A, 0};                ///< i32, counts
inline constexpr ObjectAddress interpolation_period_value{0x60C2, 1};     ///< u8
inline constexpr ObjectAddress interpolation_period_exponent{0x60C2, 2};  ///< i8, s = value * 10^exp
inline constexpr ObjectAddress supported_drive_modes{0x6502, 0};          ///< u32, bit 7 CSP, 9 CST
}  // namespace loom::cia402::object

namespace loom::cia402 {
/// Modes of operation 0x6060 (CiA 402).
enum class OperationMode : std::int8_t {
  cyclic_synchronous_position = 8,
  cyclic_synchronous_velocity = 9,
  cyclic_synchronous_torque = 10,
};
}  // namespace loom::cia402
