// SPDX-License-Identifier: MIT
#include "skyobs/bridge_ros/cloud_view.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <Eigen/Geometry>

#include "dsaam/envelope.hpp"
#include "skyobs/link/link_signing.hpp"
#include "skyobs/msgs/decode.hpp"

namespace skyobs::bridge_ros {
namespace {

constexpr std::int64_t kHistoryUs = 60'000'000;  // [us] states kept for the roll-outs

[[noreturn]] void invalid(const std::string& field, double value, const std::string& expected) {
  std::ostringstream s;
  s << "bridge_ros::CloudViewConfig: " << field << " = " << value << ", expected " << expected;
  throw std::invalid_argument(s.str());
}

std::int64_t micros(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * 1e6));
}

firmware::AircraftState to_aircraft(const aircraft_state_t& s) {
  firmware::AircraftState x;
  x.p_WB = Eigen::Vector3d(s.p_WB[0], s.p_WB[1], s.p_WB[2]);
  x.psi = s.psi;
  x.gamma = s.gamma;
  x.energy_j = s.energy_j;
  return x;
}

firmware::AircraftCommand command_of(const aircraft_state_t& s) {
  firmware::AircraftCommand u;
  u.turn_radius = s.command.turn_radius;
  u.p_in = s.command.p_in;
  u.airspeed =
      std::isfinite(s.command.airspeed) && s.command.airspeed > 0 ? s.command.airspeed : s.airspeed;
  return u;
}

std_msgs::ColorRGBA rgba(double r, double g, double b, double a = 1.0) {
  std_msgs::ColorRGBA c;
  c.r = static_cast<float>(r);
  c.g = static_cast<float>(g);
  c.b = static_cast<float>(b);
  c.a = static_cast<float>(a);
  return c;
}

geometry_msgs::Point point(const Eigen::Vector3d& p) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  return q;
}

// The colours the operator (and the rviz screenshot test) looks for.
const std_msgs::ColorRGBA kBoxColor = rgba(1.0, 0.0, 1.0);    // magenta
const std_msgs::ColorRGBA kUavColor = rgba(1.0, 1.0, 0.0);    // yellow
const std_msgs::ColorRGBA kStaleColor = rgba(0.5, 0.5, 0.5);  // grey: the station lost it

// Vertical wind on a diverging scale: blue (sink) - white (0) - red (updraft).
std_msgs::ColorRGBA diverging_color(double w, double w_max) {
  const double s = std::clamp(w / w_max, -1.0, 1.0);
  return s >= 0 ? rgba(1.0, 1.0 - s, 1.0 - s) : rgba(1.0 + s, 1.0 + s, 1.0);
}

// Low utility red, high utility green.
std_msgs::ColorRGBA utility_color(double u, double lo, double hi) {
  const double s = std::clamp((u - lo) / (hi - lo), 0.0, 1.0);
  return rgba(1.0 - s, s, 0.2);
}

// A glider seen as flat triangles, in the body frame (FLU) at life size for a 1.3 m span:
// fuselage, wing, tailplane and fin. Both windings of every triangle, so it shows from
// above and below.
std::vector<Eigen::Vector3d> glider_triangles() {
  const std::vector<Eigen::Vector3d> one_side = {
      // fuselage
      {0.6, 0.0, 0.0},
      {-0.6, 0.05, 0.0},
      {-0.6, -0.05, 0.0},
      // wing, two triangles
      {0.12, 0.644, 0.0},
      {0.12, -0.644, 0.0},
      {-0.08, -0.644, 0.0},
      {0.12, 0.644, 0.0},
      {-0.08, -0.644, 0.0},
      {-0.08, 0.644, 0.0},
      // tailplane
      {-0.45, 0.0, 0.0},
      {-0.6, 0.22, 0.0},
      {-0.6, -0.22, 0.0},
      // fin
      {-0.45, 0.0, 0.0},
      {-0.6, 0.0, 0.18},
      {-0.6, 0.0, 0.0},
  };
  std::vector<Eigen::Vector3d> both = one_side;
  for (std::size_t i = 0; i + 2 < one_side.size(); i += 3) {
    both.push_back(one_side[i]);
    both.push_back(one_side[i + 2]);
    both.push_back(one_side[i + 1]);
  }
  return both;
}

}  // namespace

ros::Time stamp_of(std::int64_t utime) {
  if (utime < 0)
    throw std::invalid_argument("bridge_ros::StampOf: utime " + std::to_string(utime) + " < 0");
  return ros::Time(static_cast<std::uint32_t>(utime / 1'000'000),
                   static_cast<std::uint32_t>((utime % 1'000'000) * 1000));
}

