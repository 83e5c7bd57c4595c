// SPDX-License-Identifier: MIT
#include "dsaam/peer_runtime.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "dsaam/identity.hpp"
#include "dsaam/log.hpp"

namespace dsaam {

namespace {

constexpr int kMaxLoggedRejects = 5;  // per flow and reason

// The run note of a presence's reason text (see PeerTransport, "Identity and synchronous
// start"): who the node is besides its topology, how it paces, when it proposes to start.
constexpr const char* kRunNote = "dsaam-run ";

struct RunNote {
  std::uint64_t config = 0, build = 0;
  double factor = 0;
  std::int64_t epoch_ns = 0;
};

// An empty reason is a note of zeros: a peer that tells no identity and does not pace.
bool read_run_note(const std::string& reason, RunNote* note) {
  if (reason.empty()) return true;
  if (reason.rfind(kRunNote, 0) != 0) return false;
  return std::sscanf(reason.c_str() + std::char_traits<char>::length(kRunNote),
                     "config=%" SCNx64 " build=%" SCNx64 " factor=%la epoch_ns=%" SCNd64,
                     &note->config, &note->build, &note->factor, &note->epoch_ns) == 4;
}

std::string hex(std::uint64_t id) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, id);
  return buf;
}

// How long before a deadline a paced node stops sleeping in the medium and spins: media
// wait in whole milliseconds at worst, and one may return a little after its timeout.
constexpr std::chrono::microseconds kPollSpin{300};

}  // namespace

// ---------------------------------------------------------------- windows and buffers

bool PeerOutput::open() const {
  for (std::size_t s = 0; s < consumed.size(); ++s)
    if (sent >= consumed[s] + queue[s]) return false;
  return true;
}

std::size_t PeerOutput::sink(const std::string& node) const {
  std::size_t s = 0;
  while (s < flow->sinks.size() && flow->sinks[s].node != node) ++s;
  return s;
}

PeerInput::PeerInput(const FlowDesc& f, std::size_t i, std::int64_t q, std::uint64_t source)
    : flow(&f),
      index(i),
      queue(q),
      source_id(source),
      expected_t(f.start),
      slots_(static_cast<std::size_t>(q)),
      held_(static_cast<std::size_t>(q), false) {}

PeerInput::Placed PeerInput::place(Message m) {
  const auto seq = static_cast<std::int64_t>(m.seq);
  if (seq < received) return Placed::kDuplicate;
  if (seq >= consumed + queue) return Placed::kBeyond;
  const std::size_t k = slot(seq);
  if (held_[k]) return Placed::kDuplicate;
  slots_[k] = std::move(m);
  held_[k] = true;
  ++ahead_;
  return Placed::kHeld;
}

bool PeerInput::advance(std::string* breach) {
  bool progressed = false;
  const bool event = flow->type == FlowType::kEvent;
  while (received < consumed + queue && held_[slot(received)]) {
    const std::size_t k = slot(received);
    if (event ? slots_[k].t < expected_t : slots_[k].t != expected_t) {
      if (breach)
        *breach = "message #" + std::to_string(received) + " has t=" + std::to_string(slots_[k].t) +
                  " but the flow's next timestamp is t=" + std::to_string(expected_t) +
                  " (time contract)";
      slots_[k] = Message{};
      held_[k] = false;
      --ahead_;
      break;
    }
    expected_t = slots_[k].next;
    ++received;
    --ahead_;
    progressed = true;
  }
  return progressed;
}

const Message* PeerInput::front() const {
  return consumed < received ? &slots_[slot(consumed)] : nullptr;
}

void PeerInput::pop() {
  const std::size_t k = slot(consumed);
  slots_[k] = Message{};
  held_[k] = false;
  ++consumed;
}

bool PeerInput::credit_due(CreditPolicy policy) const {
  if (consumed <= credited) return false;
  switch (policy) {
    case CreditPolicy::kEveryMessage:
      return true;
    case CreditPolicy::kHalfBuffer:
      return received - credited >= queue || 2 * (consumed - credited) >= queue;
    case CreditPolicy::kWhenBlocked:
      break;
  }
  return received - credited >= queue;
}

// ---------------------------------------------------------------- ports

