// SPDX-License-Identifier: MIT
#include "dsaam/transport_registry.hpp"

#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace dsaam {

std::vector<std::string> arguments(const TransportOption& option) {
  std::vector<std::string> args;
  std::visit(
      [&](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          for (const auto& v : *target) args.insert(args.end(), {option.flag, v});
        } else if constexpr (std::is_same_v<T, std::string>) {
          if (!target->empty()) args.insert(args.end(), {option.flag, *target});
        } else if constexpr (std::is_same_v<T, double>) {
          std::ostringstream os;
          os.precision(17);
          os << *target;
          args.insert(args.end(), {option.flag, os.str()});
        } else {
          args.insert(args.end(), {option.flag, std::to_string(*target)});
        }
      },
      option.target);
  return args;
}

std::vector<TransportOption> peer_timing_options(PeerOptions& options) {
  return {{"--peer-timeout", "[s] a silent peer has died", &options.peer_timeout_s, {}, {}},
          {"--start-timeout", "[s] wait for peers at start", &options.start_timeout_s, {}, {}}};
}

void TransportRegistry::add(TransportEntry entry) {
  if (find(entry.name))
    throw std::logic_error("transport '" + entry.name + "' is registered twice");
  entries_.push_back(std::move(entry));
}

const TransportEntry* TransportRegistry::find(const std::string& name) const {
  for (const auto& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

const TransportEntry& TransportRegistry::at(const std::string& name) const {
  if (const TransportEntry* e = find(name)) return *e;
  throw std::invalid_argument(unknown_transport(name, names()));
}

std::vector<std::string> TransportRegistry::names(
    const std::function<bool(const TransportEntry&)>& keep) const {
  std::vector<std::string> n;
  for (const auto& e : entries_)
    if (!keep || keep(e)) n.push_back(e.name);
  return n;
}

std::string or_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return s;
}

std::string unknown_transport(const std::string& name, const std::vector<std::string>& names,
                              const std::string& offered) {
  std::string has;
  for (const auto& n : names) has += (has.empty() ? "" : ", ") + n;
  return "unknown transport '" + name + "' (" + offered + ": " + has + ")";
}

}  // namespace dsaam
