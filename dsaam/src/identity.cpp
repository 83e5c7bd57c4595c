// SPDX-License-Identifier: MIT
#include "dsaam/identity.hpp"

namespace dsaam {

std::uint64_t hash_name(const std::string& name) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::uint64_t topology_id(const Topology& topology) {
  std::string s;
  for (const auto& n : topology.nodes()) s += "node " + n + "\n";
  for (const auto& f : topology.flows()) {
    s += "flow " + f.name + " from " + f.source + " start " + std::to_string(f.start) + " " +
         to_string(f.type) + " type " + (f.codec ? f.codec->type_name : "?") + " " +
         std::to_string(f.codec ? f.codec->fingerprint : 0) + " to";
    for (const auto& k : f.sinks) s += " " + k.node + ":" + std::to_string(k.queue);
    s += "\n";
  }
  return hash_name(s);
}

}  // namespace dsaam
