// SPDX-License-Identifier: MIT
// `skyobs link-key FILE`: a fresh random key for signed links (mode 0600), which both ends
// of a link are given with --link-key FILE. It never overwrites a file.
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "skyobs/link/link_signing.hpp"
#include "skyobs/util/process.hpp"

namespace {

int command_main(int argc, char** argv) {
  std::string path;
  CLI::App app{"skyobs link-key: a new key for signed links (32 random bytes, hexadecimal)"};
  app.add_option("FILE", path, "where to write it (must not exist; written mode 0600)")->required();
  CLI11_PARSE(app, argc, argv);
  skyobs::link::write_new_link_key(path);
  const skyobs::link::LinkKey key = skyobs::link::load_link_key(path);
  std::printf("link-key: %s, key id %08x\n", path.c_str(), key.id);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("link-key", command_main, argc, argv, 1);
}
