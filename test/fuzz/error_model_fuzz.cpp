// SPDX-License-Identifier: MIT
// Fuzz target: any bytes as an error-model graph snapshot or model file (JSON; the first
// byte picks which): read or refused with std::invalid_argument / std::runtime_error.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "skyobs/error_model/model_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const int fd = memfd_create("error_model_fuzz", 0);
  if (fd < 0) __builtin_trap();
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data + 1, size - 1, 0) != static_cast<ssize_t>(size - 1))
    __builtin_trap();
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    if (data[0] & 1) {
      (void)skyobs::error_model::read_model(path);
    } else {
      (void)skyobs::error_model::read_graph(path);
    }
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
