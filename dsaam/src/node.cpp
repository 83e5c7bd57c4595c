// SPDX-License-Identifier: MIT
#include "dsaam/node.hpp"

#include <exception>
#include <sstream>
#include <utility>

namespace dsaam {

std::string to_string_time(Time t) {
  return t == kTimeMax ? std::string("t=end") : "t=" + std::to_string(t);
}

const char* to_string(FlowType type) {
  switch (type) {
    case FlowType::kPrediction:
      return "pred";
    case FlowType::kObservation:
      return "obs";
    case FlowType::kEvent:
      break;
  }
  return "event";
}

Node::Node(std::string name, std::size_t default_queue)
    : name_(std::move(name)), default_queue_(default_queue) {
  if (name_.empty()) throw TopologyError("a node needs a non-empty name");
  if (default_queue_ == 0)
    throw TopologyError("node '" + name_ + "': default queue size must be >= 1, got 0");
}

void Node::add_output(const std::string& flow, const Codec& codec, OutputOptions options,
                      ProduceFn produce) {
  if (attached_) throw TopologyError("node '" + name_ + "': publish('" + flow + "') after attach");
  for (const auto& o : outputs_)
    if (o.flow == flow)
      throw TopologyError("node '" + name_ + "' publishes flow '" + flow + "' twice");
  Output out;
  out.flow = flow;
  out.codec = &codec;
  out.cls = options.type == FlowType::kPrediction ? 0 : 2;
  out.next_t = options.start;
  if (options.type == FlowType::kEvent) start_event_output(out);
  out.options = std::move(options);
  out.produce = std::move(produce);
  outputs_.push_back(std::move(out));
}

void Node::add_input(const std::string& flow, const Codec& codec, InputOptions options,
                     ConsumeFn consume) {
  if (attached_)
    throw TopologyError("node '" + name_ + "': subscribe('" + flow + "') after attach");
  for (const auto& i : inputs_)
    if (i.flow == flow)
      throw TopologyError("node '" + name_ + "' subscribes to flow '" + flow + "' twice");
  Input in;
  in.flow = flow;
  in.codec = &codec;
  in.queue = options.queue == 0 ? default_queue_ : options.queue;
  in.consume = std::move(consume);
  inputs_.push_back(std::move(in));
}

void Node::add_tap(const std::string& flow, Tap& tap) {
  for (auto& o : outputs_)
    if (o.flow == flow) {
      o.taps.push_back(&tap);
      return;
    }
  throw TopologyError("node '" + name_ + "' does not publish flow '" + flow + "' to tap");
}

bool Node::publishes(const std::string& flow) const {
  for (const auto& o : outputs_)
    if (o.flow == flow) return true;
  return false;
}

void Node::declare(TopologyBuilder& builder) const {
  builder.add_node(name_);
  for (const auto& o : outputs_)
    builder.add_output(name_, o.flow, o.options.start, o.options.type, o.codec, o.options.sinks);
  for (const auto& i : inputs_) builder.add_input(name_, i.flow, i.queue, i.codec);
}

void Node::attach(const Topology& topology, Transport& transport, Time stop) {
  if (attached_) throw std::logic_error("node '" + name_ + "' attached twice");
  stop_ = stop;
  for (auto& o : outputs_) {
    const FlowDesc& f = topology.flow(o.flow);
    o.num_sinks = f.sinks.size();
    o.port = transport.open_output(f, signal_);
  }
  for (auto& i : inputs_) {
    const FlowDesc& f = topology.flow(i.flow);
    i.next_t = f.start;
    if (f.type == FlowType::kEvent) start_event_input(i);
    std::size_t k = 0;
    while (k < f.sinks.size() && f.sinks[k].node != name_) ++k;
    if (k == f.sinks.size())
      throw std::logic_error("topology has no sink '" + name_ + "' on flow '" + i.flow + "'");
    i.port = transport.open_input(f, k, signal_);
  }
  time_ = 0;
  attached_ = true;
}

Node::Event Node::select() const {
  // Smallest (time, class, index); class 0 = prediction output, 1 = input, 2 = observation
  // output. Linear scans: nodes have a handful of flows, and this beats a heap there.
  Event best;
  Time best_t = kTimeMax;
  int best_cls = 3;
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    const Output& o = outputs_[k];
    if (o.next_t >= stop_) continue;  // events at or after the stop time never happen
    if (o.next_t < best_t || (o.next_t == best_t && o.cls < best_cls)) {
      best = {Kind::kOutput, k};
      best_t = o.next_t;
      best_cls = o.cls;
    }
  }
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    const Input& i = inputs_[k];
    if (i.next_t >= stop_) continue;
    if (i.next_t < best_t || (i.next_t == best_t && 1 < best_cls)) {
      best = {Kind::kInput, k};
      best_t = i.next_t;
      best_cls = 1;
    }
  }
  return best;
}

