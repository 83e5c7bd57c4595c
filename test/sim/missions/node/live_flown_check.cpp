// SPDX-License-Identifier: MIT
// live_flown_check LOG UAVS MIN_PLANS: checks in a live station's log.lcm that every vehicle
// flew the plans it was sent: each state under a plan (its command's plan_id) flies that
// plan's turn radius of the slice it names, at the slice's time, and every vehicle flew at
// least MIN_PLANS plans. Prints a line per vehicle; exits 1 naming the first failure.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>

#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>

#include "dsaam/codec.hpp"
#include "dsaam/envelope.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/msgs/decode.hpp"

namespace {

template <class T>
T payload(const skyobs::mission::LogEvent& e, bool event) {
  const auto& c = dsaam::codec_for<T>();
  const dsaam::DecodedData d = event ? dsaam::decode_event_data(c, e.data.data(), e.data.size())
                                     : dsaam::decode_data(c, e.data.data(), e.data.size());
  if (!d.ok || !d.message.payload) {
    std::fprintf(stderr, "FAIL: %s at %lld: %s\n", e.channel.c_str(),
                 static_cast<long long>(e.utime), d.error.c_str());
    std::exit(1);
  }
  return *static_cast<const T*>(d.message.payload.get());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: live_flown_check LOG UAVS MIN_PLANS\n");
    return 2;
  }
  const auto log = skyobs::mission::read_lcm_log(argv[1]);
  const int n = std::atoi(argv[2]);
  const int min_plans = std::atoi(argv[3]);
  bool ok = true;
  for (int i = 0; i < n; ++i) {
    const std::string plan_flow = "planner/plan" + std::to_string(i);
    const std::string state_flow = "firmware" + std::to_string(i) + "/state";
    std::map<std::int64_t, skyobs::control_plan_t> plans;
    for (const auto& e : log) {
      if (e.channel != plan_flow) continue;
      const auto p = payload<skyobs::control_plan_t>(e, false);
      if (p.num_slices > 0) plans[p.plan_id] = p;
    }
    std::set<std::int64_t> flown;
    int states = 0, under_plan = 0;
    for (const auto& e : log) {
      if (e.channel != state_flow) continue;
      const auto s = payload<skyobs::aircraft_state_t>(e, true);
      ++states;
      const auto& c = s.command;
      if (c.plan_id < 0) continue;
      ++under_plan;
      const auto it = plans.find(c.plan_id);
      if (it == plans.end()) {
        std::printf("FAIL: %s at %lld us flies plan %lld, which the station never sent\n",
                    state_flow.c_str(), static_cast<long long>(s.utime),
                    static_cast<long long>(c.plan_id));
        return 1;
      }
      const auto& p = it->second;
      if (c.slice_index < 0 || c.slice_index >= p.num_slices) {
        std::printf("FAIL: %s: slice %d of plan %lld, which has %d\n", state_flow.c_str(),
                    c.slice_index, static_cast<long long>(c.plan_id), p.num_slices);
        return 1;
      }
      const double r = p.turn_radius[static_cast<std::size_t>(c.slice_index)];
      const bool same = std::isinf(r) ? std::isinf(c.turn_radius) && (r > 0) == (c.turn_radius > 0)
                                      : std::abs(c.turn_radius - r) <= 1e-3 * std::abs(r);
      // The slice's time, in station time on both sides (0.2 s for the two clocks' epochs).
      const std::int64_t begin = p.start_utime + c.slice_index * p.slice_duration_us;
      const bool in_time =
          c.utime >= begin - 200000 && c.utime < begin + p.slice_duration_us + 200000;
      if (!same || !in_time) {
        std::printf(
            "FAIL: %s at %lld us: command of plan %lld slice %d (turn radius %g m at %lld "
            "us) is not the plan's (%g m from %lld us)\n",
            state_flow.c_str(), static_cast<long long>(s.utime), static_cast<long long>(c.plan_id),
            c.slice_index, c.turn_radius, static_cast<long long>(c.utime), r,
            static_cast<long long>(begin));
        return 1;
      }
      flown.insert(c.plan_id);
    }
    std::printf(
        "firmware%d: %zu plans sent, %zu flown, %d of %d states under a plan, every one "
        "on its slice's turn radius\n",
        i, plans.size(), flown.size(), under_plan, states);
    if (static_cast<int>(flown.size()) < min_plans) {
      std::printf("FAIL: firmware%d flew %zu plans, expected at least %d\n", i, flown.size(),
                  min_plans);
      ok = false;
    }
  }
  return ok ? 0 : 1;
}
