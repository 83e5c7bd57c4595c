// SPDX-License-Identifier: MIT
#include "skyobs/station/live_station.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/gp_model_t.hpp>
#include <skyobs/mission_status_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "dsaam/system.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/msgs/decode.hpp"
#include "skyobs/station/cloud_station.hpp"
#include "skyobs/station/live_inbox.hpp"
#include "skyobs/util/atomic_file.hpp"

namespace skyobs::station {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::size_t kStationQueue = 64;  // [messages] mapper and planner inputs

std::int64_t micros(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * 1e6));
}

// [us since the Unix epoch] the clock the vehicles stamp with and the pacer agrees on.
std::int64_t wall_now_us() {
  return dsaam::Pacer::realtime_now_ns() / 1000;
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The q-quantile (nearest rank) of `v`, NaN when empty.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

json summary(const std::vector<double>& v) {
  if (v.empty()) return json{{"n", 0}};
  return {{"n", v.size()},
          {"p50", quantile(v, 0.5)},
          {"p99", quantile(v, 0.99)},
          {"max", *std::max_element(v.begin(), v.end())}};
}

}  // namespace

struct LiveStation::Impl {
  LiveStationOptions o;
  int n = 0;
  std::int64_t tick_us = 0, lag_us = 0, lead_us = 0, period_us = 0;
  std::unique_ptr<lcm::LCM> rx, tx;
  std::unique_ptr<link::LinkSigner> signer;
  std::mutex put_mu;  // tx and signer, shared by the taps

  // What the threads share (the receive thread, the live node's, the plan tap's, the main one).
  std::mutex mu;
  std::unique_ptr<LiveInbox> inbox;
  std::int64_t epoch_us = 0;  // [us since the Unix epoch] station time 0
  struct FlowFigures {
    std::uint64_t taken = 0, late = 0;
    std::vector<double> delay_ms;  // arrival - stamp
  };
  std::map<std::string, FlowFigures> flows;
  std::int64_t served_until = 0;      // [us, station] the last tick served
  std::int64_t last_state_in_us = 0;  // [us, wall] the last arrival emitted
  std::int64_t last_sample_in_us = 0;
  std::map<std::int64_t, std::int64_t> period_last_in;  // plan time -> last arrival it took
  struct PlanSent {
    std::int64_t t = 0;         // [us, station] plan time
    double latency_s = 0;       // from the period's last message in to the last plan sent
    double since_period_s = 0;  // from the period's end (wall) to the last plan sent
    double margin_s = 0;        // first slice's start - when it was sent
  };
  std::vector<PlanSent> plans;
  std::map<std::int64_t, int> sent_at;     // plan time -> plans of it sent
  std::vector<std::int64_t> plan_wall_us;  // per vehicle: when its last plan was sent
  std::uint64_t plans_not_ready = 0;
  std::vector<std::string> lines;  // for the status stream (printed by the main thread)

  // The log, written as the run goes (the recorder tap's thread only): every event before
  // the earliest of the periodic flows' last recorded times is final, since every node's
  // later events are stamped at or after it (the live node's messages of a tick are
  // recorded after its status of that tick). So a run that dies still leaves its log up to
  // a replan period or so before; a run that ends writes the rest.
  std::unique_ptr<mission::LcmLogWriter> log;
  std::map<std::string, dsaam::Time> last_periodic;
  dsaam::Time written_until = 0;
  void record(mission::FlowRecorder& recorder, const std::string& flow, const dsaam::Message& m) {
    recorder.record(flow, m);
    const auto it = last_periodic.find(flow);
    if (it == last_periodic.end()) return;
    it->second = m.t;
    dsaam::Time w = dsaam::kTimeMax;
    for (const auto& [f, t] : last_periodic) w = std::min(w, t);
    if (w <= written_until) return;
    for (const mission::LogEvent& e : recorder.take_sorted_before(w)) log->write(e);
    log->flush();
    written_until = w;
  }

  void receive(const std::string& channel, const std::uint8_t* data, std::size_t size) {
    const std::int64_t now = wall_now_us();
    std::lock_guard<std::mutex> lock(mu);
    inbox->receive(channel, data, size, now);
  }

