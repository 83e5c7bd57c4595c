// SPDX-License-Identifier: MIT
#include "skyobs/slam/initializer.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "rendered_sequence.hpp"
#include "skyobs/math/constants.hpp"
#include "skyobs/slam/geometry.hpp"
#include "skyobs/slam/matcher.hpp"
#include "skyobs/slam/orb_extractor.hpp"

namespace skyobs::slam {
namespace {

using skyobs::math::kDeg;
constexpr double kRotationTol = 1.0 * kDeg;   // [rad] with 0.5 px noise, RANSAC model unrefined
constexpr double kDirectionTol = 3.0 * kDeg;  // [rad] of the baseline direction

struct Scene {
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<double> sigma2;
};

// Points seen by camera 1 at identity and camera 2 at X_C2C1, pixel noise sigma_px.
Scene make_scene(const std::vector<Eigen::Vector3d>& p_C1, const Eigen::Isometry3d& X_C2C1,
                 const PinholeCamera& cam, double sigma_px, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_px);
  Scene s;
  for (const Eigen::Vector3d& p : p_C1) {
    const Eigen::Vector2d a = cam.project(p) + Eigen::Vector2d(noise(rng), noise(rng));
    const Eigen::Vector2d b = cam.project(X_C2C1 * p) + Eigen::Vector2d(noise(rng), noise(rng));
    if (!cam.in_image(a) || !cam.in_image(b)) continue;
    s.x1.push_back(a);
    s.x2.push_back(b);
    s.sigma2.push_back(1.0);
  }
  return s;
}

PinholeCamera crop_camera() {
  return PinholeCamera::from_hfov(800, 600, 61.0 * kDeg);
}

// Ground points of a flat field 150 m below camera 1 (which looks straight down).
std::vector<Eigen::Vector3d> ground_points(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-85.0, 85.0), y(-65.0, 65.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(x(rng), y(rng), 150.0);
  return p;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

TEST(SlamInitializerTest, PlanarGroundSelectsTheHomographyAndRecoversThePose) {
  const PinholeCamera cam = crop_camera();
  // 12 m along track (image -y) with a 1.5 deg roll: the first seconds of a leg.
  const Eigen::Isometry3d X_C2C1 =
      make_isometry(Eigen::AngleAxisd(1.5 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                    Eigen::Vector3d(0.4, 12.0, 0.2));
  const Scene s = make_scene(ground_points(600, 1), X_C2C1, cam, 0.5, 2);
  const TwoViewResult r = reconstruct_two_views(s.x1, s.x2, s.sigma2, cam);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.model, TwoViewResult::Model::kHomography);
  EXPECT_GT(r.score_ratio, 0.45);
  EXPECT_LT(Eigen::AngleAxisd(r.X_C2C1.linear() * X_C2C1.linear().transpose()).angle(),
            kRotationTol);
  EXPECT_LT(angle_between(r.X_C2C1.translation(), X_C2C1.translation()), kDirectionTol);
  EXPECT_GT(r.num_triangulated, 0.9 * static_cast<double>(s.x1.size()));
  // Structure up to scale: depths of the flat ground, to the noise of a 54 px disparity
  // (0.7 px of disparity noise: sigma_z = 150 m x 0.7 / 54 = 2 m at the centre, more at the
  // edges, plus the error of the baseline direction: 3 m measured, 4 m allowed).
  const double scale = X_C2C1.translation().norm();  // the result has |t| = 1
  double sum2 = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < s.x1.size(); ++i) {
    if (!r.triangulated[i]) continue;
    const double dz = r.p_C1[i].z() * scale - 150.0;
    sum2 += dz * dz;
    ++n;
  }
  EXPECT_LT(std::sqrt(sum2 / n), 4.0);
}

TEST(SlamInitializerTest, PureTranslationOverThePlaneIsNotAmbiguous) {
  // The false decomposition of H for a translation parallel to the ground has its normal
  // along the baseline: about half the ground is behind its plane, so it loses clearly.
  const PinholeCamera cam = crop_camera();
  const Eigen::Isometry3d X_C2C1 =
      make_isometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 12.0, 0.0));
  const Scene s = make_scene(ground_points(600, 3), X_C2C1, cam, 0.5, 4);
  const TwoViewResult r = reconstruct_two_views(s.x1, s.x2, s.sigma2, cam);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.model, TwoViewResult::Model::kHomography);
  EXPECT_LT(angle_between(r.X_C2C1.translation(), X_C2C1.translation()), kDirectionTol);
  InitializerConfig strict;
  strict.ambiguity_ratio = 0.6;
  EXPECT_TRUE(reconstruct_two_views(s.x1, s.x2, s.sigma2, cam, strict).success);
  strict.ambiguity_ratio = 0.4;  // a rival keeps about half the points
  const TwoViewResult a = reconstruct_two_views(s.x1, s.x2, s.sigma2, cam, strict);
  EXPECT_FALSE(a.success);
  EXPECT_NE(a.message.find("ambiguous"), std::string::npos) << a.message;
}

