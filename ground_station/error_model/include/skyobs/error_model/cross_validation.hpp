// SPDX-License-Identifier: MIT
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/error_model/calibration.hpp"
#include "skyobs/error_model/error_model.hpp"
#include "skyobs/error_model/model_io.hpp"
#include "skyobs/error_model/trainer.hpp"

namespace skyobs::error_model {

/// The graphs whose mission is (keep == true) or is not (keep == false) `mission`, in order;
/// all of them when mission is empty.
/// @throws std::invalid_argument when none is left (the message names the mission).
std::vector<NamedSample> select_mission(const std::vector<NamedSample>& named,
                                        const std::string& mission, bool keep);

/// The missions of the graphs, in order of first appearance.
std::vector<std::string> missions_of(const std::vector<NamedSample>& named);

/// The run a graph belongs to: its name up to "_snapshot_" (the dataset's
/// <area>_run<NNN>_snapshot_<MMM>, skyobs::mission::make_errmodel_dataset), else the whole
/// name. Snapshots of one run share its drift, so a validation split takes whole runs.
std::string run_of(const std::string& name);

/// Splits the graphs into training and validation by whole runs: of the runs in name order,
/// run i goes to validation when floor((i + 1) f) > floor(i f), i.e. a fraction f of them
/// spread evenly over the list (thus over the areas), not its tail (one area).
/// @throws std::invalid_argument when no training run is left.
void split_by_run(const std::vector<NamedSample>& named, double fraction,
                  std::vector<GraphSample>* train, std::vector<GraphSample>* validation);

/// The scores of a model and of the Hessian baseline over the same pairs: the calibration
/// tables of thesis fig. 3.22 and the mean NLL. The baseline is scored by the model's law
/// (side by side, same expected column) and by Maxwell (the law its Gaussian covariance
/// implies), and only counts when every graph added carries it (has_baseline()).
class Scoreboard {
 public:
  Scoreboard(ErrorDistribution law, double dof);

  /// Adds every pair k < l of the sample: e its true relative errors (relative_errors()),
  /// sigma the model's prediction (n x n both).
  /// @throws std::invalid_argument as CalibrationTable::add.
  void add(const GraphSample& sample, const Eigen::MatrixXd& e, const Eigen::MatrixXd& sigma);
  /// Adds the other board's pairs (CalibrationTable::merge).
  void merge(const Scoreboard& other);

  const CalibrationTable& model() const { return model_; }
  const CalibrationTable& baseline() const { return baseline_; }
  const CalibrationTable& baseline_maxwell() const { return baseline_maxwell_; }
  long long graphs() const { return graphs_; }
  long long graphs_with_baseline() const { return graphs_with_baseline_; }
  bool has_baseline() const { return graphs_ > 0 && graphs_with_baseline_ == graphs_; }
  double mean_nll() const;
  /// NaN unless has_baseline().
  double baseline_mean_nll() const;

