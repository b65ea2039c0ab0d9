// LOOM_DEMAND (core/demand.hpp): a failed demand reaches the handler with its condition, file
// and line, then traps (the process dies of SIGILL or SIGTRAP, whatever the build type); a
// demand that holds costs nothing observable. The failing demand runs in a forked child.
#include "loom/core/demand.hpp"

#include <doctest/doctest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstddef>
#include <cstdio>
#include <cstring>

namespace {

int report_fd = -1;

void write_to_report_fd(const char* condition, const char* file, int line) {
  char text[256];
  const int n = std::snprintf(text, sizeof text, "%s|%s|%d", condition, file, line);
  if (n > 0) (void)!write(report_fd, text, static_cast<std::size_t>(n));
}

int element(const std::array<int, 4>& a, std::size_t i) {
  LOOM_DEMAND(i < a.size());
  return a[i];
}

struct ChildEnd {
  int status = 0;
  char text[256] = {};
};

/// Runs element(a, i) in a child with the reporting handler; its exit status and what it reported.
ChildEnd run_in_child(std::size_t i) {
  int fds[2];
  REQUIRE(pipe(fds) == 0);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    report_fd = fds[1];
    (void)loom::set_demand_handler(&write_to_report_fd);
    const std::array<int, 4> a{10, 11, 12, 13};
    _exit(element(a, i) == 10 + static_cast<int>(i) ? 0 : 1);
  }
  close(fds[1]);
  ChildEnd end;
  std::size_t got = 0;
  for (ssize_t n; (n = read(fds[0], end.text + got, sizeof end.text - 1 - got)) > 0;) got += static_cast<std::size_t>(n);
  close(fds[0]);
  REQUIRE(waitpid(pid, &end.status, 0) == pid);
  return end;
}

}  // namespace

TEST_CASE("a demand that holds returns normally, without calling the handler") {
  const ChildEnd end = run_in_child(3);
  CHECK(WIFEXITED(end.status));
  CHECK(WEXITSTATUS(end.status) == 0);
  CHECK(end.text[0] == '\0');
}

TEST_CASE("a failed demand calls the handler with its condition and place, then traps") {
  const ChildEnd end = run_in_child(4);
  REQUIRE(WIFSIGNALED(end.status));
  const int sig = WTERMSIG(end.status);
  CHECK((sig == SIGILL || sig == SIGTRAP));
  CHECK(std::strncmp(end.text, "i < a.size()|", 13) == 0);
  CHECK(std::strstr(end.text, "demand_test.cpp|") != nullptr);
}

TEST_CASE("set_demand_handler returns the handler it replaces") {
  const bool none_before = loom::set_demand_handler(&write_to_report_fd) == nullptr;
  const bool ours_back = loom::set_demand_handler(nullptr) == &write_to_report_fd;
  CHECK(none_before);
  CHECK(ours_back);
}
