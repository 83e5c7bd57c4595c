// SPDX-License-Identifier: MIT
#include "dsaam/node.hpp"

#include <cinttypes>
#include <cstdio>
#include <exception>
#include <sstream>
#include <utility>

#include "dsaam/log.hpp"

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
  in.late = options.late;
  in.tolerance = options.late_tolerance;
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
  advance_to(0);
  attached_ = true;
}

Node::Event Node::select() const {
  Time t;
  int cls;
  return select(&t, &cls);
}

Node::Event Node::select(Time* best_t_out, int* best_cls_out) const {
  // Smallest (time, class, index); class 0 = prediction output, 1 = input, 2 = observation
  // output. Linear scans: nodes have a handful of flows, and this beats a heap there. An
  // input whose message a paced run skipped (missing) has no known timestamp: left out.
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
    if (i.missing || i.next_t >= stop_) continue;
    if (i.next_t < best_t || (i.next_t == best_t && 1 < best_cls)) {
      best = {Kind::kInput, k};
      best_t = i.next_t;
      best_cls = 1;
    }
  }
  *best_t_out = best_t;
  *best_cls_out = best_cls;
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
  advance_to(o.msg.t);
  last_cls_ = o.cls;
  o.next_t = o.msg.next;
  ++o.seq;
  ++emitted_;
  queue_entries_ += o.num_sinks;
  return true;
}

void Node::check_message(const Input& in, const Message& m) const {
  if (m.t != in.next_t || m.seq != in.seq || m.next <= m.t) {
    std::ostringstream os;
    os << "node '" << name_ << "' flow '" << in.flow << "': received message #" << m.seq << " with "
       << to_string_time(m.t) << ", next " << to_string_time(m.next) << ", but expected message #"
       << in.seq << " at " << to_string_time(in.next_t)
       << (m.next <= m.t ? " (its next timestamp does not move forward)"
                         : " (a message was lost, duplicated or mis-stamped)");
    throw ContractError(os.str());
  }
}

bool Node::consume(Input& in) {
  if (in.event) return consume_event(in);
  const Message* m = in.port->front();
  if (m == nullptr) return false;
  check_message(in, *m);
  try {
    const CallbackScope scope(*this, m->t);
    in.consume(*m);
  } catch (const std::exception& e) {
    throw NodeError("node '" + name_ + "': consumer of flow '" + in.flow + "' at " +
                    to_string_time(m->t) + " threw: " + e.what());
  }
  advance_to(m->t);
  last_cls_ = 1;
  in.next_t = m->next;
  ++in.seq;
  ++consumed_;
  in.port->pop();
  return true;
}

RunStatus Node::run() {
  if (!attached_) throw std::logic_error("node '" + name_ + "' run before attach");
  if (pacer_) return run_paced();
  for (;;) {
    apply_stop_request();  // before every event: a stop requested now takes effect at once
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

void Node::request_stop(Time t) {
  Time cur = stop_request_.load(std::memory_order_relaxed);
  while (t < cur && !stop_request_.compare_exchange_weak(cur, t, std::memory_order_release)) {
  }
  signal_.notify();
}

bool Node::apply_stop_request() {
  const Time r = stop_request_.load(std::memory_order_acquire);
  if (r >= stop_) return false;
  stop_ = r;
  return true;
}

bool Node::ready() {
  // A lowered stop time can finish the node: run() applies it.
  if (stop_request_.load(std::memory_order_relaxed) < stop_) return true;
  if (has_events_ && events_due()) return true;
  if (blocked_.clock) return Clock::now() >= wake_;
  switch (blocked_.kind) {
    case Kind::kOutput:
      return outputs_[blocked_.index].port->writable();
    case Kind::kInput:
      return inputs_[blocked_.index].port->front() != nullptr ||
             (wake_ != Clock::time_point::max() && Clock::now() >= wake_);
    case Kind::kNone:
      break;
  }
  return true;
}

std::string Node::blocked_on() const {
  switch (blocked_.kind) {
    case Kind::kOutput: {
      const Output& o = outputs_[blocked_.index];
      if (blocked_.clock)
        return "output '" + o.flow + "' at " + to_string_time(o.next_t) + " (its wall deadline)";
      return "output '" + o.flow + "' at " + to_string_time(o.next_t) + " (a sink buffer is full)";
    }
    case Kind::kInput: {
      const Input& i = inputs_[blocked_.index];
      if (blocked_.clock)
        return "input '" + i.flow + "' at " + to_string_time(i.next_t) + " (its wall deadline)";
      if (i.missing)
        return "input '" + i.flow + "' message #" + std::to_string(i.seq) + " after " +
               to_string_time(i.next_t) + " (skipped as late; awaited to be discarded)";
      return "input '" + i.flow + "' at " + to_string_time(i.next_t) + " (no message yet)";
    }
    case Kind::kNone:
      break;
  }
  return {};
}

// ---------------------------------------------------------------- pacing

void Node::set_late_policy(LatePolicy policy, std::chrono::microseconds tolerance) {
  if (tolerance.count() < 0)
    throw std::invalid_argument("node '" + name_ + "': late tolerance " +
                                std::to_string(tolerance.count()) + " us, expected >= 0");
  for (auto& in : inputs_) {
    in.late = policy;
    in.tolerance = tolerance;
  }
}

void Node::set_pacer(const Pacer* pacer) {
  pacer_ = pacer;
  timing_ = NodeTiming{};
  timing_.node = name_;
  wake_ = Clock::time_point::max();
  if (!pacer_) return;
  for (const auto& o : outputs_) {
    timing_.flows.emplace_back();
    timing_.flows.back().flow = o.flow;
    timing_.flows.back().output = true;
  }
  for (const auto& i : inputs_) {
    timing_.flows.emplace_back();
    timing_.flows.back().flow = i.flow;
  }
  const PacingOptions& po = pacer_->options();
  late_ns_ = static_cast<std::int64_t>(po.late_threshold_s * 1e9);
  behind_ns_ = static_cast<std::int64_t>(po.behind_threshold_s * 1e9);
  warn_period_ =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(po.warn_period_s));
  next_warning_ = Clock::time_point{};
  behind_ = 0;
}

void Node::record(FlowTiming& f, Time t, Clock::time_point deadline, Clock::time_point now) {
  const std::int64_t late = (now - deadline).count();
  f.lateness.add(late);
  ++(late > late_ns_ ? f.late : f.on_time);
  const std::int64_t since_epoch = (now - pacer_->epoch()).count();
  if (!timing_.started) {
    timing_.started = true;
    timing_.first_event_ns = since_epoch;
    timing_.first_lateness_ns = late;
  }
  timing_.last_event_ns = since_epoch;
  if (late <= behind_ns_) return;
  // A node that cannot keep up is named, not silently slow; at most once per period.
  ++behind_;
  if (now < next_warning_) return;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "dsaam: node '%s' is behind the wall clock: %s '%s' at t=%" PRId64
                " performed %.3f ms after its deadline (realtime factor %s; %" PRIu64
                " event(s) more than %.3f ms late since the last warning)",
                name_.c_str(), f.output ? "output" : "input", f.flow.c_str(), t, late * 1e-6,
                pacing_factor_text(pacer_->factor()).c_str(), behind_, behind_ns_ * 1e-6);
  log_line(buf);
  behind_ = 0;
  next_warning_ = now + warn_period_;
}

