// SPDX-License-Identifier: MIT
#include "skyobs/error_model/model_io.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace skyobs::error_model {
namespace {

using nlohmann::json;

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path + "' for reading");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument("'" + path + "' is not valid JSON: " + e.what());
  }
}

void write_json(const std::string& path, const json& j) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot open '" + path + "' for writing");
  out << j.dump(1) << "\n";
  if (!out) throw std::runtime_error("error writing '" + path + "'");
}

void check_header(const json& j, const std::string& path, const std::string& format, int version) {
  if (!j.is_object() || j.value("format", std::string()) != format) {
    throw std::invalid_argument("'" + path + "': format is not '" + format + "'");
  }
  const json stated = j.value("version", json(-1));
  const long long v = stated.is_number_integer() ? stated.get<long long>() : -1;
  if (v != version) {
    throw std::invalid_argument("'" + path + "': version " + std::to_string(v) + ", expected " +
                                std::to_string(version));
  }
}

json positions(const std::vector<Eigen::Vector3d>& p) {
  json a = json::array();
  for (const Eigen::Vector3d& v : p) a.push_back({v.x(), v.y(), v.z()});
  return a;
}

std::vector<Eigen::Vector3d> positions_from(const json& a, const std::string& where) {
  std::vector<Eigen::Vector3d> out;
  for (const json& v : a) {
    if (!v.is_array() || v.size() != 3) {
      throw std::invalid_argument(where + ": expected [x, y, z] positions");
    }
    out.emplace_back(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  return out;
}

json vector_json(const Eigen::VectorXd& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

Eigen::VectorXd vector_from(const json& a) {
  const std::vector<double> v = a.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// An integer field: a JSON integer in [lo, hi] (get<int>() of 2e100 is undefined behaviour).
int int_field(const json& j, const char* key, long long lo, long long hi) {
  const json& v = j.at(key);
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) {
    throw std::invalid_argument(std::string(key) + ": " + v.dump() + ", expected an integer in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(v.get<long long>());
}

std::vector<int> widths_field(const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_array()) throw std::invalid_argument(std::string(key) + ": expected a list of widths");
  std::vector<int> out;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!v[k].is_number_integer() || v[k].get<long long>() < 1 ||
        v[k].get<long long>() > INT32_MAX) {
      throw std::invalid_argument(std::string(key) + "[" + std::to_string(k) + "]: " + v[k].dump() +
                                  ", expected an integer width >= 1");
    }
    out.push_back(static_cast<int>(v[k].get<long long>()));
  }
  return out;
}

// A layer of widths a -> b has a * b weights, all in the file: an architecture that needs
// more than the file holds is refused before anything is allocated for it.
void check_fits(const std::vector<int>& widths, long long parameters, const char* what) {
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) {
    if (static_cast<double>(widths[k]) * widths[k + 1] > static_cast<double>(parameters)) {
      throw std::invalid_argument(std::string(what) + ": a layer of " + std::to_string(widths[k]) +
                                  " x " + std::to_string(widths[k + 1]) +
                                  " weights, more than the file's " + std::to_string(parameters) +
                                  " parameters");
    }
  }
}

}  // namespace

void write_graph(const std::string& path, const GraphSample& sample, const std::string& mission) {
  json j;
  j["format"] = "skyobs.error_model.graph";
  j["version"] = kGraphFormatVersion;
  j["mission"] = mission;
  j["num_features"] = sample.edges.empty() ? 0 : static_cast<int>(sample.edges.front().x.size());
  j["p_WK_estimate"] = positions(sample.p_WK_estimate);
  j["p_WK_truth"] = positions(sample.p_WK_truth);
  json edges = json::array();
  for (const CovisibilityEdge& e : sample.edges) {
    edges.push_back({{"i", e.i}, {"j", e.j}, {"x", vector_json(e.x)}});
  }
  j["edges"] = edges;
  if (sample.has_baseline()) {
    const int n = sample.num_keyframes();
    std::vector<double> upper;
    upper.reserve(static_cast<size_t>(n) * static_cast<size_t>(n - 1) / 2);
    for (int k = 0; k < n; ++k) {
      for (int l = k + 1; l < n; ++l) upper.push_back(sample.baseline_sigma(k, l));
    }
    j["baseline_sigma"] = upper;
  }
  write_json(path, j);
}

