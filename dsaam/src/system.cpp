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
  std::vector<Node*> nodes;
  for (const auto& n : nodes_) {
    n->attach(topo, tr, options.stop);
    nodes.push_back(n.get());
  }
  const auto t0 = std::chrono::steady_clock::now();
  execute(nodes, options.executor, options.wait, options.cpus);
  RunStats stats;
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (Node* n : nodes) {
    stats.messages += n->emitted();
    stats.queue_entries += n->queue_entries();
  }
  return stats;
}

}  // namespace dsaam
