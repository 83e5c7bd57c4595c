// SPDX-License-Identifier: MIT
// `skyobs gp bench`: the online hyperparameter step of the mapper, timed.
#pragma once

#include <cstdint>
#include <vector>

namespace skyobs::gp::bench {

struct BenchOptions {
  std::vector<int> sizes = {300, 600};  ///< [-] samples per GP
  int repeats = 7;                      ///< [-] timed online steps per size and mode
  int offline_restarts = 9;             ///< [-] restarts of the fits that give the warm start
  std::uint64_t seed = 2024;            ///< [-] seed of the samples and of the restarts
};

/// For each size n: samples of three UAVs at 1 Hz along flight-like paths through a
/// drifting thermal and a travelling ripple (the field of bench/bench_vs_sklearn.py); the
/// previous step's optimum (an offline fit, `offline_restarts` restarts, on all but the last
/// 10 s of samples) as warm start; then GaussianProcess::optimize_hyperparameters, the
/// mapper's step, timed `repeats` times in each mode (OptimizerOptions::online() with 0 and
/// 1 restart, the tight defaults with 0 and 1 restart). Prints the median, min and max
/// seconds per GP, the evaluations, log L against an offline fit on all the samples, and
/// the cost of one evaluation split into its parts. Returns 0.
int run_bench(const BenchOptions& options);

}  // namespace skyobs::gp::bench
