// SPDX-License-Identifier: MIT
// `skyobs`: one command for every part of the stack. A command NAME is the executable
// skyobs-NAME beside this one (git-style), which the part that implements it builds with
// skyobs_add_command(); this dispatcher links no part, so that building it builds none.
#include <dirent.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "skyobs/util/process.hpp"

namespace {

std::set<std::string> external_commands(const std::string& dir) {
  std::set<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind("skyobs-", 0) == 0 && n != "skyobs-dsaam") names.insert(n.substr(7));
    }
    closedir(d);
  }
  return names;
}

void usage(std::ostream& os, const std::string& dir) {
  os << "usage: skyobs <command> [options]\n"
        "commands:\n"
        "  dsaam run TOPOLOGY.yaml [--executor threads|single]   run any DSAAM topology\n"
        "  dsaam planets [--stop TICKS] [--queue N] [--executor threads|single]\n"
        "  dsaam generate --seed N                               a random topology\n";
  for (const auto& c : external_commands(dir)) os << "  " << c << "\n";
  os << "run `skyobs <command> --help` for a command's options\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = skyobs::util::self_dir();
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage(argc < 2 ? std::cerr : std::cout, dir);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  if (cmd.find('/') == std::string::npos && (cmd == "dsaam" || external_commands(dir).count(cmd))) {
    const std::string exe = dir + "/skyobs-" + cmd;
    std::vector<char*> args(argv + 1, argv + argc);
    std::string argv0 = "skyobs " + cmd;
    args[0] = argv0.data();
    args.push_back(nullptr);
    execv(exe.c_str(), args.data());
    std::cerr << "skyobs: cannot run " << exe << ": " << std::strerror(errno) << "\n";
    return 127;
  }
  std::cerr << "skyobs: unknown command '" << cmd << "'\n";
  usage(std::cerr, dir);
  return 2;
}
