// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dsaam {

/// Lateness values [ns] in log-linear buckets (16 per power of two, so a percentile is
/// within 1/16 of the value; exact below 32 ns), with the exact count, sum and maximum.
/// Fixed size whatever the number of events: a paced run of millions of messages keeps
/// every node's histograms in a few kilobytes each.
class LatenessHistogram {
 public:
  void add(std::int64_t ns);  ///< negative values count as 0
  void merge(const LatenessHistogram& other);
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_; }
  double mean_ns() const { return count_ ? static_cast<double>(sum_) / count_ : 0.0; }
  /// [ns] the q-quantile (q in [0, 1]): the upper bound of the bucket that holds it,
  /// never above max_ns(). 0 when empty.
  std::int64_t quantile_ns(double q) const;
  /// Compact text ("count sum max bucket:n,bucket:n,...") and back, to gather the
  /// histograms of several processes. from_text returns false on malformed text.
  std::string to_text() const;
  bool from_text(const std::string& text);

 private:
  static std::size_t bucket(std::uint64_t v);
  static std::uint64_t upper(std::size_t b);  // the largest value of bucket b
  std::vector<std::uint64_t> buckets_;        // allocated on the first add
  std::uint64_t count_ = 0;
  std::uint64_t sum_ = 0;
  std::int64_t max_ = 0;
};

/// The timing of one flow at one node in a paced run: its outputs' emissions or its
/// inputs' consumptions against their deadlines.
struct FlowTiming {
  std::string flow;
  bool output = false;              ///< true: this node emits it; false: this node consumes it
  std::uint64_t on_time = 0;        ///< performed at most late_threshold after the deadline
  std::uint64_t late = 0;           ///< performed later than that
  std::uint64_t dropped = 0;        ///< skipped by an input's drop_late policy (never consumed)
  std::int64_t dropped_max_ns = 0;  ///< [ns] largest lateness seen of a dropped message
  LatenessHistogram lateness;       ///< [ns] of every performed event
};

/// The timing of one node in a paced run.
struct NodeTiming {
  std::string node;
  std::vector<FlowTiming> flows;  ///< outputs in declaration order, then inputs
  bool started = false;           ///< an event was performed
  /// [ns] wall time of the node's first event minus the epoch, and that event's lateness:
  /// the spread of first_lateness_ns over the processes of a run is its start skew.
  std::int64_t first_event_ns = 0, first_lateness_ns = 0;
  std::int64_t last_event_ns = 0;  ///< [ns] wall time of the last event minus the epoch
};

/// The timing of a paced run: every node's, with what they share.
struct TimingStats {
  double factor = 0;                   ///< 0: the run was not paced (then nothing else is filled)
  std::int64_t epoch_realtime_ns = 0;  ///< [ns since the Unix epoch] simulation time 0
  double late_threshold_s = 0;         ///< [s] on time / late boundary
  std::vector<NodeTiming> nodes;

  /// Sums over every node: outputs (`output` = true) or inputs.
  FlowTiming total(bool output) const;
  /// [ns] max - min of the nodes' first-event lateness (0 with fewer than two nodes).
  std::int64_t start_skew_ns() const;
  /// A few lines for people: totals of emitted and consumed messages (on time, late,
  /// dropped, lateness p50 / p99 / max), the start skew, then a line per flow and node.
  std::string summary() const;
  /// The same as JSON (the `timing.json` of a run): an object with "factor",
  /// "epoch_realtime_ns", "late_threshold_s", "start_skew_ns", "outputs", "inputs" and
  /// "nodes" (each with its "flows"); lateness figures in nanoseconds.
  std::string to_json() const;
};

}  // namespace dsaam
