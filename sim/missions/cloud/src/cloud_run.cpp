// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/cloud_run.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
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
                              const dsaam::PeerOptions& timing, const ProgressFn& progress,
                              const std::string& stream_path) {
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
  std::map<std::string, dsaam::Time> next;  // of each flow of this node: its last `next`
  for (const dsaam::FlowDesc& f : topology.flows())
    if (f.source == me->name()) next[f.name] = 0;
  std::unique_ptr<LcmLogWriter> stream;
  if (!stream_path.empty()) stream = std::make_unique<LcmLogWriter>(stream_path);
  std::vector<LogEvent> streamed;  // what went to the stream, in canonical order
  auto last_flush = std::chrono::steady_clock::now();
  dsaam::Tap tap([&](const std::string& flow, const dsaam::Message& m) {
    recorder.record(flow, m);
    if (progress && flow == kProgressFlow) progress(m.t);
    if (!stream) return;
    next[flow] = m.next;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_flush < std::chrono::milliseconds(500)) return;
    last_flush = now;
    // Every event before the least promise of the node's flows has been emitted.
    dsaam::Time w = dsaam::kTimeMax;
    for (const auto& [f, t] : next) w = std::min(w, t);
    for (LogEvent& e : recorder.take_sorted_before(w)) {
      stream->write(e);
      streamed.push_back(std::move(e));
    }
    stream->flush();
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
  out.log = std::move(streamed);
  for (LogEvent& e : recorder.take_sorted()) out.log.push_back(std::move(e));
  if (stream) {
    stream.reset();
    std::filesystem::remove(stream_path);
  }
  out.ground_station = mission.wall_times();
  out.messages = me->emitted();
  out.timing = transport->timing(*me);
  return out;
}

std::vector<LogEvent> merge_partial_parts(const dsaam::Topology& topology,
                                          const std::vector<std::string>& paths, dsaam::Time* cut) {
  std::vector<std::vector<LogEvent>> parts;
  dsaam::Time c = dsaam::kTimeMax;
  for (const std::string& p : paths) {
    // A log cut inside its last event (a process killed while writing) reads to the event
    // before it.
    std::vector<LogEvent> events =
        std::filesystem::exists(p) ? read_lcm_log(p) : std::vector<LogEvent>{};
    if (events.empty()) {
      c = 0;
      break;
    }
    dsaam::Time last = 0;
    for (const LogEvent& e : events) last = std::max(last, e.utime);
    c = std::min(c, last);
    parts.push_back(std::move(events));
  }
  *cut = c == dsaam::kTimeMax ? 0 : c;
  for (auto& p : parts)
    p.erase(std::remove_if(p.begin(), p.end(), [&](const LogEvent& e) { return e.utime >= *cut; }),
            p.end());
  return merge_parts(topology, std::move(parts));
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
