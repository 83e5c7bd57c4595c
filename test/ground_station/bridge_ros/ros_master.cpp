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
#include <stdexcept>
#include <string>
#include <thread>

namespace skyobs::bridge_ros::test {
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

// The watchdog: starts roscore in a process group of its own, then waits for the test
// process to close (or, dying, to drop) its end of the pipe, and stops the group.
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
  if (core > 0) setpgid(core, core);
  char c;
  while (read(read_fd, &c, 1) > 0) {
  }
  if (core > 0) {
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
  }
  _exit(0);
}

}  // namespace

int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("FreePort: socket() failed");
  sockaddr_in a = loopback(0);
  socklen_t len = sizeof a;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    throw std::runtime_error("FreePort: cannot bind a port on 127.0.0.1");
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
    watchdog(fds[0], std::to_string(port), home + "/roscore.log");
  }
  close(fds[0]);
  pipe_fd_ = fds[1];

  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!answers(port)) {
    if (std::chrono::steady_clock::now() > end) {
      throw std::runtime_error("RosMaster: roscore did not answer on " + uri_ +
                               " within 30 s (see " + home + "/roscore.log)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

RosMaster::~RosMaster() {
  if (pipe_fd_ >= 0) close(pipe_fd_);
  if (watchdog_ > 0) waitpid(watchdog_, nullptr, 0);
}

}  // namespace skyobs::bridge_ros::test
