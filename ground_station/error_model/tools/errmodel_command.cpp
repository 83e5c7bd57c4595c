// SPDX-License-Identifier: MIT
// `skyobs errmodel`: train and evaluate the learned relative error model (issue 13).
//   skyobs errmodel synth --count N --seed S --out DIR [--mission NAME]   synthetic graphs
//   skyobs errmodel train --data DIR --out MODEL [--holdout MISSION] [options]
//   skyobs errmodel eval  --model MODEL --data DIR --out REPORT_DIR [--mission MISSION]
// Held out by mission area (issue 13): train --holdout A, then eval --mission A.
// Formats: see skyobs/error_model/model_io.hpp. `eval` writes REPORT_DIR/report.json with
// `calibration`: [{sigma: k, realized, expected}] for k = 1..6 (thesis fig. 3.22), and
// `baseline_calibration` the same for the Hessian baseline when every graph carries
// `baseline_sigma` (else null, with `baseline_reason`); and, unless --no-figures, the PNG
// figures of thesis figs. 3.7-3.8 and 3.18-3.22 drawn by plot_errmodel.py.
//   skyobs errmodel dataset --runs N --out DIR [--seed S] [--missions FILE,...]
// flies crop missions (skyobs::mission::MakeErrmodelDataset: overlap 30-90 %, radius 35-50 m,
// a snapshot every 100 keyframes) into a dataset directory for train and eval.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skyobs/error_model/calibration.hpp"
#include "skyobs/error_model/model_io.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"
#include "skyobs/error_model/trainer.hpp"
#include "skyobs/mission/errmodel_dataset.hpp"

namespace em = skyobs::error_model;
using nlohmann::json;

namespace {

// Graphs whose mission is (keep == true) or is not (keep == false) `mission`; all when
// mission is empty.
std::vector<em::NamedSample> select(const std::vector<em::NamedSample>& named,
                                    const std::string& mission, bool keep) {
  std::vector<em::NamedSample> out;
  for (const em::NamedSample& s : named) {
    if (mission.empty() || (s.mission == mission) == keep) out.push_back(s);
  }
  if (out.empty()) {
    throw std::invalid_argument("no graph left after selecting mission '" + mission + "'");
  }
  return out;
}

// The run a graph belongs to: its name up to "_snapshot_" (the dataset's
// <area>_run<NNN>_snapshot_<MMM>), else the whole name. Snapshots of one run share its drift,
// so a validation split must take whole runs.
std::string run_of(const std::string& name) {
  const size_t at = name.find("_snapshot_");
  return at == std::string::npos ? name : name.substr(0, at);
}

// Splits the graphs (name order) into training and validation by whole runs: of the runs in
// name order, run i goes to validation when floor((i + 1) f) > floor(i f), i.e. a fraction f
// of them spread evenly over the list (thus over the areas), not its tail (one area).
void split_by_run(const std::vector<em::NamedSample>& named, double fraction,
                  std::vector<em::GraphSample>* train, std::vector<em::GraphSample>* validation) {
  std::vector<std::string> runs;
  for (const em::NamedSample& s : named) {
    if (runs.empty() || runs.back() != run_of(s.name)) runs.push_back(run_of(s.name));
  }
  std::vector<std::string> held;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (std::floor((i + 1) * fraction) > std::floor(i * fraction)) held.push_back(runs[i]);
  }
  for (const em::NamedSample& s : named) {
    const bool is_held = std::find(held.begin(), held.end(), run_of(s.name)) != held.end();
    (is_held ? validation : train)->push_back(s.sample);
  }
  if (train->empty()) {
    throw std::invalid_argument("--validation-fraction " + std::to_string(fraction) +
                                " leaves no training run of " + std::to_string(runs.size()));
  }
}

json calibration_json(const em::CalibrationTable& t) {
  json a = json::array();
  for (const em::CalibrationRow& r : t.rows()) {
    a.push_back({{"sigma", r.k}, {"realized", r.realized}, {"expected", r.expected}});
  }
  return a;
}

// The path of the directory of this executable: plot_errmodel.py is copied beside it.
std::string self_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().string();
}

