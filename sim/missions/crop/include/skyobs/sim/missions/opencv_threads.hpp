// SPDX-License-Identifier: MIT
#pragma once

namespace skyobs::mission {

/// OpenCV on one thread while at least one scope lives, its thread count restored when the
/// last one ends. run_crop_mission holds one for the mission's length: its figures are for one
/// core, and OpenCV's default pool (TBB here) would run part of the ORB pyramid and the
/// camera's warps on workers that no stage timer sees.
///
/// cv::setNumThreads is process-wide and not safe while another thread is inside an OpenCV
/// call (with TBB it tears down the arena that call runs in: `skyobs errmodel dataset --jobs 2`
/// crashed in libtbb when one run ended and restored the count under the other). So the
/// scopes are counted: only the first sets the count and only the last restores it, both
/// under one mutex. Not thread-safe against OpenCV calls made outside any scope meanwhile.
class OpenCvOnOneThread {
 public:
  OpenCvOnOneThread();
  ~OpenCvOnOneThread();
  OpenCvOnOneThread(const OpenCvOnOneThread&) = delete;
  OpenCvOnOneThread& operator=(const OpenCvOnOneThread&) = delete;

  /// Scopes alive now (for tests).
  static int active();
};

}  // namespace skyobs::mission
