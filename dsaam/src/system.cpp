// SPDX-License-Identifier: MIT
#include "dsaam/system.hpp"

#include <chrono>
#include <stdexcept>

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
  if (options.pacing.on()) {
    // The threads start well within a millisecond; an event due before would be late.
    const std::int64_t epoch = options.epoch_realtime_ns != 0 ? options.epoch_realtime_ns
                                                              : Pacer::realtime_now_ns() + 1000000;
    r.pacer = std::make_unique<Pacer>(options.pacing, epoch);
    for (Node* n : r.nodes) n->set_pacer(r.pacer.get());
  }
  r.t0 = std::chrono::steady_clock::now();
  if (options.executor == Executor::kThreads)
    r.group = std::make_unique<ThreadGroup>(automatic, r.control, options.cpus);
}

Time System::request_stop(Time align, Time margin) {
  if (!running_) throw std::logic_error("System::request_stop() without start()");
  Running& r = *running_;
  if (!r.pacer) throw std::logic_error("System::request_stop(): the run is not paced");
  if (align < 1) align = 1;
  // Simulation time now, by the steady clock the nodes pace on.
  const double now_us =
      std::chrono::duration<double, std::micro>(Pacer::Clock::now() - r.pacer->epoch()).count() *
      r.pacer->factor();
  Time t = static_cast<Time>(now_us) + margin;
  if (t < 1) t = 1;
  t = (t + align - 1) / align * align;
  for (Node* n : r.nodes) n->request_stop(t);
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
  try {
    if (r.group)
      r.group->join();
    else
      execute(r.nodes, r.options.executor, r.options.wait, r.options.cpus);
    if (auto e = r.control.error()) std::rethrow_exception(e);
  } catch (...) {
    finish_taps(true);
    throw;
  }
  const double sim_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.t0).count();
  finish_taps(false);
  RunStats stats;
  stats.wall_s = sim_wall;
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
