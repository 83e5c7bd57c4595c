// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/spsc_queue.hpp"
#include "dsaam/transport.hpp"

namespace dsaam {
class TransportRegistry;
}  // namespace dsaam

namespace dsaam::inproc {

/// Nodes in one process, any threads. Each (flow, sink) pair is a bounded lock-free SPSC
/// queue of the sink's buffer size; payloads are shared, never copied. A push notifies the
/// sink's signal, a pop notifies the source's, so a blocked node sleeps until its peer
/// acts. Works for one thread per node and for a single-threaded executor alike. On an
/// event flow, grants share the queues with messages and a sink's request is an atomic that
/// its source reads, with the source's signal notified.
class InprocTransport final : public Transport {
 public:
  void connect(const Topology& topology) override;
  std::unique_ptr<OutputPort> open_output(const FlowDesc& flow, Signal& signal) override;
  std::unique_ptr<InputPort> open_input(const FlowDesc& flow, std::size_t sink_index,
                                        Signal& signal) override;

  /// Shared state of one flow; public for the ports' sake.
  struct Channel {
    std::vector<std::unique_ptr<SpscQueue<Message>>> queues;  // one per sink
    std::vector<Signal*> sink_signals;
    Signal* source_signal = nullptr;
    /// Event flows: each sink's latest request (kTimeMax: none), written by the sink.
    std::unique_ptr<std::atomic<Time>[]> requests;
    std::atomic<std::uint64_t> request_epoch{0};  ///< +1 with every request
  };

 private:
  Channel& channel(const FlowDesc& flow);
  std::map<std::string, std::unique_ptr<Channel>> channels_;
};

/// Registers "inproc": every node of a system in one process (System::run).
void register_transport(TransportRegistry& registry);

}  // namespace dsaam::inproc
