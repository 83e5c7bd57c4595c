// SPDX-License-Identifier: MIT
// "dds" in the transport registry: its options and its node transports.
#include <memory>
#include <string>

#include "dsaam/dds/dds_transport.hpp"
#include "dsaam/transport_registry.hpp"

namespace dsaam::dds {

namespace {

class DdsConfig final : public TransportConfig {
 public:
  std::vector<TransportOption> options() override {
    return {{"--dds-domain", "DDS domain id, one per run (dds)", &o_.domain, {}, kDomains},
            {"--dds-interface", "network interface(s) DDS uses (dds)", &o_.interfaces, {}, {}},
            {"--dds-peer", "unicast discovery peer(s), one per host (dds)", &o_.peers, {}, {}}};
  }
  TransportOption private_channel() override {
    return {"--dds-domain",
            "dds: DDS domain id (default: one of its own, 1-230; loopback only)",
            &o_.domain,
            {},
            kDomains};
  }
  void use_private_channel(std::uint64_t key) override {
    // 0, Cyclone's default, is left to others.
    o_.domain = 1 + static_cast<std::uint32_t>(key % 230);
  }
  std::unique_ptr<PeerTransport> make(const std::string& node,
                                      const PeerOptions& timing) const override {
    DdsOptions o = o_;
    o.peer = timing;
    return std::make_unique<DdsTransport>(node, o);
  }

 private:
  static constexpr std::pair<std::int64_t, std::int64_t> kDomains{0, 230};  // DDS's domain ids
  DdsOptions o_;
};

}  // namespace

void register_transport(TransportRegistry& registry) {
  TransportEntry e;
  e.name = "dds";
  e.configure = [] { return std::make_unique<DdsConfig>(); };
  e.per_message = {{"credits", "credits_sent"}};
  registry.add(std::move(e));
}

}  // namespace dsaam::dds
