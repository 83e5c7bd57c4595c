// SPDX-License-Identifier: MIT
#include "dsaam/system.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "dsaam/error.hpp"
#include "dsaam/inproc/inproc_transport.hpp"

namespace dsaam {

Node& System::add_node(const std::string& name, std::size_t default_queue) {
  for (const auto& n : nodes_)
    if (n->name() == name) throw TopologyError("two nodes are named '" + name + "'");
  nodes_.push_back(std::make_unique<Node>(name, default_queue));
  return *nodes_.back();
}

Node& System::node(const std::string& name) {
  for (const auto& n : nodes_)
    if (n->name() == name) return *n;
  throw std::out_of_range("no node '" + name + "' in the system");
}

void System::tap(std::vector<std::string> flows, TapCallback callback) {
  taps_.push_back({std::move(flows), std::move(callback)});
}

Topology System::topology() const {
  TopologyBuilder b;
  for (const auto& n : nodes_) n->declare(b);
  return b.build();
}

struct System::Running {
  Topology topology;
  inproc::InprocTransport inproc;
  std::vector<std::unique_ptr<Tap>> taps;
  std::vector<Node*> nodes;
  RunOptions options;
  RunControl control;
  std::unique_ptr<ThreadGroup> group;
  std::unique_ptr<Pacer> pacer;
  std::chrono::steady_clock::time_point t0;
  std::mutex stop_mu;  // request_stop()
  Time stopped_at = kTimeMax;
  bool stop_exact = true;
  std::atomic<bool> ended{false};
  std::thread stop_watch;  // RunOptions::stop_flag
  ~Running() {
    ended = true;
    if (stop_watch.joinable()) stop_watch.join();
  }
};

RunStats System::run(const RunOptions& options, Transport* transport) {
  for (const auto& n : nodes_)
    if (n->manual())
      throw TopologyError("node '" + n->name() +
                          "' has manual outputs (publish_manual): use System::start(), drive "
                          "it with next()/send(), then System::join()");
  start(options, transport);
  return join();
}

void System::start(const RunOptions& options, Transport* transport) {
  if (ran_) throw std::logic_error("a dsaam::System runs once");
  ran_ = true;
  running_ = std::make_shared<Running>();
  Running& r = *running_;
  r.options = options;
  r.topology = topology();
  const Topology& topo = r.topology;
  Transport& tr = transport ? *transport : r.inproc;
  tr.connect(topo);
  for (const auto& tt : typed_taps_) {
    const FlowDesc* f = nullptr;
    for (const auto& fd : topo.flows())
      if (fd.name == tt.flow) f = &fd;
    if (!f) throw TopologyError("tap on flow '" + tt.flow + "': no node publishes it");
    if (f->codec->type_name != tt.codec->type_name)
      throw TopologyError("tap on flow '" + tt.flow + "' expects type '" + tt.codec->type_name +
                          "' but the flow carries '" + f->codec->type_name + "'");
  }
  for (const auto& spec : taps_) {
    r.taps.push_back(std::make_unique<Tap>(spec.callback));
    std::vector<std::string> flows = spec.flows;
    if (flows.empty())
      for (const auto& f : topo.flows()) flows.push_back(f.name);
    for (const auto& flow : flows) {
      bool found = false;
      for (const auto& n : nodes_)
        if (n->publishes(flow)) {
          n->add_tap(flow, *r.taps.back());
          found = true;
        }
      if (!found) throw TopologyError("tap on flow '" + flow + "': no node publishes it");
    }
  }
  std::vector<Node*> automatic;
  for (const auto& n : nodes_) {
    n->attach(topo, tr, options.stop);
    r.nodes.push_back(n.get());
    if (n->manual()) {
      if (options.executor != Executor::kThreads)
        throw TopologyError("node '" + n->name() +
                            "' has manual outputs: it needs the threads executor");
      n->set_control(&r.control);
    } else {
      automatic.push_back(n.get());
    }
  }
  r.control.wait = options.wait;
  r.control.nodes = r.nodes;
  // Before the epoch is set: a paced run's wall time is then at least its simulation time
  // over the factor, however long this thread waits for a core in between.
  r.t0 = std::chrono::steady_clock::now();
  if (options.pacing.on()) {
    // The threads start well within a millisecond; an event due before would be late.
    const std::int64_t epoch = options.epoch_realtime_ns != 0 ? options.epoch_realtime_ns
                                                              : Pacer::realtime_now_ns() + 1000000;
    r.pacer = std::make_unique<Pacer>(options.pacing, epoch);
    for (Node* n : r.nodes) n->set_pacer(r.pacer.get());
  }
  if (options.executor == Executor::kThreads)
    r.group = std::make_unique<ThreadGroup>(automatic, r.control, options.cpus);
  if (options.stop_flag) {
    r.stop_watch = std::thread([this, &r] {
      while (!r.ended.load()) {
        if (r.options.stop_flag->load() != 0) {
          request_stop(r.options.stop_align, r.options.stop_margin, r.options.stop_phase);
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
}

Time System::request_stop(Time align, Time margin, Time phase) {
  if (!running_) throw std::logic_error("System::request_stop() without start()");
  Running& r = *running_;
  std::lock_guard<std::mutex> lock(r.stop_mu);
  if (r.stopped_at != kTimeMax) return r.stopped_at;
  if (align < 1) align = 1;
  Time base = 0;
  if (r.pacer) {  // simulation time now, by the steady clock the nodes pace on
    base = static_cast<Time>(
        std::chrono::duration<double, std::micro>(Pacer::Clock::now() - r.pacer->epoch()).count() *
        r.pacer->factor());
  } else {  // the furthest time reached
    for (const Node* n : r.nodes) base = std::max(base, n->reached());
  }
  Time t =
      base > kTimeMax - margin - 2 * align - phase ? kTimeMax - 2 * align - phase : base + margin;
  if (t < 1) t = 1;
  t = (t + align - 1) / align * align + phase;
  for (Node* n : r.nodes) n->request_stop(t);
  // Every node reads the request before its next event: one that has not reached t now
  // never will. One that has went past it before the request landed.
  if (!r.pacer)
    for (const Node* n : r.nodes)
      if (n->reached() >= t) r.stop_exact = false;
  r.stopped_at = t;
  return t;
}

RunStats System::join() {
  if (!running_) throw std::logic_error("System::join() without start()");
  Running& r = *running_;
  auto finish_taps = [&](bool quiet) {
    for (auto& t : r.taps) {
      try {
        t->finish();
      } catch (...) {
        if (!quiet) throw;
      }
    }
  };
  auto end_stop_watch = [&r] {
    r.ended = true;
    if (r.stop_watch.joinable()) r.stop_watch.join();
  };
  try {
    if (r.group)
      r.group->join();
    else
      execute(r.nodes, r.options.executor, r.options.wait, r.options.cpus);
    end_stop_watch();
    if (auto e = r.control.error()) std::rethrow_exception(e);
  } catch (...) {
    end_stop_watch();
    finish_taps(true);
    throw;
  }
  const double sim_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.t0).count();
  finish_taps(false);
  RunStats stats;
  stats.wall_s = sim_wall;
  {
    std::lock_guard<std::mutex> lock(r.stop_mu);
    stats.stopped_at = r.stopped_at;
    stats.stop_exact = r.stop_exact;
  }
  for (Node* n : r.nodes) {
    stats.messages += n->emitted();
    stats.queue_entries += n->queue_entries();
    stats.dropped += n->dropped();
  }
  if (r.pacer) {
    stats.timing.factor = r.pacer->factor();
    stats.timing.epoch_realtime_ns = r.pacer->epoch_realtime_ns();
    stats.timing.late_threshold_s = r.pacer->options().late_threshold_s;
    for (Node* n : r.nodes) stats.timing.nodes.push_back(n->timing());
  }
  return stats;
}

}  // namespace dsaam
