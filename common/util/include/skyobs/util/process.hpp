// SPDX-License-Identifier: MIT
// Small helpers the mission commands share: where this executable is, and running child
// processes of it. Command-line tools only (they read the wall clock and spawn processes).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace skyobs::util {

/// Absolute path of the running executable.
inline std::string self_exe() {
  std::vector<char> buf(4096);
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
  return std::string(buf.data(), static_cast<std::size_t>(n));
}

/// Folder of the running executable (build/tools: the skyobs-* commands and scripts).
inline std::string self_dir() {
  const std::string exe = self_exe();
  return exe.substr(0, exe.rfind('/'));
}

/// Starts `args` (args[0] an absolute path) with stdout/stderr redirected to `log_path`
/// when it is not empty. @return the child's pid.
inline pid_t spawn(const std::vector<std::string>& args, const std::string& log_path = {}) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (!log_path.empty()) {
      if (std::freopen(log_path.c_str(), "w", stdout) == nullptr) _exit(126);
      dup2(STDOUT_FILENO, STDERR_FILENO);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits for `pid`; @return its exit code (128 + signal if killed).
inline int wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return 255;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}

/// Runs a command's main, turning an exception into "skyobs NAME: what" on stderr and
/// `error_code`.
inline int guarded_main(const char* name, int (*main)(int, char**), int argc, char** argv,
                        int error_code) {
  try {
    return main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "skyobs " << name << ": " << e.what() << "\n";
    return error_code;
  }
}

}  // namespace skyobs::util
