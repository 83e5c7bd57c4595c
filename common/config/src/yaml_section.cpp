// SPDX-License-Identifier: MIT
#include "skyobs/config/yaml_section.hpp"

#include <charconv>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace skyobs::config {
namespace detail {

// The reading of one mapping: what it is, where, which keys were read, and the sections
// taken from it (by key, or "key[i]" for the mappings of a list), checked with it.
struct MapState {
  YAML::Node node{YAML::NodeType::Undefined};  // a mapping, or undefined when absent
  std::string file;
  std::string path;  // "" at the top of the file
  std::set<std::string> known;
  std::map<std::string, std::shared_ptr<MapState>> children;
};

namespace {

// The shortest text that reads back to the same double ("0.95", not "0.94999999999999996").
std::string number(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

template <typename T>
bool decode_scalar(const YAML::Node& node, T& value) {
  if (!node.IsScalar()) return false;
  try {
    value = node.as<T>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

// Keys given twice anywhere under `node` (a section handed over whole, whose reader comes
// later): refused now, naming the file and the key.
void check_twice(const YAML::Node& node, const std::string& file, const std::string& path) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = text(kv.first);
      if (!seen.insert(key).second)
        throw std::invalid_argument(file + ": " + path + "." + key + ": given twice (line " +
                                    std::to_string(kv.first.Mark().line + 1) + ")");
      check_twice(kv.second, file, path + "." + key);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      check_twice(node[i], file, path + "[" + std::to_string(i) + "]");
  }
}

void check_unknown(const MapState& s) {
  if (!s.node.IsMap()) return;
  // A key given twice: YAML forbids it, yet yaml-cpp keeps both and reads the first, so the
  // second would be lost without a word.
  std::set<std::string> seen;
  for (const auto& kv : s.node) {
    const std::string key = text(kv.first);
    if (!seen.insert(key).second)
      throw std::invalid_argument(s.file + ": " + (s.path.empty() ? key : s.path + "." + key) +
                                  ": given twice (line " +
                                  std::to_string(kv.first.Mark().line + 1) + ")");
    if (s.known.count(key) == 0) {
      std::string known;
      for (const std::string& k : s.known) known += (known.empty() ? "" : ", ") + k;
      const std::string place = s.file + ": " + (s.path.empty() ? key : s.path + "." + key);
      throw std::invalid_argument(place + ": unknown key" +
                                  (known.empty() ? std::string(" (this section takes no key)")
                                                 : " (known: " + known + ")"));
    }
    if (const auto it = s.children.find(key); it != s.children.end()) check_unknown(*it->second);
    if (kv.second.IsSequence()) {
      for (std::size_t i = 0; i < kv.second.size(); ++i) {
        const auto e = s.children.find(key + "[" + std::to_string(i) + "]");
        if (e != s.children.end()) check_unknown(*e->second);
      }
    }
  }
}

}  // namespace

bool decode(const YAML::Node& node, bool& value) {
  return decode_scalar(node, value);
}
bool decode(const YAML::Node& node, int& value) {
  return decode_scalar(node, value);
}
bool decode(const YAML::Node& node, std::uint64_t& value) {
  // yaml-cpp would wrap "-3" around.
  if (node.IsScalar() && !node.Scalar().empty() && node.Scalar()[0] == '-') return false;
  return decode_scalar(node, value);
}
bool decode(const YAML::Node& node, float& value) {
  return decode_scalar(node, value);
}
bool decode(const YAML::Node& node, double& value) {
  return decode_scalar(node, value);
}
bool decode(const YAML::Node& node, std::string& value) {
  return decode_scalar(node, value);
}
const char* expected(const bool*) {
  return "true or false";
}
const char* expected(const int*) {
  return "an integer";
}
const char* expected(const std::uint64_t*) {
  return "an integer >= 0";
}
const char* expected(const float*) {
  return "a number";
}
const char* expected(const double*) {
  return "a number";
}
const char* expected(const std::string*) {
  return "a string";
}

const char* expected_each(const bool*) {
  return "true or false values";
}
const char* expected_each(const int*) {
  return "integers";
}
const char* expected_each(const std::uint64_t*) {
  return "integers >= 0";
}
const char* expected_each(const float*) {
  return "numbers";
}
const char* expected_each(const double*) {
  return "numbers";
}
const char* expected_each(const std::string*) {
  return "strings";
}

}  // namespace detail

std::string text(const YAML::Node& node) {
  if (!node.IsDefined()) return "";
  if (node.IsNull()) return "null";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}

bool Limits::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Limits::text() const {
  const bool no_lo = std::isinf(lo) && lo < 0;
  const bool no_hi = std::isinf(hi) && hi > 0;
  if (no_lo && no_hi) return "a finite number";
  if (no_hi) return (lo_open ? "> " : ">= ") + detail::number(lo);
  if (no_lo) return (hi_open ? "< " : "<= ") + detail::number(hi);
  return std::string("in ") + (lo_open ? "(" : "[") + detail::number(lo) + ", " +
         detail::number(hi) + (hi_open ? ")" : "]");
}

Section Section::root(const YAML::Node& node, const std::string& file, const std::string& path) {
  auto state = std::make_shared<detail::MapState>();
  state->file = file;
  state->path = path;
  Section s(state);
  if (node.IsDefined() && !node.IsNull()) {
    if (!node.IsMap()) {
      throw s.error("", "expected a mapping, got '" + text(node) + "'");
    }
    state->node = node;
  }
  return s;
}

bool Section::present() const {
  return state_->node.IsDefined();
}

bool Section::has(const std::string& key) const {
  if (!present()) return false;
  const YAML::Node& map = state_->node;  // const: operator[] must not add the key
  return map[key].IsDefined();
}

const std::string& Section::file() const {
  return state_->file;
}

YAML::Node Section::value(const char* key) {
  state_->known.insert(key);
  if (!has(key)) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = state_->node;
  return map[key];
}

Section Section::section(const char* key) {
  const auto it = state_->children.find(key);
  if (it != state_->children.end()) return Section(it->second);
  const YAML::Node node = value(key);
  const bool given = node.IsDefined() && !node.IsNull();  // `key:` alone: an empty section
  if (given && !node.IsMap()) {
    throw error(key, "expected a mapping, got '" + text(node) + "'");
  }
  auto child = std::make_shared<detail::MapState>();
  if (given) child->node = node;
  child->file = state_->file;
  child->path = state_->path.empty() ? key : state_->path + "." + key;
  state_->children.emplace(key, child);
  return Section(child);
}

List Section::list(const char* key) {
  const YAML::Node node = value(key);
  // `key:` alone is refused: an empty list and no list may differ (no thermals, or random).
  if (node.IsDefined() && !node.IsSequence()) {
    throw error(key, "expected a list, got '" + text(node) + "'");
  }
  return List(*this, key, node);
}

YAML::Node Section::take(const char* key) {
  YAML::Node node = value(key);
  detail::check_twice(node, state_->file, state_->path.empty() ? key : state_->path + "." + key);
  return node;
}

std::string Section::where(const std::string& key) const {
  const std::string& path = state_->path;
  const std::string place = path.empty() ? key : key.empty() ? path : path + "." + key;
  return place.empty() ? state_->file : state_->file + ": " + place;
}

std::invalid_argument Section::error(const std::string& key, const std::string& what) const {
  return std::invalid_argument(where(key) + ": " + what);
}

std::invalid_argument Section::missing(const std::string& key, const std::string& what) const {
  return error(key, "missing key (" + what + ")");
}

std::invalid_argument Section::malformed(const std::string& key, const YAML::Node& node,
                                         const std::string& expected) const {
  return error(key, "malformed value '" + text(node) + "', expected " + expected);
}

std::invalid_argument Section::out_of_limits(const std::string& key, const YAML::Node& node,
                                             const Limits& limits) const {
  return error(key, text(node) + ", expected " + limits.text());
}

void Section::finish() const {
  detail::check_unknown(*state_);
}

Section List::section(std::size_t i) {
  const std::string name = this->name(i);
  auto& children = parent_.state_->children;
  const auto it = children.find(name);
  if (it != children.end()) return Section(it->second);
  const YAML::Node node = at(i);
  if (!node.IsMap()) throw error(i, "expected a mapping, got '" + text(node) + "'");
  auto child = std::make_shared<detail::MapState>();
  child->node = node;
  child->file = parent_.state_->file;
  child->path = parent_.state_->path.empty() ? name : parent_.state_->path + "." + name;
  children.emplace(name, child);
  return Section(child);
}

YAML::Node load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the file");
  std::stringstream text;
  text << in.rdbuf();
  return load_text(text.str(), path);
}

YAML::Node load_text(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(name + ": not valid YAML: " + e.what());
  }
}

}  // namespace skyobs::config