void CloudViewConfig::validate() const {
  if (num_uavs < 1 || num_uavs > 64) invalid("num_uavs", num_uavs, "in [1, 64]");
  map.validate();
  if (world_frame.empty())
    throw std::invalid_argument("bridge_ros::CloudViewConfig: world_frame is empty");
  if (!(path_period_s > 0)) invalid("path_period_s", path_period_s, "> 0");
  if (!(marker_period_s > 0)) invalid("marker_period_s", marker_period_s, "> 0");
  if (!(slice_resample_dz > 0)) invalid("slice_resample_dz", slice_resample_dz, "> 0");
  if (!(rollout_step_s > 0)) invalid("rollout_step_s", rollout_step_s, "> 0");
  if (max_wind_arrows < 0) invalid("max_wind_arrows", max_wind_arrows, ">= 0");
  if (!(wind_arrow_scale > 0)) invalid("wind_arrow_scale", wind_arrow_scale, "> 0");
  if (!(uav_model_scale > 0)) invalid("uav_model_scale", uav_model_scale, "> 0");
  if (!(utility_max > utility_min)) invalid("utility_max", utility_max, "> utility_min");
}

CloudView::CloudView(const CloudViewConfig& config)
    : config_(config),
      map_((config.validate(), config.map)),
      model_(firmware::AircraftParams::mako()),
      uavs_(static_cast<std::size_t>(config.num_uavs)) {
  for (int i = 0; i < config_.num_uavs; ++i) {
    uavs_[i].executed.header.frame_id = config_.world_frame;
    uavs_[i].planned.header.frame_id = config_.world_frame;
  }
}

std::string CloudView::uav_frame(int uav) const {
  return config_.uav_frame_prefix + std::to_string(uav);
}

CloudView::Uav& CloudView::at(int uav_id, const char* where) {
  if (uav_id < 0 || uav_id >= config_.num_uavs) {
    throw std::invalid_argument(std::string("bridge_ros::CloudView::") + where + ": uav_id " +
                                std::to_string(uav_id) + ", expected in [0, " +
                                std::to_string(config_.num_uavs) + ")");
  }
  return uavs_[static_cast<std::size_t>(uav_id)];
}

void CloudView::advance(std::int64_t utime, ViewUpdate& update) {
  if (utime > utime_) {
    utime_ = utime;
    update.clock = stamp_of(utime);
  }
  if (!last_marker_utime_ || utime_ - *last_marker_utime_ >= micros(config_.marker_period_s)) {
    last_marker_utime_ = utime_;
    update.markers = true;
  }
}

geometry_msgs::Pose CloudView::pose_of(const firmware::AircraftState& x,
                                       const firmware::AircraftCommand& u) const {
  // R_WB = Rz(yaw) Ry(pitch) Rx(roll), FLU body in ENU (msgs/aircraft_sensors_t.lcm).
  const firmware::Attitude a = model_.attitude_of(x, u);
  const Eigen::Quaterniond q = Eigen::AngleAxisd(a.yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX());
  geometry_msgs::Pose pose;
  pose.position = point(x.p_WB);
  pose.orientation.x = q.x();
  pose.orientation.y = q.y();
  pose.orientation.z = q.z();
  pose.orientation.w = q.w();
  return pose;
}

ViewUpdate CloudView::on_status(const mission_status_t& status) {
  ViewUpdate update;
  const std::string& m = status.message;
  const std::string prefix = "stale:";
  for (int i = 0; i < config_.num_uavs; ++i) {
    bool stale = false;
    if (m.rfind(prefix, 0) == 0) {
      const std::string name = " firmware" + std::to_string(i);
      for (std::size_t at = m.find(name); at != std::string::npos; at = m.find(name, at + 1)) {
        const std::size_t end = at + name.size();
        if (end == m.size() || m[end] == ' ') stale = true;
      }
    }
    Uav& uav = uavs_[static_cast<std::size_t>(i)];
    if (uav.stale != stale) update.markers = true;
    uav.stale = stale;
  }
  advance(status.utime, update);
  return update;
}

