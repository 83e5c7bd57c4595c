// SPDX-License-Identifier: MIT
#include "dsaam/apps/topology_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

namespace dsaam::apps {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

std::string mark(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

template <class T>
T scalar(const YAML::Node& n, const std::string& where, const std::string& key) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(where, "'" + key + "' must be " +
                    (std::is_integral_v<T> ? std::string("an integer") : std::string("a string")) +
                    ", got '" + (n.IsScalar() ? n.Scalar() : std::string("a non-scalar")) + "'" +
                    mark(n));
  }
}

}  // namespace

TopologySpec parse_topology(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    fail(origin, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(origin, "expected a mapping with keys stop, nodes, flows");
  for (const auto& kv : root) {
    const auto k = kv.first.as<std::string>();
    if (k != "stop" && k != "nodes" && k != "flows")
      fail(origin, "unknown key '" + k + "' (expected stop, nodes, flows)" + mark(kv.first));
  }
  TopologySpec spec;
  if (!root["stop"]) fail(origin, "key 'stop' is missing");
  spec.stop = scalar<Time>(root["stop"], origin, "stop");
  if (spec.stop <= 0) fail(origin, "'stop' must be > 0, got " + std::to_string(spec.stop));

  const YAML::Node nodes = root["nodes"];
  if (!nodes || !nodes.IsSequence() || nodes.size() == 0)
    fail(origin, "'nodes' must be a non-empty list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string where = origin + ": nodes[" + std::to_string(i) + "]";
    const YAML::Node n = nodes[i];
    if (!n.IsMap() || !n["name"]) fail(where, "needs a 'name'" + mark(n));
    TopologySpec::NodeSpec ns;
    ns.name = scalar<std::string>(n["name"], where, "name");
    if (ns.name.empty()) fail(where, "'name' must not be empty");
    if (n["work"]) {
      const auto w = scalar<long long>(n["work"], where, "work");
      if (w < 0) fail(where, "'work' must be >= 0, got " + std::to_string(w));
      ns.work = static_cast<std::uint64_t>(w);
    }
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      if (k != "name" && k != "work")
        fail(where, "unknown key '" + k + "' (expected name, work)" + mark(kv.first));
    }
    if (!names.insert(ns.name).second) fail(where, "node '" + ns.name + "' is declared twice");
    spec.nodes.push_back(ns);
  }

  const YAML::Node flows = root["flows"];
  if (flows && !flows.IsSequence()) fail(origin, "'flows' must be a list");
  for (std::size_t i = 0; flows && i < flows.size(); ++i) {
    const YAML::Node f = flows[i];
    std::string where = origin + ": flows[" + std::to_string(i) + "]";
    if (!f.IsMap() || !f["name"]) fail(where, "needs a 'name'" + mark(f));
    TopologySpec::FlowSpec fs;
    fs.name = scalar<std::string>(f["name"], where, "name");
    where += " (" + fs.name + ")";
    for (const auto& kv : f) {
      const auto k = kv.first.as<std::string>();
      if (k != "name" && k != "from" && k != "to" && k != "start" && k != "period" && k != "type" &&
          k != "queue")
        fail(where, "unknown key '" + k +
                        "' (expected name, from, to, start, period, type, queue)" + mark(kv.first));
    }
    if (!f["from"]) fail(where, "key 'from' is missing");
    fs.from = scalar<std::string>(f["from"], where, "from");
    if (!names.count(fs.from))
      fail(where, "'from' names node '" + fs.from + "' that is not in nodes");
    if (f["to"]) {
      const YAML::Node to = f["to"];
      if (to.IsScalar()) {
        fs.to.push_back(to.as<std::string>());
      } else if (to.IsSequence()) {
        for (const auto& t : to) fs.to.push_back(scalar<std::string>(t, where, "to"));
      } else {
        fail(where, "'to' must be a node name or a list of them" + mark(to));
      }
    }
    std::set<std::string> seen;
    for (const auto& t : fs.to) {
      if (!names.count(t)) fail(where, "'to' names node '" + t + "' that is not in nodes");
      if (!seen.insert(t).second) fail(where, "'to' names node '" + t + "' twice");
    }
    if (f["start"]) fs.start = scalar<Time>(f["start"], where, "start");
    if (!f["period"]) fail(where, "key 'period' is missing");
    const YAML::Node p = f["period"];
    if (p.IsSequence()) {
      for (const auto& x : p) fs.periods.push_back(scalar<Time>(x, where, "period"));
    } else {
      fs.periods.push_back(scalar<Time>(p, where, "period"));
    }
    if (fs.periods.empty()) fail(where, "'period' must not be an empty list");
    for (Time d : fs.periods)
      if (d <= 0) fail(where, "'period' must be > 0, got " + std::to_string(d));
    if (f["type"]) {
      const auto t = scalar<std::string>(f["type"], where, "type");
      if (t == "pred") {
        fs.type = FlowType::kPrediction;
      } else if (t == "obs") {
        fs.type = FlowType::kObservation;
      } else {
        fail(where, "'type' must be pred or obs, got '" + t + "'");
      }
    }
    if (f["queue"]) {
      const auto q = scalar<long long>(f["queue"], where, "queue");
      if (q < 1) fail(where, "'queue' must be >= 1, got " + std::to_string(q));
      fs.queue = static_cast<std::size_t>(q);
    }
    for (const auto& other : spec.flows)
      if (other.name == fs.name) fail(where, "flow '" + fs.name + "' is declared twice");
    spec.flows.push_back(std::move(fs));
  }
  return spec;
}

