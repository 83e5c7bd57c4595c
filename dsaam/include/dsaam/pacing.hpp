// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "dsaam/time.hpp"

namespace dsaam {

/// Real-time mode (thesis 2.6.2, future work): how a run relates simulation time to wall time.
///
/// Off (factor 0, the default), nodes go as fast as the slowest one allows. With a factor
/// f > 0, no node performs an event (emits an output, consumes an input) of timestamp t
/// before its wall deadline `epoch + t / f` ([us] of simulation time, so f = 1 is real time,
/// 0.5 half speed, 4 four times faster). Pacing only delays events: every callback sees the
/// timestamps and data it sees unpaced, so a paced run in which nothing is dropped gives the
/// same bits as an unpaced one.
struct PacingOptions {
  double factor = 0.0;  ///< [-] simulation time per wall time; 0: off
  /// [s] an event performed more than this after its deadline counts as late (else on time).
  double late_threshold_s = 1e-3;
  /// [s] a node whose events are this late is named in a warning on stderr...
  double behind_threshold_s = 10e-3;
  /// [s] ... at most once per this much wall time.
  double warn_period_s = 1.0;
  /// [s] one node per process: the epoch (simulation time 0) is this long after the moment the
  /// last process is ready, so that every process hears it before it comes. A System in one
  /// process starts its epoch 1 ms after System::start() (the time to start its threads).
  double start_margin_s = 0.25;

  bool on() const { return factor > 0; }
};

/// "--realtime FACTOR" as a number > 0. @throws std::invalid_argument naming `option` and
/// the value otherwise (not a number, <= 0, infinite).
double parse_pacing_factor(const std::string& text, const std::string& option = "--realtime");

/// "1", "0.5", "off": a factor as the options and the logs write it.
std::string pacing_factor_text(double factor);

/// What an input does with a message that is not there when the node needs it.
enum class LatePolicy {
  /// Wait for it (lockstep): nothing is ever lost, the run is repeatable bit for bit.
  kBlock,
  /// In a paced run, a message not there at its deadline plus the input's tolerance is
  /// skipped: counted, logged once per flow, discarded when it arrives; the node goes on.
  /// Without pacing there are no deadlines and the input blocks.
  kDropLate,
};

/// "block" or "drop_late". @throws std::invalid_argument naming `option` and the value.
LatePolicy parse_late_policy(const std::string& text, const std::string& option = "--late-policy");
const char* to_string(LatePolicy policy);

/// The wall clock of a paced run: its epoch and the deadline of each timestamp. Agreed on
/// CLOCK_REALTIME (system_clock, the clock hosts share), paced on CLOCK_MONOTONIC
/// (steady_clock, which no clock adjustment moves during the run): the epoch is converted
/// once, at construction.
class Pacer {
 public:
  using Clock = std::chrono::steady_clock;
  /// @param epoch_realtime_ns [ns since the Unix epoch, system_clock] wall time of t = 0.
  /// @pre options.on()
  Pacer(const PacingOptions& options, std::int64_t epoch_realtime_ns);

  const PacingOptions& options() const { return options_; }
  double factor() const { return options_.factor; }
  std::int64_t epoch_realtime_ns() const { return epoch_realtime_ns_; }
  Clock::time_point epoch() const { return epoch_; }

  /// The wall deadline of timestamp `t`: epoch + t / factor.
  Clock::time_point deadline(Time t) const;
  /// Sleeps until `until`, precisely: a timed sleep to shortly before it (kSpin), then a
  /// busy spin. The spin does not yield: on a machine busy with other work a yield gives the
  /// core away for a whole time slice (milliseconds), while a thread waking from a sleep
  /// is scheduled promptly.
  static void sleep_until(Clock::time_point until);
  /// How long before a deadline a waiting thread stops sleeping and spins: a little more
  /// than the usual wake-up latency of a timed sleep.
  static constexpr std::chrono::microseconds kSpin{60};

  /// [ns since the Unix epoch] system_clock now.
  static std::int64_t realtime_now_ns();

 private:
  PacingOptions options_;
  std::int64_t epoch_realtime_ns_;
  Clock::time_point epoch_;
  double ns_per_tick_;  // [ns of wall time per us of simulation time]
};

}  // namespace dsaam
