// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/opencv_threads.hpp"

#include <mutex>

#include <opencv2/core/utility.hpp>

namespace skyobs::mission {
namespace {

std::mutex& scopes_mutex() {
  static std::mutex m;
  return m;
}
int g_scopes = 0;           // guarded by scopes_mutex()
int g_threads_before = -1;  // OpenCV's count when the first scope began

}  // namespace

OpenCvOnOneThread::OpenCvOnOneThread() {
  const std::lock_guard<std::mutex> lock(scopes_mutex());
  if (g_scopes++ == 0) {
    g_threads_before = cv::getNumThreads();
    cv::setNumThreads(1);
  }
}

OpenCvOnOneThread::~OpenCvOnOneThread() {
  const std::lock_guard<std::mutex> lock(scopes_mutex());
  if (--g_scopes == 0) cv::setNumThreads(g_threads_before);
}

int OpenCvOnOneThread::active() {
  const std::lock_guard<std::mutex> lock(scopes_mutex());
  return g_scopes;
}

}  // namespace skyobs::mission
