// SPDX-License-Identifier: MIT
#include "skyobs/util/build_info.hpp"

#include "skyobs_build_info.inc"

namespace skyobs::util {

const std::string& build_text() {
  static const std::string text = SKYOBS_BUILD_TEXT;
  return text;
}

std::uint64_t build_id() {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : build_text()) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace skyobs::util
