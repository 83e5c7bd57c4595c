// SPDX-License-Identifier: MIT
#include "skyobs/station/replay.hpp"
#include "skyobs/msgs/decode.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/gp_model_t.hpp>
#include <skyobs/mission_status_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "dsaam/codec.hpp"
#include "dsaam/envelope.hpp"
#include "dsaam/error.hpp"
#include "dsaam/system.hpp"
#include "skyobs/station/cloud_station.hpp"

namespace skyobs::station {

using mission::CloudMissionConfig;
using mission::FlowRecorder;
using mission::LogEvent;
namespace {

// A recorded message: its DSAAM times and its payload's LCM encoding.
struct Recorded {
  dsaam::Time t = 0, next = 0;
  std::shared_ptr<const void> payload;
  std::vector<std::uint8_t> bytes;  // payload encoding
};

// `event`: the flow is an event flow (a live station's vehicles), whose next is its t.
template <class T>
std::vector<Recorded> collect(const std::vector<LogEvent>& log, const std::string& channel,
                              bool event = false) {
  std::vector<Recorded> out;
  for (const LogEvent& e : log) {
    if (e.channel != channel) continue;
    const dsaam::DecodedData d =
        event ? dsaam::decode_event_data(dsaam::codec_for<T>(), e.data.data(), e.data.size())
              : dsaam::decode_data(dsaam::codec_for<T>(), e.data.data(), e.data.size());
    if (!d.ok) {
      throw std::invalid_argument("replay: recorded '" + channel + "' at utime " +
                                  std::to_string(e.utime) + ": " + d.error);
    }
    Recorded r;
    r.t = d.message.t;
    r.next = d.message.next;
    r.payload = d.message.payload;
    r.bytes.assign(e.data.begin(), e.data.end() - dsaam::header_size());
    out.push_back(std::move(r));
  }
  return out;
}

std::string seconds(dsaam::Time t) {
  std::ostringstream os;
  os << 1e-6 * t << " s";
  return os.str();
}

template <class V>
std::string pair(const V& a, const V& b) {
  std::ostringstream os;
  os.precision(17);
  os << a << " (replayed) vs " << b << " (recorded)";
  return os.str();
}

std::string diff_plan(const control_plan_t& a, const control_plan_t& b) {
  if (a.num_slices != b.num_slices) return "num_slices " + pair(a.num_slices, b.num_slices);
  if (a.plan_id != b.plan_id) return "plan_id " + pair(a.plan_id, b.plan_id);
  for (int j = 0; j < a.num_slices; ++j) {
    if (a.turn_radius[j] != b.turn_radius[j]) {
      return "turn_radius[" + std::to_string(j) + "] " + pair(a.turn_radius[j], b.turn_radius[j]);
    }
    if (a.p_in[j] != b.p_in[j]) {
      return "p_in[" + std::to_string(j) + "] " + pair(a.p_in[j], b.p_in[j]);
    }
  }
  if (a.utility != b.utility) return "utility " + pair(a.utility, b.utility);
  return "encoding";
}

std::string diff_model(const gp_model_t& a, const gp_model_t& b) {
  if (a.num_samples != b.num_samples) return "num_samples " + pair(a.num_samples, b.num_samples);
  static const char* kComponent[3] = {"u", "v", "w"};
  for (int c = 0; c < 3; ++c) {
    const gp_hyperparameters_t &ha = a.hyperparameters[c], &hb = b.hyperparameters[c];
    const std::string g = std::string("hyperparameters[") + kComponent[c] + "].";
    for (int d = 0; d < 3; ++d) {
      if (ha.length_scale[d] != hb.length_scale[d]) {
        return g + "length_scale[" + std::to_string(d) + "] " +
               pair(ha.length_scale[d], hb.length_scale[d]);
      }
    }
    if (ha.length_scale_t != hb.length_scale_t) {
      return g + "length_scale_t " + pair(ha.length_scale_t, hb.length_scale_t);
    }
    if (ha.sigma_f != hb.sigma_f) return g + "sigma_f " + pair(ha.sigma_f, hb.sigma_f);
    if (ha.sigma_n != hb.sigma_n) return g + "sigma_n " + pair(ha.sigma_n, hb.sigma_n);
  }
  for (int s = 0; s < a.num_samples; ++s) {
    if (a.samples[s].utime != b.samples[s].utime) {
      return "samples[" + std::to_string(s) + "].utime " +
             pair(a.samples[s].utime, b.samples[s].utime);
    }
  }
  return "encoding (samples' values)";
}

// Compares what the fresh ground station emits on a flow with the recording.
template <class T>
class Checker {
 public:
  Checker(std::string flow, std::vector<Recorded> recorded, int* compared,
          std::string (*diff)(const T&, const T&))
      : flow_(std::move(flow)), recorded_(std::move(recorded)), compared_(compared), diff_(diff) {}

