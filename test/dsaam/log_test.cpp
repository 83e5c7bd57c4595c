// SPDX-License-Identifier: MIT
// dsaam::log_line: lines logged by processes that share one stderr pipe stay whole.
#include "dsaam/log.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
#include <sstream>
#include <string>

namespace {

// Two processes log 400 lines each, built from many pieces, to the same pipe (as two
// DSAAM nodes started by one test or launch script do); the reader gets 800 whole lines,
// each exactly as written. Built with std::cerr's `<<` instead, the pieces interleave.
TEST(LogLineTest, LinesFromTwoProcessesOnOnePipeStayWhole) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  constexpr int kLines = 400;
  const auto line = [](char who, int i) {
    return std::string("dsaam[test] node ") + who + ": line " + std::to_string(i) + " " +
           std::string(150, who);
  };
  pid_t kids[2];
  for (int k = 0; k < 2; ++k) {
    kids[k] = fork();
    ASSERT_GE(kids[k], 0);
    if (kids[k] == 0) {
      close(fds[0]);
      dup2(fds[1], STDERR_FILENO);
      for (int i = 0; i < kLines; ++i) dsaam::log_line(line(static_cast<char>('a' + k), i));
      _exit(0);
    }
  }
  close(fds[1]);
  std::string all;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0) continue;  // EINTR
    all.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  for (const pid_t kid : kids) {
    int status = 0;
    ASSERT_EQ(waitpid(kid, &status, 0), kid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  std::map<char, int> next;  // each process's lines arrive whole and in its order
  std::istringstream in(all);
  int count = 0;
  for (std::string got; std::getline(in, got); ++count) {
    ASSERT_GE(got.size(), 18u) << "a torn line: '" << got << "'";
    const char who = got[17];
    ASSERT_TRUE(who == 'a' || who == 'b') << "a torn line: '" << got << "'";
    ASSERT_EQ(got, line(who, next[who]++)) << "line " << count << " is torn";
  }
  EXPECT_EQ(count, 2 * kLines);
  EXPECT_EQ(next['a'], kLines);
  EXPECT_EQ(next['b'], kLines);
}

}  // namespace
