// SPDX-License-Identifier: MIT
// "ros1" in the transport registry: its options and its node transports.
#include <memory>
#include <string>

#include "dsaam/ros1/ros1_transport.hpp"
#include "dsaam/transport_registry.hpp"

namespace dsaam::ros1 {

namespace {

class RosConfig final : public TransportConfig {
 public:
  std::vector<TransportOption> options() override {
    return {
        {"--ros-master", "ROS master URI (ros1; default: ROS_MASTER_URI)", &o_.master_uri, {}, {}},
        {"--ros-namespace",
         "ROS namespace of the run's nodes and topics, one per run (ros1)",
         &o_.ns,
         {},
         {}},
        {"--ros-acks",
         "every: ack each consumed message (thesis 2.5); half: when the source may wait or "
         "half the buffer is free (ros1)",
         &acks_,
         {"every", "half"},
         {}}};
  }
  TransportOption private_channel() override {
    return {"--ros-namespace", "ros1: ROS namespace (default: one of its own)", &o_.ns, {}, {}};
  }
  void use_private_channel(std::uint64_t key) override { o_.ns = "dsaam_" + std::to_string(key); }
  std::unique_ptr<PeerTransport> make(const std::string& node,
                                      const PeerOptions& timing) const override {
    RosOptions o = o_;
    o.acks = acks_ == "half" ? AckPolicy::kHalfBuffer : AckPolicy::kEveryMessage;
    o.peer = timing;
    return std::make_unique<RosTransport>(node, o);
  }

 private:
  RosOptions o_;
  std::string acks_ = "every";
};

}  // namespace

void register_transport(TransportRegistry& registry) {
  TransportEntry e;
  e.name = "ros1";
  e.configure = [] { return std::make_unique<RosConfig>(); };
  e.needs_service = true;  // a ROS master
  e.per_message = {{"acks", "acks_sent"}};
  registry.add(std::move(e));
}

}  // namespace dsaam::ros1
