// SPDX-License-Identifier: MIT
#include "dsaam/topology.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "dsaam/error.hpp"

namespace dsaam {

namespace {

// A directed circuit of flows whose emission at t may depend on the consumption of inputs at
// t itself, as "nodes -(flow)-> ..." (empty if none): observation flows only, or with
// `events` event flows too.
//
// Why event flows count. An event message at t is emitted from a callback at t, so its
// source grants "no message before g" only with g = the timestamp of its next event: a sink
// that must know there is nothing at t (to consume an input after it at t, or to emit an
// observation at t) needs g > t, which its source gives only once it is past t itself.
// Along a circuit of event and observation flows every node thus waits for its
// predecessor to pass t, and all of them stay at t: a deadlock as soon as their next
// events meet at one timestamp (spin_event_cycle_deadlocks, spin_event_obs_cycle_deadlocks).
// A prediction flow at t needs only what came before t, which breaks the wait (the proof of
// thesis 2.4.3 then holds along the circuit: spin_event_loop_ok, spin_event_chain_ok).
std::string inclusive_circuit(const Topology& topo, const std::vector<std::string>& nodes,
                              bool events) {
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> edges;
  for (const auto& f : topo.flows())
    if (f.type == FlowType::kObservation || (events && f.type == FlowType::kEvent))
      for (const auto& s : f.sinks) edges[f.source].push_back({s.node, f.name});
  std::map<std::string, int> color;                        // 0 new, 1 on stack, 2 done
  std::vector<std::pair<std::string, std::string>> stack;  // (node, flow taken into it)
  std::string cycle;
  std::function<bool(const std::string&)> dfs = [&](const std::string& n) {
    color[n] = 1;
    for (const auto& edge : edges[n]) {
      const std::string& to = edge.first;  // (no structured binding: lambdas capture it below)
      stack.push_back(edge);
      if (color[to] == 1) {
        auto first =
            std::find_if(stack.begin(), stack.end(), [&](const auto& e) { return e.first == to; });
        cycle = to;
        for (auto e = std::next(first); e != stack.end(); ++e)
          cycle += " -(" + e->second + ")-> " + e->first;
        return true;
      }
      if (color[to] == 0 && dfs(to)) return true;
      stack.pop_back();
    }
    color[n] = 2;
    return false;
  };
  for (const auto& n : nodes) {
    if (color[n] != 0) continue;
    stack.assign(1, {n, ""});
    if (dfs(n)) return cycle;
  }
  return {};
}

}  // namespace

const FlowDesc& Topology::flow(const std::string& flow) const {
  for (const auto& f : flows_)
    if (f.name == flow) return f;
  throw std::out_of_range("no flow '" + flow + "' in the topology");
}

std::size_t Topology::node_index(const std::string& node) const {
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i] == node) return i;
  throw std::out_of_range("no node '" + node + "' in the topology");
}

void TopologyBuilder::add_node(const std::string& node) {
  nodes_.push_back(node);
}

void TopologyBuilder::add_output(const std::string& node, const std::string& flow, Time start,
                                 FlowType type, const Codec* codec,
                                 const std::vector<std::string>& declared_sinks) {
  outs_.push_back({node, flow, start, type, codec, declared_sinks});
}

void TopologyBuilder::add_input(const std::string& node, const std::string& flow, std::size_t queue,
                                const Codec* codec) {
  ins_.push_back({node, flow, queue, codec});
}

