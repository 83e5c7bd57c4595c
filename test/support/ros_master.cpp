// SPDX-License-Identifier: MIT
#include "ros_master.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace skyobs::test {
namespace {

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

bool answers(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  const sockaddr_in a = loopback(port);
  const bool ok = connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The watchdog: starts roscore in a process group of its own, then waits for the test
// process to close (or, dying, to drop) its end of the pipe, and stops the group. When
// roscore exits first, the watchdog exits too, which the starting test sees.
[[noreturn]] void watchdog(int read_fd, const std::string& port, const std::string& log) {
  const pid_t core = fork();
  if (core == 0) {
    setpgid(0, 0);
    const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) {
      dup2(out, STDOUT_FILENO);
      dup2(out, STDERR_FILENO);
    }
    execlp("roscore", "roscore", "-p", port.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (core < 0) _exit(1);
  setpgid(core, core);
  // Wait for the test's end of the pipe to close, or for roscore to exit.
  fcntl(read_fd, F_SETFL, O_NONBLOCK);
  for (;;) {
    char c;
    const ssize_t n = read(read_fd, &c, 1);
    if (n == 0) break;  // the test closed its end, or died
    if (waitpid(core, nullptr, WNOHANG) == core) {
      kill(-core, SIGKILL);  // any child it left behind
      _exit(2);
    }
    usleep(50'000);
  }
  kill(-core, SIGINT);
  for (int i = 0; i < 50; ++i) {
    if (waitpid(core, nullptr, WNOHANG) == core) {
      kill(-core, SIGKILL);  // any child it left behind
      _exit(0);
    }
    usleep(100'000);
  }
  kill(-core, SIGKILL);
  waitpid(core, nullptr, 0);
  _exit(0);
}

}  // namespace

int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("free_port: socket() failed");
  sockaddr_in a = loopback(0);
  socklen_t len = sizeof a;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    throw std::runtime_error("free_port: cannot bind a port on 127.0.0.1");
  }
  close(fd);
  return ntohs(a.sin_port);
}

RosMaster::RosMaster(const std::string& home) {
  const int port = free_port();
  uri_ = "http://127.0.0.1:" + std::to_string(port) + "/";
  mkdir(home.c_str(), 0755);
  const std::string logs = home + "/log";
  mkdir(logs.c_str(), 0755);
  log_ = home + "/roscore.log";
  setenv("ROS_MASTER_URI", uri_.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  unsetenv("ROS_HOSTNAME");
  setenv("ROS_HOME", home.c_str(), 1);
  setenv("ROS_LOG_DIR", logs.c_str(), 1);

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("RosMaster: pipe2() failed");
  watchdog_ = fork();
  if (watchdog_ < 0) throw std::runtime_error("RosMaster: fork() failed");
  if (watchdog_ == 0) {
    close(fds[1]);
    watchdog(fds[0], std::to_string(port), log_);
  }
  close(fds[0]);
  pipe_fd_ = fds[1];

  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!answers(port)) {
    const bool exited = waitpid(watchdog_, nullptr, WNOHANG) == watchdog_;
    if (exited || std::chrono::steady_clock::now() > end) {
      if (exited) watchdog_ = -1;
      const std::string why = exited ? "exited at start" : "did not answer within 30 s";
      throw std::runtime_error("RosMaster: roscore on " + uri_ + " " + why + "; " + log_ + ":\n" +
                               slurp(log_));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

RosMaster::~RosMaster() {
  if (pipe_fd_ >= 0) close(pipe_fd_);
  if (watchdog_ > 0) waitpid(watchdog_, nullptr, 0);
}

}  // namespace skyobs::test