class PeerOutputPort final : public OutputPort {
 public:
  PeerOutputPort(PeerTransport& t, PeerOutput& o) : t_(t), o_(o) {}
  bool try_send(const Message& m) override { return t_.try_send(o_, m); }
  bool writable() override {
    if (!o_.open()) t_.refresh(o_);
    return o_.open();
  }
  Time pending_request(Time granted) override {
    Time r = kTimeMax;
    for (const Time q : o_.requests)
      if (q > granted) r = std::min(r, q);
    return r;
  }
  std::uint64_t request_epoch() override {
    t_.refresh(o_);  // media read on demand take the credits that carry requests now
    return o_.request_epoch;
  }

 private:
  PeerTransport& t_;
  PeerOutput& o_;
};

class PeerInputPort final : public InputPort {
 public:
  PeerInputPort(PeerTransport& t, PeerInput& in) : t_(t), in_(in) {}
  const Message* front() override {
    if (in_.front() == nullptr) t_.refresh(in_);
    return in_.front();
  }
  void pop() override {
    in_.pop();
    if (in_.credit_due(t_.medium_.credits)) t_.send_credit(in_);
  }
  void request(Time t) override {
    if (in_.flow->type != FlowType::kEvent)
      throw std::logic_error("request on flow '" + in_.flow->name + "', not an event flow");
    in_.request = t;
    t_.send_credit(in_);
  }

 private:
  PeerTransport& t_;
  PeerInput& in_;
};

bool PeerTransport::try_send(PeerOutput& out, const Message& m) {
  if (!out.open()) {
    refresh(out);
    if (!out.open()) return false;
  }
  if (static_cast<std::int64_t>(m.seq) != out.sent)
    throw std::logic_error(medium_.name + " transport: flow '" + out.flow->name + "' sends #" +
                           std::to_string(m.seq) + " after #" + std::to_string(out.sent - 1));
  send(out, m);
  ++out.sent;
  ++data_sent_;
  return true;
}

// ---------------------------------------------------------------- set-up

PeerTransport::PeerTransport(std::string node, PeerOptions options, PeerMedium medium)
    : node_(std::move(node)),
      options_(options),
      medium_(std::move(medium)),
      node_id_(hash_name(node_)),
      phase_(medium_.matches ? PeerPhase::kWaiting : PeerPhase::kMatched) {
  const PeerOptions& o = options_;
  if (!(o.start_timeout_s > 0) || !(o.peer_timeout_s > 0) || !(o.hello_period_s > 0) ||
      o.hello_period_s >= o.peer_timeout_s)
    throw std::invalid_argument(medium_.name + " transport of node '" + node_ +
                                "': timeouts must be > 0 and the hello period below the peer "
                                "timeout (start " +
                                seconds(o.start_timeout_s) + " s, peer " +
                                seconds(o.peer_timeout_s) + " s, hello " +
                                seconds(o.hello_period_s) + " s)");
}

PeerTransport::~PeerTransport() {
  stop_presence();
}

void PeerTransport::stop_presence() {
  {
    std::lock_guard<std::mutex> lock(presence_mu_);
    stop_ = true;
  }
  presence_cv_.notify_all();
  if (presence_thread_.joinable()) presence_thread_.join();
}

void PeerTransport::connect(const Topology& topology) {
  topology_ = dsaam::topology_id(topology);
  std::vector<std::string> peers;
  for (const FlowDesc& f : topology.flows()) {
    if (f.source == node_) {
      PeerOutput o;
      o.flow = &f;
      for (const SinkDesc& k : f.sinks) {
        o.consumed.push_back(0);
        o.queue.push_back(static_cast<std::int64_t>(k.queue));
        o.requests.push_back(kTimeMax);
        peers.push_back(k.node);
      }
      outputs_.emplace(f.name, std::move(o));
    }
    for (const SinkDesc& k : f.sinks) {
      if (k.node != node_) continue;
      inputs_.emplace(f.name,
                      PeerInput(f, 0, static_cast<std::int64_t>(k.queue), hash_name(f.source)));
      peers.push_back(f.source);
      source_peers_.push_back(f.source);
    }
  }
  std::size_t i = 0;
  for (auto& [name, o] : outputs_) o.index = i++;
  i = 0;
  for (auto& [name, in] : inputs_) in.index = i++;
  std::sort(source_peers_.begin(), source_peers_.end());
  source_peers_.erase(std::unique(source_peers_.begin(), source_peers_.end()), source_peers_.end());
  // A paced run starts together: every node of the topology takes part in the barrier.
  if (options_.pacing.on())
    for (const auto& n : topology.nodes())
      if (n != node_) peers.push_back(n);
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& p : peers) peers_[p];
  }
  if (phase_ == PeerPhase::kMatched) mark_ready();
  open_channels(topology);
  presence_thread_ = std::thread([this] { presence_loop(); });
}