ViewUpdate CloudView::on_state(const aircraft_state_t& state, bool truth) {
  ViewUpdate update;
  Uav& uav = at(state.uav_id, "OnState");
  if (truth) uav.has_truth = true;
  if (!truth && uav.has_truth) {  // the truth is shown; the estimate only moves the clock
    advance(state.utime, update);
    return update;
  }
  uav.history.push_back(state);
  while (uav.history.size() > 1 && uav.history.front().utime < state.utime - kHistoryUs) {
    uav.history.pop_front();
  }
  uav.latest = state;
  const geometry_msgs::Pose pose = pose_of(to_aircraft(state), command_of(state));

  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp_of(state.utime);
  tf.header.frame_id = config_.world_frame;
  tf.child_frame_id = uav_frame(state.uav_id);
  tf.transform.translation.x = pose.position.x;
  tf.transform.translation.y = pose.position.y;
  tf.transform.translation.z = pose.position.z;
  tf.transform.rotation = pose.orientation;
  update.transforms.push_back(tf);

  if (!uav.has_path_pose || state.utime - uav.last_path_utime >= micros(config_.path_period_s)) {
    geometry_msgs::PoseStamped p;
    p.header.stamp = tf.header.stamp;
    p.header.frame_id = config_.world_frame;
    p.pose = pose;
    uav.executed.poses.push_back(p);
    uav.executed.header.stamp = p.header.stamp;
    uav.has_path_pose = true;
    uav.last_path_utime = state.utime;
    update.executed_paths.push_back(state.uav_id);
  }
  if (map_.has_model() && (!uav.slice_altitude || std::abs(state.p_WB[2] - *uav.slice_altitude) >=
                                                      config_.slice_resample_dz)) {
    resample(state.uav_id, state.p_WB[2], update);
  }
  advance(state.utime, update);
  return update;
}

void CloudView::resample(int uav, double altitude, ViewUpdate& update) {
  Uav& u = uavs_[static_cast<std::size_t>(uav)];
  const std::int64_t t = std::max(utime_, u.latest ? u.latest->utime : 0);
  u.slice = map_.slice(altitude, 1e-6 * static_cast<double>(t), stamp_of(t));
  u.slice_altitude = altitude;
  update.slices.push_back(uav);
}

ViewUpdate CloudView::on_wind_sample(const wind_sample_t& sample) {
  ViewUpdate update;
  at(sample.uav_id, "OnWindSample");
  samples_.push_back(sample);
  ++wind_sample_count_;
  while (static_cast<int>(samples_.size()) > config_.max_wind_arrows) samples_.pop_front();
  advance(sample.utime, update);
  return update;
}

ViewUpdate CloudView::on_gp_model(const gp_model_t& model) {
  ViewUpdate update;
  map_.set_model(model);
  octree_ = map_.build_octree();
  octree_markers_.markers.assign(
      1, map_.octree_marker(*octree_, stamp_of(std::max<std::int64_t>(model.utime, 0))));
  update.octree = true;
  advance(model.utime, update);
  for (int i = 0; i < config_.num_uavs; ++i) {
    if (uavs_[i].latest) resample(i, uavs_[i].latest->p_WB[2], update);
  }
  return update;
}

ViewUpdate CloudView::on_plan(const control_plan_t& plan) {
  ViewUpdate update;
  Uav& uav = at(plan.uav_id, "OnPlan");
  if (plan.num_slices < 0 || static_cast<std::size_t>(plan.num_slices) != plan.turn_radius.size() ||
      plan.turn_radius.size() != plan.p_in.size() || plan.slice_duration_us <= 0) {
    throw std::invalid_argument(
        "bridge_ros::CloudView::on_plan: plan " + std::to_string(plan.plan_id) + " of uav " +
        std::to_string(plan.uav_id) +
        ": expected num_slices >= 0 matching its arrays and slice_duration_us > 0");
  }
  uav.plan_utility = plan.utility;
  roll_out(plan.uav_id, plan);
  update.planned_paths.push_back(plan.uav_id);
  advance(plan.utime, update);
  return update;
}

