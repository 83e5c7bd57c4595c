// SPDX-License-Identifier: MIT
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace skyobs::util {

/// Writes `text` to `path` through `path.tmp` and a rename, so that a reader never sees
/// half a file: `skyobs batch` and `skyobs errmodel dataset` resume on the files a run
/// wrote last. Header-only: the cloud and the crop missions' libraries both use it.
/// @throws std::runtime_error naming the file when it cannot be written.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  errno = 0;
  bool ok = false;
  {
    std::ofstream out(tmp, std::ios::binary);
    ok = out && (out << text) && out.flush();
    if (ok) {
      out.close();
      ok = !out.fail();
    }
  }
  if (!ok) {
    // What the system said (a full disk: "No space left on device"), and no half-written
    // file left behind, under either name.
    const std::string why = errno != 0 ? std::strerror(errno) : "write failed";
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot write '" + path.string() + "': " + why);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace skyobs::util
