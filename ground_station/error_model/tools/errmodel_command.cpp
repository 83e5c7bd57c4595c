// SPDX-License-Identifier: MIT
// `skyobs errmodel`: train and evaluate the learned relative error model.
//   skyobs errmodel synth --count N --seed S --out DIR [--mission NAME]   synthetic graphs
//   skyobs errmodel train --data DIR --out MODEL [--holdout MISSION] [options]
//   skyobs errmodel eval  --model MODEL --data DIR --out REPORT_DIR [--mission MISSION]
//   skyobs errmodel crossval --data DIR --out REPORT_DIR [training options]
// Held out by mission area: train --holdout A, then eval --mission A, for one
// area; `crossval` does it for every area of the data (em::cross_validate_by_area) and writes
// REPORT_DIR/report.json: `areas` [{mission, calibration, baseline_calibration, meets_target,
// training, ...}], `pooled` (every pair scored by the model that never saw its area) and the
// held-out target (em::CalibrationTarget), plus REPORT_DIR/model_<area>.json.
// Formats: see skyobs/error_model/model_io.hpp. `eval` writes REPORT_DIR/report.json with
// `calibration`: [{sigma: k, realized, expected}] for k = 1..6 (thesis fig. 3.22), and
// `baseline_calibration` the same for the Hessian baseline when every graph carries
// `baseline_sigma` (else null, with `baseline_reason`); and, unless --no-figures, the PNG
// figures of thesis figs. 3.7-3.8 and 3.18-3.22 drawn by plot_errmodel.py.
//   skyobs errmodel dataset --out DIR [--runs 20 --max-duration 150 --jobs 2 --seed S
//                           --missions FILE,...]
// flies crop missions into a dataset directory for train and eval: the simulation's
// skyobs-errmodel-dataset (sim/missions/crop/tools/errmodel_dataset_command.cpp) does it.
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skyobs/error_model/calibration.hpp"
#include "skyobs/error_model/cross_validation.hpp"
#include "skyobs/error_model/model_io.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"
#include "skyobs/error_model/trainer.hpp"
#include "skyobs/util/process.hpp"

namespace em = skyobs::error_model;
using nlohmann::json;

namespace {

json calibration_json(const em::CalibrationTable& t) {
  json a = json::array();
  for (const em::CalibrationRow& r : t.rows()) {
    a.push_back({{"sigma", r.k}, {"realized", r.realized}, {"expected", r.expected}});
  }
  return a;
}

// The options of `train` and `crossval`: one model's training. The defaults are those that
// meet the held-out target pooled over the crop dataset's areas (README): the Student
// t law, half the runs aside for early stopping and the law, the law refitted out of area
// when the data have two areas or more. The thesis' Maxwell training is
// `--distribution maxwell --validation-fraction 0`.
struct TrainingArgs {
  em::TrainerConfig trainer;
  em::ErrorModelConfig model;
  std::string distribution = "student_t";
  std::string law_fit = "mle";
  std::string law_source = "auto";
  double validation_fraction = 0.5;

