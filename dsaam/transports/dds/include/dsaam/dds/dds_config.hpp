// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dsaam/peer_options.hpp"

namespace dsaam::dds {

/// Where and how a DDS node talks. The defaults keep every packet on this host: the
/// loopback interface, unicast discovery of 127.0.0.1, no multicast at all.
struct DdsOptions {
  std::uint32_t domain = 0;  ///< DDS domain id (0-230); one per simulation run
  /// Network interfaces Cyclone may use, by name ("lo", "eth1") or address; the first is
  /// the one it advertises.
  std::vector<std::string> interfaces = {"lo"};
  /// Unicast discovery peers (addresses or host names), one entry per host to discover.
  std::vector<std::string> peers = {"127.0.0.1"};
  /// Participants per host and domain that unicast discovery reaches (Cyclone's
  /// MaxAutoParticipantIndex + 1): at least the number of nodes run on one host.
  int max_participants = 32;
  PeerOptions peer;  ///< start, liveness, pacing and identity of the run
};

/// The Cyclone DDS configuration (XML, for dds_create_domain) of `options`: the named
/// interfaces only, multicast off (discovery by unicast to `peers`), automatic participant
/// indices. @throws std::invalid_argument naming the option if one is empty or out of range.
std::string cyclone_config(const DdsOptions& options);

/// A DDS topic name for `prefix` + `name`: letters and digits kept, every other byte
/// written as `_XX` (hex), so distinct names give distinct, valid topic names.
std::string topic_name(const std::string& prefix, const std::string& name);

}  // namespace dsaam::dds