  // The live node's tick of time t: what arrived stamped before t, emitted at t.
  template <class T, class Take>
  void forward(dsaam::Node& node, const std::vector<dsaam::EventOutput<T>>& outs, const char* kind,
               std::int64_t t, Take take, std::int64_t* last_in) {
    std::vector<std::int64_t> arrivals;
    for (int i = 0; i < n; ++i) {
      const std::vector<T> msgs = take(i, t, &arrivals);
      FlowFigures& f = flows["firmware" + std::to_string(i) + "/" + kind];
      for (std::size_t k = 0; k < msgs.size(); ++k) {
        if (msgs[k].utime < served_until) {
          ++f.late;  // arrived after its tick was served
          continue;
        }
        node.emit(outs[static_cast<std::size_t>(i)], msgs[k]);
        ++f.taken;
        f.delay_ms.push_back(1e-3 * static_cast<double>(arrivals[k] - (epoch_us + msgs[k].utime)));
        *last_in = std::max(*last_in, arrivals[k]);
      }
    }
  }

  void tick(dsaam::Node& node, const std::vector<dsaam::EventOutput<aircraft_state_t>>& states,
            const std::vector<dsaam::EventOutput<wind_sample_t>>& samples, dsaam::Time t,
            mission_status_t& m) {
    std::lock_guard<std::mutex> lock(mu);
    LiveInbox& in = *inbox;
    forward(
        node, states, "state", t,
        [&in](int i, std::int64_t tt, std::vector<std::int64_t>* a) {
          return in.take_states(i, tt, a);
        },
        &last_state_in_us);
    // The plan of t follows the states of t, the model of t the samples before t.
    if (t % period_us == 0) period_last_in[t] = std::max(last_state_in_us, last_sample_in_us);
    forward(
        node, samples, "wind_sample", t,
        [&in](int i, std::int64_t tt, std::vector<std::int64_t>* a) {
          return in.take_wind_samples(i, tt, a);
        },
        &last_sample_in_us);
    served_until = t;
    m = mission_status_t{};
    m.utime = t;
    m.mission = mission_status_t::MISSION_CLOUD;
    m.phase = mission_status_t::PHASE_MAPPING;
    m.iteration = static_cast<std::int32_t>(plans.size());
    m.num_uavs = n;
    std::string stale;
    for (const VehicleStatus& v : in.vehicles()) {
      m.energy_j.push_back(v.state ? v.state->energy_j : std::nan(""));
      if (v.stale)
        stale += (stale.empty() ? "" : " ") + std::string("firmware") +
                 std::to_string(m.energy_j.size() - 1);
    }
    m.gp_sample_count = 0;
    for (double& w : m.wind_rmse_W) w = std::nan("");
    m.keyframe_count = 0;
    m.slam_position_rmse = std::nan("");
    m.coverage_fraction = std::nan("");
    m.message = stale.empty() ? "" : "stale: " + stale;
  }

  // On the wire, signed if there is a key. Called from the taps' threads only.
  template <class T>
  void put(const std::string& channel, const T& msg) {
    std::lock_guard<std::mutex> lock(put_mu);  // the signer's timestamps, one at a time
    const std::vector<std::uint8_t> bytes =
        link::wire_bytes(signer.get(), channel, msgs::encode(msg));
    tx->publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }

  // For the operator's view (the ROS bridge): every model, and the status once a second.
  void show(const std::string& flow, const dsaam::Message& msg) {
    if (flow == "mapper/gp_model") {
      gp_model_t m = *static_cast<const gp_model_t*>(msg.payload.get());
      m.utime += epoch_us;
      for (gp_sample_t& sm : m.samples) sm.utime += epoch_us;
      put(flow, m);
    } else if (msg.t % 1000000 == 0) {
      mission_status_t m = *static_cast<const mission_status_t*>(msg.payload.get());
      m.utime += epoch_us;
      put(flow, m);
    }
  }

