// SPDX-License-Identifier: MIT
#include "skyobs/station/live_inbox.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <type_traits>

#include "skyobs/msgs/decode.hpp"

namespace skyobs::station {

const char* not_finite(const aircraft_state_t& m) {
  for (double v : m.p_WB)
    if (!std::isfinite(v)) return "p_WB";
  for (double v : m.v_WB_W)
    if (!std::isfinite(v)) return "v_WB_W";
  if (!std::isfinite(m.psi)) return "psi";
  if (!std::isfinite(m.gamma)) return "gamma";
  if (!std::isfinite(m.airspeed)) return "airspeed";
  if (!std::isfinite(m.energy_j)) return "energy_j";
  // The command in force: what the planner propagates the state with (+inf R: straight).
  if (std::isnan(m.command.turn_radius)) return "command.turn_radius";
  if (!std::isfinite(m.command.p_in)) return "command.p_in";
  if (!std::isfinite(m.command.airspeed)) return "command.airspeed";
  return nullptr;
}

const char* out_of_range(const aircraft_state_t& m) {
  if (m.command.turn_radius == 0.0) return "command.turn_radius is 0 (a turn needs a radius)";
  return nullptr;
}

const char* out_of_range(const wind_sample_t& m) {
  for (double v : m.wind_var)
    if (v < 0) return "wind_var is negative";
  return nullptr;
}

const char* not_finite(const wind_sample_t& m) {
  for (double v : m.p_WB)
    if (!std::isfinite(v)) return "p_WB";
  for (double v : m.wind_W)
    if (!std::isfinite(v)) return "wind_W";
  for (double v : m.wind_var)
    if (!std::isfinite(v)) return "wind_var";
  return nullptr;
}

namespace {

// The messages of `q` stamped before `t`, removed from it, and when they arrived.
template <class T, class Q>
std::vector<T> take_before(Q& q, std::int64_t t, std::vector<std::int64_t>* arrivals) {
  std::vector<T> out;
  if (arrivals) arrivals->clear();
  while (!q.empty() && q.front().msg.utime < t) {
    out.push_back(q.front().msg);
    if (arrivals) arrivals->push_back(q.front().at_us);
    q.pop_front();
  }
  return out;
}

}  // namespace

const char* to_string(Refusal r) {
  switch (r) {
    case Refusal::kUnknownChannel:
      return "unknown_channel";
    case Refusal::kUnsigned:
      return "unsigned";
    case Refusal::kWrongKey:
      return "wrong_key";
    case Refusal::kTampered:
      return "tampered";
    case Refusal::kReplayed:
      return "replayed";
    case Refusal::kUndecodable:
      return "undecodable";
    case Refusal::kWrongVehicle:
      return "wrong_vehicle";
    case Refusal::kNotFinite:
      return "not_finite";
    case Refusal::kOutOfRange:
      return "out_of_range";
    case Refusal::kBeforeStart:
      return "before_start";
    case Refusal::kTimeBackwards:
      return "time_backwards";
  }
  return "?";
}

LiveInbox::LiveInbox(InboxOptions options) : options_(std::move(options)) {
  if (options_.num_uavs < 1)
    throw std::invalid_argument("live station: " + std::to_string(options_.num_uavs) +
                                " vehicles, expected at least 1");
  if (!(options_.stale_after_s > 0))
    throw std::invalid_argument("live station: stale after " +
                                std::to_string(options_.stale_after_s) + " s, expected > 0");
  if (options_.key) verifier_ = std::make_unique<link::LinkVerifier>(*options_.key);
  for (int i = 0; i < options_.num_uavs; ++i) {
    const std::string v = "firmware" + std::to_string(i);
    channels_[v + "/state"] = Channel{i, true, 0, false};
    channels_[v + "/wind_sample"] = Channel{i, false, 0, false};
  }
  vehicles_.assign(static_cast<std::size_t>(options_.num_uavs), VehicleStatus{});
  for (VehicleStatus& v : vehicles_) v.stale = true;
  states_.resize(vehicles_.size());
  samples_.resize(vehicles_.size());
}

LiveInbox::~LiveInbox() = default;

bool LiveInbox::refuse(const std::string& channel, Refusal why, const std::string& what) {
  ++refused_[why];
  bool& logged = logged_[{channel, why}];
  if (!logged) {
    logged = true;
    log_.push_back("station: " + channel + ": dropped (" + to_string(why) + "): " + what +
                   "; further ones of this kind on this channel are counted");
  }
  return false;
}

template <class T>
bool LiveInbox::accept(Channel& c, const std::string& channel, const T& m, std::int64_t now_us) {
  if (m.uav_id != c.uav)
    return refuse(channel, Refusal::kWrongVehicle,
                  "uav_id " + std::to_string(m.uav_id) + " on the channel of vehicle " +
                      std::to_string(c.uav));
  if (const char* field = not_finite(m))
    return refuse(channel, Refusal::kNotFinite, std::string(field) + " is not finite");
  if (const char* why = out_of_range(m)) return refuse(channel, Refusal::kOutOfRange, why);
  if (m.utime < options_.epoch_utime)
    return refuse(channel, Refusal::kBeforeStart,
                  "utime " + std::to_string(m.utime) + " is before the station's start " +
                      std::to_string(options_.epoch_utime));
  if (c.any && m.utime <= c.last_utime)
    return refuse(channel, Refusal::kTimeBackwards,
                  "utime " + std::to_string(m.utime) + " is not after the last accepted, " +
                      std::to_string(c.last_utime));
  c.any = true;
  c.last_utime = m.utime;
  VehicleStatus& v = vehicles_[static_cast<std::size_t>(c.uav)];
  v.heard = true;
  v.last_heard_us = now_us;
  T stamped = m;
  stamped.utime = m.utime - options_.epoch_utime;
  if constexpr (std::is_same_v<T, aircraft_state_t>) {
    stamped.command.utime = m.command.utime - options_.epoch_utime;  // the same clock
    v.state = stamped;
    states_[static_cast<std::size_t>(c.uav)].push_back({stamped, now_us});
  } else {
    samples_[static_cast<std::size_t>(c.uav)].push_back({stamped, now_us});
  }
  ++accepted_;
  return true;
}

bool LiveInbox::receive(const std::string& channel, const std::uint8_t* data, std::size_t size,
                        std::int64_t now_us) {
  const auto it = channels_.find(channel);
  if (it == channels_.end())
    return refuse(channel, Refusal::kUnknownChannel,
                  "no vehicle of the fleet (firmware0.." + std::to_string(options_.num_uavs - 1) +
                      ") speaks on it");
  std::size_t n = size;
  if (verifier_) {
    const link::Verdict v = verifier_->verify(channel, data, size, &n);
    switch (v) {
      case link::Verdict::kAccepted:
        break;
      case link::Verdict::kUnsigned:
        return refuse(channel, Refusal::kUnsigned, "not signed (this link needs --link-key)");
      case link::Verdict::kWrongKey:
        return refuse(channel, Refusal::kWrongKey, "signed with another key");
      case link::Verdict::kTampered:
        return refuse(channel, Refusal::kTampered, "its tag does not match: altered");
      case link::Verdict::kReplayed:
        return refuse(channel, Refusal::kReplayed,
                      "its link timestamp is not after the sender's last");
    }
  }
  Channel& c = it->second;
  if (c.state) {
    const msgs::Decoded<aircraft_state_t> d = msgs::decode<aircraft_state_t>(data, n);
    if (!d) return refuse(channel, Refusal::kUndecodable, d.error());
    return accept(c, channel, d.value(), now_us);
  }
  const msgs::Decoded<wind_sample_t> d = msgs::decode<wind_sample_t>(data, n);
  if (!d) return refuse(channel, Refusal::kUndecodable, d.error());
  return accept(c, channel, d.value(), now_us);
}

std::vector<aircraft_state_t> LiveInbox::take_states(int uav, std::int64_t t,
                                                     std::vector<std::int64_t>* arrivals) {
  return take_before<aircraft_state_t>(states_.at(static_cast<std::size_t>(uav)), t, arrivals);
}

std::vector<wind_sample_t> LiveInbox::take_wind_samples(int uav, std::int64_t t,
                                                        std::vector<std::int64_t>* arrivals) {
  return take_before<wind_sample_t>(samples_.at(static_cast<std::size_t>(uav)), t, arrivals);
}

std::vector<std::string> LiveInbox::update(std::int64_t now_us) {
  std::vector<std::string> changes;
  const auto stale_us = static_cast<std::int64_t>(options_.stale_after_s * 1e6);
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    VehicleStatus& v = vehicles_[i];
    const bool stale = !v.heard || now_us - v.last_heard_us > stale_us;
    if (stale == v.stale) continue;
    v.stale = stale;
    char line[96];
    if (stale)
      std::snprintf(line, sizeof line, "firmware%zu is stale: silent for %.1f s", i,
                    static_cast<double>(now_us - v.last_heard_us) * 1e-6);
    else
      std::snprintf(line, sizeof line, "firmware%zu is %s", i, v.was_live ? "back" : "heard");
    v.was_live = true;
    changes.emplace_back(line);
  }
  return changes;
}

std::vector<std::string> LiveInbox::take_log() {
  std::vector<std::string> out;
  out.swap(log_);
  return out;
}

}  // namespace skyobs::station
