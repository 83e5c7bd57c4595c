// SPDX-License-Identifier: MIT
// Cyclone DDS entities of the DDS transport: return codes, the endpoints of a node, what
// they matched, and taking samples.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <set>
#include <string>

namespace dsaam::dds {

inline constexpr int kMaxTakePerCall = 64;  // samples taken from one reader in one call

std::string retcode(dds_return_t rc);

// Throws with `what` if a DDS call failed (entities and return codes are negative then).
dds_entity_t must(dds_entity_t e, const std::string& what);

// Every flow and credit endpoint carries "<node>@<topology id>" as its USER_DATA, so that a
// node counts as matched only the endpoints of the peers it expects, in its own topology
// (not a stray endpoint of another run, or of a tool, on the same topic).
std::string endpoint_tag(const std::string& node, std::uint64_t topology);

// A RELIABLE, KEEP_ALL, volatile endpoint of this node (reader or writer) on `topic`,
// tagged `tag`, holding at most `max_samples`. @throws std::runtime_error with `what`.
dds_entity_t endpoint(dds_entity_t participant, dds_entity_t topic, bool reader,
                      std::int32_t max_samples, const std::string& tag, const dds_listener_t* wake,
                      const std::string& what);

// The tags of the endpoints `entity` (a reader: its writers; a writer: its readers) matched.
std::set<std::string> matched_tags(dds_entity_t entity, bool reader);

// Takes every sample of `reader`, `kMaxTakePerCall` at a time, handing the valid ones to
// `fn` (false: stop). Returns a negative return code on a failed take.
template <class T, class Fn>
inline dds_return_t take_all(dds_entity_t reader, Fn&& fn) {
  void* samples[kMaxTakePerCall] = {};
  dds_sample_info_t infos[kMaxTakePerCall];
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, infos, kMaxTakePerCall, kMaxTakePerCall);
    if (n <= 0) return n;
    bool more = true;
    for (dds_return_t k = 0; k < n && more; ++k)
      if (infos[k].valid_data) more = fn(*static_cast<const T*>(samples[k]));
    dds_return_loan(reader, samples, n);
    if (!more || n < kMaxTakePerCall) return 0;
  }
}

}  // namespace dsaam::dds
