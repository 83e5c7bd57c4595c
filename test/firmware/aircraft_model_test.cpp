// SPDX-License-Identifier: MIT
#include "skyobs/firmware/aircraft_model.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using skyobs::math::kPi;
// Tolerance tiers.
constexpr double kExact = 1e-12;    // algebra, rounding only
constexpr double kHand = 1e-9;      // against values computed by hand (15+ digits)
constexpr double kRk4Pos = 1e-6;    // [m] closed form against RK4, h = 1 ms
constexpr double kRk4Angle = 1e-9;  // [rad]

// The ODE of thesis appendix 1.B, written from the equations and independent of the closed
// form under test: at constant V, R, P_in,
//   x' = V cos g cos psi + w_x,  y' = V cos g sin psi + w_y,  z' = V sin g + w_z,
//   psi' = V cos g / R (eq. 1.37),  J' = -P_in (eq. 1.42),
//   g' = u g0 (n_max - u) / V until g reaches asin(V_climb / V), then 0 (eqs. 1.28-1.31).
struct OdeState {
  std::array<double, 6> y{};  // x, y, z, psi, gamma, J
};

class Rk4Reference {
 public:
  Rk4Reference(const AircraftParams& p, const AircraftCommand& c, const Eigen::Vector3d& wind,
               double gamma0)
      : v_(c.airspeed), r_(c.turn_radius), p_in_(c.p_in), wind_(wind) {
    const double w = p.mass * p.gravity;
    const double cl = 2.0 * w / (p.air_density * v_ * v_ * p.wing_area);
    const double tan_phi = v_ * v_ / (p.gravity * std::abs(r_));
    const double n = 1.0 / std::cos(std::atan(tan_phi));
    const double k = 1.0 / (kPi * p.aspect_ratio * p.oswald_efficiency);
    const double cd = p.profile_drag_coefficient + k * (n * cl) * (n * cl);
    const double drag = 0.5 * p.air_density * v_ * v_ * p.wing_area * cd;
    const double v_climb = (p.propulsion_efficiency * p_in_ - drag * v_) / w;
    gamma_target_ = std::asin(v_climb / v_);
    const double n_max = p.max_lift_coefficient / cl;
    u_ = gamma_target_ > gamma0 ? 1.0 : (gamma_target_ < gamma0 ? -1.0 : 0.0);
    gamma_rate_ = u_ * p.gravity * (n_max - u_) / v_;
    pulling_ = u_ != 0.0;
  }

  // Integrates from `s` for `duration` with step h, landing exactly on the end of the pull
  // (an event: gamma is linear there, so the crossing time is exact).
  OdeState integrate(OdeState s, double duration, double h) {
    double t = 0.0;
    while (t < duration) {
      double dt = std::min(h, duration - t);
      if (pulling_) {
        const double to_target = (gamma_target_ - s.y[4]) / gamma_rate_;
        if (to_target <= dt) {
          dt = to_target;
          s = step(s, dt);
          s.y[4] = gamma_target_;
          pulling_ = false;
          t += dt;
          continue;
        }
      }
      s = step(s, dt);
      t += dt;
    }
    return s;
  }

  double gamma_target() const { return gamma_target_; }

 private:
  std::array<double, 6> rate(const std::array<double, 6>& y) const {
    const double horizontal = v_ * std::cos(y[4]);
    return {horizontal * std::cos(y[3]) + wind_.x(),
            horizontal * std::sin(y[3]) + wind_.y(),
            v_ * std::sin(y[4]) + wind_.z(),
            horizontal / r_,
            pulling_ ? gamma_rate_ : 0.0,
            -p_in_};
  }
  OdeState step(const OdeState& s, double h) const {
    auto add = [](const std::array<double, 6>& a, const std::array<double, 6>& b, double f) {
      std::array<double, 6> r{};
      for (int i = 0; i < 6; ++i) r[i] = a[i] + f * b[i];
      return r;
    };
    const auto k1 = rate(s.y);
    const auto k2 = rate(add(s.y, k1, h / 2));
    const auto k3 = rate(add(s.y, k2, h / 2));
    const auto k4 = rate(add(s.y, k3, h));
    OdeState out;
    for (int i = 0; i < 6; ++i) out.y[i] = s.y[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    return out;
  }

  double v_, r_, p_in_;
  Eigen::Vector3d wind_;
  double gamma_target_ = 0, u_ = 0, gamma_rate_ = 0;
  bool pulling_ = false;
};

struct Case {
  const char* name;
  double radius, p_in, airspeed, gamma0, psi0, duration;
  Eigen::Vector3d wind;
};

class ClosedFormVsRk4 : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedFormVsRk4, AgreesAtEverySecond) {
  const Case c = GetParam();
  const AircraftParams params = AircraftParams::mako();
  const AircraftModel model(params);
  AircraftCommand cmd;
  cmd.turn_radius = c.radius;
  cmd.p_in = c.p_in;
  cmd.airspeed = c.airspeed;
  ASSERT_TRUE(model.within_limits(cmd)) << c.name;

