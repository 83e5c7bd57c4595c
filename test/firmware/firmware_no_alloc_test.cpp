// SPDX-License-Identifier: MIT
// The firmware step path allocates nothing after start-up and cannot throw (the firmware's
// event path, docs/conventions.md "Errors"): every global operator new is counted while
// steps run.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>
#include <type_traits>

#include "skyobs/firmware/firmware.hpp"

namespace skyobs::firmware {
namespace {

using test::g_allocations;
using test::g_counting;

// Every event of the step path is declared noexcept.
static_assert(
    noexcept(std::declval<Firmware&>().on_sensors(std::declval<const aircraft_sensors_t&>())));
static_assert(noexcept(std::declval<Firmware&>().on_plan(std::declval<const control_plan_t&>(),
                                                         0)));
static_assert(noexcept(
    std::declval<Firmware&>().fill_actuator_command(0, std::declval<actuator_command_t&>())));
static_assert(noexcept(std::declval<Firmware&>().fill_wind_sample(0,
                                                                  std::declval<wind_sample_t&>())));
static_assert(noexcept(std::declval<Firmware&>().fill_state(0, std::declval<aircraft_state_t&>())));
static_assert(noexcept(std::declval<const AircraftModel&>().propagate(
    std::declval<const AircraftState&>(), std::declval<const AircraftCommand&>(), 1.0,
    std::declval<const Eigen::Vector3d&>(), nullptr)));
static_assert(std::is_trivially_copyable_v<Plan>);

control_plan_t make_plan(std::int64_t id, std::int64_t start, double radius) {
  control_plan_t p{};
  p.utime = start;
  p.plan_id = id;
  p.start_utime = start;
  p.slice_duration_us = 1000000;
  p.airspeed = 15.0;
  p.num_slices = 20;
  p.turn_radius.assign(20, radius);
  p.p_in.assign(20, 45.0);
  return p;
}

void run_steps(WindEstimatorConfig::Mode mode) {
  FirmwareConfig config;
  config.wind.mode = mode;
  Firmware fw(config);  // start-up: may allocate
  // Messages built before the loop, as DSAAM hands them over already decoded.
  std::vector<control_plan_t> plans;
  for (int i = 0; i < 6; ++i) plans.push_back(make_plan(i, i * 10000000, i % 2 ? -70.0 : 90.0));
  control_plan_t refused = make_plan(0, 0, 5.0);  // stale and below R_min
  aircraft_sensors_t s{};
  s.gps_fix = 1;
  s.airspeed = 15.0;
  s.p_WB[2] = 800.0;
  actuator_command_t cmd{};
  wind_sample_t w{};
  aircraft_state_t st{};

  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 600; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * 100000;
    s.utime = t;
    s.v_WB_W[0] = 15.0 * std::cos(0.01 * k) + 2.0;
    s.v_WB_W[1] = 15.0 * std::sin(0.01 * k);
    s.yaw = 0.01 * k;
    s.airspeed = k % 50 == 7 ? std::nan("") : 15.0;  // some rejected readings too
    fw.on_sensors(s);
    if (k % 100 == 0) {
      fw.on_plan(plans[static_cast<std::size_t>(k / 100)], t);
      fw.on_plan(refused, t);
    }
    fw.fill_actuator_command(t, cmd);
    if (k % 10 == 0) {
      fw.fill_wind_sample(t, w);
      fw.fill_state(t, st);
    }
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The loop did run the plans and the filter.
  EXPECT_EQ(fw.counters().plans_accepted, 6u);
  EXPECT_EQ(fw.counters().plans_refused, 6u);
  EXPECT_GT(fw.counters().sensors_rejected, 0u);
  EXPECT_EQ(cmd.plan_id, 5);
}

TEST(FirmwareNoAllocTest, KalmanStepsAllocateNothing) {
  run_steps(WindEstimatorConfig::Mode::kKalman);
}
TEST(FirmwareNoAllocTest, IdealStepsAllocateNothing) {
  run_steps(WindEstimatorConfig::Mode::kIdeal);
}

// The counter works: an allocation in the counted region is seen.
TEST(FirmwareNoAllocTest, CounterSeesAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 2);
}

}  // namespace
}  // namespace skyobs::firmware
