// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "dsaam/message.hpp"
#include "dsaam/topology.hpp"

namespace skyobs::mission {

/// One event of a mission's LCM log: the flow's channel, the message's simulation time
/// [us] as the event timestamp, and the datagram exactly as the DSAAM LCM transport sends
/// it (LCM encoding of the payload, then dsaam.header_t), so lcm-logplayer replays a
/// recorded mission as live LCM traffic and lcm-spy decodes every flow.
struct LogEvent {
  std::int64_t utime = 0;
  std::string channel;
  std::uint64_t seq = 0;  ///< the message's index on its flow (also in the header)
  std::vector<std::uint8_t> data;
};

/// The recorder (docs/architecture.md, passive taps): a passive tap's callback that encodes every
/// message of the flows of `topology`. Its log is in a canonical order, (utime, flow declaration
/// index, seq), so that it is byte-identical for a seed whatever the transport, the thread
/// scheduling or the number of processes that recorded its parts.
class FlowRecorder {
 public:
  explicit FlowRecorder(const dsaam::Topology& topology);

  /// Encodes `m` of `flow`. Thread-safe. @throws std::out_of_range for an unknown flow.
  void record(const std::string& flow, const dsaam::Message& m);
  /// The events recorded so far, in canonical order (leaves the recorder empty).
  std::vector<LogEvent> take_sorted();
  /// The events recorded so far stamped before `t`, in canonical order, removed from the
  /// recorder: when no event before `t` can come any more, what a log may be written up to.
  std::vector<LogEvent> take_sorted_before(dsaam::Time t);

 private:
  const dsaam::Topology& topology_;
  std::uint64_t topology_id_;
  std::map<std::string, std::size_t> flow_index_;
  std::mutex mu_;
  std::vector<LogEvent> events_;
};

/// Sorts events into the canonical order of `topology` (see FlowRecorder).
/// @throws std::invalid_argument for a channel that is not a flow of the topology.
void sort_canonically(const dsaam::Topology& topology, std::vector<LogEvent>& events);

/// Writes an LCM event log (lcm-logplayer's format); event numbers count from 0. Through
/// `path.tmp` and a rename: a log that could not be written whole (a full disk) is not
/// left behind looking complete.
/// @throws std::runtime_error naming the path and why if it cannot be written.
void write_lcm_log(const std::string& path, const std::vector<LogEvent>& events);

/// An LCM event log written as it goes (what write_lcm_log() writes, event by event), for a
/// run whose log must survive its end: flush() puts what was written on disk.
class LcmLogWriter {
 public:
  /// @throws std::runtime_error naming the path if it cannot be created.
  explicit LcmLogWriter(const std::string& path);
  ~LcmLogWriter();
  LcmLogWriter(const LcmLogWriter&) = delete;
  LcmLogWriter& operator=(const LcmLogWriter&) = delete;
  /// @throws std::runtime_error naming the path and the event if it cannot be written.
  void write(const LogEvent& e);
  /// Hands what is buffered to the system. @throws std::runtime_error naming the path and
  /// why (e.g. "No space left on device") if it cannot: the log on disk is then partial.
  void flush();
  std::int64_t events() const { return num_; }

 private:
  std::string path_;
  void* log_;  // lcm_eventlog_t
  std::int64_t num_ = 0;
};
/// Reads an LCM event log. The seq of each event is read from its DSAAM header.
/// @throws std::runtime_error naming the path and the event if it cannot be read, or an
/// event is too short to hold a DSAAM header.
std::vector<LogEvent> read_lcm_log(const std::string& path);

}  // namespace skyobs::mission
