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

RunStats System::run(const RunOptions& options, Transport* transport) {
  if (ran_) throw std::logic_error("a dsaam::System runs once");
  ran_ = true;
  const Topology topo = topology();
  inproc::InprocTransport inproc;
  Transport& tr = transport ? *transport : inproc;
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
  std::vector<std::unique_ptr<Tap>> taps;
  for (const auto& spec : taps_) {
    taps.push_back(std::make_unique<Tap>(spec.callback));
    std::vector<std::string> flows = spec.flows;
    if (flows.empty())
      for (const auto& f : topo.flows()) flows.push_back(f.name);
    for (const auto& flow : flows) {
      bool found = false;
      for (const auto& n : nodes_)
        if (n->publishes(flow)) {
          n->add_tap(flow, *taps.back());
          found = true;
        }
      if (!found) throw TopologyError("tap on flow '" + flow + "': no node publishes it");
    }
  }
  std::vector<Node*> nodes;
  for (const auto& n : nodes_) {
    n->attach(topo, tr, options.stop);
    nodes.push_back(n.get());
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    execute(nodes, options.executor, options.wait, options.cpus);
  } catch (...) {
    for (auto& t : taps) {
      try {
        t->finish();
      } catch (...) {
      }
    }
    throw;
  }
  const double sim_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& t : taps) t->finish();
  RunStats stats;
  stats.wall_s = sim_wall;
  for (Node* n : nodes) {
    stats.messages += n->emitted();
    stats.queue_entries += n->queue_entries();
  }
  return stats;
}

}  // namespace dsaam