void CloudView::roll_out(int uav_id, const control_plan_t& plan) {
  Uav& uav = uavs_[static_cast<std::size_t>(uav_id)];
  nav_msgs::Path& path = uav.planned;
  path.poses.clear();
  path.header.stamp = stamp_of(std::max<std::int64_t>(plan.start_utime, 0));
  if (uav.history.empty()) return;  // nothing to start from: an empty path
  // The last state at or before the plan's start (the first one if all are later).
  auto it = std::upper_bound(uav.history.begin(), uav.history.end(), plan.start_utime,
                             [](std::int64_t t, const aircraft_state_t& s) { return t < s.utime; });
  const aircraft_state_t& s0 = it == uav.history.begin() ? *it : *std::prev(it);

  firmware::AircraftState x = to_aircraft(s0);
  std::int64_t t = s0.utime;
  const std::int64_t step = micros(config_.rollout_step_s);
  auto emit = [&](const firmware::AircraftState& xs, const firmware::AircraftCommand& u,
                  std::int64_t ts) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = config_.world_frame;
    p.header.stamp = stamp_of(std::max<std::int64_t>(ts, 0));
    p.pose = pose_of(xs, u);
    path.poses.push_back(p);
  };
  // Flies [t, end) with u in the mean wind at the start of the interval, one pose per step.
  auto fly = [&](const firmware::AircraftCommand& u, std::int64_t end) {
    const Eigen::Vector3d wind = map_.mean_wind(x.p_WB, 1e-6 * static_cast<double>(t));
    for (std::int64_t ts = t + step; ts < end; ts += step) {
      emit(model_.propagate(x, u, 1e-6 * static_cast<double>(ts - t), wind), u, ts);
    }
    x = model_.propagate(x, u, 1e-6 * static_cast<double>(end - t), wind);
    t = end;
  };
  if (t < plan.start_utime) fly(command_of(s0), plan.start_utime);
  for (int k = 0; k < plan.num_slices; ++k) {
    const std::int64_t a = plan.start_utime + k * plan.slice_duration_us;
    const std::int64_t b = a + plan.slice_duration_us;
    if (b <= t) continue;
    firmware::AircraftCommand u;
    u.turn_radius = plan.turn_radius[static_cast<std::size_t>(k)];
    u.p_in = plan.p_in[static_cast<std::size_t>(k)];
    u.airspeed = plan.airspeed;
    emit(x, u, t);  // the slice's first pose
    fly(u, b);
  }
  if (plan.num_slices > 0) {
    firmware::AircraftCommand u;
    u.turn_radius = plan.turn_radius.back();
    u.p_in = plan.p_in.back();
    u.airspeed = plan.airspeed;
    emit(x, u, t);
  }
}