bool Node::passed(const Input& in) const {
  // The node performed an event after the key (in.next_t, 1): consuming that message now
  // would break the order of consumption (thesis 2.3, rules 1-3).
  if (last_cls_ < 0) return false;
  return in.next_t < time_ || (in.next_t == time_ && last_cls_ == 2);
}

void Node::skip(Input& in, std::size_t index, Clock::time_point now, Clock::time_point deadline,
                const char* how) {
  FlowTiming& f = timing_.flows[outputs_.size() + index];
  const std::int64_t late = (now - deadline).count();
  const bool first = f.dropped == 0;
  ++f.dropped;
  ++dropped_;
  f.dropped_max_ns = std::max(f.dropped_max_ns, late);
  if (!first) return;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "dsaam: node '%s' input '%s': message #%" PRIu64 " at t=%" PRId64
                " %s %.3f ms after its deadline (tolerance %.3f ms): skipped (drop_late; "
                "further drops on this flow are counted and summarised at the end)",
                name_.c_str(), in.flow.c_str(), in.seq, in.next_t, how, late * 1e-6,
                static_cast<double>(in.tolerance.count()) * 1e-6);
  log_line(buf);
}

void Node::discard_arrivals(Clock::time_point now) {
  for (auto& in : inputs_) {
    if (!in.missing) continue;
    const Message* m = in.port->front();
    if (m == nullptr) continue;
    check_message(in, *m);
    FlowTiming& f = timing_.flows[outputs_.size() + static_cast<std::size_t>(&in - inputs_.data())];
    f.dropped_max_ns = std::max(f.dropped_max_ns, (now - pacer_->deadline(m->t)).count());
    in.next_t = m->next;
    ++in.seq;
    in.missing = false;
    --missing_;
    in.port->pop();
  }
}

void Node::summarise_drops() {
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    const FlowTiming& f = timing_.flows[outputs_.size() + k];
    if (f.dropped == 0) continue;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "dsaam: node '%s' input '%s': %" PRIu64
                  " message(s) skipped as late (drop_late, tolerance %.3f ms), the latest "
                  "seen %.3f ms after its deadline; %" PRIu64 " consumed",
                  name_.c_str(), inputs_[k].flow.c_str(), f.dropped,
                  static_cast<double>(inputs_[k].tolerance.count()) * 1e-6, f.dropped_max_ns * 1e-6,
                  f.on_time + f.late);
    log_line(buf);
  }
}