bool Node::emit(Output& o) {
  if (!o.pending) {
    const Time t = o.next_t;
    std::shared_ptr<const void> payload;
    Time next;
    try {
      const CallbackScope scope(*this, t);
      next = o.produce(t, payload);
    } catch (const std::exception& e) {
      throw NodeError("node '" + name_ + "': producer of flow '" + o.flow + "' at " +
                      to_string_time(t) + " threw: " + e.what());
    }
    if (next <= t)
      throw ContractError("node '" + name_ + "' flow '" + o.flow + "': next timestamp " +
                          std::to_string(next) + " is not after the message's " +
                          to_string_time(t) + " (thesis 2.3: a flow's period is > 0)");
    o.msg.t = t;
    o.msg.next = next;
    o.msg.seq = o.seq;
    o.msg.payload = std::move(payload);
    o.pending = true;
  }
  if (!o.port->try_send(o.msg)) return false;
  for (Tap* tap : o.taps) tap->push(&o.flow, o.msg);
  o.pending = false;
  o.msg.payload.reset();
  time_ = o.msg.t;
  o.next_t = o.msg.next;
  ++o.seq;
  ++emitted_;
  queue_entries_ += o.num_sinks;
  return true;
}

bool Node::consume(Input& in) {
  if (in.event) return consume_event(in);
  const Message* m = in.port->front();
  if (m == nullptr) return false;
  if (m->t != in.next_t || m->seq != in.seq || m->next <= m->t) {
    std::ostringstream os;
    os << "node '" << name_ << "' flow '" << in.flow << "': received message #" << m->seq
       << " with " << to_string_time(m->t) << ", next " << to_string_time(m->next)
       << ", but expected message #" << in.seq << " at " << to_string_time(in.next_t)
       << (m->next <= m->t ? " (its next timestamp does not move forward)"
                           : " (a message was lost, duplicated or mis-stamped)");
    throw ContractError(os.str());
  }
  try {
    const CallbackScope scope(*this, m->t);
    in.consume(*m);
  } catch (const std::exception& e) {
    throw NodeError("node '" + name_ + "': consumer of flow '" + in.flow + "' at " +
                    to_string_time(m->t) + " threw: " + e.what());
  }
  time_ = m->t;
  in.next_t = m->next;
  ++in.seq;
  ++consumed_;
  in.port->pop();
  return true;
}

RunStatus Node::run() {
  if (!attached_) throw std::logic_error("node '" + name_ + "' run before attach");
  for (;;) {
    if (has_events_ && !serve_events(false)) return RunStatus::kBlocked;
    const Event e = select();
    if (e.kind == Kind::kNone) {
      if (has_events_ && !serve_events(true)) return RunStatus::kBlocked;
      finished_ = true;
      blocked_ = {};
      return RunStatus::kFinished;
    }
    if (e.kind == Kind::kOutput && !outputs_[e.index].produce && !outputs_[e.index].pending) {
      due_ = e.index;  // a manual output: the node's own loop builds the message
      blocked_ = {};
      return RunStatus::kOutputDue;
    }
    const bool done = e.kind == Kind::kOutput ? emit(outputs_[e.index]) : consume(inputs_[e.index]);
    if (!done) {
      blocked_ = e;
      if (has_events_) request_events();
      return RunStatus::kBlocked;
    }
  }
}

bool Node::manual() const {
  for (const auto& o : outputs_)
    if (!o.produce && !o.event) return true;
  return false;
}

void Node::stage(std::size_t index, std::shared_ptr<const void> payload, Time next) {
  Output& o = outputs_.at(index);
  if (due_ != index) {
    std::string why = due_ < outputs_.size() ? "the output due is '" + outputs_[due_].flow +
                                                   "' at " + to_string_time(outputs_[due_].next_t)
                                             : std::string("no output is due (call next() first)");
    throw ContractError("node '" + name_ + "': send on flow '" + o.flow + "' at " +
                        to_string_time(o.next_t) + " but " + why);
  }
  if (next <= o.next_t)
    throw ContractError("node '" + name_ + "' flow '" + o.flow + "': next timestamp " +
                        std::to_string(next) + " is not after the message's " +
                        to_string_time(o.next_t) + " (thesis 2.3: a flow's period is > 0)");
  o.msg.t = o.next_t;
  o.msg.next = next;
  o.msg.seq = o.seq;
  o.msg.payload = std::move(payload);
  o.pending = true;
  due_ = static_cast<std::size_t>(-1);
}

bool Node::ready() {
  if (has_events_ && events_due()) return true;
  switch (blocked_.kind) {
    case Kind::kOutput:
      return outputs_[blocked_.index].port->writable();
    case Kind::kInput:
      return inputs_[blocked_.index].port->front() != nullptr;
    case Kind::kNone:
      break;
  }
  return true;
}

std::string Node::blocked_on() const {
  switch (blocked_.kind) {
    case Kind::kOutput: {
      const Output& o = outputs_[blocked_.index];
      return "output '" + o.flow + "' at " + to_string_time(o.next_t) + " (a sink buffer is full)";
    }
    case Kind::kInput: {
      const Input& i = inputs_[blocked_.index];
      return "input '" + i.flow + "' at " + to_string_time(i.next_t) + " (no message yet)";
    }
    case Kind::kNone:
      break;
  }
  return {};
}

}  // namespace dsaam