Topology TopologyBuilder::build() const {
  std::vector<std::string> problems;
  std::set<std::string> node_set;
  for (const auto& n : nodes_)
    if (!node_set.insert(n).second) problems.push_back("two nodes are named '" + n + "'");

  Topology topo;
  topo.nodes_ = nodes_;
  std::map<std::string, std::size_t> flow_index;
  for (const Out& o : outs_) {
    auto [it, fresh] = flow_index.emplace(o.flow, topo.flows_.size());
    if (!fresh) {
      problems.push_back("flow '" + o.flow + "' is published by both '" +
                         topo.flows_[it->second].source + "' and '" + o.node +
                         "' (a flow has one source)");
      continue;
    }
    FlowDesc f;
    f.name = o.flow;
    f.source = o.node;
    f.start = o.start;
    f.type = o.type;
    f.codec = o.codec;
    topo.flows_.push_back(std::move(f));
  }

  // Sinks in node declaration order, so every transport sees the same order.
  std::vector<const In*> ins;
  for (const In& i : ins_) ins.push_back(&i);
  std::stable_sort(ins.begin(), ins.end(), [&](const In* a, const In* b) {
    auto pos = [&](const std::string& n) {
      return std::find(nodes_.begin(), nodes_.end(), n) - nodes_.begin();
    };
    return pos(a->node) < pos(b->node);
  });
  for (const In* i : ins) {
    auto it = flow_index.find(i->flow);
    if (it == flow_index.end()) {
      problems.push_back("node '" + i->node + "' subscribes to flow '" + i->flow +
                         "' but no node publishes it (an input needs a source)");
      continue;
    }
    FlowDesc& f = topo.flows_[it->second];
    if (f.source == i->node) {
      problems.push_back("node '" + i->node + "' subscribes to its own flow '" + i->flow +
                         "' (self loop: a node does not send messages to itself)");
      continue;
    }
    if (i->queue == 0)
      problems.push_back("node '" + i->node + "' input '" + i->flow + "': queue size must be >= 1");
    if (f.codec && i->codec &&
        (f.codec->type_name != i->codec->type_name ||
         f.codec->fingerprint != i->codec->fingerprint))
      problems.push_back("flow '" + i->flow + "': '" + f.source + "' publishes type '" +
                         f.codec->type_name + "' but '" + i->node + "' subscribes with '" +
                         i->codec->type_name + "'");
    f.sinks.push_back({i->node, i->queue});
  }

  for (const Out& o : outs_) {
    if (o.declared_sinks.empty()) continue;
    auto it = flow_index.find(o.flow);
    if (it == flow_index.end() || topo.flows_[it->second].source != o.node) continue;
    const FlowDesc& f = topo.flows_[it->second];
    std::set<std::string> actual, declared(o.declared_sinks.begin(), o.declared_sinks.end());
    for (const auto& s : f.sinks) actual.insert(s.node);
    for (const auto& d : declared)
      if (!actual.count(d))
        problems.push_back("flow '" + o.flow + "' declares sink '" + d + "' but " +
                           (node_set.count(d) ? "node '" + d + "' does not subscribe to it"
                                              : "there is no node '" + d + "'"));
    for (const auto& a : actual)
      if (!declared.count(a))
        problems.push_back("node '" + a + "' subscribes to flow '" + o.flow +
                           "' but is not among its declared sinks");
  }

  // A directed cycle of observation flows deadlocks (thesis 2.6.2), and so does one of
  // event and observation flows (see inclusive_circuit()).
  std::string cycle = inclusive_circuit(topo, nodes_, false);
  if (!cycle.empty())
    problems.push_back("directed cycle of observation flows: " + cycle +
                       " (it would deadlock; make one of them a prediction flow)");
  else if (!(cycle = inclusive_circuit(topo, nodes_, true)).empty())
    problems.push_back("directed circuit of event and observation flows: " + cycle +
                       " (it would deadlock: each node waits for the next to pass its own time; "
                       "make one of them a prediction flow)");

  for (const auto& f : topo.flows_)
    if (!node_set.count(f.source))
      problems.push_back("flow '" + f.name + "' has source '" + f.source + "' that is not a node");

  if (!problems.empty()) {
    std::string what = "malformed DSAAM topology:";
    for (const auto& p : problems) what += "\n  - " + p;
    throw TopologyError(what);
  }
  return topo;
}

}  // namespace dsaam
