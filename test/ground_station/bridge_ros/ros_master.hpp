// SPDX-License-Identifier: MIT
#pragma once

#include <sys/types.h>
#include <string>

namespace skyobs::bridge_ros::test {

/// A free TCP port on 127.0.0.1 (bound then released: free at the time of the call).
int free_port();

/// A roscore of the test's own on a free port, in a folder of its own (ROS_HOME,
/// ROS_LOG_DIR), exported to this process (ROS_MASTER_URI, ROS_IP) so that ros::init and
/// the processes the test starts use it. A watchdog process holds it: when this object is
/// destroyed, or the test process dies in any way (a crash included), the watchdog stops
/// roscore and its children (SIGINT, then SIGKILL after 5 s).
class RosMaster {
 public:
  /// Starts roscore and waits (up to 30 s) until it answers.
  /// @throws std::runtime_error if it does not.
  explicit RosMaster(const std::string& home);
  ~RosMaster();
  RosMaster(const RosMaster&) = delete;
  RosMaster& operator=(const RosMaster&) = delete;

  const std::string& uri() const { return uri_; }

 private:
  std::string uri_;
  pid_t watchdog_ = -1;
  int pipe_fd_ = -1;  // write end: its closing tells the watchdog to stop roscore
};

}  // namespace skyobs::bridge_ros::test
