// SPDX-License-Identifier: MIT
#include "gp_bench.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <random>
#include <string>

#include "skyobs/gp/cholesky_inverse.hpp"
#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/gp/hyperparameter_optimizer.hpp"
#include "skyobs/gp/log_marginal_likelihood.hpp"
#include "skyobs/gp/robust_cholesky.hpp"
#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp::bench {
namespace {

using Clock = std::chrono::steady_clock;  // times the bench only, never an algorithm input

constexpr int kNumUavs = 3;
constexpr double kAirspeed = 15.0;      // [m/s]
constexpr int kLegSamples = 20;         // [-] samples (s) between heading changes
constexpr double kSampleNoise = 0.25;   // [m/s] as thesis 1.4.1
constexpr int kOnlineStepSeconds = 10;  // [s] the mapper relearns every 10 s

// A uniform double in [0, 1) and a standard normal (Box-Muller) from mt19937_64, whose
// sequence the standard fixes: the same samples on every platform.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}
double normal(std::mt19937_64& rng) {
  const double u = 1.0 - uniform01(rng);  // (0, 1]
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * uniform01(rng));
}

// Vertical wind [m/s] of bench_vs_sklearn.py: a thermal of 60 m radius drifting east at
// 1 m/s and weakening, layered in altitude, plus a travelling ripple.
double wind_w(double x, double y, double z, double t) {
  const double x0 = -50.0 + 1.0 * t;
  const double y0 = 20.0;
  const double r2 = (x - x0) * (x - x0) + (y - y0) * (y - y0);
  const double core = 3.0 * std::exp(-r2 / (2.0 * 60.0 * 60.0)) * std::exp(-t / 600.0);
  return core * std::sin(M_PI * (z - 500.0) / 400.0) +
         0.6 * std::sin(x / 35.0 + z / 50.0 + t / 20.0);
}

// n samples, kNumUavs UAVs at 1 Hz, in time order (as the mapper keeps them).
void flight_samples(int n, std::uint64_t seed, Inputs* X, Eigen::VectorXd* y) {
  std::mt19937_64 rng(seed);
  const int per_uav = n / kNumUavs;
  X->resize(per_uav * kNumUavs, kInputDim);
  y->resize(per_uav * kNumUavs);
  for (int uav = 0; uav < kNumUavs; ++uav) {
    Eigen::Vector3d p(uniform(rng, -300, 300), uniform(rng, -300, 300), uniform(rng, 750, 900));
    double heading = uniform(rng, 0.0, 2.0 * M_PI);
    double climb = uniform(rng, -1.0, 1.0);
    for (int k = 0; k < per_uav; ++k) {
      if (k % kLegSamples == 0) {
        heading += uniform(rng, -1.5, 1.5);
        climb = uniform(rng, -1.0, 1.0);
      }
      p += Eigen::Vector3d(kAirspeed * std::cos(heading), kAirspeed * std::sin(heading), climb);
      const double t = k;
      const int row = k * kNumUavs + uav;  // time order, UAVs interleaved
      X->row(row) << p.x(), p.y(), p.z(), t;
      (*y)[row] = wind_w(p.x(), p.y(), p.z(), t) + kSampleNoise * normal(rng);
    }
  }
}

struct Stats {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};

Stats summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

// Processor time of f (one thread), robust to the preemption of a shared machine, unlike
// the wall-clock figures per GP.
template <typename F>
Stats cpu_time(int repeats, F&& f) {
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const std::clock_t start = std::clock();
    f();
    seconds.push_back(static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC);
  }
  return summarise(seconds);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0, five = 0, fifteen = 0;
  if (!(in >> one >> five >> fifteen)) return "unknown";
  return fmt::format("{:.2f} {:.2f} {:.2f}", one, five, fifteen);
}

void print_evaluation_cost(const Inputs& X, const Eigen::VectorXd& y, const Hyperparameters& h,
                           int repeats) {
  const int n = static_cast<int>(y.size());
  LogMarginalLikelihood likelihood(X, y);
  const LogHyperparameters theta = h.to_log();
  LogHyperparameters gradient;
  likelihood.evaluate(theta, &gradient);  // workspace
  const int r = std::max(3, 3 * repeats);
  const Stats value = cpu_time(r, [&] { likelihood.evaluate(theta); });
  const Stats both = cpu_time(r, [&] { likelihood.evaluate(theta, &gradient); });
  Eigen::MatrixXd K = SeArdKernel(h).matrix(X, X);
  K.diagonal().array() += h.sigma_n * h.sigma_n;
  RobustCholesky cholesky;
  const Stats factor = cpu_time(r, [&] { cholesky.factor(K); });
  Eigen::MatrixXd inverse(n, n);
  Eigen::MatrixXd workspace(n - n / 2, n / 2);
  const Stats invert = cpu_time(r, [&] {
    inverse.triangularView<Eigen::Lower>() = cholesky.matrixL();
    cholesky_inverse_in_place(inverse, workspace);
  });
  fmt::print(
      "  one evaluation (median processor time of {}): value {:.2f} ms, value + gradient "
      "{:.2f} ms; in them, Cholesky (RobustCholesky::factor) {:.2f} ms, inverse "
      "(CholeskyInverseInPlace) {:.2f} ms\n",
      r, 1e3 * value.median, 1e3 * both.median, 1e3 * factor.median, 1e3 * invert.median);
}

}  // namespace

