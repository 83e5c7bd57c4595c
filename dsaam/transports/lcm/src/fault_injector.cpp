// SPDX-License-Identifier: MIT
#include "dsaam/lcm/fault_injector.hpp"

#include <stdexcept>
#include <utility>

namespace dsaam::lcm {

FaultInjector::FaultInjector(FaultOptions options, Publish publish)
    : o_(options), publish_(std::move(publish)), rng_(options.seed) {
  for (const auto& [name, p] : {std::pair<const char*, double>{"drop", o_.drop},
                                {"duplicate", o_.duplicate},
                                {"reorder", o_.reorder},
                                {"delay", o_.delay}})
    if (!(p >= 0 && p <= 1))
      throw std::invalid_argument(std::string("fault fraction --") + name +
                                  " must be in [0, 1], got " + std::to_string(p));
}

void FaultInjector::send(const std::string& channel, const std::vector<std::uint8_t>& data) {
  if (!o_.any()) {
    publish_(channel, data);
    return;
  }
  std::vector<Held> release;
  bool send_now = true, twice = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    std::uniform_real_distribution<double> u(0, 1);
    // A reordered datagram goes out right after this one.
    for (auto it = held_.begin(); it != held_.end();) {
      if (it->until_next) {
        release.push_back(std::move(*it));
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
    if (u(rng_) < o_.drop) {
      ++dropped_;
      send_now = false;
    } else if (u(rng_) < o_.reorder) {
      ++reordered_;
      held_.push_back({channel, data, Clock::now(), true});
      send_now = false;
    } else if (u(rng_) < o_.delay) {
      ++delayed_;
      held_.push_back(
          {channel, data,
           Clock::now() + std::chrono::microseconds(static_cast<long>(o_.delay_ms * 1000)), false});
      send_now = false;
    } else if (u(rng_) < o_.duplicate) {
      ++duplicated_;
      twice = true;
    }
  }
  if (send_now) publish_(channel, data);
  if (twice) publish_(channel, data);
  for (const auto& h : release) publish_(h.channel, h.data);
}

void FaultInjector::flush_due() {
  if (!o_.any()) return;
  std::vector<Held> release;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto now = Clock::now();
    for (auto it = held_.begin(); it != held_.end();) {
      // Reordered datagrams also leave after a while if nothing else is sent.
      if (it->due <=
          now - (it->until_next ? std::chrono::milliseconds(1) : std::chrono::milliseconds(0))) {
        release.push_back(std::move(*it));
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (const auto& h : release) publish_(h.channel, h.data);
}

}  // namespace dsaam::lcm
