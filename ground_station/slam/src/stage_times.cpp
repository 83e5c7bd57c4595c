// SPDX-License-Identifier: MIT
#include "skyobs/slam/stage_times.hpp"

#include <ctime>

namespace skyobs::slam {

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace skyobs::slam