  // The plan tap: each plan goes on the wire as soon as the planner emits it.
  void publish(const std::string& flow, const dsaam::Message& msg) {
    const auto& plan = *static_cast<const control_plan_t*>(msg.payload.get());
    const int uav = plan.uav_id;
    if (plan.num_slices == 0) {  // not ready: no model or not every vehicle heard yet
      std::lock_guard<std::mutex> lock(mu);
      ++plans_not_ready;
      return;
    }
    control_plan_t wire = plan;
    wire.utime += epoch_us;
    wire.start_utime += epoch_us;
    put(flow, wire);
    const std::int64_t now = wall_now_us();
    std::lock_guard<std::mutex> lock(mu);
    plan_wall_us[static_cast<std::size_t>(uav)] = now;
    if (++sent_at[msg.t] < n) return;
    PlanSent p;
    p.t = msg.t;
    const auto in = period_last_in.find(msg.t);
    p.latency_s = in == period_last_in.end() || in->second == 0
                      ? std::nan("")
                      : 1e-6 * static_cast<double>(now - in->second);
    p.since_period_s = 1e-6 * static_cast<double>(now - (epoch_us + msg.t));
    p.margin_s = 1e-6 * static_cast<double>(wire.start_utime - now);
    plans.push_back(p);
    lines.push_back(
        fmt::format("station: t={:.1f} s: plan {} sent, {:.2f} s after its last "
                    "message in, first slice {:.2f} s ahead",
                    1e-6 * static_cast<double>(msg.t), plan.plan_id, p.latency_s, p.margin_s));
  }

  // One line per replan period: each vehicle's last word, battery, plan age, stale or not.
  std::string status_line(std::int64_t now_us, std::int64_t station_t) {
    std::string line = fmt::format("station: t={:.0f} s", 1e-6 * static_cast<double>(station_t));
    const std::vector<VehicleStatus>& vs = inbox->vehicles();
    for (std::size_t i = 0; i < vs.size(); ++i) {
      const VehicleStatus& v = vs[i];
      line += fmt::format(" | firmware{}", i);
      if (!v.heard) {
        line += " never heard";
        continue;
      }
      line += fmt::format(" {} {:.1f} s ago", v.stale ? "STALE, last heard" : "heard",
                          1e-6 * static_cast<double>(now_us - v.last_heard_us));
      if (v.state) line += fmt::format(", battery {:.0f} kJ", 1e-3 * v.state->energy_j);
      if (plan_wall_us[i] > 0)
        line += fmt::format(", plan {:.1f} s old",
                            1e-6 * static_cast<double>(now_us - plan_wall_us[i]));
      else
        line += ", no plan yet";
    }
    std::uint64_t refused = 0;
    for (const auto& [why, count] : inbox->refused()) refused += count;
    std::uint64_t late = 0;
    for (const auto& [name, f] : flows) late += f.late;
    line += fmt::format(" | refused {}, late {}", refused, late);
    return line;
  }
};

LiveStation::LiveStation(LiveStationOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.o = std::move(options);
  s.o.config.validate("live station");
  s.n = s.o.config.num_uavs;
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("live station: " + what);
  };
  check(s.o.tick_s > 0 && s.o.tick_s <= 1,
        fmt::format("tick {} s, expected in (0, 1]", s.o.tick_s));
  s.tick_us = micros(s.o.tick_s);
  s.period_us = micros(s.o.config.replan_period_s);
  check(s.period_us % s.tick_us == 0,
        fmt::format("the replan period {} s is not a multiple of the tick {} s",
                    s.o.config.replan_period_s, s.o.tick_s));
  check(s.o.tolerance_s >= 0 && s.o.tolerance_s < s.o.config.replan_period_s,
        fmt::format("tolerance {} s, expected in [0, the replan period {} s)", s.o.tolerance_s,
                    s.o.config.replan_period_s));
  check(s.o.plan_lead_s > s.o.tolerance_s && s.o.plan_lead_s < s.o.config.replan_period_s,
        fmt::format("plan lead {} s, expected after the tolerance {} s and before the replan "
                    "period {} s",
                    s.o.plan_lead_s, s.o.tolerance_s, s.o.config.replan_period_s));
  check(s.o.duration_s >= 0, fmt::format("duration {} s, expected >= 0", s.o.duration_s));
  s.lag_us = micros(s.o.tolerance_s);
  s.lead_us = micros(s.o.plan_lead_s);
  s.rx = std::make_unique<lcm::LCM>(s.o.lcm_url);
  s.tx = std::make_unique<lcm::LCM>(s.o.lcm_url);
  if (!s.rx->good() || !s.tx->good())
    throw std::invalid_argument("live station: --lcm-url '" + s.o.lcm_url + "' cannot be opened");
  if (s.o.key) s.signer = std::make_unique<link::LinkSigner>(*s.o.key, "station");
  s.plan_wall_us.assign(static_cast<std::size_t>(s.n), 0);
}

