// SPDX-License-Identifier: MIT
// "lcm" in the transport registry: its options and its node transports.
#include <memory>
#include <string>

#include "dsaam/lcm/lcm_transport.hpp"
#include "dsaam/transport_registry.hpp"

namespace dsaam::lcm {

namespace {

class LcmConfig final : public TransportConfig {
 public:
  std::vector<TransportOption> options() override {
    return {{"--lcm-url", "LCM provider URL", &o_.url, {}, {}},
            {"--drop", "fraction of datagrams to drop (lcm)", &o_.faults.drop, {}, {}},
            {"--duplicate", "fraction of datagrams to send twice", &o_.faults.duplicate, {}, {}},
            {"--reorder", "fraction of datagrams to reorder", &o_.faults.reorder, {}, {}},
            {"--delay", "fraction of datagrams to delay 2 ms", &o_.faults.delay, {}, {}},
            {"--seed", "seed of the fault injection", &o_.faults.seed, {}, {}}};
  }
  TransportOption private_channel() override {
    return {"--lcm-url", "lcm: LCM URL (default: a port of its own, ttl=0)", &o_.url, {}, {}};
  }
  void use_private_channel(std::uint64_t key) override {
    // A multicast port of its own on the default group, never leaving this host. The key
    // (a pid) is hashed first: processes started one after the other have neighbouring
    // pids, and runs side by side must not get neighbouring ports (the test scripts use
    // ports next to their own).
    const auto spread = [](std::uint64_t k) { return (k * 2654435761u) % 4294967296u; };
    o_.url = "udpm://239.255.76.67:" + std::to_string(20000 + spread(key) % 20000) + "?ttl=0";
  }
  std::unique_ptr<PeerTransport> make(const std::string& node,
                                      const PeerOptions& timing) const override {
    LcmOptions o = o_;
    o.peer = timing;
    return std::make_unique<LcmTransport>(node, o);
  }

 private:
  LcmOptions o_;
};

}  // namespace

void register_transport(TransportRegistry& registry) {
  TransportEntry e;
  e.name = "lcm";
  e.configure = [] { return std::make_unique<LcmConfig>(); };
  e.per_message = {
      {"acks", "acks"}, {"datagrams_in", "datagrams_in"}, {"datagrams_out", "datagrams_out"}};
  registry.add(std::move(e));
}

}  // namespace dsaam::lcm
