// loom_bench_can: throughput and latency of loom's CAN buses, each against a
// reference measured in the same run (wall-clock numbers on a shared VM are
// only meaningful as ratios):
//   virtual bus: loom's simulator vs a bare ring-buffer copy of the same frames;
//                plus virtual-time latency and load from the bit-time model
//   vcan:        loom::socketcan vs a raw AF_CAN socket making the same calls
//                (write per frame, recvmmsg of up to 32 frames with timestamps);
//                latency, one frame at a time for both: kernel receive timestamp
//                - CLOCK_REALTIME before send
// Host-only program: std::vector allocates, which is fine here.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "loom/platform/can/virtual_bus.hpp"
#ifdef LOOM_BENCH_HAVE_SOCKETCAN
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "loom/platform/socketcan/socketcan_bus.hpp"
#endif

using namespace loom::can;

namespace {

std::uint64_t now_ns(clockid_t clock = CLOCK_MONOTONIC) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

struct Percentiles {
  double p50_us, p99_us, max_us;
};

Percentiles percentiles(std::vector<std::uint64_t> v) {
  if (v.empty()) return {0, 0, 0};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return static_cast<double>(v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]) / 1e3;
  };
  return {at(0.5), at(0.99), static_cast<double>(v.back()) / 1e3};
}

Frame bench_frame(std::uint32_t seq) {
  return make_frame(0x100 + (seq & 0x3F),
                    {static_cast<std::uint8_t>(seq), static_cast<std::uint8_t>(seq >> 8),
                     static_cast<std::uint8_t>(seq >> 16), 0x55, 0xAA, 0x0F, 0xF0, 0x33});
}

volatile std::uint64_t sink;  // keeps the reference loop from being optimised away