std::unique_ptr<OutputPort> PeerTransport::open_output(const FlowDesc& flow, Signal& signal) {
  auto it = outputs_.find(flow.name);
  if (it == outputs_.end())
    throw std::logic_error("node '" + node_ + "' is not the source of flow '" + flow.name + "'");
  signal_ = &signal;
  return std::make_unique<PeerOutputPort>(*this, it->second);
}

std::unique_ptr<InputPort> PeerTransport::open_input(const FlowDesc& flow, std::size_t,
                                                     Signal& signal) {
  auto it = inputs_.find(flow.name);
  if (it == inputs_.end())
    throw std::logic_error("node '" + node_ + "' is not a sink of flow '" + flow.name + "'");
  signal_ = &signal;
  return std::make_unique<PeerInputPort>(*this, it->second);
}

PeerOutput* PeerTransport::output(const std::string& flow) {
  auto it = outputs_.find(flow);
  return it == outputs_.end() ? nullptr : &it->second;
}

std::vector<std::string> PeerTransport::peers() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> names;
  for (const auto& [name, p] : peers_) names.push_back(name);
  return names;
}

std::vector<std::string> PeerTransport::sink_nodes() const {
  std::vector<std::string> names;
  for (const auto& [name, o] : outputs_)
    for (const SinkDesc& k : o.flow->sinks) names.push_back(k.node);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

// ---------------------------------------------------------------- the medium's defaults

void PeerTransport::service(Clock::time_point, Clock::duration) {}

bool PeerTransport::matched(std::string* missing) {
  if (missing) missing->clear();
  return true;
}

std::string PeerTransport::unmatched_error(const std::string& missing,
                                           const std::string& within) const {
  return missing + " did not match " + within;
}

bool PeerTransport::delivered_all() {
  for (const auto& [name, o] : outputs_)
    for (const std::int64_t c : o.consumed)
      if (c < o.sent) return false;
  return true;
}

void PeerTransport::refresh(PeerOutput&) {}
void PeerTransport::refresh(PeerInput&) {}
void PeerTransport::farewell(PeerPhase) {}
void PeerTransport::tick() {}
void PeerTransport::check_medium() {}

PeerTransport::Clock::duration PeerTransport::tick_period() const {
  return std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.hello_period_s));
}

// ---------------------------------------------------------------- what media report

void PeerTransport::on_presence(const std::string& node, std::uint64_t topology, PeerPhase phase,
                                const std::string& reason) {
  bool failed = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = peers_.find(node);
    if (it == peers_.end()) return;  // another node of the system, or another system
    RunNote note;
    const bool readable = phase == PeerPhase::kAborted || read_run_note(reason, &note);
    const std::string peer = "node '" + node_ + "': peer '" + node + "' ";
    if (topology != topology_) {
      if (error_.empty())
        error_ = peer + "runs a different topology (started from another file or version?)";
    } else if (phase == PeerPhase::kAborted) {
      if (error_.empty()) error_ = peer + "aborted: " + reason;
    } else if (!readable || note.build != options_.identity.build) {
      if (error_.empty())
        error_ = peer + "was built from other sources (build " +
                 (readable ? hex(note.build) : "'" + reason + "', unreadable") + "; this node's " +
                 hex(options_.identity.build) +
                 (options_.identity.build_text.empty() ? "" : ", " + options_.identity.build_text) +
                 "): every process of a run must run the same build";
    } else if (note.config != options_.identity.config) {
      if (error_.empty())
        error_ = peer + "was started from another configuration (" + hex(note.config) +
                 "; this node's " + hex(options_.identity.config) +
                 "): every process of a run must be given the same mission file and options";
    } else if (note.factor != options_.pacing.factor) {
      if (error_.empty())
        error_ = peer + "paces at realtime factor " + pacing_factor_text(note.factor) +
                 " but this node at " + pacing_factor_text(options_.pacing.factor) +
                 ": every process of a run must pace alike (--realtime)";
    } else {
      Peer& p = it->second;
      p.seen = true;
      p.phase = std::max(p.phase, phase);
      p.last_heard = Clock::now();
      if (note.epoch_ns != 0 && p.epoch_ns == 0) p.epoch_ns = note.epoch_ns;
    }
    failed = !error_.empty();
  }
  if (failed) notify();
}

