// SPDX-License-Identifier: MIT
#include "dsaam/pacing.hpp"

#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "dsaam/signal.hpp"

namespace dsaam {

double parse_pacing_factor(const std::string& text, const std::string& option) {
  const std::string why = option + " " + (text.empty() ? "''" : text);
  char* end = nullptr;
  const double f = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0')
    throw std::invalid_argument(why +
                                ": not a number (expected a pacing factor > 0, e.g. 1 "
                                "for real time, 0.5 for half speed)");
  if (!(f > 0) || !std::isfinite(f))
    throw std::invalid_argument(why +
                                ": expected a pacing factor > 0 (1 is real time, 0.5 "
                                "half speed, 4 four times faster)");
  return f;
}

std::string pacing_factor_text(double factor) {
  if (!(factor > 0)) return "off";
  std::ostringstream os;
  os.precision(15);  // for people: 0.05, not 0.050000000000000003
  os << factor;
  return os.str();
}

LatePolicy parse_late_policy(const std::string& text, const std::string& option) {
  if (text == "block") return LatePolicy::kBlock;
  if (text == "drop_late") return LatePolicy::kDropLate;
  throw std::invalid_argument(option + " '" + text +
                              "': unknown late policy (expected block or "
                              "drop_late)");
}

const char* to_string(LatePolicy policy) {
  return policy == LatePolicy::kBlock ? "block" : "drop_late";
}

std::int64_t Pacer::realtime_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Pacer::Pacer(const PacingOptions& options, std::int64_t epoch_realtime_ns)
    : options_(options), epoch_realtime_ns_(epoch_realtime_ns), ns_per_tick_(1e3 / options.factor) {
  if (!options_.on())
    throw std::invalid_argument("pacing factor " + pacing_factor_text(options_.factor) +
                                ", expected > 0");
  // The two clocks read back to back: the conversion errs by the time between the reads.
  const auto steady = Clock::now();
  const std::int64_t real = realtime_now_ns();
  epoch_ = steady + std::chrono::nanoseconds(epoch_realtime_ns_ - real);
}

Pacer::Clock::time_point Pacer::deadline(Time t) const {
  // Exact in integers at factor 1; otherwise a double, within a nanosecond for 100 days.
  const std::int64_t ns = options_.factor == 1.0
                              ? t * 1000
                              : static_cast<std::int64_t>(static_cast<double>(t) * ns_per_tick_);
  return epoch_ + std::chrono::nanoseconds(ns);
}

void Pacer::sleep_until(Clock::time_point until) {
  const auto sleep_to = until - kSpin;
  if (Clock::now() < sleep_to) {
    const auto ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(sleep_to.time_since_epoch()).count();
    timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    // steady_clock is CLOCK_MONOTONIC on Linux; an absolute sleep is immune to EINTR drift.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  while (Clock::now() < until) cpu_relax();
}

}  // namespace dsaam
