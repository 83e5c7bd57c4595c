// SPDX-License-Identifier: MIT
// The one reader of every YAML file skyobs reads (DSAAM's topology files aside): a file is
// parsed once into one tree, each section is handed to the reader of its part, and when
// they are done every key of every mapping they were given must have been read, so that a
// typo is an error rather than a setting silently ignored. An error names the file, the
// section path and the key, and says what was expected:
//
//   crop_ring.yaml: gusts.w20: -1, expected >= 0
//   cloud.yaml: planner.spsa_iteration: unknown key (known: airspeed, dt, ...)
//   crop_ring.yaml: area[2]: malformed value '[1, 2, 3]', expected [x, y] (2 numbers)
//
// Usage: config::read_file(path, [](config::Section& top) { ...; return result; }), where
// the function reads keys (read, require), hands sub-sections (section, list) to their
// readers, and read_file then checks the whole tree for keys nobody read.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>
#include "skyobs/math/constants.hpp"

namespace skyobs::config {

/// [rad/deg] degrees to radians, for keys written in degrees.
using math::kDeg;  // re-exported: the readers convert degrees

/// The interval a number must lie in, with its text for messages ("> 0", "in [0, 1)").
/// NaN is never inside; an infinite bound is excluded, so every interval but finite() with
/// infinite ends open also refuses infinities.
struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;

  bool contains(double v) const;
  std::string text() const;
};

inline Limits finite() {  // any finite number
  return {};
}
inline Limits positive() {  // > 0
  return {0.0, std::numeric_limits<double>::infinity(), true, true};
}
inline Limits at_least(double lo) {  // >= lo
  return {lo, std::numeric_limits<double>::infinity(), false, true};
}
inline Limits in_closed(double lo, double hi) {  // [lo, hi]
  return {lo, hi, false, false};
}
inline Limits in_open(double lo, double hi) {  // (lo, hi)
  return {lo, hi, true, true};
}
inline Limits in_closed_open(double lo, double hi) {  // [lo, hi)
  return {lo, hi, false, true};
}
inline Limits in_open_closed(double lo, double hi) {  // (lo, hi]
  return {lo, hi, true, false};
}

namespace detail {

struct MapState;

// Converts a node to a value, false when the node does not hold one of that type (then
// `value` is unchanged). What each expects is its type's description in messages.
bool decode(const YAML::Node& node, bool& value);
bool decode(const YAML::Node& node, int& value);
bool decode(const YAML::Node& node, std::uint64_t& value);
bool decode(const YAML::Node& node, float& value);
bool decode(const YAML::Node& node, double& value);
bool decode(const YAML::Node& node, std::string& value);
const char* expected(const bool*);
const char* expected(const int*);
const char* expected(const std::uint64_t*);
const char* expected(const float*);
const char* expected(const double*);
const char* expected(const std::string*);
// The same, for the elements of a list ("numbers").
const char* expected_each(const bool*);
const char* expected_each(const int*);
const char* expected_each(const std::uint64_t*);
const char* expected_each(const float*);
const char* expected_each(const double*);
const char* expected_each(const std::string*);

}  // namespace detail

/// The value as written in the file (a flow form for a list or a mapping), for messages.
std::string text(const YAML::Node& node);

class List;

/// A YAML mapping of a file being read: a handle on the reading of that mapping, shared by
/// every reader the mapping is handed to (section("camera") twice gives the same section,
/// whose keys read by either reader count as known). Absent from the file, a section reads
/// as empty.
class Section {
 public:
  /// The mapping is in the file (a key with no value, `gusts:`, is an absent section).
  bool present() const;
  /// The key is in the mapping, with a value or without (`seed:`, which no type accepts).
  bool has(const std::string& key) const;
  const std::string& file() const;

