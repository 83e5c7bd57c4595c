// SPDX-License-Identifier: MIT
#pragma once

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace skyobs::util {

/// Writes `text` to `path` through `path.tmp` and a rename, so that a reader never sees
/// half a file: `skyobs batch` and `skyobs errmodel dataset` resume on the files a run
/// wrote last. Header-only: the cloud and the crop missions' libraries both use it.
/// @throws std::runtime_error naming the file when it cannot be written.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out || !(out << text) || !out.flush()) {
      throw std::runtime_error("cannot write '" + tmp.string() + "'");
    }
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace skyobs::util
