// SPDX-License-Identifier: MIT
#include "skyobs/error_model/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "skyobs/error_model/error_distribution.hpp"

namespace skyobs::error_model {

std::vector<NamedSample> select_mission(const std::vector<NamedSample>& named,
                                        const std::string& mission, bool keep) {
  std::vector<NamedSample> out;
  for (const NamedSample& s : named) {
    if (mission.empty() || (s.mission == mission) == keep) out.push_back(s);
  }
  if (out.empty()) {
    throw std::invalid_argument("no graph left after " +
                                std::string(keep ? "keeping" : "leaving out") + " mission '" +
                                mission + "'");
  }
  return out;
}

std::vector<std::string> missions_of(const std::vector<NamedSample>& named) {
  std::vector<std::string> out;
  for (const NamedSample& s : named) {
    if (std::find(out.begin(), out.end(), s.mission) == out.end()) out.push_back(s.mission);
  }
  return out;
}

std::string run_of(const std::string& name) {
  const size_t at = name.find("_snapshot_");
  return at == std::string::npos ? name : name.substr(0, at);
}

void split_by_run(const std::vector<NamedSample>& named, double fraction,
                  std::vector<GraphSample>* train, std::vector<GraphSample>* validation) {
  std::vector<std::string> runs;
  for (const NamedSample& s : named) {
    if (runs.empty() || runs.back() != run_of(s.name)) runs.push_back(run_of(s.name));
  }
  std::vector<std::string> held;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (std::floor((i + 1) * fraction) > std::floor(i * fraction)) held.push_back(runs[i]);
  }
  for (const NamedSample& s : named) {
    const bool is_held = std::find(held.begin(), held.end(), run_of(s.name)) != held.end();
    (is_held ? validation : train)->push_back(s.sample);
  }
  if (train->empty()) {
    throw std::invalid_argument("validation fraction " + std::to_string(fraction) +
                                " leaves no training run of " + std::to_string(runs.size()));
  }
}

Scoreboard::Scoreboard(ErrorDistribution law, double dof)
    : law_(law),
      dof_(dof),
      model_(law, dof),
      baseline_(law, dof),
      baseline_maxwell_(ErrorDistribution::kMaxwell) {}

void Scoreboard::add(const GraphSample& sample, const Eigen::MatrixXd& e,
                     const Eigen::MatrixXd& sigma) {
  model_.add(e, sigma);
  ++graphs_;
  const bool baseline = sample.has_baseline();
  if (baseline) {
    baseline_.add(e, sample.baseline_sigma);
    baseline_maxwell_.add(e, sample.baseline_sigma);
    ++graphs_with_baseline_;
  }
  for (Eigen::Index k = 0; k < e.rows(); ++k) {
    for (Eigen::Index l = k + 1; l < e.cols(); ++l) {
      nll_ += negative_log_likelihood(law_, e(k, l), sigma(k, l), dof_);
      if (baseline) {
        baseline_nll_ += negative_log_likelihood(law_, e(k, l), sample.baseline_sigma(k, l), dof_);
      }
    }
  }
}

void Scoreboard::merge(const Scoreboard& other) {
  model_.merge(other.model_);
  baseline_.merge(other.baseline_);
  baseline_maxwell_.merge(other.baseline_maxwell_);
  nll_ += other.nll_;
  baseline_nll_ += other.baseline_nll_;
  graphs_ += other.graphs_;
  graphs_with_baseline_ += other.graphs_with_baseline_;
}

double Scoreboard::mean_nll() const {
  return model_.num_pairs() > 0 ? nll_ / static_cast<double>(model_.num_pairs())
                                : std::numeric_limits<double>::quiet_NaN();
}

double Scoreboard::baseline_mean_nll() const {
  return has_baseline() ? baseline_nll_ / static_cast<double>(baseline_.num_pairs())
                        : std::numeric_limits<double>::quiet_NaN();
}

namespace {

// sd / sqrt(n) of the runs' realized fractions, per k; 0 with fewer than two runs.
std::vector<double> standard_error_over(const std::vector<const HeldOutRun*>& runs) {
  std::vector<double> out(CalibrationTable::kMaxK, 0.0);
  const auto n = static_cast<double>(runs.size());
  if (runs.size() < 2) return out;
  for (int k = 0; k < CalibrationTable::kMaxK; ++k) {
    double sum = 0.0, sum2 = 0.0;
    for (const HeldOutRun* r : runs) {
      const double x = r->table.rows()[static_cast<size_t>(k)].realized;
      sum += x;
      sum2 += x * x;
    }
    const double mean = sum / n;
    const double var = std::max(0.0, (sum2 - n * mean * mean) / (n - 1.0));
    out[static_cast<size_t>(k)] = std::sqrt(var / n);
  }
  return out;
}

}  // namespace

std::vector<double> HeldOutArea::realized_standard_error() const {
  std::vector<const HeldOutRun*> all;
  for (const HeldOutRun& r : runs) all.push_back(&r);
  return standard_error_over(all);
}

std::vector<double> CrossValidation::realized_standard_error() const {
  std::vector<const HeldOutRun*> all;
  for (const HeldOutArea& a : areas) {
    for (const HeldOutRun& r : a.runs) all.push_back(&r);
  }
  return standard_error_over(all);
}

std::string to_string(LawSource s) {
  switch (s) {
    case LawSource::kValidation:
      return "validation";
    case LawSource::kOutOfArea:
      return "out_of_area";
    case LawSource::kAuto:
      return "auto";
  }
  return "?";
}

LawSource law_source_from_string(const std::string& name) {
  if (name == "validation") return LawSource::kValidation;
  if (name == "out_of_area") return LawSource::kOutOfArea;
  if (name == "auto") return LawSource::kAuto;
  throw std::invalid_argument("law source '" + name +
                              "': expected validation, out_of_area or auto");
}

