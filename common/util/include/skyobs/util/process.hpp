// SPDX-License-Identifier: MIT
// Small helpers the mission commands share: where this executable is, and running child
// processes of it. Command-line tools only (they read the wall clock and spawn processes).
#pragma once

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "skyobs/util/atomic_file.hpp"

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
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // The child ends with this process however it ends, kill -9 included: none is left
    // behind to wait for peers that are gone. (Linux: sent when the forking thread ends;
    // the commands spawn from their main thread.)
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // the parent ended before the prctl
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

/// "exit 3", "killed by signal 9 (Killed)": how a child ended, from waitpid's status.
inline std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "status " + std::to_string(status);
}

/// A command stopped by SIGINT or SIGTERM (see interrupt_flag()): guarded_main() exits with
/// 128 + the signal, as a shell reports a process the signal killed (130, 143).
struct Interrupted : std::runtime_error {
  explicit Interrupted(int sig, const std::string& what) : std::runtime_error(what), signal(sig) {}
  int signal;
};

/// The SIGINT or SIGTERM this process received (0: none), once interrupt_flag() installed
/// its handler, which it does (whatever the disposition inherited: a shell ignores SIGINT
/// for its background jobs) the first time it is called.
inline const std::atomic<int>& interrupt_flag() {
  static std::atomic<int> flag{0};
  static const bool installed = [] {
    struct sigaction sa {};
    sa.sa_handler = [](int sig) { flag.store(sig); };
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    return true;
  }();
  (void)installed;
  return flag;
}

/// Waits for every child of `kids` (name -> pid), which must be all of this process'
/// children (it reaps any). The first to fail (a non-zero exit or a
/// signal), as the system reports it, stops the others at once (SIGTERM, then SIGKILL after
/// `grace`), rather than leaving them to notice their peer's silence. So does `*interrupt`
/// becoming non-zero (interrupt_flag()): every child is stopped, none is left behind.
/// @return empty if all exited 0; else "firmware1 failed (killed by signal 9 (Killed));
/// stopped because of it: flight0, mapper", the first failure first, or "interrupted
/// (Terminated); stopped because of it: ...".
/// `on_stop`, when given, is called with what stops the others ("firmware1 failed (killed
/// by signal 9 (Killed))", "interrupted (Terminated)") before they are sent SIGTERM: a
/// launcher leaves it where they read why they stop (write_stop_reason()).
inline std::string wait_all(const std::map<std::string, pid_t>& kids,
                            std::chrono::milliseconds grace = std::chrono::milliseconds(3000),
                            const std::atomic<int>* interrupt = nullptr,
                            const std::function<void(const std::string&)>& on_stop = {}) {
  std::map<pid_t, std::string> left;
  for (const auto& [name, pid] : kids) left[pid] = name;
  std::string first;
  std::vector<std::string> stopped, also_failed;
  auto stop_deadline = std::chrono::steady_clock::time_point::max();
  while (!left.empty()) {
    if (interrupt && first.empty() && interrupt->load() != 0) {
      first = std::string("interrupted (") + strsignal(interrupt->load()) + ")";
      if (on_stop) on_stop(first);
      for (const auto& [p, n] : left) ::kill(p, SIGTERM);
      stop_deadline = std::chrono::steady_clock::now() + grace;
    }
    int status = 0;
    // Polled while an interrupt may come (or the others are being stopped).
    const pid_t pid = waitpid(-1, &status, first.empty() && !interrupt ? 0 : WNOHANG);
    if (pid < 0 && errno == EINTR) continue;
    if (pid < 0) break;  // no child left
    if (pid == 0) {      // none yet; when stopping the others, give them the grace, then kill
      if (std::chrono::steady_clock::now() > stop_deadline)
        for (const auto& [p, name] : left) ::kill(p, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    const auto it = left.find(pid);
    if (it == left.end()) continue;  // not one of these
    const std::string name = it->second;
    left.erase(it);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!first.empty()) {
      // Killed by the SIGTERM, or ended on it as stop_with_reason() ends a node (143).
      const bool on_sigterm = (WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) ||
                              (WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGTERM);
      (on_sigterm ? stopped : also_failed).push_back(name);
      continue;
    }
    if (ok) continue;
    first = name + " failed (" + describe_status(status) + ")";
    if (on_stop) on_stop("node " + first);
    for (const auto& [p, n] : left) ::kill(p, SIGTERM);
    stop_deadline = std::chrono::steady_clock::now() + grace;
  }
  if (first.empty()) return {};
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& n : v) s += (s.empty() ? "" : ", ") + n;
    return s;
  };
  std::string what = first;
  if (!also_failed.empty()) what += "; then failed: " + list(also_failed);
  if (!stopped.empty()) what += "; stopped because of it: " + list(stopped);
  return what;
}

/// The file of a launched process' folder where its launcher says why it stops the process
/// (wait_all's on_stop): "node firmware1 failed (killed by signal 9 (Killed))".
inline constexpr const char* kStopReasonFile = "stop_reason.txt";

/// Leaves `why` in `dir`/kStopReasonFile, whole or not at all. Best effort: a launcher
/// that cannot write it still stops its children (they then say only that they were
/// interrupted).
inline void write_stop_reason(const std::string& dir, const std::string& why) {
  try {
    write_file_atomically(std::filesystem::path(dir) / kStopReasonFile, why);
  } catch (const std::exception&) {
  }
}

/// For a process a launcher may stop (`skyobs node`): on SIGINT or SIGTERM (interrupt_flag())
/// a thread prints "skyobs NAME: stopped: WHY", WHY from `dir`/kStopReasonFile when its
/// launcher left one, else "interrupted (Terminated)", and ends the process with 128 + the
/// signal: a node blocked on its peers ends at once, naming what stopped the run.
inline void stop_with_reason(const std::string& name, const std::string& dir) {
  const std::atomic<int>& flag = interrupt_flag();
  std::thread([&flag, name, dir] {
    while (flag.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const int sig = flag.load();
    std::string why = std::string("interrupted (") + strsignal(sig) + ")";
    if (FILE* f = std::fopen((dir + "/" + kStopReasonFile).c_str(), "r")) {
      char buf[512];
      const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
      std::fclose(f);
      if (n > 0) why = std::string(buf, n);
    }
    std::fprintf(stderr, "skyobs %s: stopped: %s\n", name.c_str(), why.c_str());
    std::fflush(stderr);
    _exit(128 + sig);
  }).detach();
}

/// Runs a command's main, turning an exception into "skyobs NAME: what" on stderr and
/// `error_code`.
inline int guarded_main(const char* name, int (*main)(int, char**), int argc, char** argv,
                        int error_code) {
  try {
    return main(argc, argv);
  } catch (const Interrupted& e) {
    std::cerr << "skyobs " << name << ": " << e.what() << "\n";
    return 128 + e.signal;
  } catch (const std::exception& e) {
    std::cerr << "skyobs " << name << ": " << e.what() << "\n";
    return error_code;
  }
}

}  // namespace skyobs::util
