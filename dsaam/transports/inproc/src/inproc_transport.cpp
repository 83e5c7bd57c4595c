// SPDX-License-Identifier: MIT
#include "dsaam/inproc/inproc_transport.hpp"

#include <algorithm>
#include <stdexcept>

#include "dsaam/transport_registry.hpp"

namespace dsaam::inproc {
namespace {

class InprocOutput final : public OutputPort {
 public:
  explicit InprocOutput(InprocTransport::Channel& ch)
      : ch_(ch), delivered_(ch.queues.size(), false) {}

  bool try_send(const Message& m) override {
    // Thesis 2.4.2.2: the emission serves each sink of the flow once (alpha set), in any
    // order as buffer space appears; it ends when every sink is served.
    for (std::size_t k = 0; k < ch_.queues.size(); ++k) {
      if (delivered_[k]) continue;
      if (!ch_.queues[k]->try_push(m)) continue;
      delivered_[k] = true;
      ++num_delivered_;
      ch_.sink_signals[k]->notify();
    }
    if (num_delivered_ < ch_.queues.size()) return false;
    delivered_.assign(delivered_.size(), false);
    num_delivered_ = 0;
    return true;
  }

  bool writable() override {
    for (std::size_t k = 0; k < ch_.queues.size(); ++k)
      if (!delivered_[k] && !ch_.queues[k]->full()) return true;
    return false;
  }

  Time pending_request(Time granted) override {
    Time r = kTimeMax;
    if (!ch_.requests) return r;
    for (std::size_t k = 0; k < ch_.queues.size(); ++k) {
      const Time q = ch_.requests[k].load(std::memory_order_acquire);
      if (q > granted) r = std::min(r, q);
    }
    return r;
  }

  std::uint64_t request_epoch() override {
    return ch_.request_epoch.load(std::memory_order_acquire);
  }

 private:
  InprocTransport::Channel& ch_;
  std::vector<bool> delivered_;
  std::size_t num_delivered_ = 0;
};

class InprocInput final : public InputPort {
 public:
  InprocInput(InprocTransport::Channel& ch, std::size_t k) : ch_(ch), q_(*ch.queues[k]), k_(k) {}
  const Message* front() override { return q_.front(); }
  void pop() override {
    q_.pop();
    ch_.source_signal->notify();
  }
  void request(Time t) override {
    if (!ch_.requests) throw std::logic_error("inproc transport: request on a flow of no events");
    ch_.requests[k_].store(t, std::memory_order_release);
    ch_.request_epoch.fetch_add(1, std::memory_order_acq_rel);
    ch_.source_signal->notify();
  }

 private:
  InprocTransport::Channel& ch_;
  SpscQueue<Message>& q_;
  std::size_t k_;
};

}  // namespace

void InprocTransport::connect(const Topology& topology) {
  for (const auto& f : topology.flows()) {
    auto ch = std::make_unique<Channel>();
    for (const auto& s : f.sinks)
      ch->queues.push_back(std::make_unique<SpscQueue<Message>>(s.queue));
    ch->sink_signals.assign(f.sinks.size(), nullptr);
    if (f.type == FlowType::kEvent) {
      ch->requests = std::make_unique<std::atomic<Time>[]>(f.sinks.size());
      for (std::size_t k = 0; k < f.sinks.size(); ++k) ch->requests[k].store(kTimeMax);
    }
    channels_[f.name] = std::move(ch);
  }
}

InprocTransport::Channel& InprocTransport::channel(const FlowDesc& flow) {
  auto it = channels_.find(flow.name);
  if (it == channels_.end())
    throw std::logic_error("inproc transport: flow '" + flow.name + "' was not connected");
  return *it->second;
}

std::unique_ptr<OutputPort> InprocTransport::open_output(const FlowDesc& flow, Signal& signal) {
  Channel& ch = channel(flow);
  ch.source_signal = &signal;
  return std::make_unique<InprocOutput>(ch);
}

std::unique_ptr<InputPort> InprocTransport::open_input(const FlowDesc& flow, std::size_t sink_index,
                                                       Signal& signal) {
  Channel& ch = channel(flow);
  ch.sink_signals.at(sink_index) = &signal;
  return std::make_unique<InprocInput>(ch, sink_index);
}

void register_transport(TransportRegistry& registry) {
  TransportEntry e;
  e.name = "inproc";
  registry.add(std::move(e));
}

}  // namespace dsaam::inproc
