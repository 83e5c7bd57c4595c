// SPDX-License-Identifier: MIT
#include "dsaam/apps/synthetic.hpp"

#include <cinttypes>
#include <cstdio>
#include "dsaam/apps/wire_types.hpp"

namespace dsaam::apps {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

namespace {

std::uint64_t hash_name(const std::string& s) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Synthetic compute: `work` dependent multiply-xorshift rounds the optimiser cannot skip.
std::uint64_t burn(std::uint64_t x, std::uint64_t work) {
  for (std::uint64_t i = 0; i < work; ++i) x = mix64(x ^ i);
  return x;
}

}  // namespace

void declare_synthetic_node(Node& node, const TopologySpec& spec, SyntheticState& state) {
  state.name = node.name();
  for (const auto& n : spec.nodes)
    if (n.name == node.name()) state.work = n.work;
  state.digest = hash_name(node.name());
  for (const auto& f : spec.flows) {
    if (f.from != node.name()) continue;
    const std::uint64_t flow_hash = hash_name(f.name);
    OutputOptions opt;
    opt.start = f.start;
    opt.type = f.type;
    opt.sinks = f.to;
    auto index = std::make_shared<std::size_t>(0);
    node.publish<synthetic_t>(
        f.name,
        [&state, flow_hash, periods = f.periods, index](Time t, synthetic_t& payload) {
          payload.utime = t;
          payload.value = static_cast<std::int64_t>(
              mix64(state.digest ^ flow_hash ^ static_cast<std::uint64_t>(t)));
          return t + periods[(*index)++ % periods.size()];
        },
        opt);
  }
  for (const auto& f : spec.flows) {
    bool sink = false;
    for (const auto& t : f.to) sink = sink || t == node.name();
    if (!sink) continue;
    const std::uint64_t flow_hash = hash_name(f.name);
    InputOptions opt;
    opt.queue = f.queue;
    node.subscribe<synthetic_t>(
        f.name,
        [&state, flow_hash](const synthetic_t& msg, Time t, Time next) {
          const auto payload = static_cast<std::uint64_t>(msg.value);
          std::uint64_t x = state.digest;
          x = mix64(x ^ flow_hash);
          x = mix64(x ^ static_cast<std::uint64_t>(t));
          x = mix64(x ^ static_cast<std::uint64_t>(next));
          x = mix64(x ^ payload);
          state.digest = burn(x, state.work);
          ++state.consumed;
        },
        opt);
  }
}

std::string node_line(const Node& node, const SyntheticState& state) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "node %s t=%" PRId64 " consumed=%" PRIu64 " digest=%016" PRIx64,
                node.name().c_str(), node.time(), node.consumed(), state.digest);
  return buf;
}

}  // namespace dsaam::apps