void bench_virtual(std::uint32_t frames) {
  printf("== virtual bus (in-process, %u classic 8-byte frames, timed model 1 Mbit/s, exact stuffing)\n",
         frames);
  static VirtualBus<2, 64, 64> bus;
  static Frame ring[64];
  Frame out[64];
  std::uint64_t received = 0;
  // Alternate the two measurements and keep the median of each, so that load
  // from other processes hits both alike.
  constexpr int repetitions = 5;
  std::vector<double> loom_runs, ref_runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    const std::uint64_t t0 = now_ns();
    for (std::uint32_t seq = 0; seq < frames;) {
      for (int k = 0; k < 32 && seq < frames; ++k) bus.node(0).send(bench_frame(seq++));
      bus.run_until_idle();
      received += bus.node(1).receive(out);
    }
    loom_runs.push_back(static_cast<double>(now_ns() - t0) / 1e9);

    // Reference: the same frames built and copied through a ring of the same depth.
    std::uint64_t checksum = 0;
    const std::uint64_t t1 = now_ns();
    for (std::uint32_t seq = 0; seq < frames;) {
      int n = 0;
      for (; n < 32 && seq < frames; ++n) ring[n] = bench_frame(seq++);
      for (int i = 0; i < n; ++i) {
        out[i] = ring[i];
        for (std::uint8_t byte : out[i].data) checksum += byte;
      }
    }
    sink = checksum;
    ref_runs.push_back(static_cast<double>(now_ns() - t1) / 1e9);
  }
  std::sort(loom_runs.begin(), loom_runs.end());
  std::sort(ref_runs.begin(), ref_runs.end());
  const double loom_s = loom_runs[repetitions / 2];
  const double ref_s = ref_runs[repetitions / 2];
  printf(
      "  loom virtual bus:  %12.0f frames/s wall clock (median of %d runs, %llu frames delivered in all)\n",
      frames / loom_s, repetitions, static_cast<unsigned long long>(received));
  printf("  reference ring:    %12.0f frames/s (plain copy of the same frames)\n", frames / ref_s);
  printf("  ratio loom/ring:   %12.2f x the time per frame\n", loom_s / ref_s);
  printf("  virtual time:      %.3f s of bus time, load %.1f %%, %.1f simulated frames/s\n",
         static_cast<double>(bus.now_ns()) / 1e9,
         100.0 * static_cast<double>(bus.busy_ns()) / static_cast<double>(bus.now_ns()),
         static_cast<double>(received) / (static_cast<double>(bus.now_ns()) / 1e9));

  // Virtual-time latency of a 1 kHz cycle: 7 commands from node 0, 7 replies
  // from the drives, every 1 ms; send-to-receive latency includes queueing.
  struct Scenario {
    const char* name;
    VirtualBusConfig config;
    bool fd;
  };
  VirtualBusConfig classic;
  VirtualBusConfig fd;
  fd.rates = BitRates{1'000'000, 5'000'000};
  const Scenario scenarios[] = {{"classic 1 Mbit/s, 8-byte frames", classic, false},
                                {"FD 1/5 Mbit/s BRS, 8-byte frames", fd, true}};
  for (const Scenario& s : scenarios) {
    VirtualBus<8, 16, 64>* cycle = new VirtualBus<8, 16, 64>(s.config);  // host program: heap is fine
    std::vector<std::uint64_t> latency;
    std::vector<std::uint64_t> sent_at(1 << 16, 0);
    std::uint64_t overruns = 0;
    for (std::uint32_t c = 0; c < 1000; ++c) {
      const std::uint64_t t = c * 1'000'000ull;
      cycle->advance_to(t);
      for (std::uint32_t j = 0; j < 7; ++j) {
        Frame cmd = make_frame(
            0x200 + j, {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(c >> 8), 0, 0, 0, 0, 0, 0});
        Frame reply = make_frame(
            0x180 + j, {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(c >> 8), 1, 1, 1, 1, 1, 1});
        if (s.fd) {
          cmd.fd = reply.fd = true;
          cmd.brs = reply.brs = true;
        }
        cycle->node(0).send(cmd);
        cycle->node(1 + j).send(reply);
      }
      cycle->advance_to(t + 999'999);
      Frame got[64];
      const std::size_t n = cycle->node(0).receive(got);
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t sent_cycle = got[i].data[0] | (std::uint32_t{got[i].data[1]} << 8);
        latency.push_back(got[i].timestamp_ns - sent_cycle * 1'000'000ull);
        if (sent_cycle != c) ++overruns;
      }
      for (std::size_t node = 1; node < 8; ++node) cycle->node(node).receive(got);
    }
    const Percentiles p = percentiles(latency);
    printf(
        "  1 kHz cycle, 7 commands + 7 replies, %s: load %.0f %%, reply latency p50 %.1f us, max %.1f us, "
        "%llu replies a cycle late, %llu of 7000 commands refused (tx queue full: they lose arbitration)\n",
        s.name, 100.0 * static_cast<double>(cycle->busy_ns()) / static_cast<double>(cycle->now_ns()),
        p.p50_us, p.max_us, static_cast<unsigned long long>(overruns),
        static_cast<unsigned long long>(cycle->node(0).counters().tx_full));
    delete cycle;
  }
}

#ifdef LOOM_BENCH_HAVE_SOCKETCAN
using loom::socketcan::OpenStatus;
using loom::socketcan::SocketCanBus;

int raw_socket(const char* ifname) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
  if (fd < 0) return -1;
  const int on = 1;
  setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(ifname));
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Reads one frame with its kernel timestamp (ns, CLOCK_REALTIME); 0 if none.
std::uint64_t raw_read_timestamped(int fd) {
  can_frame f;
  iovec iov{&f, sizeof f};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  if (recvmsg(fd, &msg, MSG_DONTWAIT) < 0) return 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts;
      memcpy(&ts, CMSG_DATA(c), sizeof ts);
      return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull +
             static_cast<std::uint64_t>(ts.tv_nsec);
    }
  }
  return 1;
}

volatile std::uint64_t g_sink = 0;  // keeps the timestamps read