bool PeerTransport::admit(const PeerInput& in, std::uint64_t topology, std::uint64_t source_id) {
  if (topology != topology_) {
    reject(in.flow->name, medium_.other_topology);
    return false;
  }
  if (source_id != in.source_id) {
    reject(in.flow->name, medium_.unknown_source + " (not node '" + in.flow->source + "')");
    return false;
  }
  return true;
}

bool PeerTransport::deliver(PeerInput& in, Time t, Time next, std::uint64_t seq,
                            const std::uint8_t* payload, std::size_t size) {
  const std::string msg = "message #" + std::to_string(seq);
  const bool event = in.flow->type == FlowType::kEvent;
  std::string why;
  if (static_cast<std::int64_t>(seq) != in.received)
    why = msg + " where #" + std::to_string(in.received) + " was due (lost or duplicated)";
  else if (event && (t < in.expected_t || next < t))
    why = msg + " has t=" + std::to_string(t) + ", next=" + std::to_string(next) +
          " but the event flow was granted up to t=" + std::to_string(in.expected_t) +
          " (time contract)";
  else if (!event && (t != in.expected_t || next <= t))
    why = msg + " has t=" + std::to_string(t) + ", next=" + std::to_string(next) +
          " but the flow's next timestamp is t=" + std::to_string(in.expected_t) +
          " (time contract)";
  else if (in.received >= in.consumed + in.queue)
    why = msg + " is beyond the sink's buffer (consumed " + std::to_string(in.consumed) +
          ", queue " + std::to_string(in.queue) + "): the source ignored " + medium_.credit_word;
  Message m;
  if (why.empty() && !(event && size == 0)) {  // an event flow's empty payload: a grant
    std::string error;
    m.payload = in.flow->codec->decode(payload, size, &error);
    if (!m.payload) why = msg + " does not decode as " + in.flow->codec->type_name + ": " + error;
  }
  if (!why.empty()) {
    ++rejected_;
    fail("node '" + node_ + "': flow '" + in.flow->name + "' from '" + in.flow->source +
         "': " + why);
    return false;
  }
  m.t = t;
  m.next = next;
  m.seq = seq;
  in.place(std::move(m));
  in.advance(nullptr);
  const auto buffered = static_cast<std::uint64_t>(in.received - in.consumed);
  for (std::uint64_t seen = max_buffered_.load(); buffered > seen;)
    if (max_buffered_.compare_exchange_weak(seen, buffered)) break;
  if (in.credit_due(medium_.credits)) send_credit(in);
  return true;
}

void PeerTransport::on_request(PeerOutput& out, std::size_t sink, Time request) {
  if (out.flow->type != FlowType::kEvent || sink >= out.requests.size()) return;
  if (out.requests[sink] == request) return;
  out.requests[sink] = request;
  ++out.request_epoch;
  notify();
}

void PeerTransport::reject(const std::string& flow, const std::string& why) {
  ++rejected_;
  std::lock_guard<std::mutex> lock(mu_);
  // One reason per text up to its first number, so that each message's own numbers do not
  // make every rejection a new reason.
  const int n = ++reject_logged_[flow + ": " + why.substr(0, why.find_first_of("0123456789"))];
  if (n <= kMaxLoggedRejects)
    log_line("dsaam[" + medium_.name + "] node " + node_ + ": rejected " + medium_.sample +
             " on '" + flow + "': " + why +
             (n == kMaxLoggedRejects ? " (further such rejections not logged)" : ""));
}

void PeerTransport::fail(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (error_.empty()) error_ = what;
  }
  notify();
}

void PeerTransport::notify() {
  if (Signal* s = signal_.load()) s->notify();
}

