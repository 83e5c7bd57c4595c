// SPDX-License-Identifier: MIT
// Event flows (thesis 2.6.2): emission from callbacks, grants, requests and horizons. The
// rules are in node.hpp ("Event flows"); this file keeps them apart from the run loop.
#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "dsaam/node.hpp"

namespace dsaam {

void InputPort::request(Time) {
  throw std::logic_error("this transport does not carry event flows");
}

void Node::start_event_output(Output& o) {
  o.event = true;
  o.granted = o.next_t;  // the source emits nothing before the flow's start
  o.next_t = kTimeMax;   // never an event of its own: select() and lower_bound() skip it
  has_events_ = true;
}

void Node::start_event_input(Input& in) {
  in.event = true;
  in.horizon = in.next_t;  // the flow's start
  has_events_ = true;
}

void Node::stage_event(std::size_t index, std::shared_ptr<const void> payload) {
  Output& o = outputs_.at(index);
  if (!o.event)
    throw ContractError("node '" + name_ + "': emit on flow '" + o.flow +
                        "', which is not an event output (publish_event)");
  Time t;
  if (in_callback_)
    t = callback_t_;
  else if (due_ < outputs_.size())
    t = outputs_[due_].next_t;
  else
    throw ContractError("node '" + name_ + "': emit on flow '" + o.flow +
                        "' outside a callback of the node (an event message takes the "
                        "timestamp of the callback it is emitted from)");
  // Every grant was the timestamp of an event not yet performed, so a callback's time is
  // never below it: anything else is a bug of the time management.
  if (t < o.granted)
    throw std::logic_error("node '" + name_ + "' flow '" + o.flow + "': emission at " +
                           to_string_time(t) + " after a grant of " + to_string_time(o.granted));
  Message m;
  m.t = t;
  m.next = t;  // delta = 0: the next message is at >= t
  m.seq = o.seq++;
  m.payload = std::move(payload);
  o.entries.push_back(std::move(m));
  o.granted = t;
}

Time Node::lower_bound() const {
  // The timestamp of the next event the node can perform: no callback, hence no emission,
  // happens before it. Event inputs count with their front message or horizon.
  Time lb = kTimeMax;
  for (const Output& o : outputs_)
    if (o.next_t < stop_) lb = std::min(lb, o.next_t);
  for (const Input& i : inputs_)
    if (i.next_t < stop_) lb = std::min(lb, i.next_t);
  return lb;
}

void Node::refresh_event_inputs() {
  for (Input& in : inputs_) {
    if (!in.event) continue;
    for (;;) {
      const Message* m = in.port->front();
      if (m == nullptr) {
        in.next_t = in.horizon;
        break;
      }
      if (m->seq != in.seq || m->t < in.horizon) {
        std::ostringstream os;
        os << "node '" << name_ << "' event flow '" << in.flow << "': received entry #" << m->seq
           << " at " << to_string_time(m->t) << " but expected entry #" << in.seq << " at or after "
           << to_string_time(in.horizon) << " (a message was lost, duplicated or mis-stamped)";
        throw ContractError(os.str());
      }
      if (m->payload) {
        in.next_t = m->t;
        break;
      }
      in.horizon = m->t;  // a grant: no message before it
      ++in.seq;
      in.port->pop();
    }
  }
}

bool Node::consume_event(Input& in) {
  const Message* m = in.port->front();
  if (m == nullptr) return false;
  if (!m->payload || m->t != in.next_t) {
    // A grant, or a message later than the horizon select() went by, arrived meanwhile:
    // look again at every key before consuming anything.
    refresh_event_inputs();
    return true;
  }
  const Time t = m->t;
  try {
    const CallbackScope scope(*this, t);
    in.consume(*m);
  } catch (const std::exception& e) {
    throw NodeError("node '" + name_ + "': consumer of flow '" + in.flow + "' at " +
                    to_string_time(t) + " threw: " + e.what());
  }
  advance_to(t);
  in.horizon = t;
  ++in.seq;
  ++consumed_;
  in.port->pop();
  refresh_event_inputs();
  return true;
}

bool Node::serve_events(bool finishing) {
  // Entries a sink has no room for yet hold the node back only before an event at a later
  // timestamp: the node goes on at the same timestamp meanwhile, since the sink may need one
  // of those events first (a message at t of another of its flows that goes before the event
  // input at t), e.g. after more emissions in one callback than the sink's buffer holds.
  refresh_event_inputs();
  const Time lb = finishing ? kTimeMax : lower_bound();
  bool blocked = false;
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    Output& o = outputs_[k];
    if (!o.event) continue;
    // A grant when a sink asks for no more than the node can promise, and a last one of
    // kTimeMax at the end: a finished node answers no request.
    o.seen_epoch = o.port->request_epoch();  // before reading the requests
    const bool due = finishing ? o.granted < kTimeMax
                               : lb > o.granted && o.port->pending_request(o.granted) <= lb;
    if (due) {
      Message g;  // null payload: a grant
      g.t = lb;
      g.next = lb;
      g.seq = o.seq++;
      o.entries.push_back(std::move(g));
      o.granted = lb;
    }
    while (!o.entries.empty()) {
      const Message& m = o.entries.front();
      if (!o.port->try_send(m)) {
        if ((finishing || lb > m.t) && !blocked) {
          blocked_ = {Kind::kOutput, k};
          blocked = true;
        }
        break;
      }
      if (m.payload) {
        // Paced: its lateness is that of the callback it was emitted from, sent at once.
        if (pacer_) record(timing_.flows[k], m.t, pacer_->deadline(m.t), Clock::now());
        for (Tap* tap : o.taps) tap->push(&o.flow, m);
        ++emitted_;
        queue_entries_ += o.num_sinks;
      } else {
        ++grants_;
      }
      o.entries.pop_front();
    }
  }
  return !blocked;
}