 private:
  ErrorDistribution law_;
  double dof_;
  CalibrationTable model_;
  CalibrationTable baseline_;
  CalibrationTable baseline_maxwell_;
  double nll_ = 0.0;
  double baseline_nll_ = 0.0;
  long long graphs_ = 0;
  long long graphs_with_baseline_ = 0;
};

/// Which pairs the Student t law of a trained model (nu, sigma's factor) is fitted on.
enum class LawSource {
  /// The validation runs (TrainerConfig::fit_law): runs of the training areas that the
  /// descent did not see. On the crop data this is optimistic for a new area (each area
  /// has its own error scale, so a model is overconfident on an area it never
  /// saw by more than on unseen runs of areas it saw).
  kValidation,
  /// Nested leave-one-area-out (fit_law_out_of_area): each training area predicted by a
  /// model trained without it; the law fitted on those pairs is applied on top of the
  /// validation fit. The calibration then carries the area-to-area spread that a model
  /// meets on a new area. Costs one more training per training area.
  kOutOfArea,
  /// kOutOfArea when it can be (a kStudentT model with its law fit, graphs of at least two
  /// areas), else kValidation (resolve_law_source). `skyobs errmodel train|crossval` default
  /// to it: crossval's folds train on four areas of the crop dataset, while a dataset of one
  /// area (the synthetic data of the tests) still trains, saying which source it used.
  kAuto,
};

/// "validation" / "out_of_area" / "auto", and back. @throws std::invalid_argument on an
/// unknown name.
std::string to_string(LawSource s);
LawSource law_source_from_string(const std::string& name);

/// How a model is trained on the graphs of some areas (`skyobs errmodel train`, and each
/// model of cross_validate_by_area).
struct CrossValidationOptions {
  TrainerConfig trainer;
  ErrorModelConfig model;
  /// Of each area's training runs, this fraction (whole runs) is kept aside for early
  /// stopping and the Student t law fit (split_by_run); 0: none.
  double validation_fraction = 0.0;
  LawSource law_source = LawSource::kValidation;
};

/// The law source train_model uses for these graphs: options.law_source, with kAuto resolved.
/// @param why when not null and kAuto falls back to kValidation, set to the reason (else
///   cleared).
LawSource resolve_law_source(const std::vector<NamedSample>& data,
                             const CrossValidationOptions& options, std::string* why = nullptr);

/// The Student t law fitted out of area: on every pair of each area, predicted by a model
/// trained (with the options' validation split and law fit) on the other areas.
struct OutOfAreaLaw {
  StudentTLawFit law;              ///< factor on top of each inner model's own validation fit
  std::vector<std::string> areas;  ///< the areas predicted, in order
};

struct TrainedModel;
/// Inner models of fit_law_out_of_area by the areas they were trained on (missions_of their
/// graphs, in order). Cross-validation shares one across its folds: the model trained
/// without areas A and B serves fold A (B predicted) and fold B (A predicted) alike.
using InnerModelCache = std::map<std::vector<std::string>, TrainedModel>;

/// @param cache may be null; the graphs must be the same for the same areas across calls.
/// @throws std::invalid_argument on graphs of fewer than two areas, a model that is not
///   kStudentT or a trainer without fit_law; std::runtime_error when an inner training does
///   not converge (naming the area left out).
OutOfAreaLaw fit_law_out_of_area(const std::vector<NamedSample>& data,
                                 const CrossValidationOptions& options,
                                 InnerModelCache* cache = nullptr);

/// A model trained as the options say.
struct TrainedModel {
  ErrorModel model;
  TrainingSummary training;
  long long training_graphs = 0;
  long long validation_graphs = 0;
  /// LawSource::kOutOfArea: the law applied after training (areas empty otherwise).
  OutOfAreaLaw out_of_area;
  LawSource law_source = LawSource::kValidation;  ///< the one used (kAuto resolved)
  std::string law_source_note;  ///< why kAuto fell back to kValidation; empty otherwise
};

/// Splits the graphs by run (split_by_run), trains, and with LawSource::kOutOfArea refits
/// the law out of area and applies it (apply_student_t_law). Deterministic.
/// @throws as split_by_run, Trainer::train and fit_law_out_of_area;
///   std::runtime_error when the training does not converge.
TrainedModel train_model(const std::vector<NamedSample>& data,
                         const CrossValidationOptions& options, InnerModelCache* cache = nullptr);

/// One run of a held-out area, scored alone.
struct HeldOutRun {
  std::string run;  ///< run_of() of its graphs' names
  CalibrationTable table;
};

/// One held-out area: the model trained on every other area, scored on this one.
struct HeldOutArea {
  std::string mission;
  TrainedModel trained;  ///< on every other area
  Scoreboard score;
  /// The same pairs run by run, in name order. The pairs of one run share its drift, so the
  /// area's realized fractions are an average over its few runs, not over its many pairs.
  std::vector<HeldOutRun> runs;

  /// Standard error of the area's realized fraction within k sigma (k = 1..kMaxK), from
  /// the spread of the runs' fractions: sd / sqrt(number of runs); 0 with one run.
  std::vector<double> realized_standard_error() const;
};

/// Leave-one-area-out cross-validation (held out by mission area, trained on the others):
/// for each mission of the data in turn, a model trained on the other missions'
/// graphs predicts this mission's. `pooled` merges the areas' boards, so that every pair is
/// scored by a model that never saw its area. Deterministic (each training is).
struct CrossValidation {
  std::vector<HeldOutArea> areas;
  Scoreboard pooled{ErrorDistribution::kMaxwell, 0.0};

  /// As HeldOutArea::realized_standard_error, over the runs of every area.
  std::vector<double> realized_standard_error() const;
};

/// @param on_area called after each area (progress; may be empty).
/// @throws std::invalid_argument on fewer than two missions or a bad option;
///   std::runtime_error when an area's training does not converge (naming the area).
CrossValidation cross_validate_by_area(const std::vector<NamedSample>& data,
                                       const CrossValidationOptions& options,
                                       const std::function<void(const HeldOutArea&)>& on_area = {});

}  // namespace skyobs::error_model