std::optional<ViewUpdate> CloudView::feed(const std::string& channel, const std::uint8_t* data,
                                          std::size_t size) {
  // The message without what may follow it (DSAAM's header in a log or on a simulation's
  // LCM flows, a live link's signature), decoded within its bytes (msgs::decode): the view
  // listens to live networks.
  std::size_t plain = size;
  if (const auto h = dsaam::read_header(data, size);
      h && h->payload_size >= 0 &&
      static_cast<std::size_t>(h->payload_size) + dsaam::header_size() == size) {
    plain = static_cast<std::size_t>(h->payload_size);
  } else {
    plain = link::plain_size(data, size);
  }
  auto decode = [&](auto& msg) {
    auto d = msgs::decode<std::decay_t<decltype(msg)>>(data, plain);
    if (!d) {
      throw std::invalid_argument("bridge_ros::CloudView::feed: channel '" + channel +
                                  "': " + d.error());
    }
    msg = std::move(d).value();
  };
  auto ends_with = [&](const std::string& suffix) {
    return channel.size() > suffix.size() &&
           channel.compare(channel.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (channel.rfind("flight", 0) == 0 && ends_with("/truth")) {
    if (!config_.show_truth) return std::nullopt;
    aircraft_state_t m;
    decode(m);
    return on_state(m, /*truth=*/true);
  }
  if (channel.rfind("firmware", 0) == 0 && ends_with("/state")) {
    aircraft_state_t m;
    decode(m);
    return on_state(m, /*truth=*/false);
  }
  if (channel.rfind("firmware", 0) == 0 && ends_with("/wind_sample")) {
    wind_sample_t m;
    decode(m);
    return on_wind_sample(m);
  }
  if (channel == "mapper/gp_model") {
    gp_model_t m;
    decode(m);
    return on_gp_model(m);
  }
  if (channel.rfind("planner/plan", 0) == 0) {
    control_plan_t m;
    decode(m);
    return on_plan(m);
  }
  if (channel == "live/status") {
    mission_status_t m;
    decode(m);
    return on_status(m);
  }
  return std::nullopt;
}

std::vector<std::string> CloudView::channels() const {
  std::vector<std::string> c = {"mapper/gp_model", "live/status"};
  for (int i = 0; i < config_.num_uavs; ++i) {
    const std::string id = std::to_string(i);
    for (const std::string& name : {"flight" + id + "/truth", "firmware" + id + "/state",
                                    "firmware" + id + "/wind_sample", "planner/plan" + id})
      if (config_.show_truth || name.rfind("flight", 0) != 0) c.push_back(name);
  }
  return c;
}

visualization_msgs::MarkerArray CloudView::markers() const {
  visualization_msgs::MarkerArray array;
  const ros::Time stamp = stamp_of(utime_);
  auto marker = [&](const std::string& ns, int id, int type) {
    visualization_msgs::Marker m;
    m.header.frame_id = config_.world_frame;
    m.header.stamp = stamp;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = 1.0;
    m.color = rgba(1, 1, 1);
    return m;
  };

  // The mission box: its 12 edges.
  visualization_msgs::Marker box = marker("box", 0, visualization_msgs::Marker::LINE_LIST);
  box.scale.x = 3.0;
  box.color = kBoxColor;
  const Eigen::Vector3d c = config_.map.box_center, h = 0.5 * config_.map.box_size;
  auto corner = [&](int i) {
    return Eigen::Vector3d(c.x() + ((i & 1) ? h.x() : -h.x()), c.y() + ((i & 2) ? h.y() : -h.y()),
                           c.z() + ((i & 4) ? h.z() : -h.z()));
  };
  for (int i = 0; i < 8; ++i) {
    for (int bit : {1, 2, 4}) {
      if (!(i & bit)) {
        box.points.push_back(point(corner(i)));
        box.points.push_back(point(corner(i | bit)));
      }
    }
  }
  array.markers.push_back(box);

  static const std::vector<Eigen::Vector3d> glider = glider_triangles();
  for (int i = 0; i < config_.num_uavs; ++i) {
    const Uav& uav = uavs_[static_cast<std::size_t>(i)];
    if (!uav.latest) continue;
    visualization_msgs::Marker model = marker("uav", i, visualization_msgs::Marker::TRIANGLE_LIST);
    model.pose = pose_of(to_aircraft(*uav.latest), command_of(*uav.latest));
    model.scale.x = model.scale.y = model.scale.z = config_.uav_model_scale;
    const std_msgs::ColorRGBA& color = uav.stale ? kStaleColor : kUavColor;
    model.color = color;
    for (const auto& p : glider) model.points.push_back(point(p));
    array.markers.push_back(model);

    // A sphere at the glider's centre: seen from any side, where the flat model is edge-on.
    visualization_msgs::Marker dot = marker("uav_position", i, visualization_msgs::Marker::SPHERE);
    dot.pose.position = model.pose.position;
    dot.scale.x = dot.scale.y = dot.scale.z = 0.6 * config_.uav_model_scale;  // [m]
    dot.color = color;
    array.markers.push_back(dot);

    visualization_msgs::Marker label =
        marker("uav_label", i, visualization_msgs::Marker::TEXT_VIEW_FACING);
    label.pose.position = point(Eigen::Vector3d(uav.latest->p_WB[0], uav.latest->p_WB[1],
                                                uav.latest->p_WB[2] + config_.uav_model_scale));
    label.scale.z = 0.75 * config_.uav_model_scale;  // [m] text height
    label.text = uav.stale ? uav_frame(i) + " (stale)" : uav_frame(i);
    array.markers.push_back(label);

    if (uav.plan_utility && !uav.planned.poses.empty()) {
      visualization_msgs::Marker plan = marker("plans", i, visualization_msgs::Marker::LINE_STRIP);
      plan.scale.x = 2.0;
      plan.color = utility_color(*uav.plan_utility, config_.utility_min, config_.utility_max);
      for (const auto& p : uav.planned.poses) plan.points.push_back(p.pose.position);
      array.markers.push_back(plan);
    }
  }

  // Wind samples, oldest first; ids cycle over max_wind_arrows so each arrow keeps its id.
  std::int64_t index = wind_sample_count_ - static_cast<std::int64_t>(samples_.size());
  for (const wind_sample_t& s : samples_) {
    visualization_msgs::Marker arrow =
        marker("wind_samples", static_cast<int>(index++ % config_.max_wind_arrows),
               visualization_msgs::Marker::ARROW);
    const Eigen::Vector3d p(s.p_WB[0], s.p_WB[1], s.p_WB[2]);
    const Eigen::Vector3d wind(s.wind_W[0], s.wind_W[1], s.wind_W[2]);
    arrow.points.push_back(point(p));
    arrow.points.push_back(point(p + config_.wind_arrow_scale * wind));
    arrow.scale.x = 1.0;  // shaft diameter [m]
    arrow.scale.y = 2.5;  // head diameter [m]
    arrow.scale.z = 4.0;  // head length [m]
    arrow.color = diverging_color(wind.z(), config_.map.color_w_max);
    array.markers.push_back(arrow);
  }
  return array;
}

}  // namespace skyobs::bridge_ros