  /// Reads `key` into `value` when present, else leaves it.
  /// @return whether the key was there.
  /// @throws std::invalid_argument when the value is not of the type, or not within limits.
  template <typename T>
  bool read(const char* key, T& value) {
    return read_impl(key, value, nullptr);
  }
  template <typename T>
  bool read(const char* key, T& value, const Limits& limits) {
    return read_impl(key, value, &limits);
  }
  /// As read, but a missing key is an error that says what the key holds.
  template <typename T>
  void require(const char* key, T& value, const std::string& what) {
    if (!read_impl(key, value, nullptr)) throw missing(key, what);
  }
  template <typename T>
  void require(const char* key, T& value, const Limits& limits, const std::string& what) {
    if (!read_impl(key, value, &limits)) throw missing(key, what);
  }
  /// Reads a list of exactly N numbers, `shape` naming them in messages ("[x, y, z]").
  template <int N>
  bool read_vector(const char* key, Eigen::Matrix<double, N, 1>& value, const char* shape,
                   const Limits& limits = finite());

  /// The sub-mapping `key` (absent: an empty section).
  /// @throws std::invalid_argument when the key holds something else than a mapping.
  Section section(const char* key);
  /// The list `key` (absent: an empty list, which List::present tells from `[]`).
  /// @throws std::invalid_argument when the key holds something else than a list, or nothing.
  List list(const char* key);
  /// The value of `key` as it is, for a reader that checks it as a file of its own
  /// (read_node): the key is known here, what is below it is that reader's.
  YAML::Node take(const char* key);

  /// "<file>: <path>.<key>", the place of `key` in messages ("<file>: <path>" for "").
  std::string where(const std::string& key = "") const;
  /// An error at `key`: "<where(key)>: <what>".
  std::invalid_argument error(const std::string& key, const std::string& what) const;
  /// "<where(key)>: missing key (<what>)".
  std::invalid_argument missing(const std::string& key, const std::string& what) const;
  /// Runs `check` (a struct's validate()) and gives its std::invalid_argument the place of
  /// this section: the check for the constraints between keys, once each key is read.
  template <typename F>
  void validate(F&& check) const {
    try {
      check();
    } catch (const std::invalid_argument& e) {
      throw error("", e.what());
    }
  }

  /// Every key of this mapping, and of the sections and lists taken from it, was read.
  /// read_file, read_text and read_node call it on the whole file.
  /// @throws std::invalid_argument naming the first unknown key, in the file's order.
  void finish() const;

 private:
  friend class List;
  template <typename F>
  friend auto read_node(const YAML::Node& node, const std::string& file, const std::string& path,
                        F&& read);

  explicit Section(std::shared_ptr<detail::MapState> state) : state_(std::move(state)) {}
  static Section root(const YAML::Node& node, const std::string& file, const std::string& path);

  // The value of `key` (marked known), or an undefined node when absent.
  YAML::Node value(const char* key);
  std::invalid_argument malformed(const std::string& key, const YAML::Node& node,
                                  const std::string& expected) const;
  std::invalid_argument out_of_limits(const std::string& key, const YAML::Node& node,
                                      const Limits& limits) const;

  template <typename T>
  bool read_impl(const char* key, T& value, const Limits* limits) {
    const YAML::Node node = this->value(key);
    if (!node) return false;
    decode_into(key, node, value, limits);
    return true;
  }

  template <typename T>
  void decode_into(const std::string& key, const YAML::Node& node, T& value,
                   const Limits* limits) const {
    T v{};
    if (!detail::decode(node, v)) throw malformed(key, node, detail::expected(&v));
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (limits && !limits->contains(static_cast<double>(v)))
        throw out_of_limits(key, node, *limits);
    }
    value = v;
  }

  template <typename T>
  void decode_into(const std::string& key, const YAML::Node& node, std::vector<T>& value,
                   const Limits* limits) const {
    T probe{};
    if (!node.IsSequence())
      throw malformed(key, node, std::string("a list of ") + detail::expected_each(&probe));
    std::vector<T> v(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) {
      decode_into(key + "[" + std::to_string(i) + "]", node[i], v[i], limits);
    }
    value = std::move(v);
  }

  template <int N>
  void decode_vector(const std::string& key, const YAML::Node& node,
                     Eigen::Matrix<double, N, 1>& value, const char* shape,
                     const Limits& limits) const {
    const std::string expected = std::string(shape) + " (" + std::to_string(N) + " numbers)";
    if (!node.IsSequence() || node.size() != static_cast<std::size_t>(N))
      throw malformed(key, node, expected);
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      if (!detail::decode(node[i], v[i])) throw malformed(key, node, expected);
      if (!limits.contains(v[i]))
        throw out_of_limits(key + "[" + std::to_string(i) + "]", node[i], limits);
    }
    value = v;
  }

  std::shared_ptr<detail::MapState> state_;
};

