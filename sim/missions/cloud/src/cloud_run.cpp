// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/cloud_run.hpp"

#include <chrono>
#include <deque>
#include <stdexcept>

#include "dsaam/system.hpp"
#include "dsaam/tap.hpp"

namespace skyobs::mission {
namespace {

constexpr const char* kProgressFlow = "planner/plan0";

}  // namespace

dsaam::Topology cloud_topology(CloudMission& mission) {
  std::deque<dsaam::Node> nodes;
  dsaam::TopologyBuilder builder;
  for (const std::string& name : mission.node_names()) {
    nodes.emplace_back(name);
    mission.declare(nodes.back());
    nodes.back().declare(builder);
  }
  return builder.build();
}

CloudRunOutput run_cloud_in_process(CloudMission& mission, dsaam::Executor executor,
                                    const ProgressFn& progress, const dsaam::PacingOptions& pacing,
                                    const std::atomic<int>* stop_flag) {
  dsaam::System system;
  for (const std::string& name : mission.node_names()) mission.declare(system.add_node(name));
  const dsaam::Topology topology = system.topology();
  FlowRecorder recorder(topology);
  system.tap({}, [&recorder, &progress](const std::string& flow, const dsaam::Message& m) {
    recorder.record(flow, m);
    if (progress && flow == kProgressFlow) progress(m.t);
  });
  dsaam::RunOptions options;
  options.stop = mission.stop_utime();
  options.executor = executor;
  options.pacing = pacing;
  options.stop_flag = stop_flag;
  // At whole seconds, + 1 us as stop_utime(): the run of a mission of that duration.
  options.stop_align = 1000000;
  options.stop_margin = 1000000;
  options.stop_phase = 1;
  const dsaam::RunStats stats = system.run(options);
  CloudRunOutput out;
  out.log = recorder.take_sorted();
  out.ground_station = mission.wall_times();
  out.wall_s = stats.wall_s;
  out.messages = stats.messages;
  out.timing = stats.timing;
  out.stopped_at = stats.stopped_at;
  out.stop_exact = stats.stop_exact;
  return out;
}

CloudRunOutput run_cloud_node(CloudMission& mission, const std::string& node,
                              const dsaam::TransportConfig& config,
                              const dsaam::PeerOptions& timing, const ProgressFn& progress) {
  std::deque<dsaam::Node> nodes;
  dsaam::TopologyBuilder builder;
  dsaam::Node* me = nullptr;
  for (const std::string& name : mission.node_names()) {
    nodes.emplace_back(name);
    mission.declare(nodes.back());
    nodes.back().declare(builder);
    if (name == node) me = &nodes.back();
  }
  if (me == nullptr) throw std::invalid_argument("cloud mission: no node '" + node + "'");
  const dsaam::Topology topology = builder.build();
  const std::unique_ptr<dsaam::PeerTransport> transport = config.make(node, timing);
  // Taps on the flows this node emits.
  FlowRecorder recorder(topology);
  dsaam::Tap tap([&recorder, &progress](const std::string& flow, const dsaam::Message& m) {
    recorder.record(flow, m);
    if (progress && flow == kProgressFlow) progress(m.t);
  });
  for (const dsaam::FlowDesc& f : topology.flows()) {
    if (f.source == me->name()) me->add_tap(f.name, tap);
  }
  transport->connect(topology);
  me->attach(topology, *transport, mission.stop_utime());
  const auto t0 = std::chrono::steady_clock::now();
  transport->run(*me);
  tap.finish();
  CloudRunOutput out;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.log = recorder.take_sorted();
  out.ground_station = mission.wall_times();
  out.messages = me->emitted();
  out.timing = transport->timing(*me);
  return out;
}

std::vector<LogEvent> merge_parts(const dsaam::Topology& topology,
                                  std::vector<std::vector<LogEvent>> parts) {
  std::vector<LogEvent> all;
  for (auto& p : parts) {
    for (auto& e : p) all.push_back(std::move(e));
  }
  sort_canonically(topology, all);
  return all;
}

}  // namespace skyobs::mission
