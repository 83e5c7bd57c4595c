// SPDX-License-Identifier: MIT
#pragma once
// What a live ground station takes from its vehicles: plain LCM messages of the msgs catalog
// (no DSAAM header), `skyobs.aircraft_state_t` on `firmware<i>/state` and
// `skyobs.wind_sample_t` on `firmware<i>/wind_sample`, `utime` in microseconds since the
// Unix epoch (LCM's convention for live traffic), optionally signed (skyobs/link). The inbox
// checks each one and keeps the good ones, stamped in station time (utime minus the
// station's epoch), for the station's DSAAM flows; it knows which vehicles are heard and
// which are stale. It reads no clock: the caller says when each message arrived.
//
// Refused, counted per reason, the first of each kind per channel named in the log: a
// channel of no vehicle of the fleet, a message that does not sign (when a key is given),
// does not decode (the msgs catalog's bounded decoder, a foreign fingerprint included),
// names another vehicle than its channel's, holds a NaN or an infinity (but a straight
// command's turn radius), a value out of range (a turn radius of 0, a negative variance),
// or is stamped
// before the station's start or not after the last accepted on its channel.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "skyobs/link/link_signing.hpp"

namespace skyobs::station {

/// What the inbox checks of a message's values, for a sender too (a vehicle withholds what
/// the station would refuse): the first field that is not finite (a straight command's
/// infinite turn radius is fine), or nullptr...
const char* not_finite(const aircraft_state_t& m);
const char* not_finite(const wind_sample_t& m);
/// ... and the first value out of its range, with why, or nullptr.
const char* out_of_range(const aircraft_state_t& m);
const char* out_of_range(const wind_sample_t& m);

struct InboxOptions {
  int num_uavs = 3;              ///< vehicles firmware0 .. firmware<num_uavs - 1>
  double stale_after_s = 3.0;    ///< [s] a vehicle silent this long is stale
  std::int64_t epoch_utime = 0;  ///< [us since the Unix epoch] station time 0
  /// Verify signed messages with this key (refusing unsigned ones); null: plain LCM.
  std::optional<link::LinkKey> key;
};

/// Why a message was refused.
enum class Refusal {
  kUnknownChannel,
  kUnsigned,
  kWrongKey,
  kTampered,
  kReplayed,
  kUndecodable,
  kWrongVehicle,
  kNotFinite,
  kOutOfRange,
  kBeforeStart,
  kTimeBackwards,
};
const char* to_string(Refusal r);

/// One vehicle as the station knows it.
struct VehicleStatus {
  bool heard = false;                     ///< a message of it was accepted
  bool stale = false;                     ///< silent for stale_after_s (or never heard)
  std::int64_t last_heard_us = 0;         ///< [us, wall] when its last accepted message arrived
  std::optional<aircraft_state_t> state;  ///< its last state (utime in station time)
  bool was_live = false;                  ///< it was heard, then reported (update())
};

class LiveInbox {
 public:
  /// @throws std::invalid_argument on num_uavs < 1 or stale_after_s <= 0.
  explicit LiveInbox(InboxOptions options);
  ~LiveInbox();

  /// A message on `channel` that arrived at `now_us` [us, wall]. @return true if accepted.
  bool receive(const std::string& channel, const std::uint8_t* data, std::size_t size,
               std::int64_t now_us);

  /// The accepted messages of vehicle `uav` stamped before `t` [us, station time], in
  /// order, removed from the inbox; `arrivals` (if given) gets when each arrived [us, wall].
  std::vector<aircraft_state_t> take_states(int uav, std::int64_t t,
                                            std::vector<std::int64_t>* arrivals = nullptr);
  std::vector<wind_sample_t> take_wind_samples(int uav, std::int64_t t,
                                               std::vector<std::int64_t>* arrivals = nullptr);

  /// Marks vehicles stale or back at `now_us`; @return what changed, a line per vehicle
  /// ("firmware1 is stale: silent for 3.2 s", "firmware1 is back").
  std::vector<std::string> update(std::int64_t now_us);
  const std::vector<VehicleStatus>& vehicles() const { return vehicles_; }

  /// Refused messages per reason, and the log's lines not yet taken (the first refusal of
  /// each reason on each channel, with what was wrong).
  const std::map<Refusal, std::uint64_t>& refused() const { return refused_; }
  std::vector<std::string> take_log();
  std::uint64_t accepted() const { return accepted_; }

 private:
  struct Channel {
    int uav = -1;
    bool state = false;           // else wind_sample
    std::int64_t last_utime = 0;  // [us, wall clock of the vehicle] of the last accepted
    bool any = false;
  };
  bool refuse(const std::string& channel, Refusal why, const std::string& what);
  template <class T>
  bool accept(Channel& c, const std::string& channel, const T& m, std::int64_t now_us);

  InboxOptions options_;
  std::unique_ptr<link::LinkVerifier> verifier_;
  std::map<std::string, Channel> channels_;
  std::vector<VehicleStatus> vehicles_;
  template <class T>
  struct Arrived {
    T msg;
    std::int64_t at_us;  // [us, wall]
  };
  std::vector<std::deque<Arrived<aircraft_state_t>>> states_;
  std::vector<std::deque<Arrived<wind_sample_t>>> samples_;
  std::map<Refusal, std::uint64_t> refused_;
  std::map<std::pair<std::string, Refusal>, bool> logged_;
  std::vector<std::string> log_;
  std::uint64_t accepted_ = 0;
};

}  // namespace skyobs::station
