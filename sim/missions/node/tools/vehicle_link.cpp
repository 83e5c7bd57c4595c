// SPDX-License-Identifier: MIT
#include "vehicle_link.hpp"

#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <type_traits>

#include <fmt/format.h>
#include <lcm/lcm-cpp.hpp>

#include "skyobs/msgs/decode.hpp"
#include "skyobs/station/live_inbox.hpp"

namespace skyobs::node {

VehicleLink::VehicleLink(int uav, const std::string& url, std::optional<link::LinkKey> key)
    : uav_(uav) {
  const std::string v = "firmware" + std::to_string(uav);
  state_channel_ = v + "/state";
  sample_channel_ = v + "/wind_sample";
  plan_channel_ = "planner/plan" + std::to_string(uav);
  rx_ = std::make_unique<lcm::LCM>(url);
  tx_ = std::make_unique<lcm::LCM>(url);
  if (!rx_->good() || !tx_->good())
    throw std::invalid_argument("--lcm-url '" + url + "' cannot be opened");
  if (key) {
    signer_ = std::make_unique<link::LinkSigner>(*key, v);
    verifier_ = std::make_unique<link::LinkVerifier>(*key);
  }
  link_.report = [this](std::int64_t epoch_us, dsaam::Time, const aircraft_state_t& state,
                        const wind_sample_t& sample) { report(epoch_us, state, sample); };
  link_.poll = [this](std::int64_t, dsaam::Time) { return poll(); };
  link_.verdict = [this](const control_plan_t&, firmware::PlanStatus status, const char* message) {
    verdict(status, message);
  };
  rx_->subscribeFunction(
      plan_channel_,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, VehicleLink* self) {
        self->receive(channel, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size);
      },
      this);
  receiver_ = std::thread([this] {
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (stop_) return;
      }
      rx_->handleTimeout(50);
    }
  });
}

VehicleLink::~VehicleLink() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  receiver_.join();
}

void VehicleLink::refuse(const std::string& why, const std::string& what) {
  if (refused_[why]++ == 0)
    std::cerr << "firmware" << uav_ << ": " << plan_channel_ << ": dropped (" << why
              << "): " << what << "; further ones of this kind are counted\n";
}

void VehicleLink::receive(const std::string& channel, const std::uint8_t* data, std::size_t size) {
  std::lock_guard<std::mutex> lock(mu_);
  std::size_t n = size;
  if (verifier_) {
    const link::Verdict v = verifier_->verify(channel, data, size, &n);
    if (v != link::Verdict::kAccepted) return refuse(link::to_string(v), "does not verify");
  }
  const msgs::Decoded<control_plan_t> d = msgs::decode<control_plan_t>(data, n);
  if (!d) return refuse("undecodable", d.error());
  if (d.value().uav_id != uav_)
    return refuse("wrong_vehicle", "uav_id " + std::to_string(d.value().uav_id));
  mailbox_.push_back(d.value());
  ++plans_;
}

void VehicleLink::verdict(firmware::PlanStatus status, const char* message) {
  const std::string s = firmware::to_string(status);
  std::lock_guard<std::mutex> lock(mu_);
  // The first refusal of each kind is named; the others are counted.
  if (verdicts_[s]++ == 0 && status != firmware::PlanStatus::kAccepted)
    std::cerr << "firmware" << uav_ << ": " << message
              << "; further ones of this kind are counted\n";
}

std::vector<control_plan_t> VehicleLink::poll() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<control_plan_t> out;
  out.swap(mailbox_);
  return out;
}

template <class T>
void VehicleLink::send(const std::string& channel, T msg, std::int64_t epoch_us,
                       std::int64_t* last) {
  msg.utime += epoch_us;
  if constexpr (std::is_same_v<T, aircraft_state_t>) msg.command.utime += epoch_us;
  // A vehicle sends what the station takes: nothing before its first reading (NaN), and a
  // time that only goes forward.
  if (station::not_finite(msg) || station::out_of_range(msg) || msg.utime <= *last) {
    ++withheld_;
    return;
  }
  *last = msg.utime;
  const std::vector<std::uint8_t> bytes =
      link::wire_bytes(signer_.get(), channel, msgs::encode(msg));
  tx_->publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
}

void VehicleLink::report(std::int64_t epoch_us, const aircraft_state_t& state,
                         const wind_sample_t& sample) {
  const std::uint64_t before = withheld_;
  send(state_channel_, state, epoch_us, &last_state_);
  if (withheld_ == before) ++states_;
  const std::uint64_t mid = withheld_;
  send(sample_channel_, sample, epoch_us, &last_sample_);
  if (withheld_ == mid) ++samples_;
}

std::string VehicleLink::summary() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::string refused, verdicts;
  for (const auto& [why, count] : refused_) refused += fmt::format(" {} {}", why, count);
  for (const auto& [what, count] : verdicts_) verdicts += fmt::format(" {} {}", what, count);
  return fmt::format(
      "firmware{}: live link: {} states and {} wind samples sent ({} withheld), {} plans "
      "taken (the firmware's verdicts:{}), refused on the link:{}",
      uav_, states_, samples_, withheld_, plans_, verdicts.empty() ? " none" : verdicts,
      refused.empty() ? " none" : refused);
}

}  // namespace skyobs::node