// What plot_errmodel.py draws, written beside report.json:
//   figures.json   meta data (below);
//   pairs.f32      float32 records (e, sigma, baseline sigma or NaN, |p_k - p_l| true) [m],
//                  every stride-th pair of the evaluation (at most kMaxPairs records), for
//                  the histograms of thesis figs. 3.18-3.21;
//   example.f32    the largest graph's n x n matrices e, sigma (and the baseline's), float32
//                  row-major one after the other, for figs. 3.7-3.8.
class FigureData {
 public:
  static constexpr long long kMaxPairs = 2000000;
  static inline const std::vector<std::string> kFigureNames{
      "calibration.png",     "hist_error.png",     "hist_sigma.png",      "hist_ratio.png",
      "hist_ratio_distance.png", "example_errors.png", "example_matrices.png"};

  FigureData(std::string dir, bool baseline, const std::vector<em::NamedSample>& data)
      : dir_(std::move(dir)), baseline_(baseline) {
    long long total = 0;
    int largest = -1;
    for (const em::NamedSample& s : data) {
      const long long n = s.sample.num_keyframes();
      total += n * (n - 1) / 2;
      if (s.sample.num_keyframes() > largest) {
        largest = s.sample.num_keyframes();
        example_name_ = s.name;
      }
    }
    stride_ = std::max(1LL, (total + kMaxPairs - 1) / kMaxPairs);
  }