LiveStation::~LiveStation() = default;

LiveStationResult LiveStation::run(const std::atomic<int>& stop, std::ostream& status) {
  Impl& s = *impl_;
  const int n = s.n;
  CloudStation station(s.o.config, s.lead_us);
  dsaam::System system;
  dsaam::Node& live = system.add_node("live");
  std::vector<dsaam::EventOutput<aircraft_state_t>> states;
  std::vector<dsaam::EventOutput<wind_sample_t>> samples;
  for (int i = 0; i < n; ++i) {
    const std::string v = "firmware" + std::to_string(i);
    states.push_back(live.publish_event<aircraft_state_t>(v + "/state"));
    samples.push_back(live.publish_event<wind_sample_t>(v + "/wind_sample"));
  }
  live.publish<mission_status_t>(
      "live/status",
      [&s, &live, &states, &samples](dsaam::Time t, mission_status_t& m) {
        s.tick(live, states, samples, t, m);
        return t + s.tick_us;
      },
      dsaam::OutputOptions{s.tick_us, dsaam::FlowType::kPrediction, {}});
  station.declare_mapper(system.add_node("mapper", kStationQueue));
  station.declare_planner(system.add_node("planner", kStationQueue));

  const dsaam::Topology topology = system.topology();
  mission::FlowRecorder recorder(topology);
  fs::create_directories(s.o.out_dir);
  const std::string log_path = (fs::path(s.o.out_dir) / "log.lcm").string();
  s.log = std::make_unique<mission::LcmLogWriter>(log_path);
  s.last_periodic["live/status"] = 0;
  s.last_periodic["mapper/gp_model"] = 0;
  for (int i = 0; i < n; ++i) s.last_periodic["planner/plan" + std::to_string(i)] = 0;
  system.tap({}, [&s, &recorder](const std::string& flow, const dsaam::Message& m) {
    s.record(recorder, flow, m);
  });
  std::vector<std::string> plan_flows;
  for (int i = 0; i < n; ++i) plan_flows.push_back("planner/plan" + std::to_string(i));
  // Two taps, so that a model (large) never delays a plan.
  system.tap(plan_flows,
             [&s](const std::string& flow, const dsaam::Message& m) { s.publish(flow, m); });
  system.tap({"mapper/gp_model", "live/status"},
             [&s](const std::string& flow, const dsaam::Message& m) { s.show(flow, m); });

  // Station time 0 is a moment from now; the nodes run `tolerance` behind it.
  s.epoch_us = wall_now_us() + 20000;
  InboxOptions io;
  io.num_uavs = n;
  io.stale_after_s = s.o.stale_after_s;
  io.epoch_utime = s.epoch_us;
  io.key = s.o.key;
  s.inbox = std::make_unique<LiveInbox>(io);
  s.rx->subscribeFunction(
      "firmware[0-9]+/(state|wind_sample)",
      +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, Impl* impl) {
        impl->receive(channel, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size);
      },
      &s);
  std::atomic<bool> rx_stop{false};
  std::thread receiver([&s, &rx_stop] {
    while (!rx_stop.load(std::memory_order_relaxed)) s.rx->handleTimeout(50);
  });

  dsaam::RunOptions ro;
  ro.pacing.factor = 1;
  // The boundary's ticks wait for the tolerance on purpose: a tick is never "late" for it.
  ro.pacing.behind_threshold_s = 1.0;
  ro.epoch_realtime_ns = (s.epoch_us + s.lag_us) * 1000;
  if (s.o.duration_s > 0) {
    const std::int64_t d = micros(s.o.duration_s);
    ro.stop = (d + s.tick_us - 1) / s.tick_us * s.tick_us;
  }
  const double cpu0 = cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  status << fmt::format(
                "station: live on {} for firmware0..{}, {}; plans every {:g} s starting {:g} s "
                "ahead; Ctrl-C ends it\n",
                s.o.lcm_url, n - 1, s.o.key ? "signed (" + s.o.key->path + ")" : "unsigned",
                s.o.config.replan_period_s, s.o.plan_lead_s)
         << std::flush;

  std::atomic<bool> done{false};
  std::exception_ptr error;
  dsaam::RunStats stats;
  system.start(ro);
  std::thread joiner([&] {
    try {
      stats = system.join();
    } catch (...) {
      error = std::current_exception();
    }
    done = true;
  });
  std::int64_t stop_us = ro.stop;
  bool stopping = false;
  std::int64_t next_status = s.period_us + s.period_us / 2;
  while (!done.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (stop.load() != 0 && !stopping) {
      stopping = true;
      stop_us = system.request_stop(s.tick_us, s.tick_us);
      status << fmt::format("station: stopping at t={:.1f} s\n",
                            1e-6 * static_cast<double>(stop_us));
    }
    const std::int64_t now = wall_now_us();
    std::vector<std::string> out;
    {
      std::lock_guard<std::mutex> lock(s.mu);
      for (std::string& l : s.inbox->update(now)) out.push_back("station: " + l);
      for (std::string& l : s.inbox->take_log()) out.push_back(std::move(l));
      for (std::string& l : s.lines) out.push_back(std::move(l));
      s.lines.clear();
      const std::int64_t station_t = now - s.epoch_us;
      if (station_t >= next_status) {
        out.push_back(s.status_line(now, station_t));
        next_status += s.period_us;
      }
    }
    for (const std::string& l : out) status << l << "\n";
    status << std::flush;
  }
  joiner.join();
  rx_stop = true;
  receiver.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = cpu_seconds() - cpu0;
  if (error) std::rethrow_exception(error);

  // The rest of the log, the timing and the configuration.
  for (const mission::LogEvent& e : recorder.take_sorted()) s.log->write(e);
  s.log.reset();
  LiveStationResult r;
  r.stop_us = stop_us;
  r.wall_s = wall_s;
  r.plans_sent = static_cast<int>(s.plans.size());
  r.log_path = log_path;
  r.timing_path = (fs::path(s.o.out_dir) / "timing.json").string();
  util::write_file_atomically(fs::path(s.o.out_dir) / "mission.yaml", mission::to_yaml(s.o.config));
  std::lock_guard<std::mutex> lock(s.mu);
  std::vector<double> latency, since_period, margin;
  json plans = json::array();
  for (const Impl::PlanSent& p : s.plans) {
    if (std::isfinite(p.latency_s)) latency.push_back(p.latency_s);
    since_period.push_back(p.since_period_s);
    margin.push_back(p.margin_s);
    plans.push_back({{"t_s", 1e-6 * static_cast<double>(p.t)},
                     {"latency_s", std::isfinite(p.latency_s) ? json(p.latency_s) : json()},
                     {"since_period_end_s", p.since_period_s},
                     {"first_slice_ahead_s", p.margin_s}});
  }
  json flows = json::object();
  for (const auto& [name, f] : s.flows) {
    flows[name] = {{"taken", f.taken}, {"late", f.late}, {"delay_ms", summary(f.delay_ms)}};
  }
  json refused = json::object();
  for (const auto& [why, count] : s.inbox->refused()) refused[to_string(why)] = count;
  const json timing = {
      {"lcm_url", s.o.lcm_url},
      {"uavs", n},
      {"signed", s.o.key.has_value()},
      {"tick_s", s.o.tick_s},
      {"tolerance_s", s.o.tolerance_s},
      {"plan_lead_s", s.o.plan_lead_s},
      {"epoch_utime", s.epoch_us},
      {"stop_s", 1e-6 * static_cast<double>(stop_us)},
      {"wall_s", wall_s},
      {"cpu_s", cpu_s},
      {"cpu_share", wall_s > 0 ? cpu_s / wall_s : 0.0},
      {"gp_fit_s", station.wall_times().gp_fit_s},
      {"planning_s", station.wall_times().planning_s},
      {"plan_latency_s", summary(latency)},
      {"plan_since_period_end_s", summary(since_period)},
      {"first_slice_ahead_s",
       margin.empty() ? json() : json(*std::min_element(margin.begin(), margin.end()))},
      {"plans", plans},
      {"plans_not_ready", s.plans_not_ready},
      {"accepted", s.inbox->accepted()},
      {"flows", flows},
      {"refused", refused},
      {"dsaam", json::parse(stats.timing.to_json())}};
  util::write_file_atomically(r.timing_path, timing.dump(1) + "\n");
  return r;
}

}  // namespace skyobs::station