// Reads up to 32 frames with one recvmmsg, each with its kernel timestamp, as
// loom::socketcan's receive() does (the best use of the socket for throughput);
// returns the frames read.
std::size_t raw_read_batch(int fd) {
  constexpr unsigned batch = 32;
  can_frame f[batch];
  iovec iov[batch];
  alignas(cmsghdr) char control[batch][CMSG_SPACE(sizeof(timespec))];
  mmsghdr msgs[batch];
  for (unsigned i = 0; i < batch; ++i) {
    iov[i] = {&f[i], sizeof f[i]};
    msgs[i] = mmsghdr{};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = control[i];
    msgs[i].msg_hdr.msg_controllen = sizeof control[i];
  }
  const int got = recvmmsg(fd, msgs, batch, MSG_DONTWAIT, nullptr);
  if (got <= 0) return 0;
  std::uint64_t stamps = 0;
  for (int i = 0; i < got; ++i)
    for (cmsghdr* c = CMSG_FIRSTHDR(&msgs[i].msg_hdr); c; c = CMSG_NXTHDR(&msgs[i].msg_hdr, c))
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamps += static_cast<std::uint64_t>(ts.tv_nsec);
      }
  g_sink = g_sink + stamps;
  return static_cast<std::size_t>(got);
}

bool wait_fd(int fd, int ms) {
  pollfd p{fd, POLLIN, 0};
  return poll(&p, 1, ms) > 0;
}

int bench_vcan(std::uint32_t frames, std::uint32_t samples) {
  SocketCanBus tx, rx;
  if (tx.open("vcan0") != OpenStatus::ok || rx.open("vcan0") != OpenStatus::ok) {
    fprintf(stderr, "loom_bench_can: %s\n", tx.error_message()[0] ? tx.error_message() : rx.error_message());
    return 77;
  }
  printf("== SocketCAN over vcan0 (%s kernel), %u classic 8-byte frames\n",
         getenv("LOOM_VCAN_MODE_ACTIVE") ? "user-mode Linux" : "host", frames);
  Frame out[64];
  std::uint64_t received = 0, retries = 0;
  const std::uint64_t t0 = now_ns();
  for (std::uint32_t seq = 0; seq < frames;) {
    for (int k = 0; k < 32 && seq < frames; ++k) {
      if (tx.send(bench_frame(seq)) == SendResult::sent) {
        ++seq;
      } else {
        ++retries;
        break;
      }
    }
    received += rx.receive(out);
  }
  while (received < frames && rx.wait_readable(200)) received += rx.receive(out);
  const double loom_s = static_cast<double>(now_ns() - t0) / 1e9;
  const std::uint64_t dropped = rx.counters().dropped;

  const int rtx = raw_socket("vcan0"), rrx = raw_socket("vcan0");
  if (rtx < 0 || rrx < 0) {
    fprintf(stderr, "loom_bench_can: raw reference socket failed\n");
    return 1;
  }
  std::uint64_t raw_received = 0;
  const std::uint64_t t1 = now_ns();
  for (std::uint32_t seq = 0; seq < frames;) {
    for (int k = 0; k < 32 && seq < frames; ++k) {
      can_frame f{};
      const Frame b = bench_frame(seq);
      f.can_id = b.id;
      f.len = b.len;
      memcpy(f.data, b.data.data(), 8);
      if (write(rtx, &f, sizeof f) == static_cast<ssize_t>(sizeof f)) {
        ++seq;
      } else {
        break;
      }
    }
    raw_received += raw_read_batch(rrx);
  }
  while (raw_received < frames && wait_fd(rrx, 200))
    for (std::size_t n = raw_read_batch(rrx); n > 0; n = raw_read_batch(rrx)) raw_received += n;
  const double raw_s = static_cast<double>(now_ns() - t1) / 1e9;
  printf("  loom socketcan:    %12.0f frames/s (%llu received, %llu dropped, %llu tx-full retries)\n",
         frames / loom_s, static_cast<unsigned long long>(received), static_cast<unsigned long long>(dropped),
         static_cast<unsigned long long>(retries));
  printf("  raw AF_CAN socket: %12.0f frames/s (%llu received; write per frame, recvmmsg of up to 32 with\n"
         "                     timestamps: the same calls as loom::socketcan)\n", frames / raw_s,
         static_cast<unsigned long long>(raw_received));
  printf("  ratio loom/raw:    %12.2f x the time per frame\n", loom_s / raw_s);

  // Latency: one frame at a time, kernel receive timestamp minus the time
  // just before send(), both CLOCK_REALTIME.
  std::vector<std::uint64_t> loom_lat, raw_lat;
  for (std::uint32_t i = 0; i < samples; ++i) {
    const std::uint64_t before = now_ns(CLOCK_REALTIME);
    if (tx.send(bench_frame(i)) != SendResult::sent) continue;
    if (!rx.wait_readable(1000)) continue;
    if (rx.receive(std::span<Frame>(out, 1)) == 1 && out[0].timestamp_ns >= before)
      loom_lat.push_back(out[0].timestamp_ns - before);
    rx.receive(out);  // anything else
  }
  for (std::uint32_t i = 0; i < samples; ++i) {
    can_frame f{};
    f.can_id = 0x100;
    f.len = 8;
    const std::uint64_t before = now_ns(CLOCK_REALTIME);
    if (write(rtx, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) continue;
    if (!wait_fd(rrx, 1000)) continue;
    const std::uint64_t stamp = raw_read_timestamped(rrx);
    if (stamp > before) raw_lat.push_back(stamp - before);
    while (raw_read_timestamped(rrx) != 0) {
    }
  }
  close(rtx);
  close(rrx);
  const Percentiles lp = percentiles(loom_lat), rp = percentiles(raw_lat);
  printf("  latency send->kernel rx timestamp, %u samples:\n", samples);
  printf("    loom socketcan:    p50 %8.1f us  p99 %8.1f us  max %8.1f us\n", lp.p50_us, lp.p99_us,
         lp.max_us);
  printf("    raw AF_CAN socket: p50 %8.1f us  p99 %8.1f us  max %8.1f us\n", rp.p50_us, rp.p99_us,
         rp.max_us);
  printf("    ratio loom/raw p50: %.2f\n", rp.p50_us > 0 ? lp.p50_us / rp.p50_us : 0.0);
  return 0;
}
#endif

void usage(FILE* f) {
  fprintf(f,
          "usage: loom_bench_can [--virtual] [--vcan] [--frames N] [--samples N]\n"
          "  --virtual    benchmark the in-process virtual bus (default if nothing chosen)\n"
          "  --vcan       benchmark SocketCAN over vcan0 (run under scripts/vcan)\n"
          "  --frames N   frames for throughput (default 200000)\n"
          "  --samples N  one-frame round trips for latency (default 20000)\n"
          "Prints frames/s and latency percentiles, each next to a reference measured in the same run.\n");
}

}  // namespace

