// SPDX-License-Identifier: MIT
// The payload types of DSAAM's own workloads (planets, synthetic topologies), with what
// dsaam::codec_for needs to decode them from untrusted bytes: both are fixed-size.
#pragma once

#include <dsaam/planet_vec2_t.hpp>
#include <dsaam/synthetic_t.hpp>

namespace dsaam {

constexpr bool dsaam_fixed_size(const planet_vec2_t* /*type*/) {
  return true;
}
constexpr bool dsaam_fixed_size(const synthetic_t* /*type*/) {
  return true;
}

}  // namespace dsaam