TopologySpec load_topology(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open topology file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_topology(ss.str(), path);
}

std::string to_yaml(const TopologySpec& spec) {
  std::ostringstream os;
  os << "stop: " << spec.stop << "\nnodes:\n";
  for (const auto& n : spec.nodes) os << "  - name: " << n.name << "\n    work: " << n.work << "\n";
  os << "flows:\n";
  for (const auto& f : spec.flows) {
    os << "  - name: " << f.name << "\n    from: " << f.from << "\n    to: [";
    for (std::size_t i = 0; i < f.to.size(); ++i) os << (i ? ", " : "") << f.to[i];
    os << "]\n    start: " << f.start << "\n    period: [";
    for (std::size_t i = 0; i < f.periods.size(); ++i) os << (i ? ", " : "") << f.periods[i];
    os << "]\n    type: " << to_string(f.type) << "\n    queue: " << f.queue << "\n";
  }
  return os.str();
}

TopologySpec generate_topology(std::uint64_t seed, const GenerateOptions& o) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  TopologySpec spec;
  spec.stop = o.stop;
  const int n = uniform(o.min_nodes, o.max_nodes);
  for (int i = 0; i < n; ++i) spec.nodes.push_back({"n" + std::to_string(i), 0});
  // Observation flows only go up a random rank order: no directed observation cycle.
  std::vector<int> rank(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rank[static_cast<std::size_t>(i)] = i;
  std::shuffle(rank.begin(), rank.end(), rng);
  for (int i = 0; i < n; ++i) {
    const int outs = uniform(1, 3);
    for (int k = 0; k < outs; ++k) {
      TopologySpec::FlowSpec f;
      f.name = spec.nodes[static_cast<std::size_t>(i)].name + "/f" + std::to_string(k);
      f.from = spec.nodes[static_cast<std::size_t>(i)].name;
      for (int j = 0; j < n; ++j)
        if (j != i && chance(0.5)) f.to.push_back(spec.nodes[static_cast<std::size_t>(j)].name);
      if (f.to.empty() && !chance(0.1)) {
        int j = uniform(0, n - 2);
        if (j >= i) ++j;
        f.to.push_back(spec.nodes[static_cast<std::size_t>(j)].name);
      }
      f.start = uniform(0, 5);
      const int np = uniform(1, 3);
      for (int p = 0; p < np; ++p) f.periods.push_back(uniform(1, 7));
      f.queue = static_cast<std::size_t>(uniform(1, 4));
      bool obs_ok = true;
      for (const auto& t : f.to) {
        const int j = std::stoi(t.substr(1));
        obs_ok = obs_ok && rank[static_cast<std::size_t>(j)] > rank[static_cast<std::size_t>(i)];
      }
      f.type = obs_ok && chance(o.obs_fraction) ? FlowType::kObservation : FlowType::kPrediction;
      spec.flows.push_back(std::move(f));
    }
  }
  return spec;
}

std::vector<std::uint64_t> expected_messages(const TopologySpec& spec) {
  std::vector<std::uint64_t> counts;
  for (const auto& f : spec.flows) {
    std::uint64_t c = 0;
    for (Time t = f.start; t < spec.stop; ++c) t += f.periods[c % f.periods.size()];
    counts.push_back(c);
  }
  return counts;
}

}  // namespace dsaam::apps
