// SPDX-License-Identifier: MIT
#include "skyobs/util/build_info.hpp"

#include "skyobs/math/seed.hpp"
#include "skyobs_build_info.inc"

namespace skyobs::util {

const std::string& build_text() {
  static const std::string text = SKYOBS_BUILD_TEXT;
  return text;
}

std::uint64_t build_id() {
  return math::fnv1a64(build_text());
}

}  // namespace skyobs::util
