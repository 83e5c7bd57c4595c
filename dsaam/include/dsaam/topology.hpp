// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "dsaam/codec.hpp"
#include "dsaam/time.hpp"

namespace dsaam {

/// The three flow types (thesis 2.3 and 2.6.2).
/// - Prediction: the message of timestamp T describes the state over [T, next) computed
///   from inputs strictly before T: consuming T forbids emitting T' <= T (rule 3).
/// - Observation: the message of timestamp T is an instantaneous reading of inputs up to
///   and including T (a sensor): consuming T forbids emitting T' < T only. A directed cycle
///   of observation flows would deadlock and is rejected.
/// - Event (delta = 0): the source emits only when it has something (Node::publish_event,
///   Node::emit), at the timestamp of the callback it emits from; no message says when the
///   next one comes. A sink that would wait on it asks the source for a grant ("no message
///   before g", thesis 2.6.2's NMR-like request). A directed circuit of event and
///   observation flows alone would deadlock and is rejected.
enum class FlowType { kPrediction, kObservation, kEvent };

const char* to_string(FlowType type);

/// One sink of a flow: the node that consumes it and its buffer size.
struct SinkDesc {
  std::string node;
  std::size_t queue = 0;  ///< [messages] buffer size, >= 1
};

/// One flow of a system, as every transport sees it.
struct FlowDesc {
  std::string name;
  std::string source;           ///< node that emits it
  std::vector<SinkDesc> sinks;  ///< in a fixed order (node declaration order)
  Time start = 0;               ///< timestamp of the first message
  FlowType type = FlowType::kPrediction;
  const Codec* codec = nullptr;
};

/// The flows of a whole system, validated: every input has exactly one source, no node
/// consumes its own flow, payload types agree, declared sinks exist, no directed cycle of
/// observation flows and no directed circuit made of event and observation flows only
/// (thesis 2.4.2.1 well-formedness and 2.6.2). Built by
/// `Topology::build(nodes)`; a violation throws TopologyError naming nodes and flows.
class Topology {
 public:
  const std::vector<FlowDesc>& flows() const { return flows_; }
  const std::vector<std::string>& nodes() const { return nodes_; }
  /// @throws std::out_of_range if `flow` is not a flow of the system.
  const FlowDesc& flow(const std::string& flow) const;
  /// Index of `node` among the nodes. @throws std::out_of_range if unknown.
  std::size_t node_index(const std::string& node) const;

 private:
  friend class TopologyBuilder;
  std::vector<std::string> nodes_;
  std::vector<FlowDesc> flows_;
};

/// Collects what each node declares, then validates it into a Topology.
class TopologyBuilder {
 public:
  void add_node(const std::string& node);
  void add_output(const std::string& node, const std::string& flow, Time start, FlowType type,
                  const Codec* codec, const std::vector<std::string>& declared_sinks);
  void add_input(const std::string& node, const std::string& flow, std::size_t queue,
                 const Codec* codec);
  /// @throws TopologyError with every problem found, one per line.
  Topology build() const;

 private:
  struct Out {
    std::string node, flow;
    Time start;
    FlowType type;
    const Codec* codec;
    std::vector<std::string> declared_sinks;
  };
  struct In {
    std::string node, flow;
    std::size_t queue;
    const Codec* codec;
  };
  std::vector<std::string> nodes_;
  std::vector<Out> outs_;
  std::vector<In> ins_;
};

}  // namespace dsaam
