// SPDX-License-Identifier: MIT
#pragma once

namespace skyobs::slam {

/// [s] CPU time of the calling thread, for timing figures only: no result of the SLAM may
/// depend on it (determinism).
double thread_cpu_seconds();

/// [s] CPU time spent in each stage of MonocularSlam::track, summed over the images. For
/// reports and profiling: nothing in the SLAM reads these.
struct StageTimes {
  double extraction = 0.0;       // ORB features (pyramid, FAST, descriptors)
  double initialisation = 0.0;   // two-view initialisation, before the map exists
  double tracking = 0.0;         // motion model, local map, pose optimisation, relocalisation
  double local_mapping = 0.0;    // keyframe insertion, triangulation, local bundle adjustment
  double culling = 0.0;          // redundant-keyframe culling
  double loop_detection = 0.0;   // loop closing of keyframes whose loop did not close
  double loop_correction = 0.0;  // loop closing of keyframes that closed one (incl. global BA)
  // Parts of the stages above (not added again in total()): which piece of a stage grows.
  double pose_optimisation = 0.0;  // of tracking: the motion-model and local-map pose optimisations
  double local_map_search = 0.0;   // of tracking: gathering the local map, projecting it
  double local_bundle_adjustment = 0.0;  // of local_mapping
  // of loop_correction: the CPU of the threads that solved handed-over global BAs (merged or
  // cancelled; LoopCloserConfig::global_ba_handover_keyframes), counted when they end. The
  // only stage time not spent on the thread that calls track().
  double global_ba_thread = 0.0;

  double total() const {
    return extraction + initialisation + tracking + local_mapping + culling + loop_detection +
           loop_correction;
  }
};

/// Sizes of the local maps searched by the tracking, summed over the frames (figures only:
/// their growth along a flight explains the tracking's).
struct LocalMapTotals {
  long frames = 0;     // frames whose local map was searched
  long keyframes = 0;  // local keyframes
  long points = 0;     // local map points projected into the frame
};

/// Adds the calling thread's CPU time between construction and destruction to *sum.
class ScopedCpuTimer {
 public:
  explicit ScopedCpuTimer(double* sum) : sum_(sum), start_(thread_cpu_seconds()) {}
  ~ScopedCpuTimer() { *sum_ += thread_cpu_seconds() - start_; }
  ScopedCpuTimer(const ScopedCpuTimer&) = delete;
  ScopedCpuTimer& operator=(const ScopedCpuTimer&) = delete;

 private:
  double* sum_;
  double start_;
};

}  // namespace skyobs::slam
