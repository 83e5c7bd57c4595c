// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "dsaam/peer_runtime.hpp"

namespace dsaam {

/// One command-line option of a transport, for any parser: the parser writes the value it
/// reads through `target`, so the option's type is the target's.
struct TransportOption {
  using Target = std::variant<std::string*, double*, std::uint32_t*, std::uint64_t*,
                              std::vector<std::string>*>;
  std::string flag;  ///< e.g. "--lcm-url"
  std::string help;
  Target target;
  std::vector<std::string> choices;  ///< when not empty: the only values accepted
  std::optional<std::pair<std::int64_t, std::int64_t>> range;  ///< accepted [min, max]
};

/// The command-line arguments that give `option`'s current value to another process:
/// "FLAG VALUE", once per element of a list, none for an empty text (the default then).
/// Reals keep every digit.
std::vector<std::string> arguments(const TransportOption& option);

/// The options of the peer runtime's timing (--peer-timeout, --start-timeout), common to
/// every transport of one node per process.
std::vector<TransportOption> peer_timing_options(PeerOptions& options);

/// A transport's settings for one run of one node per process, as a command line sets
/// them, and the factory of its node transports.
class TransportConfig {
 public:
  virtual ~TransportConfig() = default;
  /// Every option of the transport, writing into this configuration.
  virtual std::vector<TransportOption> options() = 0;
  /// The option that says where a run meets (an LCM URL, a DDS domain), as offered by a
  /// command whose runs meet where no other run does unless told (use_private_channel).
  virtual TransportOption private_channel() = 0;
  /// Makes the run meet where no other run on this host does, derived from `key` (e.g.
  /// the process id of the command that starts the run), so that runs at the same time
  /// never hear each other.
  virtual void use_private_channel(std::uint64_t key) = 0;
  /// The transport of node `node` of the run. @throws what the transport's constructor
  /// throws (e.g. a medium that cannot be opened, naming it).
  virtual std::unique_ptr<PeerTransport> make(const std::string& node,
                                              const PeerOptions& timing) const = 0;
};

/// A transport, as a command line selects it by name.
struct TransportEntry {
  std::string name;  ///< e.g. "lcm"
  /// The configuration of one run of one node per process; empty for a transport that
  /// runs every node of a system in one process (System::run).
  std::function<std::unique_ptr<TransportConfig>()> configure;
  /// The transport needs a service of its own running (e.g. a ROS master): a command that
  /// starts everything a run needs by itself cannot offer it.
  bool needs_service = false;
  /// Figures of a run's report per message emitted: {label, counter} gives
  /// "<label>_per_message" from the sum of the processes' `counter` (PeerTransport::counters).
  std::vector<std::pair<std::string, std::string>> per_message;

  bool per_process() const { return static_cast<bool>(configure); }
};

/// The transports a program can run on, by name, in the order they were added.
class TransportRegistry {
 public:
  /// @throws std::logic_error if a transport of that name is registered already.
  void add(TransportEntry entry);
  /// @throws std::invalid_argument if no transport is called `name`, listing those there are.
  const TransportEntry& at(const std::string& name) const;
  const TransportEntry* find(const std::string& name) const;
  const std::vector<TransportEntry>& entries() const { return entries_; }
  /// The names of the transports `keep` keeps (every one by default).
  std::vector<std::string> names(const std::function<bool(const TransportEntry&)>& keep = {}) const;

 private:
  std::vector<TransportEntry> entries_;
};

/// "a, b or c": names in a sentence.
std::string or_list(const std::vector<std::string>& names);

/// The error of a transport `name` that is none of `names` (a transport not built is not
/// registered): "unknown transport 'x' (this build has: inproc, lcm)"; `offered` says whose
/// transports `names` are.
std::string unknown_transport(const std::string& name, const std::vector<std::string>& names,
                              const std::string& offered = "this build has");

}  // namespace dsaam
