// SocketCAN on a real kernel CAN stack (vcan0/vcan1 from scripts/vcan): the
// shared bus contract, then what only SocketCAN has: error frames from the
// interface, interface states, FD capability from the MTU, kernel timestamps.
// Host-only test code: std::vector and std::system are fine here.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "loom/test/can/bus_contract.hpp"
#include "vcan_main.hpp"

using namespace loom;
using loom::socketcan::OpenStatus;
using loom::socketcan::SocketCanBus;
namespace contract = loom::test::can;

namespace {

constexpr int wait_ms = 2000;  // a bound on waiting, never an asserted time

struct SocketCanHarness {
  SocketCanBus nodes[3];
  SocketCanHarness() {
    for (SocketCanBus& n : nodes) REQUIRE(n.open("vcan0") == OpenStatus::ok);
  }
  can::Bus& node(std::size_t i) { return nodes[i]; }
  void flush() {}
  bool wait(can::Bus& b) { return static_cast<SocketCanBus&>(b).wait_readable(wait_ms); }
  bool fd() const { return nodes[0].fd_enabled(); }
};

bool shell(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1").c_str()) == 0;
}

std::uint64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

// A raw socket of our own, to put error frames on the interface as a CAN
// driver would (vcan passes them to sockets that asked for errors).
struct RawSocket {
  int fd = -1;
  explicit RawSocket(const char* ifname) {
    fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(ifname));
    REQUIRE(fd >= 0);
    REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  }
  ~RawSocket() { close(fd); }
  bool write_error(std::uint32_t error_class, std::uint8_t d1 = 0, std::uint8_t tec = 0,
                   std::uint8_t rec = 0) {
    can_frame f{};
    f.can_id = CAN_ERR_FLAG | error_class;
    f.len = CAN_ERR_DLC;
    f.data[1] = d1;
    f.data[6] = tec;
    f.data[7] = rec;
    return write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  }
};

}  // namespace

TEST_CASE("vcan contract: frames reach every other socket byte for byte, in order, classic and FD") {
  SocketCanHarness h;
  REQUIRE(h.fd());  // scripts/vcan creates vcan0 with MTU 72
  contract::check_exchange_byte_for_byte(h);
}

TEST_CASE("vcan contract: receive filters pass exactly what they match") {
  SocketCanHarness h;
  contract::check_filters_pass_exactly(h);
}

TEST_CASE("vcan contract: a 10000-frame burst read along arrives complete and in order") {
  SocketCanHarness h;
  contract::check_burst_read_along_arrives_complete_in_order(h, 10000);
}

TEST_CASE("vcan contract: an unread 10000-frame burst counts every lost frame (kernel drop count)") {
  SocketCanHarness h;
  contract::check_unread_burst_counts_every_loss(h, 10000);
  CHECK(h.nodes[1].counters().dropped > 0);  // the socket buffer did overflow
}

TEST_CASE("vcan contract: receive never writes more than its span") {
  SocketCanHarness h;
  contract::check_receive_respects_capacity(h);
}

TEST_CASE("vcan contract: malformed frames are rejected and counted") {
  SocketCanHarness h;
  contract::check_malformed_frames_rejected(h);
}

TEST_CASE("frames on vcan0 never appear on vcan1") {
  SocketCanBus a, b, other;
  REQUIRE(a.open("vcan0") == OpenStatus::ok);
  REQUIRE(b.open("vcan0") == OpenStatus::ok);
  REQUIRE(other.open("vcan1") == OpenStatus::ok);
  REQUIRE(a.send(can::make_frame(0x101, {1})) == can::SendResult::sent);
  REQUIRE(b.wait_readable(wait_ms));
  can::Frame out[4];
  CHECK(b.receive(out) == 1);
  CHECK(other.receive(out) == 0);
  // and the other way round
  REQUIRE(other.send(can::make_frame(0x102, {2})) == can::SendResult::sent);
  SocketCanBus other2;
  REQUIRE(other2.open("vcan1") == OpenStatus::ok);
  REQUIRE(other.send(can::make_frame(0x103, {3})) == can::SendResult::sent);
  REQUIRE(other2.wait_readable(wait_ms));
  CHECK(other2.receive(out) == 1);
  CHECK(b.receive(out) == 0);
}

TEST_CASE("kernel receive timestamps lie between the send and the read, in CLOCK_REALTIME") {
  SocketCanBus a, b;
  REQUIRE(a.open("vcan0") == OpenStatus::ok);
  REQUIRE(b.open("vcan0") == OpenStatus::ok);
  const std::uint64_t before = realtime_ns();
  REQUIRE(a.send(can::make_frame(0x55, {5})) == can::SendResult::sent);
  REQUIRE(b.wait_readable(wait_ms));
  can::Frame out[1];
  REQUIRE(b.receive(out) == 1);
  const std::uint64_t after = realtime_ns();
  CHECK(out[0].timestamp_ns >= before);
  CHECK(out[0].timestamp_ns <= after);
}

