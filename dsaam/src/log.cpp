// SPDX-License-Identifier: MIT
#include "dsaam/log.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace dsaam {

void log_line(std::string line) {
  line.push_back('\n');
  // Anything std::cerr or stdio still holds must come out first, or this line would
  // overtake it.
  std::fflush(stderr);
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;  // stderr is gone: nothing better to do with a log line
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace dsaam
