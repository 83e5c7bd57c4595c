// SPDX-License-Identifier: MIT
#pragma once
// Multicast ports of the LCM tests: from the process id hashed, so that tests started one
// after the other (neighbouring pids) get ports far apart, as the scripts and the LCM
// transport's private channels do.
#include <unistd.h>

#include <cstdint>

namespace dsaam::test {

inline std::uint64_t hashed_pid() {
  return static_cast<std::uint64_t>(getpid()) * 2654435761u % 4294967296u;
}

}  // namespace dsaam::test
