// SPDX-License-Identifier: MIT
#include "child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <stdexcept>

#include <fmt/format.h>

namespace skyobs::sim {
namespace {

constexpr std::size_t kMaxError = 1 << 16;  // bytes of an error message

// Child to parent: 'O' or 'E', a 64-bit length, that many bytes (the result or the error).
bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

[[noreturn]] void child(int fd, const std::function<std::string()>& produce, double cpu_seconds) {
  const auto cpu = static_cast<rlim_t>(std::ceil(cpu_seconds));
  const rlimit limit{cpu, cpu + 1};  // SIGXCPU at the soft limit, SIGKILL one second later
  setrlimit(RLIMIT_CPU, &limit);
  char kind = 'O';
  std::string bytes;
  try {
    bytes = produce();
  } catch (const std::exception& e) {
    kind = 'E';
    bytes = e.what();
  }
  const std::uint64_t n = bytes.size();
  const bool ok = write_all(fd, &kind, 1) &&
                  write_all(fd, reinterpret_cast<const char*>(&n), sizeof n) &&
                  write_all(fd, bytes.data(), bytes.size());
  _exit(ok ? 0 : 1);  // no atexit handlers, no destructors of the parent's objects
}

// Kills and reaps the child on every way out of run_in_child().
struct Reaper {
  pid_t pid;
  int status = 0;
  bool reaped = false;
  int wait() {
    while (!reaped) {
      if (waitpid(pid, &status, 0) == pid)
        reaped = true;
      else if (errno != EINTR)
        break;
    }
    return status;
  }
  ~Reaper() {
    if (!reaped) {
      kill(pid, SIGKILL);
      wait();
    }
  }
};

}  // namespace

std::string run_in_child(const std::function<std::string()>& produce, const std::string& what,
                         double cpu_seconds, double wall_seconds, std::size_t max_bytes) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(fmt::format("{}: cannot make a pipe: {}", what, std::strerror(errno)));
  }
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(fds[0]);
    close(fds[1]);
    throw std::runtime_error(fmt::format("{}: cannot fork: {}", what, std::strerror(e)));
  }
  if (pid == 0) {
    close(fds[0]);
    child(fds[1], produce, cpu_seconds);
  }
  close(fds[1]);
  Reaper reaper{pid};
  // Reads everything the child writes, until it closes the pipe (or the wall limit).
  std::string got;
  bool timed_out = false;
  {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(wall_seconds));
    char buf[1 << 16];
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        timed_out = true;
        break;
      }
      pollfd p{fds[0], POLLIN, 0};
      const int r = poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left.count(), 1000)));
      if (r < 0 && errno != EINTR) break;
      if (r <= 0) continue;
      const ssize_t k = ::read(fds[0], buf, sizeof buf);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) break;
      got.append(buf, static_cast<std::size_t>(k));
      if (got.size() > max_bytes + kMaxError + 9) break;  // more than the child may send
    }
  }
  close(fds[0]);
  std::uint64_t n = 0;
  if (got.size() >= 9) std::memcpy(&n, got.data() + 1, sizeof n);
  const bool too_much = got.size() > max_bytes + kMaxError + 9 ||
                        (got.size() >= 9 && n > (got[0] == 'E' ? kMaxError : max_bytes));
  if (timed_out || too_much) kill(pid, SIGKILL);
  const int status = reaper.wait();
  if (too_much) {
    throw std::runtime_error(
        fmt::format("{}: answered more than the {} bytes it may (stopped)", what, max_bytes));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && got.size() >= 9 && n == got.size() - 9 &&
      (got[0] == 'O' || got[0] == 'E')) {
    if (got[0] == 'E') throw std::runtime_error(got.substr(9));
    return got.substr(9);
  }
  if (timed_out) {
    throw std::runtime_error(
        fmt::format("{}: no answer within {} s (stopped)", what, wall_seconds));
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGXCPU) {
      throw std::runtime_error(
          fmt::format("{}: more than the CPU limit of {} s (stopped)", what, cpu_seconds));
    }
    if (sig == SIGKILL) {
      throw std::runtime_error(
          fmt::format("{}: killed (past its CPU limit of {} s, or the system out of memory)", what,
                      cpu_seconds));
    }
    throw std::runtime_error(fmt::format("{}: crashed ({})", what, strsignal(sig)));
  }
  throw std::runtime_error(fmt::format("{}: ended without an answer (exit status {})", what,
                                       WIFEXITED(status) ? WEXITSTATUS(status) : -1));
}

}  // namespace skyobs::sim
