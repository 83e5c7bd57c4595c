// SPDX-License-Identifier: MIT
#pragma once
// The live link of one vehicle (`skyobs node firmware<i> --live`): the station's side of the
// firmware in plain LCM, as skyobs station --live expects it (skyobs/station/live_inbox.hpp):
// it publishes skyobs.aircraft_state_t on firmware<i>/state and skyobs.wind_sample_t on
// firmware<i>/wind_sample, utime in microseconds since the Unix epoch, and takes
// skyobs.control_plan_t from planner/plan<i>; signed and verified with a link key if given.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <skyobs/control_plan_t.hpp>

#include "skyobs/firmware/firmware_node.hpp"
#include "skyobs/link/link_signing.hpp"

namespace lcm {
class LCM;
}

namespace skyobs::node {

class VehicleLink {
 public:
  /// @throws std::invalid_argument if `url` cannot be opened.
  VehicleLink(int uav, const std::string& url, std::optional<link::LinkKey> key);
  ~VehicleLink();
  VehicleLink(const VehicleLink&) = delete;
  VehicleLink& operator=(const VehicleLink&) = delete;

  /// What the firmware calls (wire_firmware's link).
  const firmware::FirmwareLink& firmware_link() const { return link_; }
  /// Counts: states and samples sent, plans taken, plans refused per reason.
  std::string summary() const;

 private:
  void report(std::int64_t epoch_us, const aircraft_state_t& state, const wind_sample_t& sample);
  std::vector<control_plan_t> poll();
  void receive(const std::string& channel, const std::uint8_t* data, std::size_t size);
  template <class T>
  void send(const std::string& channel, T msg, std::int64_t epoch_us, std::int64_t* last);
  void refuse(const std::string& why, const std::string& what);
  void verdict(firmware::PlanStatus status, const char* message);

  int uav_;
  std::string state_channel_, sample_channel_, plan_channel_;
  std::unique_ptr<lcm::LCM> rx_, tx_;
  std::unique_ptr<link::LinkSigner> signer_;
  std::unique_ptr<link::LinkVerifier> verifier_;
  firmware::FirmwareLink link_;
  std::int64_t last_state_ = 0, last_sample_ = 0;  // [us, wall] last sent
  std::uint64_t states_ = 0, samples_ = 0, withheld_ = 0;
  mutable std::mutex mu_;  // the receive thread's mailbox and counts
  std::vector<control_plan_t> mailbox_;
  std::uint64_t plans_ = 0;
  std::map<std::string, std::uint64_t> verdicts_;  // the firmware's, per status (node thread)
  std::map<std::string, std::uint64_t> refused_;
  bool stop_ = false;
  std::thread receiver_;
};

}  // namespace skyobs::node
