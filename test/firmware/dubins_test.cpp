// SPDX-License-Identifier: MIT
#include "skyobs/firmware/dubins.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include "skyobs/math/constants.hpp"

namespace {

// Seeded uniform draws with the same values on every platform (mt19937_64's output is
// specified; std::uniform_real_distribution's is not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }

 private:
  std::mt19937_64 gen_;
};

using skyobs::firmware::DubinsSegment;
using skyobs::firmware::Pose2;
using skyobs::firmware::shortest_dubins_path;
using skyobs::firmware::wrap_angle;

using skyobs::math::kPi;
constexpr double kPosTol = 1e-6;  // [m]
constexpr double kAngTol = 1e-9;  // [rad]

void expect_continuous(const Pose2& from, const Pose2& to, const std::vector<DubinsSegment>& path) {
  Pose2 pose = from;
  for (const DubinsSegment& s : path) {
    EXPECT_LT((s.start.p_W - pose.p_W).norm(), kPosTol);
    EXPECT_LT(std::abs(wrap_angle(s.start.psi - pose.psi)), kAngTol);
    EXPECT_GT(s.length, 0.0);
    pose = s.end();
  }
  EXPECT_LT((pose.p_W - to.p_W).norm(), kPosTol);
  EXPECT_LT(std::abs(wrap_angle(pose.psi - to.psi)), 1e-7);
}

TEST(DubinsTest, StraightAheadIsOneLine) {
  const Pose2 from{{0.0, 0.0}, 0.3};
  const Pose2 to{{100.0 * std::cos(0.3), 100.0 * std::sin(0.3)}, 0.3};
  const auto path = shortest_dubins_path(from, to, 40.0);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_TRUE(path[0].is_straight());
  EXPECT_NEAR(path[0].length, 100.0, 1e-9);
}

TEST(DubinsTest, UTurnTwoRadiiApartIsHalfCircle) {
  const double r = 40.0;
  const Pose2 from{{0.0, 0.0}, 0.0};
  const Pose2 to{{0.0, 2.0 * r}, kPi};  // left of the start, heading back
  const auto path = shortest_dubins_path(from, to, r);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_NEAR(path[0].turn_radius, r, 1e-12);
  EXPECT_NEAR(path[0].length, kPi * r, 1e-6);
  expect_continuous(from, to, path);
}

TEST(DubinsTest, UTurnOneRadiusApartNeedsLongerPath) {
  // Adjacent legs closer than 2 R: the path bulbs out (C C C), longer than the half circle.
  const double r = 40.0;
  const Pose2 from{{0.0, 0.0}, 0.0};
  const Pose2 to{{0.0, r}, kPi};
  const auto path = shortest_dubins_path(from, to, r);
  expect_continuous(from, to, path);
  EXPECT_GT(skyobs::firmware::path_length(path), kPi * r);
}

TEST(DubinsTest, RandomPairsEndAtGoalWithBoundedCurvature) {
  Rng rng(20261214);
  for (int i = 0; i < 2000; ++i) {
    const double r = rng.uniform(35.0, 50.0);
    const double span = (i % 2 == 0) ? 60.0 : 600.0;  // near (C C C) and far (C S C) pairs
    const Pose2 from{{rng.uniform(-span, span), rng.uniform(-span, span)}, rng.uniform(-kPi, kPi)};
    const Pose2 to{{rng.uniform(-span, span), rng.uniform(-span, span)}, rng.uniform(-kPi, kPi)};
    const auto path = shortest_dubins_path(from, to, r);
    expect_continuous(from, to, path);
    const double length = skyobs::firmware::path_length(path);
    EXPECT_GE(length, (to.p_W - from.p_W).norm() - kPosTol);
    // A C S C path always exists whose arcs are each at most one turn: bound on the optimum.
    EXPECT_LE(length, (to.p_W - from.p_W).norm() + 4.0 * r + 4.0 * kPi * r);
    for (const DubinsSegment& s : path) {
      if (!s.is_straight()) {
        EXPECT_NEAR(std::abs(s.turn_radius), r, 1e-12);
      }
    }
  }
}

TEST(DubinsTest, ReversedProblemHasTheSameLength) {
  // Flown backwards, a path from a to b is a path from b to a with both headings turned by
  // pi, of the same length and curvature: the two shortest lengths must agree. A word
  // missed by the constructions breaks this symmetry.
  Rng rng(7);
  for (int i = 0; i < 500; ++i) {
    const Pose2 a{{rng.uniform(-200, 200), rng.uniform(-200, 200)}, rng.uniform(-kPi, kPi)};
    const Pose2 b{{rng.uniform(-200, 200), rng.uniform(-200, 200)}, rng.uniform(-kPi, kPi)};
    const Pose2 ar{a.p_W, wrap_angle(a.psi + kPi)};
    const Pose2 br{b.p_W, wrap_angle(b.psi + kPi)};
    const double forward = skyobs::firmware::path_length(shortest_dubins_path(a, b, 40.0));
    const double backward = skyobs::firmware::path_length(shortest_dubins_path(br, ar, 40.0));
    EXPECT_NEAR(forward, backward, 1e-6);
  }
}

TEST(DubinsTest, RejectsBadRadius) {
  EXPECT_THROW(shortest_dubins_path(Pose2{}, Pose2{}, 0.0), std::invalid_argument);
  EXPECT_THROW(shortest_dubins_path(Pose2{}, Pose2{}, -3.0), std::invalid_argument);
  EXPECT_THROW(shortest_dubins_path(Pose2{}, Pose2{}, std::nan("")), std::invalid_argument);
}

}  // namespace

namespace {

TEST(DubinsPathTest, ReadsConsecutiveSegmentsByArcLength) {
  const Pose2 a{{0.0, 0.0}, 0.0};
  const Pose2 b{{300.0, 200.0}, 2.0};
  const auto segs = shortest_dubins_path(a, b, 40.0);
  const skyobs::firmware::DubinsPath path(segs);
  EXPECT_NEAR(path.length(), skyobs::firmware::path_length(segs), 1e-12);
  EXPECT_LT((path.at(0.0).p_W - a.p_W).norm(), 1e-9);
  EXPECT_LT((path.at(path.length()).p_W - b.p_W).norm(), 1e-6);
  EXPECT_LT((path.at(1e9).p_W - b.p_W).norm(), 1e-6);  // clamped
  // Continuous: small steps move by at most the step.
  for (double s = 0.0; s < path.length(); s += 0.7) {
    EXPECT_LE((path.at(s + 0.1).p_W - path.at(s).p_W).norm(), 0.1 + 1e-9);
  }
  EXPECT_NEAR(std::abs(path.curvature(1e-3)), 1.0 / 40.0, 1e-12);
  EXPECT_THROW(skyobs::firmware::DubinsPath({}), std::invalid_argument);
}

}  // namespace
