// SPDX-License-Identifier: MIT
// The transport registry on a CLI11 command line (header-only, for the commands that parse
// with CLI11: the DSAAM library itself does not).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <variant>
#include <vector>

#include "dsaam/transport_registry.hpp"

namespace dsaam {

/// Adds `option` to `app`: CLI11 parses into its target, so the option's type (and its
/// errors) are the target's.
inline CLI::Option* add_transport_option(CLI::App& app, const TransportOption& option) {
  CLI::Option* o =
      std::visit([&](auto* target) { return app.add_option(option.flag, *target, option.help); },
                 option.target);
  if (!option.choices.empty()) o->check(CLI::IsMember(option.choices));
  if (option.range) o->check(CLI::Range(option.range->first, option.range->second));
  return o;
}

/// The check of a --transport option: one of `names` (the help shows them), else an error
/// naming them (`offered`: whose they are, see unknown_transport).
inline CLI::Validator transport_names(const std::vector<std::string>& names,
                                      const std::string& offered = "this build has") {
  std::string set;
  for (const auto& n : names) set += (set.empty() ? "{" : ",") + n;
  return CLI::Validator(
      [names, offered](std::string& name) -> std::string {
        for (const auto& n : names)
          if (n == name) return {};
        return unknown_transport(name, names, offered);
      },
      set + "}");
}

}  // namespace dsaam
