// SPDX-License-Identifier: MIT
// Fuzz target: any bytes as an LCM log file through the flow-log reader (what `skyobs
// replay`, `skyobs cloud --parts` and the reports read): it reads or throws, within the
// bytes of the file.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "skyobs/mission/flow_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A file in memory: the reader takes a path.
  static const int fd = memfd_create("flow_log_fuzz", 0);
  if (fd < 0) __builtin_trap();
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
    __builtin_trap();
  try {
    const auto events = skyobs::mission::read_lcm_log("/proc/self/fd/" + std::to_string(fd));
    std::size_t bytes = 0;
    for (const auto& e : events) bytes += e.data.size() + e.channel.size();
    if (bytes > size) __builtin_trap();  // no event holds more than the file
  } catch (const std::exception&) {
  }
  return 0;
}