Node::Event Node::select_paced(Clock::time_point now, Clock::time_point* wake) const {
  // The events of known timestamps, as select() orders them; missing inputs are left out.
  Time best_t;
  int best_cls;
  const Event best = select(&best_t, &best_cls);
  // A missing input may still bring, in time, a message to consume before `best`: one of
  // timestamp < best_t (<= best_t before an observation output, or an input declared
  // later). It holds `best` back until all of those are past their deadline + tolerance.
  // Once the node has nothing else to do, it holds the end until every message before the
  // stop time is past it, then until its skipped message arrives, to be discarded.
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    const Input& i = inputs_[k];
    if (!i.missing) continue;
    if (best.kind == Kind::kNone) {
      const Clock::time_point until =
          stop_ == kTimeMax ? Clock::time_point::max() : pacer_->deadline(stop_ - 1) + i.tolerance;
      *wake = now < until ? until : Clock::time_point::max();
      return {Kind::kInput, k};
    }
    const bool same_time = best_cls == 2 || (best_cls == 1 && k < best.index);
    const Clock::time_point until = pacer_->deadline(same_time ? best_t : best_t - 1) + i.tolerance;
    if (now < until) {
      *wake = until;
      return {Kind::kInput, k};
    }
  }
  return best;
}

RunStatus Node::run_paced() {
  // The clock is read for every event that may be early, and at least every kReread events
  // of a node behind the clock: a reading costs as much as a cheap event, and a node that
  // is behind measures its lateness to within the time of those few events.
  constexpr int kReread = 8;
  Clock::time_point now = Clock::now();
  int reads = 0;
  for (;; ++reads) {
    // Read before every event: a stop requested while this loop runs takes effect at once.
    apply_stop_request();
    if (reads == kReread) {
      now = Clock::now();
      reads = 0;
    }
    if (missing_ > 0) discard_arrivals(now);
    // Event outputs: what the last callback emitted leaves now, and grants as in run(). A
    // grant promises nothing about the wall clock, so it may leave ahead of it: each of the
    // sink's events still waits for its own deadline.
    if (has_events_ && !serve_events(false)) {
      wake_ = Clock::time_point::max();
      return RunStatus::kBlocked;
    }
    Clock::time_point wake = Clock::time_point::max();
    Event e = select_paced(now, &wake);
    if (e.kind == Kind::kNone) {
      if (has_events_ && !serve_events(true)) {
        wake_ = Clock::time_point::max();
        return RunStatus::kBlocked;
      }
      if (!finished_) summarise_drops();
      finished_ = true;
      blocked_ = {};
      wake_ = Clock::time_point::max();
      return RunStatus::kFinished;
    }
    if (e.kind == Kind::kInput && inputs_[e.index].missing) {
      blocked_ = e;
      wake_ = wake;
      return RunStatus::kBlocked;
    }
    if (e.kind == Kind::kOutput && !outputs_[e.index].produce && !outputs_[e.index].pending) {
      due_ = e.index;  // a manual output: built now, emitted at its deadline
      blocked_ = {};
      return RunStatus::kOutputDue;
    }
    const Time t = e.kind == Kind::kOutput ? outputs_[e.index].next_t : inputs_[e.index].next_t;
    const Clock::time_point deadline = pacer_->deadline(t);
    if (now < deadline) now = Clock::now();
    if (now < deadline) {
      e.clock = true;
      blocked_ = e;
      wake_ = deadline;
      if (has_events_) request_events();  // as run() does whenever it blocks
      return RunStatus::kBlocked;
    }
    if (e.kind == Kind::kOutput) {
      Output& o = outputs_[e.index];
      if (!emit(o)) {
        blocked_ = e;
        wake_ = Clock::time_point::max();
        if (has_events_) request_events();
        return RunStatus::kBlocked;
      }
      record(timing_.flows[e.index], t, deadline, now);
      continue;
    }
    Input& in = inputs_[e.index];
    if (in.event) {
      // An event input blocks whatever its policy: a message of it is not known to come
      // before it arrives, so none can be late. At its horizon's deadline the node takes a
      // message or a grant that arrived, or asks its source for one (request_events).
      const std::uint64_t consumed = consumed_;
      if (consume(in)) {
        if (consumed_ > consumed)
          record(timing_.flows[outputs_.size() + e.index], t, deadline, now);
        continue;
      }
      blocked_ = e;
      wake_ = Clock::time_point::max();
      request_events();
      return RunStatus::kBlocked;
    }
    const bool drops = in.late == LatePolicy::kDropLate;
    if (in.port->front() != nullptr) {
      if (drops && passed(in)) {
        const Message* m = in.port->front();
        check_message(in, *m);
        skip(in, e.index, now, deadline, "came");
        in.next_t = m->next;
        ++in.seq;
        in.port->pop();
        continue;
      }
      consume(in);
      record(timing_.flows[outputs_.size() + e.index], t, deadline, now);
      continue;
    }
    if (drops && (passed(in) || now >= deadline + in.tolerance)) {
      skip(in, e.index, now, deadline, "not there");
      in.missing = true;
      ++missing_;
      continue;
    }
    blocked_ = e;
    wake_ = drops ? deadline + in.tolerance : Clock::time_point::max();
    return RunStatus::kBlocked;
  }
}

}  // namespace dsaam