  void add(const em::NamedSample& s, const Eigen::MatrixXd& e, const Eigen::MatrixXd& sigma) {
    const int n = s.sample.num_keyframes();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int k = 0; k < n; ++k) {
      for (int l = k + 1; l < n; ++l, ++seen_) {
        if (seen_ % stride_ != 0) continue;
        const double d =
            (s.sample.p_WK_truth[static_cast<size_t>(k)] - s.sample.p_WK_truth[static_cast<size_t>(l)])
                .norm();
        pairs_.insert(pairs_.end(),
                      {static_cast<float>(e(k, l)), static_cast<float>(sigma(k, l)),
                       baseline_ ? static_cast<float>(s.sample.baseline_sigma(k, l)) : nan,
                       static_cast<float>(d)});
      }
    }
    if (s.name == example_name_ && example_.empty()) {
      for (const Eigen::MatrixXd* m : {&e, &sigma, &s.sample.baseline_sigma}) {
        if (m->size() == 0) continue;
        for (int k = 0; k < n; ++k) {
          for (int l = 0; l < n; ++l) example_.push_back(static_cast<float>((*m)(k, l)));
        }
      }
      example_n_ = n;
    }
  }

  void write() const {
    std::filesystem::create_directories(dir_);
    write_floats(dir_ + "/pairs.f32", pairs_);
    write_floats(dir_ + "/example.f32", example_);
    std::vector<std::string> matrices{"e", "sigma"};
    if (baseline_) matrices.push_back("baseline_sigma");
    const json meta = {{"pairs_file", "pairs.f32"},
                       {"pair_fields", {"e", "sigma", "baseline_sigma", "distance"}},
                       {"num_pairs", pairs_.size() / 4},
                       {"stride", stride_},
                       {"has_baseline", baseline_},
                       {"example", {{"name", example_name_},
                                    {"n", example_n_},
                                    {"file", "example.f32"},
                                    {"matrices", matrices}}},
                       {"figures", kFigureNames}};
    std::ofstream(dir_ + "/figures.json") << meta.dump(1) << "\n";
  }

 private:
  static void write_floats(const std::string& path, const std::vector<float>& v) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(v.size() * sizeof(float)));
    if (!out) throw std::runtime_error("error writing '" + path + "'");
  }

  std::string dir_;
  bool baseline_;
  long long stride_ = 1;
  long long seen_ = 0;
  std::vector<float> pairs_;
  std::string example_name_;
  int example_n_ = 0;
  std::vector<float> example_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skyobs errmodel: the learned relative error model of thesis 3.3.3-3.5"};
  app.require_subcommand(1);

  auto* synth = app.add_subcommand("synth", "write synthetic covisibility graphs");
  int count = 100;
  std::uint64_t synth_seed = 1;
  std::string synth_out, synth_mission = "synthetic";
  em::SyntheticGraphConfig synth_config;
  synth->add_option("--count", count, "number of graphs")->check(CLI::PositiveNumber);
  synth->add_option("--seed", synth_seed, "seed");
  synth->add_option("--min-keyframes", synth_config.min_keyframes);
  synth->add_option("--max-keyframes", synth_config.max_keyframes);
  synth->add_option("--out", synth_out, "output directory")->required();
  synth->add_option("--mission", synth_mission, "mission name, also the file prefix")
      ->capture_default_str();

  auto* train = app.add_subcommand("train", "train a model on a dataset directory");
  std::string train_data, train_out, distribution = "maxwell", holdout;
  em::TrainerConfig tc;
  em::ErrorModelConfig mc;
  train->add_option("--data", train_data, "dataset directory of *.json graphs")->required();
  train->add_option("--out", train_out, "model file to write")->required();
  train->add_option("--epochs", tc.epochs)->capture_default_str();
  train->add_option("--batch-size", tc.batch_size)->capture_default_str();
  train->add_option("--learning-rate", tc.learning_rate)->capture_default_str();
  train->add_option("--seed", tc.seed)->capture_default_str();
  train->add_option("--f-hidden", mc.f_hidden, "hidden sizes of f")->delimiter(',');
  train->add_option("--g-hidden", mc.g_hidden, "hidden sizes of g")->delimiter(',');
  train->add_option("--distribution", distribution, "maxwell | half_normal | student_t")
      ->capture_default_str();
  train->add_option("--dof", mc.dof, "student_t: nu to start from (refitted on the validation runs)")
      ->capture_default_str();
  train->add_option("--holdout", holdout, "leave out the graphs of this mission");
  double validation_fraction = 0.0;
  train
      ->add_option("--validation-fraction", validation_fraction,
                   "fraction of the training runs (whole runs, spread over the areas) kept "
                   "aside for early stopping and the student_t law fit")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();

  auto* eval = app.add_subcommand("eval", "evaluate a model: calibration table");
  std::string eval_model, eval_data, eval_out, eval_mission;
  eval->add_option("--model", eval_model, "model file")->required();
  eval->add_option("--data", eval_data, "dataset directory")->required();
  eval->add_option("--out", eval_out, "report directory")->required();
  eval->add_option("--mission", eval_mission, "evaluate only the graphs of this mission");
  bool no_figures = false;
  eval->add_flag("--no-figures", no_figures,
                 "write report.json only, no PNG (the figures need python3-matplotlib)");

  auto* dataset = app.add_subcommand("dataset", "fly crop missions into a dataset directory");
  skyobs::mission::ErrmodelDatasetOptions dataset_options;
  for (const char* area : {"boustrophedon", "hammer", "irregular", "l_shape", "ring"}) {
    dataset_options.mission_files.push_back(fmt::format("{}/launch/missions/crop_{}.yaml",
                                                        SKYOBS_SOURCE_DIR, area));
  }
  dataset->add_option("--runs", dataset_options.runs, "number of crop missions")
      ->required()
      ->check(CLI::PositiveNumber);
  dataset->add_option("--out", dataset_options.out_dir, "dataset directory")->required();
  dataset->add_option("--seed", dataset_options.seed, "draws each run's overlap, radius, gusts")
      ->capture_default_str();
  dataset->add_option("--missions", dataset_options.mission_files,
                      "the areas, flown in turn (default: launch/missions/crop_*.yaml)")
      ->delimiter(',');
  dataset->add_option("--max-duration", dataset_options.max_duration_s,
                      "[s] stop every flight then (small datasets)");
  dataset->add_option("--snapshot-every", dataset_options.snapshot_every, "[keyframes]")
      ->capture_default_str();
  dataset->add_flag("!--no-baseline", dataset_options.hessian_baseline,
                    "graphs without the Hessian baseline (faster; eval then scores the model only)");

  CLI11_PARSE(app, argc, argv);
  const bool figures_on = !no_figures;
  try {
    if (dataset->parsed()) {
      dataset_options.progress = [&dataset_options](int run, const std::string& area, bool done) {
        fmt::print(stderr, "errmodel dataset: run {}/{} {}{}\n", run + 1, dataset_options.runs, area,
                   done ? " (done before)" : "");
      };
      const auto runs = skyobs::mission::MakeErrmodelDataset(dataset_options);
      size_t graphs = 0;
      for (const auto& r : runs) {
        fmt::print("run {:3d} {:<20} overlap {:.2f} radius {:4.1f} m: {:4d} keyframes, ATE {:.3f} m, "
                   "{} graphs{}\n",
                   r.index, r.area, r.overlap, r.turn_radius, r.keyframes, r.ate_rmse_m,
                   r.graphs.size(), r.resumed ? " (done before)" : "");
        graphs += r.graphs.size();
      }
      fmt::print("wrote {} graphs of {} runs to {}\n", graphs, runs.size(), dataset_options.out_dir);
      return graphs > 0 ? 0 : 1;
    }
    if (synth->parsed()) {
      std::filesystem::create_directories(synth_out);
      const auto graphs = em::make_synthetic_dataset(synth_config, count, synth_seed);
      for (size_t k = 0; k < graphs.size(); ++k) {
        em::write_graph(fmt::format("{}/{}_{:05d}.json", synth_out, synth_mission, k),
                        graphs[k].sample, synth_mission);
      }
      fmt::print("wrote {} graphs to {}\n", graphs.size(), synth_out);
      return 0;
    }
    if (train->parsed()) {
      mc.distribution = em::error_distribution_from_string(distribution);
      std::vector<em::GraphSample> data, validation;
      split_by_run(select(em::read_dataset(train_data), holdout, false), validation_fraction, &data,
                   &validation);
      em::ErrorModel model(mc);
      const auto start = std::chrono::steady_clock::now();  // reporting only
      const em::TrainingSummary s = em::Trainer(tc).train(data, &model, validation);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      json out = {{"converged", s.converged},
                  {"message", s.message},
                  {"graphs", data.size()},
                  {"parameters", model.num_parameters()},
                  {"restarts", s.restarts},
                  {"baseline_nll", s.baseline_loss},
                  {"initial_nll", s.initial_loss},
                  {"final_nll", s.best_epoch >= 0 ? s.epoch_loss[static_cast<size_t>(s.best_epoch)]
                                                  : (s.epoch_loss.empty() ? s.initial_loss
                                                                          : s.epoch_loss.back())},
                  {"skipped_batches", s.skipped_batches},
                  {"validation_graphs", validation.size()},
                  {"validation_nll", s.validation_loss},
                  {"best_epoch", s.best_epoch},
                  {"distribution", em::to_string(mc.distribution)},
                  {"seconds", seconds},
                  {"seconds_per_epoch", tc.epochs > 0 ? seconds / tc.epochs : 0.0}};
      if (s.law.dof > 0.0) {
        out["law_fit"] = {{"dof", s.law.dof},
                          {"scale", s.law.scale},
                          {"mean_log_density", s.law.mean_log_density},
                          {"pairs", s.law.pairs},
                          {"on", s.law_fitted_on_validation ? "validation" : "training"}};
      }
      fmt::print("{}\n", out.dump(1));
      if (!s.converged) return 1;
      em::write_model(train_out, model);
      return 0;
    }
    if (eval->parsed()) {
      const em::ErrorModel model = em::read_model(eval_model);
      const auto data = select(em::read_dataset(eval_data), eval_mission, true);
      const em::ErrorDistribution law = model.config().distribution;
      // The baseline is scored by the same law and table as the model (hessian_baseline.hpp),
      // over the same pairs: only when every evaluated graph carries it.
      size_t with_baseline = 0;
      for (const em::NamedSample& s : data) with_baseline += s.sample.has_baseline() ? 1 : 0;
      const bool baseline = with_baseline == data.size();
      const double dof = model.config().dof;
      // The baseline is scored by the model's law (same expected column, side by side) and,
      // when that is not Maxwell, also by Maxwell: its Gaussian covariance implies that law.
      em::CalibrationTable table(law, dof);
      em::CalibrationTable baseline_table(law, dof);
      em::CalibrationTable baseline_maxwell(em::ErrorDistribution::kMaxwell);
      double nll = 0.0;
      double baseline_nll = 0.0;
      double pairs = 0.0;
      double worst_seconds = 0.0;
      int largest = 0;
      FigureData figures(eval_out, baseline, data);
      for (const em::NamedSample& s : data) {
        const auto start = std::chrono::steady_clock::now();
        const Eigen::MatrixXd sigma = model.predict(s.sample).sigma;
        worst_seconds = std::max(
            worst_seconds,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        largest = std::max(largest, s.sample.num_keyframes());
        const Eigen::MatrixXd e = em::relative_errors(s.sample);
        table.add(e, sigma);
        if (baseline) {
          baseline_table.add(e, s.sample.baseline_sigma);
          baseline_maxwell.add(e, s.sample.baseline_sigma);
        }
        for (int k = 0; k < e.rows(); ++k) {
          for (int l = k + 1; l < e.cols(); ++l) {
            nll += em::negative_log_likelihood(law, e(k, l), sigma(k, l), dof);
            if (baseline) {
              baseline_nll +=
                  em::negative_log_likelihood(law, e(k, l), s.sample.baseline_sigma(k, l), dof);
            }
            pairs += 1.0;
          }
        }
        if (figures_on) figures.add(s, e, sigma);
      }
      std::filesystem::create_directories(eval_out);
      json report = {{"model", eval_model},
                     {"data", eval_data},
                     {"mission", eval_mission},
                     {"distribution", em::to_string(law)},
                     {"dof", law == em::ErrorDistribution::kStudentT ? json(dof) : json(nullptr)},
                     {"graphs", data.size()},
                     {"pairs", table.num_pairs()},
                     {"mean_nll", nll / pairs},
                     {"calibration", calibration_json(table)}};
      const std::string no_baseline_reason =
          fmt::format("{} of the {} evaluated graphs carry baseline_sigma; the baseline is "
                      "scored only when all do",
                      with_baseline, data.size());
      if (baseline) {
        report["baseline_calibration"] = calibration_json(baseline_table);
        report["baseline_mean_nll"] = baseline_nll / pairs;
        if (law != em::ErrorDistribution::kMaxwell) {
          report["baseline_calibration_maxwell"] = calibration_json(baseline_maxwell);
        }
      } else {
        report["baseline_calibration"] = nullptr;
        report["baseline_reason"] = no_baseline_reason;
      }
      if (figures_on) {
        figures.write();
        report["figures"] = FigureData::kFigureNames;
      }
      std::ofstream(eval_out + "/report.json") << report.dump(1) << "\n";
      fmt::print("{} graphs, {} pairs, mean NLL {:.4f} nats/pair ({}{})\n", data.size(),
                 table.num_pairs(), nll / pairs, em::to_string(law),
                 law == em::ErrorDistribution::kStudentT ? fmt::format(", nu {:.3g}", dof) : "");
      if (baseline) {
        fmt::print("baseline (Hessian) mean NLL {:.4f} nats/pair\n", baseline_nll / pairs);
        const bool also_maxwell = law != em::ErrorDistribution::kMaxwell;
        fmt::print(" k  model     baseline  expected{}\n",
                   also_maxwell ? "  | baseline  expected (maxwell)" : "");
        const auto rows = table.rows();
        const auto base_rows = baseline_table.rows();
        const auto max_rows = baseline_maxwell.rows();
        for (size_t q = 0; q < rows.size(); ++q) {
          fmt::print(" {}  {:.4f}    {:.4f}    {:.4f}{}\n", rows[q].k, rows[q].realized,
                     base_rows[q].realized, rows[q].expected,
                     also_maxwell ? fmt::format("    | {:.4f}    {:.4f}", max_rows[q].realized,
                                                max_rows[q].expected)
                                  : "");
        }
      } else {
        fmt::print("baseline: none ({})\n", no_baseline_reason);
        fmt::print(" k  realized  expected\n");
        for (const em::CalibrationRow& r : table.rows()) {
          fmt::print(" {}  {:.4f}    {:.4f}\n", r.k, r.realized, r.expected);
        }
      }
      fmt::print("slowest inference {:.4f} s (largest graph {} keyframes)\n", worst_seconds,
                 largest);
      if (figures_on) {
        const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_errmodel.py' '{}'",
                                            self_dir(), eval_out);
        const int status = std::system(cmd.c_str());
        if (status != 0) {
          std::fprintf(stderr,
                       "skyobs errmodel: figure script failed (status %d): %s "
                       "(--no-figures skips it)\n",
                       status, cmd.c_str());
          return 1;
        }
        fmt::print("figures in {}\n", eval_out);
      }
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skyobs errmodel: %s\n", e.what());
    return 1;
  }
  return 0;
}