  AircraftState x0;
  x0.p_WB = Eigen::Vector3d(10.0, -20.0, 800.0);
  x0.psi = c.psi0;
  x0.gamma = c.gamma0;
  x0.energy_j = params.battery_energy;

  Rk4Reference ref(params, cmd, c.wind, c.gamma0);
  OdeState s;
  s.y = {x0.p_WB.x(), x0.p_WB.y(), x0.p_WB.z(), x0.psi, x0.gamma, x0.energy_j};
  for (int k = 1; k <= static_cast<int>(c.duration); ++k) {
    s = ref.integrate(s, 1.0, 1e-3);
    const AircraftState x = model.propagate(x0, cmd, k, c.wind);
    SCOPED_TRACE(std::string(c.name) + " t=" + std::to_string(k));
    EXPECT_NEAR(x.p_WB.x(), s.y[0], kRk4Pos);
    EXPECT_NEAR(x.p_WB.y(), s.y[1], kRk4Pos);
    EXPECT_NEAR(x.p_WB.z(), s.y[2], kRk4Pos);
    EXPECT_NEAR(wrap_heading(x.psi - s.y[3]), 0.0, kRk4Angle);
    EXPECT_NEAR(x.gamma, s.y[4], kRk4Angle);
    EXPECT_NEAR(x.energy_j, s.y[5], 1e-6);
  }
}

