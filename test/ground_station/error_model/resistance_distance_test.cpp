// SPDX-License-Identifier: MIT
#include "skyobs/error_model/resistance_distance.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fstream>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <nlohmann/json.hpp>

#include "gradient_check.hpp"
#include "skyobs/error_model/mlp.hpp"

namespace skyobs::error_model {
namespace {

constexpr double kTight = 1e-10;

using Edges = std::vector<std::pair<int, int>>;

// A connected random graph: a spanning path plus random chords, conductances in [0.2, 2].
void random_graph(std::uint64_t seed, int n, Edges* edges, Eigen::VectorXd* w) {
  NormalSampler rng(seed);
  edges->clear();
  for (int k = 0; k + 1 < n; ++k) edges->emplace_back(k, k + 1);
  for (int k = 0; k < n; ++k) {
    for (int l = k + 2; l < n; ++l) {
      if (rng.uniform() < 0.3) edges->emplace_back(k, l);
    }
  }
  w->resize(static_cast<Eigen::Index>(edges->size()));
  for (Eigen::Index e = 0; e < w->size(); ++e) (*w)(e) = 0.2 + 1.8 * rng.uniform();
}

TEST(ResistanceDistanceTest, SeriesResistorsOnAPath) {
  const Edges edges{{0, 1}, {1, 2}, {2, 3}};
  const Eigen::Vector3d w(2.0, 0.5, 4.0);
  const ResistanceDistance rd(4, edges, w);
  EXPECT_NEAR(rd.resistances()(0, 1), 0.5, kTight);
  EXPECT_NEAR(rd.resistances()(0, 3), 0.5 + 2.0 + 0.25, kTight);
  EXPECT_NEAR(rd.resistances()(1, 3), 2.0 + 0.25, kTight);
}

TEST(ResistanceDistanceTest, CycleAndCompleteGraph) {
  const int n = 7;
  Edges cycle;
  for (int k = 0; k < n; ++k) cycle.emplace_back(k, (k + 1) % n);
  const ResistanceDistance rc(n, cycle, Eigen::VectorXd::Ones(n));
  for (int k = 1; k < n; ++k) {
    EXPECT_NEAR(rc.resistances()(0, k), k * (n - k) / static_cast<double>(n), kTight);
  }
  Edges complete;
  for (int k = 0; k < n; ++k) {
    for (int l = k + 1; l < n; ++l) complete.emplace_back(k, l);
  }
  const ResistanceDistance rk(n, complete,
                              Eigen::VectorXd::Ones(static_cast<Eigen::Index>(complete.size())));
  EXPECT_NEAR(rk.resistances()(2, 5), 2.0 / n, kTight);
}

TEST(ResistanceDistanceTest, FosterSymmetryTriangleInequality) {
  Edges edges;
  Eigen::VectorXd w;
  random_graph(3, 15, &edges, &w);
  const ResistanceDistance rd(15, edges, w);
  const Eigen::MatrixXd& r = rd.resistances();
  double foster = 0.0;  // Foster's theorem: sum_e w_e R_e = n - 1
  for (size_t e = 0; e < edges.size(); ++e) {
    foster += w(static_cast<Eigen::Index>(e)) * r(edges[e].first, edges[e].second);
  }
  EXPECT_NEAR(foster, 14.0, 1e-9);
  EXPECT_EQ((r - r.transpose()).cwiseAbs().maxCoeff(), 0.0);
  for (int i = 0; i < 15; ++i) {
    EXPECT_EQ(r(i, i), 0.0);
    for (int j = 0; j < 15; ++j) {
      if (i != j) {
        EXPECT_GT(r(i, j), 0.0);
      }
      for (int k = 0; k < 15; ++k) EXPECT_LE(r(i, k), r(i, j) + r(j, k) + 1e-12);
    }
  }
  // L+ has zero row sums (its null space is 1, as L's).
  EXPECT_LT(rd.laplacian_pseudoinverse().rowwise().sum().cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ResistanceDistanceTest, AddingAnEdgeNeverIncreasesResistance) {
  Edges edges;
  Eigen::VectorXd w;
  random_graph(4, 12, &edges, &w);
  const ResistanceDistance before(12, edges, w);
  edges.emplace_back(0, 11);
  Eigen::VectorXd w2(w.size() + 1);
  w2 << w, 0.5;
  const ResistanceDistance after(12, edges, w2);
  EXPECT_LE((after.resistances() - before.resistances()).maxCoeff(), 1e-12);
  EXPECT_LT(after.resistances()(0, 11), before.resistances()(0, 11));
}

TEST(ResistanceDistanceTest, PairDerivativeMatchesCentralDifferences) {
  Edges edges;
  Eigen::VectorXd w;
  random_graph(5, 9, &edges, &w);
  const ResistanceDistance rd(9, edges, w);
  for (const auto& [k, l] : {std::pair<int, int>{0, 8}, {2, 5}, {3, 4}}) {
    Eigen::VectorXd analytic(w.size());
    for (Eigen::Index e = 0; e < w.size(); ++e) {
      analytic(e) = rd.d_resistance_d_conductance(k, l, static_cast<int>(e));
    }
    const auto r_kl = [&, k = k, l = l](const Eigen::VectorXd& wp) {
      return ResistanceDistance(9, edges, wp).resistances()(k, l);
    };
    EXPECT_LT(testing_support::max_relative_error(r_kl, w, analytic), kGradientTolerance);
  }
}

TEST(ResistanceDistanceTest, BackwardMatchesCentralDifferences) {
  Edges edges;
  Eigen::VectorXd w;
  random_graph(6, 10, &edges, &w);
  NormalSampler rng(7);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(10, 10);
  for (int k = 0; k < 10; ++k) {
    for (int l = k + 1; l < 10; ++l) g(k, l) = rng();
  }
  const ResistanceDistance rd(10, edges, w);
  const Eigen::VectorXd analytic = rd.backward(g);
  const auto loss = [&](const Eigen::VectorXd& wp) {
    const Eigen::MatrixXd r = ResistanceDistance(10, edges, wp).resistances();
    return (g.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().array() * r.array()).sum();
  };
  EXPECT_LT(testing_support::max_relative_error(loss, w, analytic), kGradientTolerance);
}

// Committed reference: networkx.resistance_distance(G, weight="weight",
// invert_weight=False) on three random graphs (ground_station/error_model/tools/
// make_networkx_reference.py).
// Several 64-column blocks of the blocked inverse (resistance_distance.cpp): L+ is the
// Moore-Penrose pseudoinverse, L L+ = I - J/n and L+ 1 = 0, and each R_kl equals a direct
// solve of the grounded Laplacian (node 0 removed): R_0l = (L_00^-1)_ll.
TEST(ResistanceDistanceTest, PseudoinverseOfALargeGraph) {
  const int n = 150;
  Edges edges;
  Eigen::VectorXd w;
  random_graph(11, n, &edges, &w);
  const ResistanceDistance rd(n, edges, w);
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n, n);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = edges[e];
    const double c = w(static_cast<Eigen::Index>(e));
    l(i, i) += c;
    l(j, j) += c;
    l(i, j) -= c;
    l(j, i) -= c;
  }
  const Eigen::MatrixXd& g = rd.laplacian_pseudoinverse();
  const Eigen::MatrixXd centering =
      Eigen::MatrixXd::Identity(n, n) - Eigen::MatrixXd::Constant(n, n, 1.0 / n);
  EXPECT_LT((l * g - centering).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((g * Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff(), 1e-10);
  const Eigen::MatrixXd grounded_inverse =
      l.bottomRightCorner(n - 1, n - 1).llt().solve(Eigen::MatrixXd::Identity(n - 1, n - 1));
  for (int k = 1; k < n; ++k) {
    EXPECT_NEAR(rd.resistances()(0, k), grounded_inverse(k - 1, k - 1),
                1e-10 * grounded_inverse(k - 1, k - 1));
  }
}

TEST(ResistanceDistanceTest, EqualsNetworkxOnCommittedGraphs) {
  std::ifstream in(SKYOBS_ERROR_MODEL_TEST_DATA_DIR "/networkx_resistance.json");
  ASSERT_TRUE(in) << "missing networkx_resistance.json";
  const nlohmann::json ref = nlohmann::json::parse(in);
  ASSERT_EQ(ref.at("graphs").size(), 3u);
  for (const nlohmann::json& g : ref.at("graphs")) {
    const int n = g.at("n").get<int>();
    Edges edges;
    std::vector<double> w;
    for (const nlohmann::json& e : g.at("edges")) {
      edges.emplace_back(e[0].get<int>(), e[1].get<int>());
      w.push_back(e[2].get<double>());
    }
    const ResistanceDistance rd(
        n, edges, Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size())));
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double expected = g.at("resistance")[static_cast<size_t>(i)][static_cast<size_t>(j)];
        worst = std::max(
            worst, std::abs(rd.resistances()(i, j) - expected) / std::max(1.0, std::abs(expected)));
      }
    }
    EXPECT_LT(worst, 1e-9) << n << " nodes";
  }
}