namespace {

// Why the out-of-area law fit cannot be made on graphs of `areas` areas; empty when it can.
std::string out_of_area_obstacle(size_t areas, const CrossValidationOptions& options) {
  if (areas < 2) {
    return "needs graphs of at least two areas, got " + std::to_string(areas) +
           (areas == 1 ? " area" : " areas");
  }
  if (options.model.distribution != ErrorDistribution::kStudentT || !options.trainer.fit_law) {
    return "needs the student_t distribution with its law fit, got " +
           to_string(options.model.distribution);
  }
  return "";
}

void check_out_of_area(const std::vector<std::string>& missions,
                       const CrossValidationOptions& options) {
  const std::string obstacle = out_of_area_obstacle(missions.size(), options);
  if (!obstacle.empty()) throw std::invalid_argument("out-of-area law fit: " + obstacle);
}

}  // namespace

LawSource resolve_law_source(const std::vector<NamedSample>& data,
                             const CrossValidationOptions& options, std::string* why) {
  if (why != nullptr) why->clear();
  if (options.law_source != LawSource::kAuto) return options.law_source;
  const std::string obstacle = out_of_area_obstacle(missions_of(data).size(), options);
  if (obstacle.empty()) return LawSource::kOutOfArea;
  if (why != nullptr) *why = "the out-of-area law fit " + obstacle;
  return LawSource::kValidation;
}

OutOfAreaLaw fit_law_out_of_area(const std::vector<NamedSample>& data,
                                 const CrossValidationOptions& options, InnerModelCache* cache) {
  const std::vector<std::string> missions = missions_of(data);
  check_out_of_area(missions, options);
  CrossValidationOptions inner = options;
  inner.law_source = LawSource::kValidation;  // one level of nesting
  OutOfAreaLaw out;
  PairErrors pairs;
  for (const std::string& mission : missions) {
    const std::vector<NamedSample> others = select_mission(data, mission, false);
    std::optional<TrainedModel> trained_here;
    const TrainedModel* m = nullptr;
    if (cache != nullptr) {
      const std::vector<std::string> key = missions_of(others);
      auto it = cache->find(key);
      if (it == cache->end()) it = cache->emplace(key, train_model(others, inner)).first;
      m = &it->second;
    } else {
      m = &trained_here.emplace(train_model(others, inner));
    }
    for (const NamedSample& s : select_mission(data, mission, true)) pairs.add(m->model, s.sample);
    out.areas.push_back(mission);
  }
  out.law = options.trainer.law_fit == TrainerConfig::LawFit::kCalibration
                ? fit_student_t_law_to_calibration(pairs)
                : fit_student_t_law(pairs);
  return out;
}

TrainedModel train_model(const std::vector<NamedSample>& data,
                         const CrossValidationOptions& options, InnerModelCache* cache) {
  std::string note;
  const LawSource source = resolve_law_source(data, options, &note);
  if (source == LawSource::kOutOfArea) check_out_of_area(missions_of(data), options);
  std::vector<GraphSample> train, validation;
  split_by_run(data, options.validation_fraction, &train, &validation);
  TrainedModel out{ErrorModel(options.model),
                   TrainingSummary{},
                   static_cast<long long>(train.size()),
                   static_cast<long long>(validation.size()),
                   OutOfAreaLaw{},
                   source,
                   note};
  out.training = Trainer(options.trainer).train(train, &out.model, validation);
  if (!out.training.converged) {
    std::string names;
    for (const std::string& a : missions_of(data)) names += (names.empty() ? "" : ", ") + a;
    throw std::runtime_error("training on " + names + " did not converge: " + out.training.message);
  }
  if (source == LawSource::kOutOfArea) {
    out.out_of_area = fit_law_out_of_area(data, options, cache);
    apply_student_t_law(out.out_of_area.law, &out.model);
  }
  return out;
}

CrossValidation cross_validate_by_area(const std::vector<NamedSample>& data,
                                       const CrossValidationOptions& options,
                                       const std::function<void(const HeldOutArea&)>& on_area) {
  const std::vector<std::string> missions = missions_of(data);
  if (missions.size() < 2) {
    throw std::invalid_argument(
        "cross-validation by area needs graphs of at least two missions, "
        "got " +
        std::to_string(missions.size()));
  }
  CrossValidation out;
  InnerModelCache inner_models;
  for (const std::string& mission : missions) {
    const auto trained = [&] {
      try {
        return train_model(select_mission(data, mission, false), options, &inner_models);
      } catch (const std::runtime_error& e) {
        throw std::runtime_error("cross-validation without mission '" + mission + "': " + e.what());
      }
    };
    HeldOutArea area{
        mission, trained(), Scoreboard(options.model.distribution, options.model.dof), {}};
    const ErrorModel& model = area.trained.model;
    // The law fit may have changed nu: score by the trained model's law.
    area.score = Scoreboard(model.config().distribution, model.config().dof);
    for (const NamedSample& s : select_mission(data, mission, true)) {
      const Eigen::MatrixXd e = relative_errors(s.sample);
      const Eigen::MatrixXd sigma = model.predict(s.sample).sigma;
      area.score.add(s.sample, e, sigma);
      const std::string run = run_of(s.name);
      if (area.runs.empty() || area.runs.back().run != run) {
        area.runs.push_back(
            {run, CalibrationTable(model.config().distribution, model.config().dof)});
      }
      area.runs.back().table.add(e, sigma);
    }
    out.pooled.merge(area.score);
    if (on_area) on_area(area);
    out.areas.push_back(std::move(area));
  }
  return out;
}

}  // namespace skyobs::error_model