void Node::request_events() {
  // The smallest key among the events the node could perform but for its event inputs'
  // horizons: (time, class, index) as select() orders them.
  Time bt = kTimeMax;
  int bc = 3;
  std::size_t bi = 0;
  auto better = [&](Time t, int c, std::size_t i) {
    if (t >= stop_) return;
    if (t < bt || (t == bt && (c < bc || (c == bc && i < bi)))) {
      bt = t;
      bc = c;
      bi = i;
    }
  };
  for (std::size_t k = 0; k < outputs_.size(); ++k) better(outputs_[k].next_t, outputs_[k].cls, k);
  for (std::size_t k = 0; k < inputs_.size(); ++k)
    if (!inputs_[k].event || inputs_[k].port->front() != nullptr) better(inputs_[k].next_t, 1, k);
  // What the sinks of this node's event outputs ask of it: it can grant that only once its
  // own event inputs reach it, so it passes the request on (a chain of event flows
  // advances on one request per link, not on the farthest need of its last node).
  // Only a request above this input's horizon is held back by it.
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    Input& in = inputs_[k];
    if (!in.event || in.port->front() != nullptr || in.horizon >= stop_) continue;
    // (g, 1, k) must be above the key (bt, bc, bi): g = bt if that key goes first at equal
    // timestamps, bt + 1 otherwise.
    Time own = stop_;
    if (bt < stop_) own = (bc < 1 || (bc == 1 && bi < k)) ? bt : bt + 1;
    Time forwarded = kTimeMax;
    for (Output& o : outputs_)
      if (o.event)
        forwarded = std::min(forwarded, o.port->pending_request(std::max(o.granted, in.horizon)));
    const Time need = std::min({own, forwarded, stop_});
    if (need <= in.horizon || need == in.requested) continue;
    in.port->request(need);
    in.requested = need;
    ++requests_;
  }
}

bool Node::events_due() {
  for (Output& o : outputs_) {
    if (!o.event) continue;
    if (!o.entries.empty() && o.port->writable()) return true;
    // A request made since the node last served: to answer, or to pass on.
    if (o.port->request_epoch() != o.seen_epoch) return true;
  }
  return false;
}

}  // namespace dsaam