TEST(ResistanceDistanceTest, DisconnectedOrBadGraphsAreClearErrors) {
  const Edges two_components{{0, 1}, {2, 3}};
  try {
    ResistanceDistance(4, two_components, Eigen::Vector2d(1.0, 1.0));
    FAIL() << "a disconnected graph was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disconnected"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ResistanceDistance(3, Edges{{0, 1}, {1, 2}}, Eigen::Vector2d(1.0, 0.0)),
               std::invalid_argument);
  EXPECT_THROW(ResistanceDistance(3, Edges{{0, 1}, {1, 2}}, Eigen::Vector2d(1.0, NAN)),
               std::invalid_argument);
  EXPECT_THROW(ResistanceDistance(3, Edges{{0, 1}, {1, 1}}, Eigen::Vector2d(1.0, 1.0)),
               std::invalid_argument);
  EXPECT_THROW(ResistanceDistance(3, Edges{{0, 1}, {1, 3}}, Eigen::Vector2d(1.0, 1.0)),
               std::invalid_argument);
  // Conductances 1e-16 beside 1: rcond ~ 1e-17, refused rather than returning garbage.
  try {
    ResistanceDistance(3, Edges{{0, 1}, {1, 2}}, Eigen::Vector2d(1.0, 1e-17));
    FAIL() << "an ill-conditioned graph was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ill-conditioned"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skyobs::error_model