TEST(SlamInitializerTest, GeneralSceneSelectsTheFundamentalMatrix) {
  const PinholeCamera cam = crop_camera();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-0.5, 0.5), z(4.0, 20.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 600; ++i) {
    const double d = z(rng);
    p.emplace_back(x(rng) * d, 0.75 * x(rng) * d, d);
  }
  const Eigen::Isometry3d X_C2C1 = make_isometry(
      Eigen::AngleAxisd(3.0 * kDeg, Eigen::Vector3d(0.3, 1.0, 0.0).normalized()).toRotationMatrix(),
      Eigen::Vector3d(-1.0, 0.2, 0.1));
  const Scene s = make_scene(p, X_C2C1, cam, 0.5, 6);
  const TwoViewResult r = reconstruct_two_views(s.x1, s.x2, s.sigma2, cam);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.model, TwoViewResult::Model::kFundamental);
  EXPECT_LT(r.score_ratio, 0.45);
  EXPECT_LT(Eigen::AngleAxisd(r.X_C2C1.linear() * X_C2C1.linear().transpose()).angle(),
            kRotationTol);
  EXPECT_LT(angle_between(r.X_C2C1.translation(), X_C2C1.translation()), kDirectionTol);
}

TEST(SlamInitializerTest, TooLittleParallaxFails) {
  const PinholeCamera cam = crop_camera();
  const Eigen::Isometry3d X_C2C1 =
      make_isometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.5, 0.0));
  const Scene s = make_scene(ground_points(600, 7), X_C2C1, cam, 0.5, 8);
  const TwoViewResult r = reconstruct_two_views(s.x1, s.x2, s.sigma2, cam);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.message.empty());
}

TEST(SlamInitializerTest, ScoresOfAnExactHomography) {
  const PinholeCamera cam = crop_camera();
  const Eigen::Isometry3d X_C2C1 =
      make_isometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(3.0, 0.0, 0.0));
  const Scene s = make_scene(ground_points(50, 9), X_C2C1, cam, 0.0, 10);
  // H = K (R + t n^T / d) K^-1, plane z = 150 in camera 1.
  const Eigen::Matrix3d H =
      cam.K() *
      (X_C2C1.linear() + X_C2C1.translation() * Eigen::Vector3d(0, 0, 1).transpose() / 150.0) *
      cam.K().inverse();
  // Every match scores the full 5.991 twice.
  EXPECT_NEAR(homography_score(H, s.x1, s.x2, s.sigma2), 2.0 * 5.991 * s.x1.size(), 1e-6);
}

TEST(SlamInitializerTest, RenderedCropImagesInitialiseWithTheHomography) {
  test_data::Renderer renderer;
  const auto shots = test_data::fly(40.0, 0.0, 1);
  OrbExtractor orb;
  const Frame f1 = orb.extract(0, shots[0].utime, renderer.render(shots[0]));
  std::vector<Eigen::Vector2d> prev(f1.size());
  for (std::size_t i = 0; i < f1.size(); ++i) prev[i] = f1.pixel(i);
  // Match image by image up to 0.6 s later (9 m), as the SLAM does.
  std::vector<int> m;
  Frame f2;
  for (int k = 1; k <= 20; ++k) {
    f2 = orb.extract(k, shots[static_cast<std::size_t>(k)].utime,
                     renderer.render(shots[static_cast<std::size_t>(k)]));
    matcher::search_for_initialization(f1, f2, 100.0, 0.9, &prev, &m);
  }
  Scene s;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m[i] < 0) continue;
    s.x1.push_back(f1.pixel(i));
    s.x2.push_back(f2.pixel(static_cast<std::size_t>(m[i])));
    s.sigma2.push_back(f1.sigma2(i));
  }
  ASSERT_GT(s.x1.size(), 300u);
  const TwoViewResult r = reconstruct_two_views(s.x1, s.x2, s.sigma2, renderer.pinhole());
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.model, TwoViewResult::Model::kHomography);
  const Eigen::Isometry3d X_C2C1 = shots[20].X_WC.inverse() * shots[0].X_WC;
  EXPECT_LT(Eigen::AngleAxisd(r.X_C2C1.linear() * X_C2C1.linear().transpose()).angle(), 0.5 * kDeg);
  EXPECT_LT(angle_between(r.X_C2C1.translation(), X_C2C1.translation()), 5.0 * kDeg);
}

TEST(SlamInitializerTest, RejectsMismatchedInput) {
  EXPECT_THROW(reconstruct_two_views({Eigen::Vector2d::Zero()}, {}, {1.0}, crop_camera()),
               std::invalid_argument);
  InitializerConfig c;
  c.homography_ratio = 1.5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
