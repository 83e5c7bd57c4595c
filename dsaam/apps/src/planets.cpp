// SPDX-License-Identifier: MIT
#include "dsaam/apps/planets.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include "dsaam/apps/wire_types.hpp"

#include "dsaam/apps/synthetic.hpp"

namespace dsaam::apps {
namespace {

constexpr double kUniverse = 1000.0;  // [m] side of the wrapped square
constexpr double kTick = 0.01;        // [s] one tick of simulation time
constexpr double kG = 50.0;           // [m^3/(kg s^2)] toy gravitational constant
constexpr double kSoftening = 20.0;   // [m] keeps close passes finite

struct BodyInfo {
  const char* name;
  Time period;  // [ticks]
  double mass;  // [kg]
  Vec2 pos0, vel0;
  std::array<bool, 4> attracts;  // attracts[k]: this body attracts body k
};

// Rules of thesis appendix 2.A.
constexpr std::array<BodyInfo, 4> kInfo = {{
    {"red", 4, 400.0, {200, 300}, {3, 0}, {true, true, false, true}},
    {"green", 3, 300.0, {700, 250}, {0, 4}, {false, true, true, true}},
    {"blue", 2, 200.0, {650, 750}, {-4, 1}, {false, false, true, true}},
    {"yellow", 1, 100.0, {250, 700}, {2, -3}, {true, false, false, false}},
}};

std::size_t idx(Body b) {
  return static_cast<std::size_t>(b);
}

// Shortest displacement on the torus.
double wrap_delta(double d) {
  if (d > kUniverse / 2) return d - kUniverse;
  if (d < -kUniverse / 2) return d + kUniverse;
  return d;
}

double wrap(double x) {
  x = std::fmod(x, kUniverse);
  return x < 0 ? x + kUniverse : x;
}

void advance(PlanetState& s, Time t) {
  if (t <= s.t) return;
  const double dt = static_cast<double>(t - s.t) * kTick;
  Vec2 acc;
  for (Body a : kBodies) {
    if (a == s.body || !kInfo[idx(a)].attracts[idx(s.body)]) continue;
    const Vec2& p = s.others[idx(a)];
    const double dx = wrap_delta(p.x - s.pos.x);
    const double dy = wrap_delta(p.y - s.pos.y);
    const double r2 = dx * dx + dy * dy + kSoftening * kSoftening;
    const double f = kG * kInfo[idx(a)].mass / (r2 * std::sqrt(r2));
    acc.x += f * dx;
    acc.y += f * dy;
  }
  // Semi-implicit Euler.
  s.vel.x += acc.x * dt;
  s.vel.y += acc.y * dt;
  s.pos.x = wrap(s.pos.x + s.vel.x * dt);
  s.pos.y = wrap(s.pos.y + s.vel.y * dt);
  s.t = t;
}

}  // namespace

const char* body_name(Body b) {
  return kInfo[idx(b)].name;
}

void declare_planet_node(Node& node, Body b, std::size_t queue, PlanetState& state) {
  const BodyInfo& info = kInfo[idx(b)];
  state.body = b;
  state.t = 0;
  state.pos = info.pos0;
  state.vel = info.vel0;
  for (Body a : kBodies) state.others[idx(a)] = kInfo[idx(a)].pos0;
  const std::string me = info.name;
  std::vector<std::string> sinks;
  for (Body k : kBodies)
    if (k != b && info.attracts[idx(k)]) sinks.push_back(body_name(k));
  OutputOptions opt;
  opt.start = 0;
  opt.type = FlowType::kPrediction;
  opt.sinks = sinks;
  const Time period = info.period;
  // Position first: at equal timestamps outputs go in declaration order, so the step
  // happens in the position's producer and the speed reports the same state.
  auto fill = [](planet_vec2_t& out, Time t, const Vec2& v) {
    out.utime = t;
    out.x = v.x;
    out.y = v.y;
  };
  node.publish<planet_vec2_t>(
      me + "/pos",
      [&state, period, fill](Time t, planet_vec2_t& out) {
        advance(state, t);
        fill(out, t, state.pos);
        return t + period;
      },
      opt);
  node.publish<planet_vec2_t>(
      me + "/speed",
      [&state, period, fill](Time t, planet_vec2_t& out) {
        advance(state, t);
        fill(out, t, state.vel);
        return t + period;
      },
      opt);
  InputOptions in;
  in.queue = queue;
  for (Body a : kBodies) {
    if (a == b || !kInfo[idx(a)].attracts[idx(b)]) continue;
    const std::size_t k = idx(a);
    node.subscribe<planet_vec2_t>(
        std::string(body_name(a)) + "/pos",
        [&state, k](const planet_vec2_t& p, Time, Time) {
          state.others[k] = {p.x, p.y};
        },
        in);
    // Consumed as in the thesis (each body takes its attractors' speeds too), unused.
    node.subscribe<planet_vec2_t>(
        std::string(body_name(a)) + "/speed", [](const planet_vec2_t&, Time, Time) {}, in);
  }
}

std::uint64_t planets_digest(const std::vector<PlanetState>& states) {
  std::uint64_t h = 0;
  for (const auto& s : states) {
    for (double v : {s.pos.x, s.pos.y, s.vel.x, s.vel.y}) {
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      h = mix64(h ^ bits);
    }
    h = mix64(h ^ static_cast<std::uint64_t>(s.t));
  }
  return h;
}

std::string planet_line(const PlanetState& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-6s t=%" PRId64 " x=%.17g y=%.17g vx=%.17g vy=%.17g",
                body_name(s.body), s.t, s.pos.x, s.pos.y, s.vel.x, s.vel.y);
  return buf;
}

}  // namespace dsaam::apps
