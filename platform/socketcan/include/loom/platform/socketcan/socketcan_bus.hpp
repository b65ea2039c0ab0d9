#pragma once
// loom::can::Bus over a Linux SocketCAN raw socket bound to one interface.
//
// Non-blocking throughout: send() never waits (a full queue is tx_full,
// counted), receive() takes what the kernel holds. Errors are values; every
// failure to open says what to do about it. No heap: the control loop may own
// one of these per bus.
#include <cstddef>
#include <cstdint>
#include <span>

#include "loom/platform/can/bus.hpp"
#include "loom/platform/can/frame.hpp"

namespace loom::socketcan {

enum class [[nodiscard]] OpenStatus : std::uint8_t {
  ok,
  no_af_can,            ///< the kernel has no SocketCAN (AF_CAN / CAN_RAW)
  no_such_interface,    ///< no network interface with that name
  not_a_can_interface,  ///< the interface exists but is not CAN
  interface_down,       ///< the interface exists but is not up
  permission_denied,
  invalid_name,  ///< empty or longer than IFNAMSIZ - 1
  socket_error,  ///< another system call failed (see error_message())
};

constexpr const char* to_string(OpenStatus s) {
  switch (s) {
    case OpenStatus::ok:
      return "ok";
    case OpenStatus::no_af_can:
      return "no AF_CAN";
    case OpenStatus::no_such_interface:
      return "no such interface";
    case OpenStatus::not_a_can_interface:
      return "not a CAN interface";
    case OpenStatus::interface_down:
      return "interface down";
    case OpenStatus::permission_denied:
      return "permission denied";
    case OpenStatus::invalid_name:
      return "invalid interface name";
    case OpenStatus::socket_error:
      return "socket error";
  }
  return "unknown";
}

struct SocketCanOptions {
  bool fd = true;                 ///< enable CAN FD if the interface MTU allows it (72)
  bool error_frames = true;       ///< receive error frames (CAN_ERR_MASK) and decode them into state()
  bool kernel_timestamps = true;  ///< SO_TIMESTAMPNS: receive time from the kernel (CLOCK_REALTIME)
  bool receive_own = false;       ///< also receive this socket's own frames
  int receive_buffer_bytes = 0;   ///< SO_RCVBUF(FORCE) size; 0 keeps the kernel default
};

class SocketCanBus final : public can::Bus {
 public:
  SocketCanBus() = default;
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  /// Open a raw socket on `interface` (e.g. "vcan0", "can0"). On failure the
  /// bus stays closed and error_message() says what went wrong and what to do.
  OpenStatus open(const char* interface, const SocketCanOptions& options = {});
  void close();
  bool is_open() const { return fd_ >= 0; }
  const char* interface_name() const { return name_; }
  /// The last failure (open, send, receive), as a sentence; "" if none.
  const char* error_message() const { return message_; }
  /// The socket, for poll()/epoll in an event loop.
  int native_handle() const { return fd_; }
  /// Wait up to timeout_ms for received frames (poll). For tools and tests;
  /// a control loop calls receive() on its own schedule instead.
  bool wait_readable(int timeout_ms) const;

  can::SendResult send(const can::Frame& frame) override;
  std::size_t receive(std::span<can::Frame> out) override;
  can::BusState state() const override { return state_; }
  /// counters().dropped is the kernel's count of frames this socket lost
  /// (receive buffer overflow), read with SO_MEMINFO: one system call.
  can::BusCounters counters() const override;
  bool fd_enabled() const override { return fd_enabled_; }
  bool set_filters(std::span<const can::Filter> filters) override;

  /// Last error counters reported by the controller in an error frame.
  std::uint8_t tx_error_count() const { return tec_; }
  std::uint8_t rx_error_count() const { return rec_; }
  /// errno of the last failed send (0 if none).
  int last_send_errno() const { return last_send_errno_; }

 private:
  void fail(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void apply_error_frame(std::uint32_t can_id, const std::uint8_t* data);

  int fd_ = -1;
  char name_[16] = {};
  char message_[320] = {};
  bool fd_enabled_ = false;
  can::BusState state_ = can::BusState::down;
  can::BusCounters counters_{};
  std::uint32_t kernel_drops_seen_ = 0;
  std::uint8_t tec_ = 0;
  std::uint8_t rec_ = 0;
  int last_send_errno_ = 0;
};

}  // namespace loom::socketcan
