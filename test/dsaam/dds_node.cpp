// SPDX-License-Identifier: MIT
// Test helper: runs one node of a topology file (synthetic workload) or of the planets over
// DDS in this process, and prints its result lines as `skyobs dsaam node` does for LCM:
//   dds_node NAME TOPOLOGY.yaml|planets [--stop T] [--queue N] --domain D
//            [--start-timeout S] [--peer-timeout S]
// Every process declares every node (so each sees the whole topology) and runs its own.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <deque>
#include <iostream>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/dds/dds_transport.hpp"

namespace {

int run(const std::string& name, const std::string& topology, dsaam::Time stop, std::size_t queue,
        const dsaam::dds::DdsOptions& options) {
  using namespace dsaam::apps;
  const bool planets = topology == "planets";
  TopologySpec spec;
  if (!planets) spec = load_topology(topology);
  std::deque<dsaam::Node> nodes;
  std::deque<SyntheticState> synthetic;
  std::deque<PlanetState> bodies;
  std::size_t me = static_cast<std::size_t>(-1);
  dsaam::TopologyBuilder builder;
  const std::size_t n = planets ? kBodies.size() : spec.nodes.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string node_name = planets ? body_name(kBodies[i]) : spec.nodes[i].name;
    nodes.emplace_back(node_name);
    if (planets)
      declare_planet_node(nodes.back(), kBodies[i], queue, bodies.emplace_back());
    else
      declare_synthetic_node(nodes.back(), spec, synthetic.emplace_back());
    nodes.back().declare(builder);
    if (node_name == name) me = i;
  }
  if (me == static_cast<std::size_t>(-1))
    throw std::runtime_error("no node '" + name + "' in " + topology);
  const dsaam::Topology topo = builder.build();
  dsaam::dds::DdsTransport transport(name, options);
  transport.connect(topo);
  dsaam::Node& node = nodes[me];
  node.attach(topo, transport, planets ? stop : spec.stop);
  const auto t0 = std::chrono::steady_clock::now();
  transport.run(node);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (planets) {
    const PlanetState& s = bodies[me];
    std::printf("planet_state %zu %" PRId64 " %a %a %a %a\n", me, s.t, s.pos.x, s.pos.y, s.vel.x,
                s.vel.y);
  } else {
    std::cout << node_line(node, synthetic[me]) << "\n";
  }
  const dsaam::dds::DdsStats st = transport.stats();
  std::printf("stats emitted=%" PRIu64 " queue_entries=%" PRIu64 " run_s=%.6f data_sent=%" PRIu64
              " credits_sent=%" PRIu64 " credits_received=%" PRIu64 " rejected=%" PRIu64
              " max_buffered=%" PRIu64 "\n",
              node.emitted(), node.queue_entries(), run_s, st.data_sent, st.credits_sent,
              st.credits_received, st.rejected, st.max_buffered);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"one DSAAM node over Cyclone DDS (test helper)", "dds_node"};
  std::string name, topology;
  dsaam::Time stop = 100000;
  std::size_t queue = 3;
  dsaam::dds::DdsOptions o;
  app.add_option("name", name, "node name")->required();
  app.add_option("topology", topology, "topology file, or the word planets")->required();
  app.add_option("--stop", stop, "[ticks] stop time (planets)")->check(CLI::PositiveNumber);
  app.add_option("--queue", queue, "sink buffer size (planets)")->check(CLI::PositiveNumber);
  app.add_option("--domain", o.domain, "DDS domain id")->required();
  app.add_option("--start-timeout", o.peer.start_timeout_s, "[s] wait for peers at start");
  app.add_option("--peer-timeout", o.peer.peer_timeout_s, "[s] a silent peer has died");
  app.add_option("--interface", o.interfaces, "network interface(s) (default lo)");
  app.add_option("--peer", o.peers, "discovery peer address(es) (default 127.0.0.1)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(name, topology, stop, queue, o);
  } catch (const std::exception& e) {
    std::cerr << "dds_node: " << e.what() << "\n";
    return 1;
  }
}
