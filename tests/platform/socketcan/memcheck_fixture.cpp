// The planted fault of test_platform_socketcan_vcan_memcheck: on vcan0 it sends a
// frame to itself, receives it with recvmmsg and a control buffer (as
// loom::socketcan does), then branches on a control byte the kernel did not
// write. Memcheck must report that uninitialised read: it shows that the checker,
// run inside user-mode Linux, sees what the kernel fills in and what it leaves
// (exit 77: no vcan0 here). Host test code.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <ctime>

int main() {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    std::puts("SKIP: no AF_CAN here");
    return 77;
  }
  const int on = 1;
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on);
  setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex("vcan0"));
  if (addr.can_ifindex == 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    std::puts("SKIP: vcan0 is not available");
    return 77;
  }
  can_frame out{};
  out.can_id = 0x123;
  out.len = 8;
  if (write(fd, &out, sizeof out) != static_cast<ssize_t>(sizeof out)) return 1;
  pollfd p{fd, POLLIN, 0};
  if (poll(&p, 1, 2000) <= 0) return 1;
  can_frame in;
  iovec iov{&in, sizeof in};
  // Room for two control messages; the kernel writes only the timestamp.
  alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(unsigned))];
  mmsghdr msg{};
  msg.msg_hdr.msg_iov = &iov;
  msg.msg_hdr.msg_iovlen = 1;
  msg.msg_hdr.msg_control = control;
  msg.msg_hdr.msg_controllen = sizeof control;
  if (recvmmsg(fd, &msg, 1, MSG_DONTWAIT, nullptr) != 1) return 1;
  // The planted fault: the last byte lies past what the kernel wrote (msg_controllen).
  const unsigned char unwritten = control[sizeof control - 1];
  if (unwritten == 0x5a) std::puts("unlikely");
  std::printf("received 0x%x, control length %zu of %zu\n", in.can_id, static_cast<std::size_t>(msg.msg_hdr.msg_controllen),
              sizeof control);
  close(fd);
  return 0;
}
