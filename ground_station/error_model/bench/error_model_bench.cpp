// SPDX-License-Identifier: MIT
// Prints figures (not a test): inference time on a large synthetic graph with the thesis'
// architecture (target: <= 100 ms at 500 keyframes), and the time of one batch
// gradient. Usage: error_model_bench [num_keyframes=500]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "skyobs/error_model/error_model.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"

namespace em = skyobs::error_model;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 500;
  em::SyntheticGraphConfig cfg;
  cfg.min_keyframes = cfg.max_keyframes = n;
  cfg.keyframes_per_leg = 25;
  const em::SyntheticGraph g = em::make_synthetic_graph(cfg, 1);
  em::ErrorModel model{em::ErrorModelConfig{}};
  model.fit_feature_scaling({g.sample});
  model.initialize(1);
  using clock = std::chrono::steady_clock;
  double best_predict = 1e9;
  double best_gradient = 1e9;
  double best_predict_cpu = 1e9;  // CPU time: the figure that a loaded machine does not inflate
  for (int rep = 0; rep < 3; ++rep) {
    auto t0 = clock::now();
    const std::clock_t c0 = std::clock();
    const em::ErrorModel::Prediction p = model.predict(g.sample);
    best_predict_cpu =
        std::min(best_predict_cpu, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    best_predict = std::min(best_predict, std::chrono::duration<double>(clock::now() - t0).count());
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(model.num_parameters());
    t0 = clock::now();
    model.loss(g.sample, &grad);
    best_gradient =
        std::min(best_gradient, std::chrono::duration<double>(clock::now() - t0).count());
  }
  std::printf(
      "%d keyframes, %zu edges, %d parameters: predict %.1f ms (CPU %.1f ms), "
      "loss+gradient %.1f ms\n",
      n, g.sample.edges.size(), model.num_parameters(), 1e3 * best_predict, 1e3 * best_predict_cpu,
      1e3 * best_gradient);
  return 0;
}