int run_bench(const BenchOptions& options) {
  fmt::print(
      "skyobs gp bench: the mapper's online hyperparameter step per GP; {} repeats, "
      "seed {}, load average {}\n",
      options.repeats, options.seed, load_average());
  Hyperparameters initial;  // bench_vs_sklearn.py's starting point
  initial.length_scales = Input::Constant(10.0);
  initial.sigma_f = 1.0;
  initial.sigma_n = 0.1;
  for (const int size : options.sizes) {
    Inputs X;
    Eigen::VectorXd y;
    flight_samples(size, options.seed + static_cast<std::uint64_t>(size), &X, &y);
    const int n = static_cast<int>(y.size());
    const int previous_n = std::max(1, n - kOnlineStepSeconds * kNumUavs);

    OptimizerOptions offline;
    offline.restarts = options.offline_restarts;
    offline.seed = options.seed;
    LogMarginalLikelihood previous_likelihood(X.topRows(previous_n), y.head(previous_n));
    const OptimizerSummary previous =
        HyperparameterOptimizer(offline).optimize(previous_likelihood, initial);
    LogMarginalLikelihood full_likelihood(X, y);
    const OptimizerSummary reference =
        HyperparameterOptimizer(offline).optimize(full_likelihood, initial);
    const Hyperparameters& warm = previous.hyperparameters;
    fmt::print(
        "n = {}: warm start = fit on the first {} samples ({} restarts): l = [{:.1f}, "
        "{:.1f}, {:.1f}, {:.1f}], sigma_f = {:.3f}, sigma_n = {:.3f}; reference fit "
        "on all: log L = {:.4f}\n",
        n, previous_n, offline.restarts, warm.length_scales[0], warm.length_scales[1],
        warm.length_scales[2], warm.length_scales[3], warm.sigma_f, warm.sigma_n,
        reference.log_marginal_likelihood);

    GaussianProcess gp(warm);
    for (int i = 0; i < n; ++i) gp.add_sample(X.row(i).transpose(), y[i]);
    struct Mode {
      const char* name;
      OptimizerOptions options;
    };
    OptimizerOptions online0 = OptimizerOptions::online();
    online0.restarts = 0;
    OptimizerOptions tight0;
    tight0.restarts = 0;
    OptimizerOptions tight1;
    tight1.restarts = 1;
    const Mode modes[] = {{"online, warm start only       ", online0},
                          {"online, warm start + 1 restart", OptimizerOptions::online()},
                          {"tight,  warm start only       ", tight0},
                          {"tight,  warm start + 1 restart", tight1}};
    std::vector<double> medians;
    for (const Mode& mode : modes) {
      OptimizerOptions o = mode.options;
      o.seed = options.seed + 1;
      OptimizerSummary summary;
      std::vector<double> seconds;
      std::vector<double> cpu_seconds;
      for (int r = 0; r < options.repeats; ++r) {
        gp.set_hyperparameters(warm);  // untimed: the state a new step starts from
        const auto start = Clock::now();
        const std::clock_t cpu_start = std::clock();
        summary = gp.optimize_hyperparameters(o);
        cpu_seconds.push_back(static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC);
        seconds.push_back(std::chrono::duration<double>(Clock::now() - start).count());
      }
      const Stats s = summarise(seconds);
      medians.push_back(s.median);
      fmt::print(
          "  {}: {:.3f} s per GP (median; min {:.3f}, max {:.3f}; processor time "
          "{:.3f} s), {} evaluations (+ {} on the subsample), log L = {:.4f} ({:+.4f} "
          "vs reference), {}\n",
          mode.name, s.median, s.min, s.max, summarise(cpu_seconds).median, summary.evaluations,
          summary.subsample_evaluations, summary.log_marginal_likelihood,
          summary.log_marginal_likelihood - reference.log_marginal_likelihood,
          to_string(summary.status));
    }
    print_evaluation_cost(X, y, warm, options.repeats);
    fmt::print("online seconds/GP at n = {}: {:.3f} (warm start only), {:.3f} (+ 1 restart)\n", n,
               medians[0], medians[1]);
  }
  fmt::print("load average after: {}\n", load_average());
  return 0;
}

}  // namespace skyobs::gp::bench
