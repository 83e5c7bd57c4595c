// SPDX-License-Identifier: MIT
// `skyobs gp`: the wind GP of thesis 1.2 from the command line.
//   skyobs gp fit --samples FILE.csv [--restarts N] [--seed S] [--init l_x,l_y,l_z,l_t,sf,sn]
//                 [--online] [--subsample-stride K]
// fits the hyperparameters of one GP to rows x,y,z,t,value and prints JSON;
//   skyobs gp bench [--sizes N...] [--repeats R] [--restarts N] [--seed S]
// times the mapper's online step (gp_bench.hpp).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gp_bench.hpp"
#include "skyobs/gp/hyperparameter_optimizer.hpp"
#include "skyobs/gp/log_marginal_likelihood.hpp"
#include "skyobs/gp/samples_csv.hpp"
#include "skyobs/util/json_number.hpp"

namespace {

using skyobs::gp::Hyperparameters;

nlohmann::json to_json(const Hyperparameters& h) {
  return {{"length_scales",
           {h.length_scales[0], h.length_scales[1], h.length_scales[2], h.length_scales[3]}},
          {"sigma_f", h.sigma_f},
          {"sigma_n", h.sigma_n}};
}

int fit(const std::string& samples_path, const skyobs::gp::OptimizerOptions& options,
        const std::vector<double>& init, bool verbose) {
  const skyobs::gp::Samples samples = skyobs::gp::read_samples_csv_file(samples_path);
  Hyperparameters initial;
  if (!init.empty()) {
    initial.length_scales << init[0], init[1], init[2], init[3];
    initial.sigma_f = init[4];
    initial.sigma_n = init[5];
  }
  initial.to_log();  // validates --init

  // The CLI times the fit; the algorithm itself never reads a clock.
  const auto start = std::chrono::steady_clock::now();
  skyobs::gp::LogMarginalLikelihood likelihood(samples.X, samples.y);
  const skyobs::gp::OptimizerSummary summary =
      skyobs::gp::HyperparameterOptimizer(options).optimize(likelihood, initial);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json out = {
      {"samples", samples.y.size()},
      {"hyperparameters", to_json(summary.hyperparameters)},
      {"log_marginal_likelihood", skyobs::util::json_number(summary.log_marginal_likelihood)},
      {"evaluations", summary.evaluations},
      {"subsample_evaluations", summary.subsample_evaluations},
      {"local_runs", summary.runs.size()},
      {"seconds", seconds},
      {"status", skyobs::gp::to_string(summary.status)},
      {"message", summary.message},
      {"max_jitter", summary.max_jitter},
      {"restart_strategy", skyobs::gp::to_string(options.restart_strategy)},
      {"restart_subsample_stride", options.restart_subsample_stride},
      {"tolerances",
       {{"ftol_rel", options.relative_function_tolerance},
        {"ftol_abs", options.absolute_function_tolerance},
        {"xtol_rel", options.relative_parameter_tolerance},
        {"gtol", options.projected_gradient_tolerance}}},
  };
  if (verbose) {
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& r : summary.runs) {
      runs.push_back(
          {{"start", to_json(Hyperparameters::from_log(r.start))},
           {"end", to_json(Hyperparameters::from_log(r.end))},
           {"log_marginal_likelihood", skyobs::util::json_number(r.log_marginal_likelihood)},
           {"evaluations", r.evaluations},
           {"subsample_evaluations", r.subsample_evaluations},
           {"result", r.nlopt_message}});
    }
    out["runs"] = runs;
  }
  std::cout << out.dump(2) << "\n";
  return summary.is_solution_usable() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skyobs gp: Gaussian-process wind map (thesis 1.2)"};
  app.require_subcommand(1);
  CLI::App* fit_command = app.add_subcommand(
      "fit", "learn the hyperparameters of one GP (CSV rows x,y,z,t,value) and print JSON");
  std::string samples_path;
  skyobs::gp::OptimizerOptions options;
  std::vector<double> init;
  bool verbose = false;
  fit_command
      ->add_option("--samples", samples_path, "CSV file of x,y,z,t,value rows [m, m, m, s, m/s]")
      ->required();
  fit_command->add_option("--restarts", options.restarts, "seeded restarts after the warm start")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  fit_command->add_option("--seed", options.seed, "seed of the restart points")
      ->capture_default_str();
  fit_command->add_option("--init", init, "warm start l_x,l_y,l_z,l_t,sigma_f,sigma_n")
      ->delimiter(',')
      ->expected(6);
  fit_command
      ->add_option("--max-evaluations", options.max_evaluations_per_run,
                   "likelihood evaluations per local run")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  fit_command
      ->add_option("--ftol-rel", options.relative_function_tolerance,
                   "stop a local run when -log L changes by less than this, relatively")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  fit_command
      ->add_option("--xtol-rel", options.relative_parameter_tolerance,
                   "...or the log hyperparameters by less than this, relatively")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  fit_command
      ->add_option("--ftol-abs", options.absolute_function_tolerance,
                   "...or -log L by less than this, absolutely (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  fit_command
      ->add_option("--gtol", options.projected_gradient_tolerance,
                   "...or every projected gradient component is below this")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  std::string strategy = "basin";
  fit_command
      ->add_option("--restart-strategy", strategy,
                   "basin: basin hopping around the best optimum (the thesis); uniform: uniform "
                   "in the bounds (scikit-learn)")
      ->check(CLI::IsMember({"basin", "uniform"}))
      ->capture_default_str();
  fit_command
      ->add_option("--step", options.basin_hopping_step,
                   "basin-hopping step in each log hyperparameter")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  fit_command
      ->add_option("--subsample-stride", options.restart_subsample_stride,
                   "coarse-to-fine restarts: each restart first converges on every k-th sample "
                   "(1: off)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  fit_command->add_flag("--verbose", verbose, "also print every local run");
  bool online = false;
  fit_command->add_flag(
      "--online", online,
      "the mapper's online step (OptimizerOptions::online(): one restart, "
      "--subsample-stride 2 --ftol-abs 1e-4 --gtol 1e-2); options given explicitly "
      "still apply");

  skyobs::gp::bench::BenchOptions bench_options;
  CLI::App* bench_command = app.add_subcommand(
      "bench", "time the mapper's online hyperparameter step per GP (prints figures)");
  bench_command->add_option("--sizes", bench_options.sizes, "samples per GP")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bench_command->add_option("--repeats", bench_options.repeats, "timed steps per size and mode")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bench_command
      ->add_option("--restarts", bench_options.offline_restarts,
                   "restarts of the offline fits that give the warm start")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  bench_command->add_option("--seed", bench_options.seed, "seed of the samples and restarts")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  options.restart_strategy = strategy == "uniform" ? skyobs::gp::RestartStrategy::kUniform
                                                   : skyobs::gp::RestartStrategy::kBasinHopping;
  if (online) {
    // The preset, then whatever was given on the command line.
    const skyobs::gp::OptimizerOptions preset = skyobs::gp::OptimizerOptions::online();
    if (fit_command->count("--restarts") == 0) options.restarts = preset.restarts;
    if (fit_command->count("--ftol-rel") == 0) {
      options.relative_function_tolerance = preset.relative_function_tolerance;
    }
    if (fit_command->count("--ftol-abs") == 0) {
      options.absolute_function_tolerance = preset.absolute_function_tolerance;
    }
    if (fit_command->count("--xtol-rel") == 0) {
      options.relative_parameter_tolerance = preset.relative_parameter_tolerance;
    }
    if (fit_command->count("--gtol") == 0) {
      options.projected_gradient_tolerance = preset.projected_gradient_tolerance;
    }
    if (fit_command->count("--subsample-stride") == 0) {
      options.restart_subsample_stride = preset.restart_subsample_stride;
    }
    if (fit_command->count("--max-evaluations") == 0) {
      options.max_evaluations_per_run = preset.max_evaluations_per_run;
    }
  }
  try {
    if (bench_command->parsed()) return skyobs::gp::bench::run_bench(bench_options);
    return fit(samples_path, options, init, verbose);
  } catch (const std::exception& e) {
    std::cerr << "skyobs gp " << (bench_command->parsed() ? "bench" : "fit") << ": " << e.what()
              << "\n";
    return 1;
  }
}