const Eigen::Vector3d kNoWind = Eigen::Vector3d::Zero();
INSTANTIATE_TEST_SUITE_P(
    Phases, ClosedFormVsRk4,
    ::testing::Values(
        // Level turns: P_in chosen near the level power, small pulls either way.
        Case{"left_turn_level", 50.0, 33.6, 15.0, 0.0, 0.3, 20.0, kNoWind},
        Case{"right_turn_level", -40.0, 33.0, 15.0, 0.0, -2.9, 20.0, kNoWind},
        // Straight: R = +inf and -inf, climbing and gliding.
        Case{"straight_climb", kStraight, 80.0, 15.0, 0.0, 1.0, 20.0, kNoWind},
        Case{"straight_glide_neg_inf", -kStraight, 0.0, 15.0, 0.0, 3.1, 20.0, kNoWind},
        // Climbing and descending turns, pulls from a non-zero gamma0 both ways.
        Case{"climbing_turn", 30.0, 100.0, 15.0, -0.05, 0.0, 20.0, kNoWind},
        Case{"descending_turn", -25.0, 0.0, 15.0, 0.15, 2.0, 20.0, kNoWind},
        Case{"pull_down_from_steep_climb", 60.0, 40.0, 18.0, 0.4, -1.0, 20.0, kNoWind},
        // Minimum-radius turn at the lowest airspeed, slow and fast flight, with wind.
        Case{"tight_slow_turn_in_wind", 36.3, 50.0, 12.0, 0.0, 0.5, 20.0,
             Eigen::Vector3d(3.0, -1.5, 0.8)},
        Case{"fast_wide_turn_in_wind", 500.0, 90.0, 25.0, 0.0, -0.7, 20.0,
             Eigen::Vector3d(-4.0, 2.0, -0.3)}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

// Hand-computed cruise values (V = 15 m/s, rho = 1.225, Mako of table 1.1), to 15 digits:
//   W = 0.9 * 9.81 = 8.829 N
//   C_L = 2 W / (rho V^2 S) = 17.658 / (1.225 * 225 * 0.27) = 0.237278911564626
//   n_max = 0.4 / C_L = 1.68577981651376
//   k = 1 / (pi * 6.14 * 0.93) = 0.0557440871044431
//   C_D = 0.0233 + k C_L^2 = 0.0264384635608367
//   D = 0.5 * 1.225 * 225 * 0.27 * C_D = 0.983758705059007 N (0.803 N without rho)
//   P_aero = D V = 14.7563805758851 W; level P_in = P_aero / 0.45 = 32.7919568353002 W
//   R_min = V^2 / (g sqrt(n_max^2 - 1)) = 16.8999709582699 m
TEST(AircraftModelTest, HandComputedCruiseValues) {
  const AircraftModel model(AircraftParams::mako());
  EXPECT_NEAR(model.weight(), 8.829, kExact);
  EXPECT_NEAR(model.lift_coefficient(15.0), 0.237278911564626, kHand);
  EXPECT_NEAR(model.max_load_factor(15.0), 1.68577981651376, kHand);
  EXPECT_NEAR(model.min_turn_radius(15.0), 16.8999709582699, kHand);
  EXPECT_NEAR(model.level_flight_power(15.0, kStraight), 32.7919568353002, kHand);

  AircraftCommand level{kStraight, 32.7919568353002, 15.0};
  const FlightPerformance f = model.performance(level);
  EXPECT_NEAR(f.drag_coefficient, 0.0264384635608367, kHand);
  EXPECT_NEAR(f.drag, 0.983758705059007, kHand);  // eq. 1.20 with rho: not 0.803 N
  EXPECT_NEAR(f.aero_power, 14.7563805758851, kHand);
  EXPECT_NEAR(f.climb_rate, 0.0, kHand);
  EXPECT_NEAR(f.gamma_target, 0.0, kHand);
  EXPECT_EQ(f.load_factor, 1.0);
  EXPECT_EQ(f.bank_angle, 0.0);
}

// A 50 m turn at cruise: tan(phi) = 225 / (9.81 * 50) = 0.458715596330275,
// n = sqrt(1 + tan^2) = 1.10019089176226, P_aero = 15.1249741314329 W.
TEST(AircraftModelTest, HandComputedTurnValues) {
  const AircraftModel model(AircraftParams::mako());
  const FlightPerformance f = model.performance(AircraftCommand{-50.0, 0.0, 15.0});
  EXPECT_NEAR(f.bank_angle, std::atan(0.458715596330275), kHand);
  EXPECT_NEAR(f.load_factor, 1.10019089176226, kHand);
  EXPECT_NEAR(f.aero_power, 15.1249741314329, kHand);
  EXPECT_NEAR(f.climb_rate, -15.1249741314329 / 8.829, kHand);  // glide: motor off
  EXPECT_NEAR(model.level_flight_power(15.0, 50.0), 15.1249741314329 / 0.45, kHand);
}

// Level flight at the level power: nothing moves but x, y and the battery.
TEST(AircraftModelTest, LevelStraightFlightIsAStraightLine) {
  const AircraftModel model(AircraftParams::mako());
  AircraftState x0;
  x0.psi = kPi / 2;  // north
  x0.energy_j = 1000.0;
  const AircraftCommand cmd{kStraight, model.level_flight_power(15.0, kStraight), 15.0};
  const AircraftState x = model.propagate(x0, cmd, 10.0, Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_NEAR(x.p_WB.x(), 10.0, 1e-9);  // wind only
  EXPECT_NEAR(x.p_WB.y(), 150.0, 1e-9);
  EXPECT_NEAR(x.p_WB.z(), 0.0, 1e-9);
  EXPECT_NEAR(x.psi, kPi / 2, kExact);
  EXPECT_NEAR(x.energy_j, 1000.0 - 10.0 * cmd.p_in, 1e-9);
}

// A level left turn closes its circle after 2 pi R / V and goes round counter-clockwise.
TEST(AircraftModelTest, LevelTurnClosesItsCircle) {
  const AircraftModel model(AircraftParams::mako());
  const double r = 40.0;
  const AircraftCommand cmd{r, model.level_flight_power(15.0, r), 15.0};
  AircraftState x0;
  const double period = 2 * kPi * r / 15.0;
  const AircraftState quarter = model.propagate(x0, cmd, period / 4);
  EXPECT_NEAR(quarter.p_WB.x(), r, 1e-9);  // heading east, turning left: centre at (0, R)
  EXPECT_NEAR(quarter.p_WB.y(), r, 1e-9);
  EXPECT_NEAR(quarter.psi, kPi / 2, 1e-12);
  const AircraftState full = model.propagate(x0, cmd, period);
  EXPECT_NEAR(full.p_WB.norm(), 0.0, 1e-9);
  EXPECT_NEAR(wrap_heading(full.psi), 0.0, 1e-12);
}

// The corrected eq. 1.39 against the printed one: after a pull-up in a turn the printed form
// is off by far more than the RK4 error; the corrected form is the exact integral.
TEST(AircraftModelTest, HeadingOverPullMatchesCorrectedEq139NotPrinted) {
  const AircraftParams params = AircraftParams::mako();
  const AircraftModel model(params);
  const AircraftCommand cmd{30.0, 100.0, 15.0};
  const double t_pull = model.pull_duration(0.0, cmd);
  ASSERT_GT(t_pull, 0.1);
  const double t = 5.0;
  const FlightPerformance f = model.performance(cmd);
  const double n_max = f.max_load_factor;
  const double r_pull = 15.0 * 15.0 / (params.gravity * (n_max - 1.0));  // eq. 1.30, u = +1
  const double g1 = f.gamma_target;
  const double corrected = r_pull / 30.0 * std::sin(g1) + 15.0 / 30.0 * std::cos(g1) * (t - t_pull);
  const double printed = 15.0 / 30.0 * std::sin(g1) + g1 * (t - t_pull);
  const AircraftState x = model.propagate(AircraftState{}, cmd, t);
  EXPECT_NEAR(x.psi, corrected, kExact * 10);
  EXPECT_GT(std::abs(x.psi - printed), 0.1);
}

// The simulator steps at 0.1 s; the executor hands over mid-slice: propagation composes.
TEST(AircraftModelTest, PropagationComposes) {
  const AircraftModel model(AircraftParams::mako());
  AircraftState x0;
  x0.gamma = -0.1;
  x0.energy_j = 5000;
  const Eigen::Vector3d wind(2.0, 1.0, 0.5);
  for (const AircraftCommand& cmd :
       {AircraftCommand{25.0, 90.0, 15.0}, AircraftCommand{-kStraight, 0.0, 20.0}}) {
    AircraftState stepped = x0;
    for (int k = 0; k < 100; ++k) stepped = model.propagate(stepped, cmd, 0.1, wind);
    const AircraftState once = model.propagate(x0, cmd, 10.0, wind);
    EXPECT_NEAR((stepped.p_WB - once.p_WB).norm(), 0.0, 1e-9);
    EXPECT_NEAR(wrap_heading(stepped.psi - once.psi), 0.0, 1e-12);
    EXPECT_NEAR(stepped.gamma, once.gamma, 1e-12);
    EXPECT_NEAR(stepped.energy_j, once.energy_j, 1e-9);
  }
}

TEST(AircraftModelTest, ZeroDurationIsIdentityAndBadDurationIsReported) {
  const AircraftModel model(AircraftParams::mako());
  AircraftState x0;
  x0.p_WB = Eigen::Vector3d(1, 2, 3);
  x0.psi = 0.5;
  x0.gamma = 0.1;
  const AircraftCommand cmd{50.0, 30.0, 15.0};
  const AircraftState same = model.propagate(x0, cmd, 0.0);
  EXPECT_EQ(same.p_WB, x0.p_WB);
  EXPECT_EQ(same.gamma, x0.gamma);
  for (double bad : {-1.0, std::nan(""), kStraight}) {
    CommandReport report;
    const AircraftState s = model.propagate(x0, cmd, bad, Eigen::Vector3d::Zero(), &report);
    EXPECT_TRUE(report.duration_invalid) << bad;
    EXPECT_EQ(s.p_WB, x0.p_WB);
  }
}

TEST(AircraftModelTest, ClampsAndReportsEachLimit) {
  const AircraftParams params = AircraftParams::mako();
  const AircraftModel model(params);
  {
    CommandReport r;
    const AircraftCommand c = model.clamp(AircraftCommand{-5.0, 30.0, 15.0}, &r);
    EXPECT_TRUE(r.turn_radius_clamped);
    EXPECT_FALSE(r.p_in_clamped || r.airspeed_clamped || r.invalid);
    EXPECT_NEAR(c.turn_radius, -16.8999709582699, kHand);  // sign kept
  }
  {
    CommandReport r;
    const AircraftCommand c = model.clamp(AircraftCommand{kStraight, 500.0, 30.0}, &r);
    EXPECT_TRUE(r.p_in_clamped && r.airspeed_clamped);
    EXPECT_EQ(c.p_in, params.max_input_power);
    EXPECT_EQ(c.airspeed, params.max_airspeed);
  }
  {
    // The minimum radius follows the clamped airspeed: at V_min = 12 m/s it is 36.3 m.
    CommandReport r;
    const AircraftCommand c = model.clamp(AircraftCommand{20.0, -3.0, 5.0}, &r);
    EXPECT_TRUE(r.airspeed_clamped && r.turn_radius_clamped && r.p_in_clamped);
    EXPECT_NEAR(c.turn_radius, model.min_turn_radius(12.0), kExact);
    EXPECT_NEAR(model.min_turn_radius(12.0), 36.2, 0.1);
    EXPECT_EQ(c.p_in, 0.0);
  }
  {
    CommandReport r;
    const AircraftCommand c =
        model.clamp(AircraftCommand{std::nan(""), std::nan(""), std::nan("")}, &r);
    EXPECT_TRUE(r.invalid);
    EXPECT_EQ(c.turn_radius, kStraight);
    EXPECT_EQ(c.airspeed, params.cruise_airspeed);
    EXPECT_NEAR(c.p_in, 32.7919568353002, kHand);  // level flight: the safest guess
    EXPECT_EQ(r.to_string(), "invalid");
  }
  {
    CommandReport r;
    model.clamp(AircraftCommand{0.0, 30.0, 15.0}, &r);
    EXPECT_TRUE(r.invalid);
  }
  CommandReport none;
  model.clamp(AircraftCommand{17.0, 30.0, 15.0}, &none);
  EXPECT_FALSE(none.any());
  EXPECT_TRUE(model.within_limits(AircraftCommand{-kStraight, 0.0, 12.0}));
}

// propagate flies the clamped command, so an out-of-range command equals its clamp.
TEST(AircraftModelTest, PropagateFliesTheClampedCommand) {
  const AircraftModel model(AircraftParams::mako());
  AircraftState x0;
  CommandReport r;
  const AircraftCommand bad{3.0, 400.0, 15.0};
  const AircraftState a = model.propagate(x0, bad, 4.0, Eigen::Vector3d::Zero(), &r);
  const AircraftState b = model.propagate(x0, model.clamp(bad), 4.0);
  EXPECT_TRUE(r.turn_radius_clamped && r.p_in_clamped);
  EXPECT_EQ(a.p_WB, b.p_WB);
  EXPECT_EQ(a.psi, b.psi);
}

TEST(AircraftModelTest, ClimbRateBeyondAirspeedIsHeldAtVertical) {
  AircraftParams params;
  params.max_input_power = 1000.0;  // eta P = 450 W lifts 8.8 N at 50 m/s > V
  const AircraftModel model(params);
  CommandReport r;
  const FlightPerformance f = model.performance(AircraftCommand{kStraight, 1000.0, 15.0}, &r);
  EXPECT_TRUE(r.climb_clamped);
  EXPECT_NEAR(f.gamma_target, kPi / 2, kExact);
}

// Pull timing of eqs. 1.29-1.32 from level flight: gamma_dot = u g (n_max - u) / V.
TEST(AircraftModelTest, PullDurationFollowsEq132) {
  const AircraftModel model(AircraftParams::mako());
  const AircraftCommand up{kStraight, 100.0, 15.0};
  const FlightPerformance f = model.performance(up);
  ASSERT_GT(f.gamma_target, 0.0);
  EXPECT_NEAR(model.pull_duration(0.0, up),
              f.gamma_target * 15.0 / (9.81 * (f.max_load_factor - 1.0)), kExact);
  const AircraftCommand down{kStraight, 0.0, 15.0};
  const FlightPerformance g = model.performance(down);
  EXPECT_NEAR(model.pull_duration(0.0, down),
              -g.gamma_target * 15.0 / (9.81 * (g.max_load_factor + 1.0)), kExact);
  // Already at the target: no pull.
  EXPECT_EQ(model.pull_duration(g.gamma_target, down), 0.0);
}

TEST(AircraftModelTest, AttitudeFollowsRep103) {
  const AircraftModel model(AircraftParams::mako());
  AircraftState x;
  x.psi = 1.0;
  x.gamma = 0.1;
  const Attitude left = model.attitude_of(x, AircraftCommand{50.0, 30.0, 15.0});
  EXPECT_LT(left.roll, 0.0);  // left turn: left wing down, roll < 0
  EXPECT_NEAR(left.roll, -std::atan(225.0 / (9.81 * 50.0)), kExact);
  EXPECT_EQ(left.pitch, -0.1);  // nose up: pitch < 0
  EXPECT_EQ(left.yaw, 1.0);
  EXPECT_GT(model.attitude_of(x, AircraftCommand{-50.0, 30.0, 15.0}).roll, 0.0);
  const Eigen::Vector3d v = AircraftModel::air_velocity(x, 15.0);
  EXPECT_NEAR(v.norm(), 15.0, kExact);
  EXPECT_NEAR(v.z(), 15.0 * std::sin(0.1), kExact);
}

TEST(AircraftModelTest, WrapAngleIsHalfOpen) {
  EXPECT_NEAR(wrap_heading(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_heading(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_heading(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_EQ(wrap_heading(0.25), 0.25);
}

}  // namespace
}  // namespace skyobs::firmware
