// SPDX-License-Identifier: MIT
#include "skyobs/mapper_node/wind_mapper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace skyobs::mapper {
namespace {

constexpr std::int64_t kSecond = 1000000;  // [us]

// Three UAVs circling at 15 m/s in a smooth field; sample k of UAV i at k s.
Eigen::Vector3d position(int uav, int k) {
  const double a = 0.05 * k + 2.1 * uav;
  return Eigen::Vector3d(100.0 * uav + 300.0 * std::cos(a), 300.0 * std::sin(a),
                         800.0 + 20.0 * uav + 0.5 * k);
}

Eigen::Vector3d wind(const Eigen::Vector3d& p, double t) {
  return Eigen::Vector3d(
      2.0 + 0.5 * std::sin(p.x() / 150.0), -1.0 + 0.3 * std::cos(p.y() / 120.0),
      1.5 * std::exp(-(p.x() * p.x() + p.y() * p.y()) / (2 * 200.0 * 200.0)) * std::cos(t / 100.0));
}

// Feeds samples k = first..last of the three UAVs; `fed` (optional) gets what was fed, for
// comparisons: recomputing wind() at a call site of its own can differ in the last bit (the
// compiler may fold the libm calls there at compile time, correctly rounded, while the
// runtime libm's FMA variants round otherwise).
void feed(WindMapper& mapper, int first, int last, std::vector<Eigen::Vector3d>* fed = nullptr) {
  for (int k = first; k <= last; ++k) {
    for (int uav = 0; uav < 3; ++uav) {
      const Eigen::Vector3d p = position(uav, k);
      const Eigen::Vector3d w = wind(p, k);
      mapper.add_sample(k * kSecond, uav, p, w);
      if (fed != nullptr) fed->push_back(w);
    }
  }
}

TEST(WindMapperTest, RetentionDropsSamplesOfAllThreeGps) {
  WindMapper mapper;  // l_t = 50 s initially: samples older than 107.3 s go
  std::vector<Eigen::Vector3d> fed;
  feed(mapper, 0, 199, &fed);
  // Kept: ages <= 107.30 s from t = 199 s, i.e. k >= 92 (199 - 91 = 108 > 107.3).
  EXPECT_EQ(mapper.num_samples(), 3 * (199 - 92 + 1));
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(mapper.gp(c).size(), mapper.num_samples());
    EXPECT_EQ(mapper.gp(c).inputs()(0, 3), 92.0);
  }
  gp_model_t msg;
  mapper.fill_model(200 * kSecond, msg);
  ASSERT_EQ(msg.num_samples, mapper.num_samples());
  EXPECT_EQ(msg.samples.front().utime, 92 * kSecond);
  EXPECT_EQ(msg.samples.back().utime, 199 * kSecond);
  EXPECT_EQ(msg.samples.back().uav_id, 2);
  const Eigen::Vector3d p = position(2, 199);
  EXPECT_EQ(msg.samples.back().p_W[1], p.y());
  EXPECT_EQ(msg.samples.back().wind_W[2], fed.back().z());
}

// A cap on the samples keeps the newest, in all three GPs, on top of retention.
TEST(WindMapperTest, MaxSamplesKeepsTheNewest) {
  WindMapperOptions o;
  o.max_samples = 50;
  WindMapper mapper(o);
  feed(mapper, 0, 99);  // retention alone would keep k >= 0 (ages <= 107.3 s): 300
  EXPECT_EQ(mapper.num_samples(), 50);
  gp_model_t msg;
  mapper.fill_model(100 * kSecond, msg);
  // 50 of 3 per second: k = 99 (3), ..., 84 (3), and 83's last two (UAVs 1 and 2).
  EXPECT_EQ(msg.samples.front().utime, 83 * kSecond);
  EXPECT_EQ(msg.samples.front().uav_id, 1);
  EXPECT_EQ(msg.samples.back().utime, 99 * kSecond);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(mapper.gp(c).size(), 50);
  o.max_samples = -1;
  EXPECT_THROW(WindMapper{o}, std::invalid_argument);
}

TEST(WindMapperTest, LearningImprovesTheFitAndIsReproducible) {
  WindMapperOptions options;
  options.seed = 42;
  WindMapper a(options);
  WindMapper b(options);
  feed(a, 0, 59);
  feed(b, 0, 59);
  gp_model_t before;
  a.fill_model(60 * kSecond, before);
  const auto summaries = a.learn_hyperparameters();
  b.learn_hyperparameters();
  gp_model_t after;
  gp_model_t again;
  a.fill_model(60 * kSecond, after);
  b.fill_model(60 * kSecond, again);
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(summaries[c].is_solution_usable()) << summaries[c].brief_report();
    EXPECT_GT(after.hyperparameters[c].log_marginal_likelihood,
              before.hyperparameters[c].log_marginal_likelihood);
    EXPECT_EQ(after.hyperparameters[c].sigma_f, again.hyperparameters[c].sigma_f);
    EXPECT_EQ(after.hyperparameters[c].length_scale_t, again.hyperparameters[c].length_scale_t);
  }
  EXPECT_EQ(after.model_id, before.model_id + 1);
  EXPECT_EQ(a.learning_steps(), 1);
  // The map predicts the field between samples.
  const Eigen::Vector3d p = 0.5 * (position(0, 30) + position(0, 31));
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(a.gp(c).predict(gp::Input(p.x(), p.y(), p.z(), 30.5)).mean, wind(p, 30.5)[c], 0.05);
  }
}

TEST(WindMapperTest, TheThreeGpsOnThreadsGiveTheBitsOfOneThread) {
  WindMapperOptions parallel;
  parallel.seed = 7;
  WindMapperOptions serial = parallel;
  serial.parallel_components = false;
  WindMapper a(parallel);
  WindMapper b(serial);
  for (int step = 0; step < 3; ++step) {  // warm starts from the previous step's optimum
    feed(a, 20 * step, 20 * step + 19);
    feed(b, 20 * step, 20 * step + 19);
    const auto sa = a.learn_hyperparameters();
    const auto sb = b.learn_hyperparameters();
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(sa[c].evaluations, sb[c].evaluations) << "step " << step << " component " << c;
      EXPECT_EQ(sa[c].log_marginal_likelihood, sb[c].log_marginal_likelihood);
    }
  }
  gp_model_t ma;
  gp_model_t mb;
  a.fill_model(60 * kSecond, ma);
  b.fill_model(60 * kSecond, mb);
  for (int c = 0; c < 3; ++c) {
    const gp_hyperparameters_t& x = ma.hyperparameters[c];
    const gp_hyperparameters_t& y = mb.hyperparameters[c];
    for (int d = 0; d < 3; ++d) EXPECT_EQ(x.length_scale[d], y.length_scale[d]);
    EXPECT_EQ(x.length_scale_t, y.length_scale_t);
    EXPECT_EQ(x.sigma_f, y.sigma_f);
    EXPECT_EQ(x.sigma_n, y.sigma_n);
    EXPECT_EQ(x.log_marginal_likelihood, y.log_marginal_likelihood);
  }
}

TEST(WindMapperTest, RejectsSamplesOutOfOrderOrNotFinite) {
  WindMapper mapper;
  mapper.add_sample(5 * kSecond, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_THROW(mapper.add_sample(4 * kSecond, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
               std::invalid_argument);
  EXPECT_THROW(
      mapper.add_sample(6 * kSecond, 1, Eigen::Vector3d(0, NAN, 0), Eigen::Vector3d::Zero()),
      std::invalid_argument);
  EXPECT_EQ(mapper.num_samples(), 1);
}

}  // namespace
}  // namespace skyobs::mapper
