// SPDX-License-Identifier: MIT
#include "dsaam/dds/dds_config.hpp"

#include <cctype>
#include <cstdio>
#include <stdexcept>

namespace dsaam::dds {

namespace {

// The few characters that could break out of an XML attribute are not valid in interface
// names or host names anyway: refuse them rather than escape them.
void check_xml_safe(const std::string& value, const char* what) {
  if (value.empty() || value.find_first_of("<>&\"'") != std::string::npos)
    throw std::invalid_argument(std::string("dds options: ") + what + " '" + value +
                                "' is empty or holds one of <>&\"'");
}

}  // namespace

std::string cyclone_config(const DdsOptions& o) {
  if (o.domain > 230)
    throw std::invalid_argument("dds options: domain " + std::to_string(o.domain) +
                                " is out of range (0-230)");
  if (o.interfaces.empty())
    throw std::invalid_argument("dds options: no network interface named (e.g. \"lo\")");
  if (o.peers.empty())
    throw std::invalid_argument("dds options: no discovery peer named (e.g. \"127.0.0.1\")");
  if (!(o.peer.peer_timeout_s >= 0.1 && o.peer.peer_timeout_s <= 3600))
    throw std::invalid_argument("dds options: peer_timeout_s " +
                                std::to_string(o.peer.peer_timeout_s) +
                                " is out of range (0.1-3600 s)");
  if (o.max_participants < 1 || o.max_participants > 120)
    throw std::invalid_argument("dds options: max_participants " +
                                std::to_string(o.max_participants) + " is out of range (1-120)");
  std::string x = "<CycloneDDS><Domain id=\"any\"><General><Interfaces>";
  for (const auto& i : o.interfaces) {
    check_xml_safe(i, "interface");
    // An address is given as such, anything else as an interface name.
    const bool address =
        std::isdigit(static_cast<unsigned char>(i[0])) || i.find(':') != std::string::npos;
    x += std::string("<NetworkInterface ") + (address ? "address" : "name") + "=\"" + i + "\"/>";
  }
  // No multicast: discovery and data go by unicast to the peers' addresses only, so nothing
  // leaves the host unless a peer on another host is named.
  x += "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
       "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
       std::to_string(o.max_participants - 1) + "</MaxAutoParticipantIndex><Peers>";
  for (const auto& p : o.peers) {
    check_xml_safe(p, "peer");
    x += "<Peer address=\"" + p + "\"/>";
  }
  // A writer deleted with unacknowledged samples lingers this long (Cyclone's default is
  // 1 s per writer): only an aborting node deletes such writers, its peer may be dead, and
  // a normal end waits for every acknowledgement first (DdsTransport::run).
  // The participants of a process that died are forgotten after their lease: the peer
  // timeout, not Cyclone's 10 s, so that a rerun on the same domain soon after a crash does
  // not wait for the acknowledgements of a dead reader.
  char lease[32];
  std::snprintf(lease, sizeof lease, "%.3f s", o.peer.peer_timeout_s);
  x += std::string("</Peers><LeaseDuration>") + lease + "</LeaseDuration>";
  x += "</Discovery><Internal><WriterLingerDuration>50 ms</WriterLingerDuration>"
       "</Internal></Domain></CycloneDDS>";
  return x;
}

std::string topic_name(const std::string& prefix, const std::string& name) {
  std::string t = prefix;
  for (unsigned char c : name) {
    if (std::isalnum(c)) {
      t += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "_%02X", c);
      t += buf;
    }
  }
  return t;
}

}  // namespace dsaam::dds