namespace {

// A field of the wrong JSON type throws json::type_error out of get<>() and value<>(): said
// as a bad file, naming it, as every other error of these readers.
template <class F>
auto naming_file(const std::string& path, F read) {
  try {
    return read();
  } catch (const json::exception& e) {
    throw std::invalid_argument("'" + path + "': " + e.what());
  }
}

NamedSample read_graph_file(const std::string& path) {
  const json j = read_json(path);
  check_header(j, path, "skyobs.error_model.graph", kGraphFormatVersion);
  NamedSample out;
  out.name = std::filesystem::path(path).stem().string();
  try {
    out.mission = j.value("mission", std::string());
    const int num_features = int_field(j, "num_features", 1, INT32_MAX);
    out.sample.p_WK_estimate = positions_from(j.at("p_WK_estimate"), path);
    out.sample.p_WK_truth = positions_from(j.at("p_WK_truth"), path);
    for (const json& e : j.at("edges")) {
      out.sample.edges.push_back(CovisibilityEdge{int_field(e, "i", 0, INT32_MAX),
                                                  int_field(e, "j", 0, INT32_MAX),
                                                  vector_from(e.at("x"))});
    }
    if (j.contains("baseline_sigma")) {
      const std::vector<double> upper = j.at("baseline_sigma").get<std::vector<double>>();
      const int n = out.sample.num_keyframes();
      const size_t expected = static_cast<size_t>(n) * static_cast<size_t>(std::max(n - 1, 0)) / 2;
      if (upper.size() != expected) {
        throw std::invalid_argument(
            "baseline_sigma: " + std::to_string(upper.size()) +
            " values, expected n (n - 1) / 2 = " + std::to_string(expected) + " for " +
            std::to_string(n) + " keyframes");
      }
      Eigen::MatrixXd& b = out.sample.baseline_sigma;
      b = Eigen::MatrixXd::Zero(n, n);
      size_t q = 0;
      for (int k = 0; k < n; ++k) {
        for (int l = k + 1; l < n; ++l) b(k, l) = b(l, k) = upper[q++];
      }
    }
    validate(out.sample, num_features);
  } catch (const json::exception& e) {
    throw std::invalid_argument("'" + path + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("'" + path + "': " + e.what());
  }
  return out;
}

}  // namespace

NamedSample read_graph(const std::string& path) {
  return naming_file(path, [&] { return read_graph_file(path); });
}

std::vector<NamedSample> read_dataset(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) {
    throw std::runtime_error("dataset '" + dir + "' is not a directory");
  }
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error("dataset '" + dir + "' holds no *.json graph");
  std::vector<NamedSample> out;
  for (const std::string& f : files) out.push_back(read_graph(f));
  return out;
}

int feature_count(const std::vector<NamedSample>& data, const std::string& what) {
  int count = -1;
  std::string first;
  for (const NamedSample& s : data) {
    for (const CovisibilityEdge& e : s.sample.edges) {
      const auto n = static_cast<int>(e.x.size());
      if (count < 0) {
        count = n;
        first = s.name;
      } else if (n != count) {
        throw std::invalid_argument(what + ": graph '" + s.name + "' has edges of " +
                                    std::to_string(n) + " features, graph '" + first + "' of " +
                                    std::to_string(count) +
                                    ": expected one feature set for the whole dataset");
      }
    }
  }
  if (count < 0) throw std::invalid_argument(what + ": no graph has an edge");
  return count;
}

void write_model(const std::string& path, const ErrorModel& model) {
  const ErrorModelConfig& c = model.config();
  json j;
  j["format"] = "skyobs.error_model.model";
  j["version"] = kModelFormatVersion;
  j["config"] = {{"num_features", c.num_features}, {"f_hidden", c.f_hidden},
                 {"num_channels", c.num_channels}, {"g_hidden", c.g_hidden},
                 {"sigma_floor", c.sigma_floor},   {"distribution", to_string(c.distribution)}};
  if (c.distribution == ErrorDistribution::kStudentT) j["config"]["dof"] = c.dof;
  j["feature_mean"] = vector_json(model.feature_mean());
  j["feature_scale"] = vector_json(model.feature_scale());
  j["parameters"] = vector_json(model.parameters());
  write_json(path, j);
}

namespace {

ErrorModel read_model_file(const std::string& path) {
  const json j = read_json(path);
  check_header(j, path, "skyobs.error_model.model", kModelFormatVersion);
  try {
    const json& jc = j.at("config");
    ErrorModelConfig c;
    c.num_features = int_field(jc, "num_features", 1, INT32_MAX);
    c.f_hidden = widths_field(jc, "f_hidden");
    c.num_channels = int_field(jc, "num_channels", 1, INT32_MAX);
    c.g_hidden = widths_field(jc, "g_hidden");
    const json& parameters = j.at("parameters");
    const long long n = parameters.is_array() ? static_cast<long long>(parameters.size()) : 0;
    std::vector<int> f{c.num_features}, g{c.num_channels};
    f.insert(f.end(), c.f_hidden.begin(), c.f_hidden.end());
    f.push_back(c.num_channels);
    g.insert(g.end(), c.g_hidden.begin(), c.g_hidden.end());
    g.push_back(1);
    check_fits(f, n, "config.f_hidden");
    check_fits(g, n, "config.g_hidden");
    c.sigma_floor = jc.at("sigma_floor").get<double>();
    c.distribution = error_distribution_from_string(jc.at("distribution").get<std::string>());
    if (c.distribution == ErrorDistribution::kStudentT) c.dof = jc.at("dof").get<double>();
    ErrorModel model(c);
    const Eigen::VectorXd theta = vector_from(j.at("parameters"));
    if (theta.size() != model.num_parameters()) {
      throw std::invalid_argument("parameters: " + std::to_string(theta.size()) +
                                  " values, the architecture needs " +
                                  std::to_string(model.num_parameters()));
    }
    model.set_parameters(theta);
    model.set_feature_scaling(vector_from(j.at("feature_mean")),
                              vector_from(j.at("feature_scale")));
    return model;
  } catch (const json::exception& e) {
    throw std::invalid_argument("'" + path + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("'" + path + "': " + e.what());
  }
}

}  // namespace

ErrorModel read_model(const std::string& path) {
  return naming_file(path, [&] { return read_model_file(path); });
}

}  // namespace skyobs::error_model
