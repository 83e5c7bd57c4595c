// SPDX-License-Identifier: MIT
// `skyobs`: one command for every part of the stack. Each subcommand belongs to the module
// that implements it; this file only dispatches.
#include <cstring>
#include <iostream>
#include <string>

#include "dsaam/apps/cli.hpp"

namespace {

void usage(std::ostream& os) {
  os << "usage: skyobs <command> [options]\n"
        "commands:\n"
        "  dsaam run TOPOLOGY.yaml [--executor threads|single]   run any DSAAM topology\n"
        "  dsaam planets [--stop TICKS] [--queue N] [--executor threads|single]\n"
        "  dsaam generate --seed N                               a random topology\n"
        "run `skyobs <command> --help` for a command's options\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  if (cmd == "dsaam") return dsaam::apps::main(argc - 1, argv + 1);
  std::cerr << "skyobs: unknown command '" << cmd << "'\n";
  usage(std::cerr);
  return 2;
}
