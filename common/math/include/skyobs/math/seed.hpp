// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string_view>

namespace skyobs::math {

/// FNV-1a 64-bit of `text`: the name hash of seeds, build identities and link senders.
inline std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // offset basis
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;  // prime
  }
  return h;
}

/// A seed for one consumer of randomness, derived from the mission seed and a name (the
/// node's or the model's), so that each consumer has its own stream and adding a consumer
/// does not shift the draws of the others (docs/conventions.md, determinism). The world
/// models and the ground station both draw from it, so it lives below both.
///
/// seed = splitmix64(mission_seed XOR fnv1a64(name)).
inline std::uint64_t derive_seed(std::uint64_t mission_seed, std::string_view name) {
  std::uint64_t z = mission_seed ^ fnv1a64(name);
  z += 0x9e3779b97f4a7c15ULL;  // splitmix64 finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace skyobs::math