  em::CrossValidationOptions options() const {
    em::CrossValidationOptions o;
    o.trainer = trainer;
    o.trainer.law_fit = em::law_fit_from_string(law_fit);
    o.model = model;
    o.model.distribution = em::error_distribution_from_string(distribution);
    o.validation_fraction = validation_fraction;
    o.law_source = em::law_source_from_string(law_source);
    return o;
  }
};

void add_training_options(CLI::App* cmd, TrainingArgs* a) {
  cmd->add_option("--epochs", a->trainer.epochs)->capture_default_str();
  cmd->add_option("--batch-size", a->trainer.batch_size)->capture_default_str();
  cmd->add_option("--learning-rate", a->trainer.learning_rate)->capture_default_str();
  cmd->add_option("--seed", a->trainer.seed)->capture_default_str();
  cmd->add_option("--initialisations", a->trainer.initialisations,
                  "independent initialisations per training, the one of lowest validation NLL "
                  "kept")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--f-hidden", a->model.f_hidden, "hidden sizes of f")->delimiter(',');
  cmd->add_option("--g-hidden", a->model.g_hidden, "hidden sizes of g")->delimiter(',');
  cmd->add_option("--distribution", a->distribution, "maxwell | half_normal | student_t")
      ->capture_default_str();
  cmd->add_option("--dof", a->model.dof,
                  "student_t: nu to start from (refitted on the validation runs)")
      ->capture_default_str();
  cmd->add_option("--law-fit", a->law_fit,
                  "student_t: fit nu and sigma's factor by maximum likelihood (mle) or to the "
                  "fractions within 1-3 sigma (calibration)")
      ->check(CLI::IsMember({"mle", "calibration"}))
      ->capture_default_str();
  cmd->add_option("--law-source", a->law_source,
                  "student_t: fit the law on the validation runs, or out_of_area as well "
                  "(each training area predicted by a model trained on the others; one more "
                  "training per area); auto: out_of_area when the model is student_t and the "
                  "data have two areas or more, else validation")
      ->check(CLI::IsMember({"validation", "out_of_area", "auto"}))
      ->capture_default_str();
  cmd->add_option("--validation-fraction", a->validation_fraction,
                  "fraction of the training runs (whole runs, spread over the areas) kept "
                  "aside for early stopping and the student_t law fit")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
}

// What `train` prints: the training summary.
json training_json(const em::TrainedModel& t) {
  const em::TrainingSummary& s = t.training;
  const em::ErrorModel& model = t.model;
  json out = {{"converged", s.converged},
              {"message", s.message},
              {"graphs", t.training_graphs},
              {"parameters", model.num_parameters()},
              {"restarts", s.restarts},
              {"initialisation_nll", s.initialisation_nll},
              {"kept_initialisation", s.kept_initialisation},
              {"baseline_nll", s.baseline_loss},
              {"initial_nll", s.initial_loss},
              {"final_nll", s.best_epoch >= 0
                                ? s.epoch_loss[static_cast<size_t>(s.best_epoch)]
                                : (s.epoch_loss.empty() ? s.initial_loss : s.epoch_loss.back())},
              {"skipped_batches", s.skipped_batches},
              {"validation_graphs", t.validation_graphs},
              {"validation_nll", s.validation_loss},
              {"best_epoch", s.best_epoch},
              {"distribution", em::to_string(model.config().distribution)}};
  if (s.law.dof > 0.0) {
    out["law_fit"] = {{"dof", s.law.dof},
                      {"scale", s.law.scale},
                      {"mean_log_density", s.law.mean_log_density},
                      {"pairs", s.law.pairs},
                      {"method", em::to_string(s.law_fit)},
                      {"calibration_sse", s.law.calibration_sse},
                      {"on", s.law_fitted_on_validation ? "validation" : "training"}};
  }
  out["law_source"] = em::to_string(t.law_source);
  if (!t.law_source_note.empty()) out["law_source_note"] = t.law_source_note;
  if (!t.out_of_area.areas.empty()) {
    const em::StudentTLawFit& o = t.out_of_area.law;
    // Applied on top of law_fit: the model's nu is this dof, its sigma law_fit's scale times
    // this one.
    out["law_out_of_area"] = {{"dof", o.dof},
                              {"scale", o.scale},
                              {"mean_log_density", o.mean_log_density},
                              {"pairs", o.pairs},
                              {"calibration_sse", o.calibration_sse},
                              {"areas", t.out_of_area.areas}};
  }
  return out;
}

// The scores of a board as report.json gives them (eval, and each area of crossval).
void add_scores(const em::Scoreboard& board, json* report) {
  (*report)["pairs"] = board.model().num_pairs();
  (*report)["mean_nll"] = board.mean_nll();
  (*report)["calibration"] = calibration_json(board.model());
  if (board.has_baseline()) {
    (*report)["baseline_calibration"] = calibration_json(board.baseline());
    (*report)["baseline_mean_nll"] = board.baseline_mean_nll();
    (*report)["baseline_calibration_maxwell"] = calibration_json(board.baseline_maxwell());
  } else {
    (*report)["baseline_calibration"] = nullptr;
    (*report)["baseline_reason"] = fmt::format(
        "{} of the {} evaluated graphs carry baseline_sigma; the baseline is "
        "scored only when all do",
        board.graphs_with_baseline(), board.graphs());
  }
}

// Prints the calibration table, the model and the baseline side by side.
void print_table(const em::Scoreboard& board, bool also_maxwell) {
  const auto rows = board.model().rows();
  if (!board.has_baseline()) {
    fmt::print(" k  realized  expected\n");
    for (const em::CalibrationRow& r : rows) {
      fmt::print(" {}  {:.4f}    {:.4f}\n", r.k, r.realized, r.expected);
    }
    return;
  }
  fmt::print(" k  model     baseline  expected{}\n",
             also_maxwell ? "  | baseline  expected (maxwell)" : "");
  const auto base_rows = board.baseline().rows();
  const auto max_rows = board.baseline_maxwell().rows();
  for (size_t q = 0; q < rows.size(); ++q) {
    fmt::print(" {}  {:.4f}    {:.4f}    {:.4f}{}\n", rows[q].k, rows[q].realized,
               base_rows[q].realized, rows[q].expected,
               also_maxwell ? fmt::format("    | {:.4f}    {:.4f}", max_rows[q].realized,
                                          max_rows[q].expected)
                            : "");
  }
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
      "calibration.png",         "hist_error.png",     "hist_sigma.png",      "hist_ratio.png",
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
        const double d = (s.sample.p_WK_truth[static_cast<size_t>(k)] -
                          s.sample.p_WK_truth[static_cast<size_t>(l)])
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
                       {"example",
                        {{"name", example_name_},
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
  std::string train_data, train_out, holdout;
  TrainingArgs train_args;
  train->add_option("--data", train_data, "dataset directory of *.json graphs")->required();
  train->add_option("--out", train_out, "model file to write")->required();
  add_training_options(train, &train_args);
  train->add_option("--holdout", holdout, "leave out the graphs of this mission");

  auto* crossval = app.add_subcommand(
      "crossval", "held out by mission area: train on the other areas, score each area");
  std::string crossval_data, crossval_out;
  TrainingArgs crossval_args;
  crossval->add_option("--data", crossval_data, "dataset directory of *.json graphs")->required();
  crossval->add_option("--out", crossval_out, "report directory (report.json, model_<area>.json)")
      ->required();
  add_training_options(crossval, &crossval_args);

  auto* eval = app.add_subcommand("eval", "evaluate a model: calibration table");
  std::string eval_model, eval_data, eval_out, eval_mission;
  eval->add_option("--model", eval_model, "model file")->required();
  eval->add_option("--data", eval_data, "dataset directory")->required();
  eval->add_option("--out", eval_out, "report directory")->required();
  eval->add_option("--mission", eval_mission, "evaluate only the graphs of this mission");
  bool no_figures = false;
  eval->add_flag("--no-figures", no_figures,
                 "write report.json only, no PNG (the figures need python3-matplotlib)");

  // `dataset` flies crop missions: the simulation's executable skyobs-errmodel-dataset does
  // it, with every argument after the word (its own --help included).
  auto* dataset = app.add_subcommand("dataset", "fly crop missions into a dataset directory");
  dataset->prefix_command();
  dataset->set_help_flag();

  CLI11_PARSE(app, argc, argv);
  const bool figures_on = !no_figures;
  try {
    if (dataset->parsed()) {
      const std::string exe = skyobs::util::self_dir() + "/skyobs-errmodel-dataset";
      if (access(exe.c_str(), X_OK) != 0) {
        throw std::runtime_error("dataset needs the simulation: " + exe +
                                 " is not built (configure with sim in SKYOBS_PARTS)");
      }
      std::vector<std::string> args{exe};
      for (const std::string& a : dataset->remaining()) args.push_back(a);
      std::vector<char*> argv_out;
      for (std::string& a : args) argv_out.push_back(a.data());
      argv_out.push_back(nullptr);
      std::fflush(stdout);
      execv(exe.c_str(), argv_out.data());
      throw std::runtime_error("cannot run " + exe);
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
      em::CrossValidationOptions options = train_args.options();
      const auto data = em::select_mission(em::read_dataset(train_data), holdout, false);
      options.model.num_features = em::feature_count(data, "dataset '" + train_data + "'");
      const auto start = std::chrono::steady_clock::now();  // reporting only
      const em::TrainedModel t = em::train_model(data, options);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!t.law_source_note.empty()) {
        fmt::print(stderr, "errmodel train: law source validation, not out of area: {}\n",
                   t.law_source_note);
      }
      json out = training_json(t);
      out["seconds"] = seconds;
      out["seconds_per_epoch"] =
          train_args.trainer.epochs > 0 ? seconds / train_args.trainer.epochs : 0.0;
      fmt::print("{}\n", out.dump(1));
      em::write_model(train_out, t.model);
      return 0;
    }
    if (crossval->parsed()) {
      em::CrossValidationOptions options = crossval_args.options();
      const auto data = em::read_dataset(crossval_data);
      options.model.num_features = em::feature_count(data, "dataset '" + crossval_data + "'");
      std::filesystem::create_directories(crossval_out);
      const em::CalibrationTarget target;
      json areas = json::array();
      const auto start = std::chrono::steady_clock::now();  // reporting only
      auto area_start = start;
      const em::CrossValidation cv =
          em::cross_validate_by_area(data, options, [&](const em::HeldOutArea& area) {
            const auto now = std::chrono::steady_clock::now();
            const double area_seconds = std::chrono::duration<double>(now - area_start).count();
            area_start = now;
            const std::string model_file = fmt::format("model_{}.json", area.mission);
            const em::ErrorModel& model = area.trained.model;
            em::write_model(crossval_out + "/" + model_file, model);
            json a = {{"mission", area.mission},
                      {"model", model_file},
                      {"graphs", area.score.graphs()},
                      {"dof", model.config().distribution == em::ErrorDistribution::kStudentT
                                  ? json(model.config().dof)
                                  : json(nullptr)},
                      {"meets_target", target.met_by(area.score.model())},
                      {"training", training_json(area.trained)}};
            add_scores(area.score, &a);
            // The runs one by one, and the standard error of the area's fractions they give.
            json runs = json::array();
            for (const em::HeldOutRun& r : area.runs) {
              runs.push_back({{"run", r.run},
                              {"pairs", r.table.num_pairs()},
                              {"calibration", calibration_json(r.table)}});
            }
            a["runs"] = runs;
            a["realized_standard_error"] = area.realized_standard_error();
            a["seconds"] = area_seconds;  // training and scoring, wall time
            areas.push_back(a);
            fmt::print(
                "held out {}: {} graphs, {} pairs, mean NLL {:.4f}{}; trained on {} graphs "
                "({} for validation, law source {}{}) in {:.0f} s\n",
                area.mission, area.score.graphs(), area.score.model().num_pairs(),
                area.score.mean_nll(),
                area.score.has_baseline()
                    ? fmt::format(" (baseline {:.4f})", area.score.baseline_mean_nll())
                    : "",
                area.trained.training_graphs + area.trained.validation_graphs,
                area.trained.validation_graphs, em::to_string(area.trained.law_source),
                area.trained.law_source_note.empty() ? "" : ": " + area.trained.law_source_note,
                area_seconds);
            print_table(area.score, options.model.distribution != em::ErrorDistribution::kMaxwell);
            const std::vector<double> se = area.realized_standard_error();
            fmt::print(
                " over its {} runs, standard error of the realized fraction at 1 / 2 / 3 "
                "sigma: {:.3f} / {:.3f} / {:.3f}\n",
                area.runs.size(), se[0], se[1], se[2]);
            fmt::print(
                " target (|realized - expected| <= {} at 1, 2 sigma, >= {} of it at 3): "
                "{}\n",
                target.tolerance, target.three_sigma_ratio,
                target.met_by(area.score.model()) ? "met" : "missed");
            std::fflush(stdout);  // each area as it ends, also into a log (block-buffered)
          });
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      int met = 0;
      for (const em::HeldOutArea& a : cv.areas) met += target.met_by(a.score.model()) ? 1 : 0;
      json pooled = {{"graphs", cv.pooled.graphs()},
                     {"meets_target", target.met_by(cv.pooled.model())}};
      add_scores(cv.pooled, &pooled);
      pooled["realized_standard_error"] = cv.realized_standard_error();
      const json report = {
          {"data", crossval_data},
          {"distribution", em::to_string(options.model.distribution)},
          {"validation_fraction", options.validation_fraction},
          {"law_source", em::to_string(options.law_source)},
          {"target",
           {{"tolerance", target.tolerance}, {"three_sigma_ratio", target.three_sigma_ratio}}},
          {"areas", areas},
          {"areas_meeting_target", met},
          {"pooled", pooled},
          {"seconds", seconds}};
      std::ofstream(crossval_out + "/report.json") << report.dump(1) << "\n";
      fmt::print(
          "pooled over the {} held-out areas (each pair scored by the model that did not see "
          "its area): {} pairs, mean NLL {:.4f}\n",
          cv.areas.size(), cv.pooled.model().num_pairs(), cv.pooled.mean_nll());
      print_table(cv.pooled, options.model.distribution != em::ErrorDistribution::kMaxwell);
      const std::vector<double> se = cv.realized_standard_error();
      fmt::print(
          " over all runs, standard error of the realized fraction at 1 / 2 / 3 sigma: "
          "{:.3f} / {:.3f} / {:.3f}\n",
          se[0], se[1], se[2]);
      fmt::print(" target: {} pooled; met by {} of the {} areas\n",
                 target.met_by(cv.pooled.model()) ? "met" : "missed", met, cv.areas.size());
      fmt::print("report in {}/report.json ({:.0f} s)\n", crossval_out, seconds);
      return 0;
    }
    if (eval->parsed()) {
      const em::ErrorModel model = em::read_model(eval_model);
      const auto data = em::select_mission(em::read_dataset(eval_data), eval_mission, true);
      const int features = em::feature_count(data, "dataset '" + eval_data + "'");
      if (features != model.config().num_features) {
        throw std::invalid_argument(
            "model '" + eval_model + "' takes " + std::to_string(model.config().num_features) +
            " features per edge, dataset '" + eval_data + "' has " + std::to_string(features) +
            " (train the model on data of the same skyobs, or fly the data again)");
      }
      const em::ErrorDistribution law = model.config().distribution;
      const double dof = model.config().dof;
      em::Scoreboard board(law, dof);
      size_t with_baseline = 0;
      for (const em::NamedSample& s : data) with_baseline += s.sample.has_baseline() ? 1 : 0;
      double worst_seconds = 0.0;
      int largest = 0;
      FigureData figures(eval_out, with_baseline == data.size(), data);
      for (const em::NamedSample& s : data) {
        const auto start = std::chrono::steady_clock::now();
        const Eigen::MatrixXd sigma = model.predict(s.sample).sigma;
        worst_seconds = std::max(
            worst_seconds,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        largest = std::max(largest, s.sample.num_keyframes());
        const Eigen::MatrixXd e = em::relative_errors(s.sample);
        board.add(s.sample, e, sigma);
        if (figures_on) figures.add(s, e, sigma);
      }
      std::filesystem::create_directories(eval_out);
      json report = {{"model", eval_model},
                     {"data", eval_data},
                     {"mission", eval_mission},
                     {"distribution", em::to_string(law)},
                     {"dof", law == em::ErrorDistribution::kStudentT ? json(dof) : json(nullptr)},
                     {"graphs", data.size()}};
      add_scores(board, &report);
      if (law == em::ErrorDistribution::kMaxwell) report.erase("baseline_calibration_maxwell");
      if (figures_on) {
        figures.write();
        report["figures"] = FigureData::kFigureNames;
      }
      std::ofstream(eval_out + "/report.json") << report.dump(1) << "\n";
      fmt::print("{} graphs, {} pairs, mean NLL {:.4f} nats/pair ({}{})\n", data.size(),
                 board.model().num_pairs(), board.mean_nll(), em::to_string(law),
                 law == em::ErrorDistribution::kStudentT ? fmt::format(", nu {:.3g}", dof) : "");
      if (board.has_baseline()) {
        fmt::print("baseline (Hessian) mean NLL {:.4f} nats/pair\n", board.baseline_mean_nll());
      } else {
        fmt::print("baseline: none ({})\n", report["baseline_reason"].get<std::string>());
      }
      print_table(board, law != em::ErrorDistribution::kMaxwell);
      fmt::print("slowest inference {:.4f} s (largest graph {} keyframes)\n", worst_seconds,
                 largest);
      if (figures_on) {
        const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_errmodel.py' '{}'",
                                            skyobs::util::self_dir(), eval_out);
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