TEST_CASE("error frames from the interface are decoded: warning, passive, bus-off, restart") {
  SocketCanBus bus;
  REQUIRE(bus.open("vcan1") == OpenStatus::ok);
  RawSocket driver("vcan1");
  can::Frame out[4];
  auto settle = [&] {
    bus.wait_readable(wait_ms);
    return bus.receive(out);  // error frames update state; they are not data
  };
  CHECK(bus.state() == can::BusState::error_active);
  REQUIRE(driver.write_error(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 100, 3));
  CHECK(settle() == 0);
  CHECK(bus.state() == can::BusState::error_warning);
  CHECK(bus.tx_error_count() == 100);
  REQUIRE(driver.write_error(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  settle();
  CHECK(bus.state() == can::BusState::error_passive);
  REQUIRE(driver.write_error(CAN_ERR_BUSOFF));
  settle();
  CHECK(bus.state() == can::BusState::bus_off);
  CHECK(bus.send(can::make_frame(0x1, {})) == can::SendResult::bus_off);
  REQUIRE(driver.write_error(CAN_ERR_RESTARTED));
  settle();
  CHECK(bus.state() == can::BusState::error_active);
  const can::BusCounters c = bus.counters();
  CHECK(c.error_frames == 4);
  CHECK(c.error_warning_events == 1);
  CHECK(c.error_passive_events == 1);
  CHECK(c.bus_off_events == 1);
  CHECK(c.restarts == 1);
  CHECK(c.received == 0);
  CHECK(bus.send(can::make_frame(0x1, {})) == can::SendResult::sent);
}

TEST_CASE("a socket that did not ask for error frames never sees them") {
  socketcan::SocketCanOptions no_errors;
  no_errors.error_frames = false;
  SocketCanBus bus;
  REQUIRE(bus.open("vcan1", no_errors) == OpenStatus::ok);
  RawSocket driver("vcan1");
  REQUIRE(driver.write_error(CAN_ERR_BUSOFF));
  bus.wait_readable(100);
  can::Frame out[1];
  CHECK(bus.receive(out) == 0);
  CHECK(bus.state() == can::BusState::error_active);
  CHECK(bus.counters().error_frames == 0);
}

TEST_CASE("opening a missing interface says how to create it or to use scripts/vcan") {
  SocketCanBus bus;
  CHECK(bus.open("loomnone0") == OpenStatus::no_such_interface);
  CHECK(std::strstr(bus.error_message(), "ip link add dev loomnone0 type vcan") != nullptr);
  CHECK(std::strstr(bus.error_message(), "scripts/vcan") != nullptr);
}

TEST_CASE("opening an interface that is down says how to bring it up") {
  REQUIRE(shell("ip link add dev loomdown0 type vcan"));
  SocketCanBus bus;
  CHECK(bus.open("loomdown0") == OpenStatus::interface_down);
  CHECK(std::strstr(bus.error_message(), "ip link set loomdown0 up") != nullptr);
  CHECK_FALSE(bus.is_open());
  shell("ip link del dev loomdown0");
}

TEST_CASE("an interface that goes down while open turns sends into errors and the state into down") {
  REQUIRE(shell("ip link add dev loomdrop0 type vcan && ip link set loomdrop0 up"));
  SocketCanBus bus;
  REQUIRE(bus.open("loomdrop0") == OpenStatus::ok);
  CHECK(bus.send(can::make_frame(0x1, {})) == can::SendResult::sent);
  REQUIRE(shell("ip link set loomdrop0 down"));
  CHECK(bus.send(can::make_frame(0x1, {})) == can::SendResult::error);
  CHECK(bus.state() == can::BusState::down);
  CHECK(std::strstr(bus.error_message(), "ip link set loomdrop0 up") != nullptr);
  shell("ip link del dev loomdrop0");
}

TEST_CASE("a classic-only interface (MTU 16) leaves FD off and rejects FD frames") {
  REQUIRE(
      shell("ip link add dev loomclassic0 type vcan && ip link set loomclassic0 mtu 16 && ip link set "
            "loomclassic0 up"));
  SocketCanBus a, b;
  REQUIRE(a.open("loomclassic0") == OpenStatus::ok);
  REQUIRE(b.open("loomclassic0") == OpenStatus::ok);
  CHECK_FALSE(a.fd_enabled());
  CHECK(a.send(can::make_fd_frame(0x10, {1, 2, 3})) == can::SendResult::rejected);
  CHECK(a.send(can::make_frame(0x10, {1, 2, 3})) == can::SendResult::sent);
  REQUIRE(b.wait_readable(wait_ms));
  can::Frame out[2];
  CHECK(b.receive(out) == 1);
  CHECK_FALSE(out[0].fd);
  shell("ip link del dev loomclassic0");
}

TEST_CASE("FD can be declined on an FD-capable interface") {
  socketcan::SocketCanOptions classic;
  classic.fd = false;
  SocketCanBus bus;
  REQUIRE(bus.open("vcan0", classic) == OpenStatus::ok);
  CHECK_FALSE(bus.fd_enabled());
  CHECK(bus.send(can::make_fd_frame(0x10, {1})) == can::SendResult::rejected);
}

TEST_CASE("opening a non-CAN interface is refused with the link type") {
  SocketCanBus bus;
  const OpenStatus s = bus.open("lo");
  CHECK(s == OpenStatus::not_a_can_interface);
  CHECK(std::strstr(bus.error_message(), "not a CAN interface") != nullptr);
}

TEST_CASE("a tiny receive buffer overflows sooner and every overflow is counted") {
  socketcan::SocketCanOptions small;
  small.receive_buffer_bytes = 4096;
  SocketCanBus tx, rx;
  REQUIRE(tx.open("vcan0") == OpenStatus::ok);
  REQUIRE(rx.open("vcan0", small) == OpenStatus::ok);
  for (std::uint32_t i = 0; i < 200; ++i) REQUIRE(tx.send(contract::burst_frame(i)) == can::SendResult::sent);
  std::vector<can::Frame> got;
  contract::drain(rx, &got);
  CHECK(got.size() < 200);
  CHECK(got.size() + rx.counters().dropped == 200);
}

TEST_CASE("a full interface queue (ENOBUFS) is reported as tx_full and counted, never lost silently") {
  // A token-bucket qdisc holding at most 10 classic frames (160 bytes) at
  // 8 kbit/s stands in for a real controller's short txqueuelen.
  REQUIRE(shell(
      "ip link add dev loomslow0 type vcan && ip link set loomslow0 mtu 16 && ip link set loomslow0 up"));
  if (!shell("tc qdisc add dev loomslow0 root tbf rate 8kbit burst 32 limit 160")) {
    shell("insmod /usr/lib/uml/modules/$(uname -r)/kernel/net/sched/sch_tbf.ko || modprobe sch_tbf");
    REQUIRE(shell("tc qdisc add dev loomslow0 root tbf rate 8kbit burst 32 limit 160"));
  }
  SocketCanBus tx, rx;
  REQUIRE(tx.open("loomslow0") == OpenStatus::ok);
  REQUIRE(rx.open("loomslow0") == OpenStatus::ok);
  std::uint64_t sent = 0, full = 0, other = 0;
  for (std::uint32_t i = 0; i < 100; ++i) {
    const can::SendResult r = tx.send(contract::burst_frame(i));
    if (r == can::SendResult::sent) {
      ++sent;
    } else if (r == can::SendResult::tx_full) {
      ++full;
    } else {
      ++other;
    }
  }
  CHECK(other == 0);
  CHECK(full > 0);
  CHECK(sent + full == 100);
  CHECK(tx.counters().tx_full == full);
  CHECK(tx.counters().sent == sent);
  CHECK((tx.last_send_errno() == ENOBUFS || tx.last_send_errno() == EAGAIN));
  // Whatever the queue accepted reaches the other socket; nothing else does.
  // The qdisc releases its backlog at 8 kbit/s (about 60 frames a second), so
  // the frames still queued arrive after the loop: wait for them, each wait
  // bounded, then make sure no further frame follows.
  std::vector<can::Frame> got;
  contract::drain(rx, &got);
  while (got.size() < sent && rx.wait_readable(wait_ms)) contract::drain(rx, &got);
  CHECK(got.size() == sent);
  CHECK_FALSE(rx.wait_readable(200));
  shell("ip link del dev loomslow0");
}

#ifdef LOOM_TEST_COUNT_ALLOCATIONS
#include "loom/test/alloc_counter.hpp"

TEST_CASE("SocketCAN send, receive, counters and state make no heap allocation") {
  SocketCanBus a, b;
  REQUIRE(a.open("vcan0") == OpenStatus::ok);
  REQUIRE(b.open("vcan0") == OpenStatus::ok);
  can::Frame out[16];
  std::size_t received = 0;
  std::uint64_t dropped = 0;
  loom::test::AllocationWindow window;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    (void)a.send(contract::burst_frame(i));
    (void)a.send(can::make_fd_frame(0x200, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
    received += b.receive(out);
    dropped += b.counters().dropped;
    (void)b.state();
  }
  const std::uint64_t allocations = window.allocations();
  CHECK(allocations == 0);
  CHECK(received + dropped >= 1000);
}
#endif