  void operator()(const T& msg, dsaam::Time t, dsaam::Time next) {
    const std::string at = "'" + flow_ + "' at t = " + seconds(t);
    if (index_ >= recorded_.size()) {
      throw std::runtime_error(at + ": the replay emits a message the recording does not have");
    }
    const Recorded& r = recorded_[index_++];
    if (r.t != t || r.next != next) {
      throw std::runtime_error(at + ": timestamps (" + seconds(t) + ", next " + seconds(next) +
                               ") differ from the recording's (" + seconds(r.t) + ", next " +
                               seconds(r.next) + ")");
    }
    std::vector<std::uint8_t> bytes;
    dsaam::codec_for<T>().encode(&msg, bytes);
    if (bytes != r.bytes) {
      throw std::runtime_error(at + ": differs from the recording: " +
                               diff_(msg, *static_cast<const T*>(r.payload.get())));
    }
    ++*compared_;
  }

  std::size_t remaining() const { return recorded_.size() - index_; }
  const std::string& flow() const { return flow_; }

 private:
  std::string flow_;
  std::vector<Recorded> recorded_;
  std::size_t index_ = 0;
  int* compared_;
  std::string (*diff_)(const T&, const T&);
};

// Publishes a recorded flow again with its recorded times.
template <class T>
void republish(dsaam::Node& node, const std::string& flow, std::vector<Recorded> recorded) {
  if (recorded.empty()) throw std::invalid_argument("replay: the log has no '" + flow + "'");
  const dsaam::Time start = recorded.front().t;
  auto data = std::make_shared<std::vector<Recorded>>(std::move(recorded));
  auto index = std::make_shared<std::size_t>(0);
  node.publish<T>(
      flow,
      [data, index, flow](dsaam::Time t, T& msg) -> dsaam::Time {
        if (*index >= data->size()) {
          // The recording ended (the mission's stop): nothing more will be asked before it.
          throw std::runtime_error("replay: '" + flow +
                                   "' asked beyond the recording at t = " + seconds(t));
        }
        const Recorded& r = (*data)[(*index)++];
        msg = *static_cast<const T*>(r.payload.get());
        return r.next;
      },
      dsaam::OutputOptions{start, dsaam::FlowType::kPrediction, {}});
}

// The recorded messages of an event flow, emitted again by `node` on `out` in the callback of
// their recorded time.
template <class T>
struct Reemitter {
  dsaam::EventOutput<T> out;
  std::vector<Recorded> recorded;
  std::size_t index = 0;
  void at(dsaam::Node& node, dsaam::Time t) {
    for (; index < recorded.size() && recorded[index].t <= t; ++index) {
      if (recorded[index].t < t)
        throw std::runtime_error("replay: a recorded event message at t = " +
                                 seconds(recorded[index].t) + " is not at a tick of live/status");
      node.emit(out, *static_cast<const T*>(recorded[index].payload.get()));
    }
  }
};

// A live station's boundary node again (skyobs/station/live_station.hpp): its clock
// live/status at its recorded times, and at each tick the vehicles' messages it emitted then,
// on the same event flows. @return the run's stop time (the last tick's next).
dsaam::Time republish_live(dsaam::Node& node, int n, const std::vector<LogEvent>& log) {
  struct Live {
    std::vector<Recorded> ticks;
    std::size_t index = 0;
    std::vector<Reemitter<aircraft_state_t>> states;
    std::vector<Reemitter<wind_sample_t>> samples;
  };
  auto live = std::make_shared<Live>();
  for (int i = 0; i < n; ++i) {
    const std::string v = "firmware" + std::to_string(i);
    live->states.push_back({node.publish_event<aircraft_state_t>(v + "/state"),
                            collect<aircraft_state_t>(log, v + "/state", true)});
    live->samples.push_back({node.publish_event<wind_sample_t>(v + "/wind_sample"),
                             collect<wind_sample_t>(log, v + "/wind_sample", true)});
  }
  live->ticks = collect<mission_status_t>(log, "live/status");
  const dsaam::Time start = live->ticks.front().t, stop = live->ticks.back().next;
  node.publish<mission_status_t>(
      "live/status",
      [live, &node](dsaam::Time t, mission_status_t& msg) -> dsaam::Time {
        const Recorded& r = live->ticks.at(live->index++);
        msg = *static_cast<const mission_status_t*>(r.payload.get());
        for (auto& s : live->states) s.at(node, t);
        for (auto& s : live->samples) s.at(node, t);
        return r.next;
      },
      dsaam::OutputOptions{start, dsaam::FlowType::kPrediction, {}});
  return stop;
}

}  // namespace

ReplayResult replay_ground_station(const CloudMissionConfig& config,
                                   const std::vector<LogEvent>& log) {
  config.validate("replay");
  const int n = config.num_uavs;
  const bool live = std::any_of(log.begin(), log.end(),
                                [](const LogEvent& e) { return e.channel == "live/status"; });
  std::vector<std::vector<Recorded>> recorded_plans;
  for (int i = 0; i < n; ++i)
    recorded_plans.push_back(collect<control_plan_t>(log, "planner/plan" + std::to_string(i)));
  // A live station starts each plan of time T at T + its plan lead; the recorded plans say
  // which (the simulated mission's is 0).
  dsaam::Time lead = 0;
  if (!recorded_plans[0].empty()) {
    const Recorded& r = recorded_plans[0].front();
    lead = static_cast<const control_plan_t*>(r.payload.get())->start_utime - r.t;
  }
  dsaam::System system;
  dsaam::Time stop = static_cast<dsaam::Time>(std::llround(config.duration_s * 1e6)) + 1;
  if (live) {
    stop = republish_live(system.add_node("live"), n, log);
  } else {
    dsaam::Node& onboard = system.add_node("replay/onboard");
    for (int i = 0; i < n; ++i) {
      const std::string id = std::to_string(i);
      std::vector<Recorded> samples = collect<wind_sample_t>(log, "firmware" + id + "/wind_sample");
      std::vector<Recorded> states = collect<aircraft_state_t>(log, "firmware" + id + "/state");
      // A partial log (a run cut short: partial.json) covers each flow up to its last
      // message's next: the replay ends where the first flow's recording does.
      for (const std::vector<Recorded>* r : {&samples, &states})
        if (!r->empty()) stop = std::min(stop, r->back().next);
      republish<wind_sample_t>(onboard, "firmware" + id + "/wind_sample", std::move(samples));
      republish<aircraft_state_t>(onboard, "firmware" + id + "/state", std::move(states));
    }
  }
  CloudStation station(config, lead);
  station.declare_mapper(system.add_node("mapper", live ? 64 : 3));
  station.declare_planner(system.add_node("planner", live ? 64 : 3));

  ReplayResult result;
  dsaam::Node& check = system.add_node("replay/check");
  auto models = std::make_shared<Checker<gp_model_t>>("mapper/gp_model",
                                                      collect<gp_model_t>(log, "mapper/gp_model"),
                                                      &result.models_compared, &diff_model);
  check.subscribe<gp_model_t>(
      "mapper/gp_model",
      [models](const gp_model_t& m, dsaam::Time t, dsaam::Time next) { (*models)(m, t, next); });
  std::vector<std::shared_ptr<Checker<control_plan_t>>> plans;
  for (int i = 0; i < n; ++i) {
    const std::string flow = "planner/plan" + std::to_string(i);
    plans.push_back(std::make_shared<Checker<control_plan_t>>(
        flow, std::move(recorded_plans[static_cast<std::size_t>(i)]), &result.plans_compared,
        &diff_plan));
    auto c = plans.back();
    check.subscribe<control_plan_t>(
        flow, [c](const control_plan_t& m, dsaam::Time t, dsaam::Time next) { (*c)(m, t, next); });
  }
  const dsaam::Topology topology = system.topology();
  FlowRecorder recorder(topology);
  system.tap({"mapper/gp_model"}, [&recorder](const std::string& flow, const dsaam::Message& m) {
    recorder.record(flow, m);
  });
  for (int i = 0; i < n; ++i) {
    system.tap({"planner/plan" + std::to_string(i)},
               [&recorder](const std::string& flow, const dsaam::Message& m) {
                 recorder.record(flow, m);
               });
  }
  dsaam::RunOptions options;
  options.stop = stop;
  try {
    system.run(options);
  } catch (const dsaam::NodeError& e) {
    result.first_difference = e.what();
  }
  result.log = recorder.take_sorted();
  if (result.first_difference.empty()) {
    if (models->remaining() > 0) {
      result.first_difference = "'mapper/gp_model': " + std::to_string(models->remaining()) +
                                " recorded models were not reproduced";
    }
    for (const auto& p : plans) {
      if (result.first_difference.empty() && p->remaining() > 0) {
        result.first_difference = "'" + p->flow() + "': " + std::to_string(p->remaining()) +
                                  " recorded plans were not reproduced";
      }
    }
  }
  result.identical = result.first_difference.empty();
  return result;
}

}  // namespace skyobs::station