void PeerTransport::check() {
  check_medium();
  std::lock_guard<std::mutex> lock(mu_);
  if (!error_.empty()) throw std::runtime_error(error_);
}

// ---------------------------------------------------------------- presence and liveness

std::string PeerTransport::list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s;
}

std::string PeerTransport::seconds(double s) {
  return std::to_string(s).substr(0, 4);
}

std::int64_t PeerTransport::epoch_proposal() const {
  const std::int64_t ready = ready_ns_.load();
  return ready == 0 ? 0 : ready + static_cast<std::int64_t>(options_.pacing.start_margin_s * 1e9);
}

std::string PeerTransport::run_note() const {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "%sconfig=%016" PRIx64 " build=%016" PRIx64 " factor=%a epoch_ns=%" PRId64,
                kRunNote, options_.identity.config, options_.identity.build, options_.pacing.factor,
                options_.pacing.on() ? epoch_proposal() : 0);
  return buf;
}

TimingStats PeerTransport::timing(const Node& node) const {
  TimingStats t;
  if (!pacer_) return t;
  t.factor = pacer_->factor();
  t.epoch_realtime_ns = pacer_->epoch_realtime_ns();
  t.late_threshold_s = pacer_->options().late_threshold_s;
  t.nodes.push_back(node.timing());
  return t;
}

void PeerTransport::mark_ready() {
  std::int64_t none = 0;
  ready_ns_.compare_exchange_strong(none, Pacer::realtime_now_ns());
}

void PeerTransport::announce_now() {
  const PeerPhase phase = phase_.load();
  std::string reason;
  if (phase == PeerPhase::kAborted) {
    std::lock_guard<std::mutex> lock(mu_);
    reason = reason_;
  } else {
    reason = run_note();
  }
  announce(phase, time_.load(), reason);
}

void PeerTransport::presence_loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.hello_period_s));
  const auto tick = std::min(period, tick_period());
  std::unique_lock<std::mutex> lock(presence_mu_);
  for (;;) {
    lock.unlock();
    announce_now();
    lock.lock();
    const auto until = Clock::now() + period;
    do {
      if (presence_cv_.wait_until(lock, std::min(until, Clock::now() + tick),
                                  [this] { return stop_; }))
        return;
      this->tick();
    } while (Clock::now() < until);
  }
}

void PeerTransport::check_peers(Clock::time_point now) {
  // Called right after the medium delivered what arrived, so that a busy node does not
  // mistake its own backlog for a peer's silence.
  const auto timeout = std::chrono::duration<double>(options_.peer_timeout_s);
  std::vector<std::string> dead;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [name, p] : peers_)
      if (p.seen && p.phase < PeerPhase::kDone && now - p.last_heard > timeout)
        dead.push_back(name);
  }
  if (!dead.empty())
    fail("node '" + node_ + "': no word from node " + list(dead) + " for " +
         seconds(options_.peer_timeout_s) + " s (it stopped or died)");
}

bool PeerTransport::sources_done() {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& p : source_peers_)
    if (peers_[p].phase < PeerPhase::kDone) return false;
  return true;
}

// ---------------------------------------------------------------- the run

void PeerTransport::say_goodbye() {
  announce_now();
  const Clock::duration repeat =
      medium_.goodbye_repeat.count() > 0 ? medium_.goodbye_repeat : medium_.goodbye;
  const auto until = Clock::now() + medium_.goodbye;
  auto next = Clock::now() + repeat;
  try {
    for (auto now = Clock::now(); now < until; now = Clock::now()) {
      if (now >= next) {
        announce_now();
        next += repeat;
      }
      poll(std::min(until, next) - now, [] { return false; });
    }
  } catch (const std::exception&) {
    // The run has ended: what arrives now no longer matters.
  }
}

