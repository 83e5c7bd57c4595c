// SPDX-License-Identifier: MIT
// The mission layer's reader of one YAML mapping (cloud.yaml's sections, the crop missions'
// `slam:`): every key it reads is remembered, so that an unknown one (a typo) is an error
// naming where it is rather than a silently ignored setting.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace skyobs::config {

class Section {
 public:
  Section(const YAML::Node& node, std::string where) : node_(node), where_(std::move(where)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) throw Error("", "expected a mapping");
  }

  bool Has(const char* key) const { return node_ && node_.IsMap() && node_[key]; }

  template <typename T>
  void Read(const char* key, T& value) {
    seen_.insert(key);
    if (!Has(key)) return;
    try {
      value = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      throw Error(key, "malformed value '" + Text(node_[key]) + "'");
    }
  }

  void ReadVector3(const char* key, Eigen::Vector3d& value) {
    std::vector<double> v;
    Read(key, v);
    if (!Has(key)) return;
    if (v.size() != 3) throw Error(key, "expected [x, y, z], got " + Text(node_[key]));
    value = Eigen::Vector3d(v[0], v[1], v[2]);
  }

  void ReadRange(const char* key, Eigen::Vector2d& value) {
    std::vector<double> v;
    Read(key, v);
    if (!Has(key)) return;
    if (v.size() != 2) throw Error(key, "expected [min, max], got " + Text(node_[key]));
    value = Eigen::Vector2d(v[0], v[1]);
  }

  YAML::Node Child(const char* key) {
    seen_.insert(key);
    return Has(key) ? node_[key] : YAML::Node();
  }

  std::string Where(const std::string& key) const {
    return where_ + (key.empty() ? "" : (where_.back() == ':' ? " " : ".") + key);
  }

  void RejectUnknown() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (seen_.count(key) == 0) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        throw Error(key, "unknown key (known: " + known + ")");
      }
    }
  }

  std::invalid_argument Error(const std::string& key, const std::string& what) const {
    return std::invalid_argument(Where(key) + ": " + what);
  }

  static std::string Text(const YAML::Node& n) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }

 private:
  YAML::Node node_;
  std::string where_;
  std::set<std::string> seen_;
};

}  // namespace skyobs::config
