// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dsaam/node.hpp"

namespace dsaam::apps {

/// The planets workload of thesis appendix 2.A: four bodies in a closed square universe
/// with wrapped coordinates. Red updates every 4 ticks, green every 3, blue every 2, yellow
/// every tick; each publishes a position flow and a speed flow. Attraction rules: red
/// attracts red, green and yellow; green attracts green, blue and yellow; blue attracts
/// blue and yellow; yellow attracts red. A body consumes the position and speed flows of
/// every *other* body that attracts it (one body per colour, so self-attraction is void):
/// red <- yellow; green <- red; blue <- green; yellow <- red, green, blue.
///
/// Note: the thesis' table 2.1 has 1.52 queue entries per message, which these rules give
/// only if blue also had two sinks; we follow the rules as written (1.28 entries/message).
struct Vec2 {
  double x = 0;
  double y = 0;
};

enum class Body { kRed, kGreen, kBlue, kYellow };
inline constexpr std::array<Body, 4> kBodies = {Body::kRed, Body::kGreen, Body::kBlue,
                                                Body::kYellow};
const char* body_name(Body b);

/// One body's simulation state.
struct PlanetState {
  Body body = Body::kRed;
  Time t = 0;  ///< [ticks] time of pos/vel
  Vec2 pos, vel;
  std::array<Vec2, 4> others{};  ///< last consumed position of each attractor
};

/// Declares body `b` on `node` (named after the body) with sink buffers of `queue`.
/// @pre state outlives the run.
void declare_planet_node(Node& node, Body b, std::size_t queue, PlanetState& state);

/// Bit-exact digest of the bodies' final states.
std::uint64_t planets_digest(const std::vector<PlanetState>& states);

/// "red t=99996 x=... y=... vx=... vy=..." with every digit (%.17g).
std::string planet_line(const PlanetState& s);

}  // namespace dsaam::apps