void PeerTransport::barrier(Clock::time_point t0) {
  const auto timeout = std::chrono::duration<double>(options_.start_timeout_s);
  for (;;) {
    check();
    std::string unmatched;
    if (phase_ == PeerPhase::kWaiting && matched(&unmatched)) {
      mark_ready();
      phase_ = PeerPhase::kMatched;
      announce_now();
    }
    const bool paced = options_.pacing.on();
    std::vector<std::string> absent, waiting;
    std::int64_t epoch = epoch_proposal();
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& [name, p] : peers_) {
        if (!p.seen)
          absent.push_back(name);
        else if (p.phase < PeerPhase::kMatched || (paced && p.epoch_ns == 0))
          waiting.push_back(name);
        epoch = std::max(epoch, p.epoch_ns);
      }
    }
    if (phase_ == PeerPhase::kMatched && absent.empty() && waiting.empty()) {
      // Every node's proposal heard: the same maximum everywhere (see the class comment).
      if (paced) epoch_ns_ = epoch;
      return;
    }
    if (Clock::now() - t0 > timeout) {
      const std::string within = "within " + seconds(options_.start_timeout_s) + " s";
      std::string why = "node '" + node_ + "': ";
      if (!absent.empty())
        why += "node " + list(absent) + " did not appear " + within + medium_.absent_where;
      else if (!waiting.empty())
        why += "node " + list(waiting) + " appeared but " + medium_.unmatched_peer + " " + within;
      else
        why += unmatched_error(unmatched, within);
      throw std::runtime_error(why);
    }
    poll(medium_.barrier_slice, [] { return false; });
  }
}

void PeerTransport::run(Node& node) {
  signal_ = &node.signal();
  const auto never = [] { return false; };
  const auto ready = [&node] { return node.ready(); };
  try {
    barrier(Clock::now());
    if (options_.pacing.on()) {
      pacer_ = std::make_unique<Pacer>(options_.pacing, epoch_ns_);
      node.set_pacer(pacer_.get());
    }
    phase_ = PeerPhase::kRunning;
    announce_now();
    {
      // Peers heard during the barrier count as heard now: the liveness clock starts here.
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [name, p] : peers_) p.last_heard = Clock::now();
    }
    for (;;) {
      check();
      if (node.run() == RunStatus::kFinished) break;
      time_ = node.time();
      auto idle_since = Clock::now();
      service(idle_since, {});  // credits out before we wait
      poll({}, ready);
      while (!node.ready()) {
        check();
        // A paced node waits in the medium to shortly before its deadline (media wait in
        // whole milliseconds), then sleeps precisely to it: what arrives meanwhile waits
        // in the medium. Waiting for a late message (drop_late), it polls the medium.
        Clock::duration slice = medium_.wait_slice;
        if (const auto wake = node.wake_time(); wake != Clock::time_point::max()) {
          const auto left =
              std::chrono::floor<std::chrono::milliseconds>(wake - Clock::now() - kPollSpin);
          if (left.count() <= 0 && node.waits_for_clock()) {
            Pacer::sleep_until(wake);
            continue;
          }
          slice = std::max(Clock::duration::zero(), std::min(slice, Clock::duration(left)));
        }
        poll(slice, ready);
        if (slice == Clock::duration::zero()) std::this_thread::sleep_for(kPollSpin / 6);
        const auto now = Clock::now();
        check_peers(now);
        // Waiting for a deadline is not waiting for a peer: no repeat or NACK is due.
        if (node.waits_for_clock()) idle_since = now;
        service(now, now - idle_since);
      }
    }
    time_ = node.time();
    if (medium_.final_credits)
      for (auto& [name, in] : inputs_)
        if (in.consumed > in.credited) send_credit(in);
    const auto linger_since = Clock::now();
    for (;;) {
      check();
      const bool delivered = delivered_all();
      if (delivered && phase_ != PeerPhase::kDone) {
        phase_ = PeerPhase::kDone;
        announce_now();
      }
      if (delivered && sources_done()) break;
      poll(medium_.wait_slice, never);
      const auto now = Clock::now();
      check_peers(now);
      service(now, now - linger_since);
    }
    phase_ = PeerPhase::kDone;
    say_goodbye();
    farewell(PeerPhase::kDone);
  } catch (const std::exception& e) {
    std::string why = e.what();
    const std::string blocked = node.blocked_on();
    if (!blocked.empty()) why += "; node '" + node_ + "' was waiting for " + blocked;
    {
      std::lock_guard<std::mutex> lock(mu_);
      reason_ = why;
    }
    phase_ = PeerPhase::kAborted;
    say_goodbye();
    farewell(PeerPhase::kAborted);
    throw std::runtime_error(why);
  }
}

}  // namespace dsaam