int main(int argc, char** argv) {
  bool virtual_bus = false, vcan = false;
  unsigned long frames = 200'000, samples = 20'000;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return 0;
    } else if (!strcmp(a, "--virtual")) {
      virtual_bus = true;
    } else if (!strcmp(a, "--vcan")) {
      vcan = true;
    } else if ((!strcmp(a, "--frames") || !strcmp(a, "--samples")) && i + 1 < argc) {
      char* end = nullptr;
      const unsigned long v = strtoul(argv[++i], &end, 10);
      if (!end || *end || v == 0 || v > 100'000'000) {
        fprintf(stderr, "loom_bench_can: %s needs a count between 1 and 100000000, got '%s'\n", a, argv[i]);
        return 2;
      }
      (!strcmp(a, "--frames") ? frames : samples) = v;
    } else {
      fprintf(stderr, "loom_bench_can: unknown argument '%s'\n", a);
      usage(stderr);
      return 2;
    }
  }
  if (!virtual_bus && !vcan) virtual_bus = true;
  if (virtual_bus) bench_virtual(static_cast<std::uint32_t>(frames));
  if (vcan) {
#ifdef LOOM_BENCH_HAVE_SOCKETCAN
    return bench_vcan(static_cast<std::uint32_t>(frames), static_cast<std::uint32_t>(samples));
#else
    fprintf(stderr, "loom_bench_can: built without SocketCAN (not Linux)\n");
    return 77;
#endif
  }
  return 0;
}