/// A YAML list of a file being read, taken from its section (Section::list).
class List {
 public:
  bool present() const { return node_.IsDefined(); }
  std::size_t size() const { return present() ? node_.size() : 0; }

  /// Element i as a mapping, "<key>[i]" in messages.
  Section section(std::size_t i);
  /// Element i as a value (as Section::read of a present key).
  template <typename T>
  void read(std::size_t i, T& value) {
    parent_.decode_into(name(i), at(i), value, nullptr);
  }
  template <typename T>
  void read(std::size_t i, T& value, const Limits& limits) {
    parent_.decode_into(name(i), at(i), value, &limits);
  }
  template <int N>
  void read_vector(std::size_t i, Eigen::Matrix<double, N, 1>& value, const char* shape,
                   const Limits& limits = finite()) {
    parent_.decode_vector(name(i), at(i), value, shape, limits);
  }

  std::string where() const { return parent_.where(key_); }
  std::string where(std::size_t i) const { return parent_.where(name(i)); }
  std::invalid_argument error(const std::string& what) const { return parent_.error(key_, what); }
  std::invalid_argument error(std::size_t i, const std::string& what) const {
    return parent_.error(name(i), what);
  }

 private:
  friend class Section;
  List(Section parent, std::string key, YAML::Node node)
      : parent_(std::move(parent)), key_(std::move(key)), node_(std::move(node)) {}
  std::string name(std::size_t i) const { return key_ + "[" + std::to_string(i) + "]"; }
  YAML::Node at(std::size_t i) const {
    const YAML::Node& list = node_;  // const: operator[] must not grow the list
    return list[i];
  }

  Section parent_;
  std::string key_;
  YAML::Node node_;
};

template <int N>
bool Section::read_vector(const char* key, Eigen::Matrix<double, N, 1>& value, const char* shape,
                          const Limits& limits) {
  const YAML::Node node = this->value(key);
  if (!node) return false;
  decode_vector(key, node, value, shape, limits);
  return true;
}

/// Parses a YAML file.
/// @throws std::invalid_argument "<path>: cannot read the file" or "<path>: not valid YAML: ...".
YAML::Node load_file(const std::string& path);
/// Parses YAML text, `name` naming it in errors.
YAML::Node load_text(const std::string& text, const std::string& name);

/// Reads the mapping `node` with `read(Section&)`, then checks that every key of it was
/// read (Section::finish). `file` and `path` name it in messages: the mapping at the top
/// of a file has the path "", a section handed over by Section::take its key ("wind_field").
/// @return what `read` returns.
template <typename F>
auto read_node(const YAML::Node& node, const std::string& file, const std::string& path, F&& read) {
  Section top = Section::root(node, file, path);
  if constexpr (std::is_void_v<decltype(read(top))>) {
    read(top);
    top.finish();
  } else {
    auto result = read(top);
    top.finish();
    return result;
  }
}

/// read_node on the top of the file at `path`.
template <typename F>
auto read_file(const std::string& path, F&& read) {
  return read_node(load_file(path), path, "", std::forward<F>(read));
}

/// read_node on the top of YAML text, `name` naming it in messages as a file would be.
template <typename F>
auto read_text(const std::string& text, const std::string& name, F&& read) {
  return read_node(load_text(text, name), name, "", std::forward<F>(read));
}

}  // namespace skyobs::config
