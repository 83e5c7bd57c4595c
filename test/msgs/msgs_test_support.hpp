// SPDX-License-Identifier: MIT
// Shared by the msgs tests and msgs_sample_writer (so no GoogleTest here): the list of
// covered types, random valid encodings of any catalog type, a field recorder, and
// hand-written samples.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "skyobs/msgs/decode.hpp"

namespace skyobs::msgs::testing {

/// Every type of msgs/, in file order. MsgsCatalogTest.EveryLcmFileIsCovered fails when a
/// .lcm file is not listed here; list it, and pin its fingerprint in fingerprint_test.cpp.
using CatalogTypes =
    std::tuple<skyobs::actuator_command_t, skyobs::aircraft_sensors_t, skyobs::aircraft_state_t,
               skyobs::camera_image_t, skyobs::control_plan_t, skyobs::coverage_plan_t,
               skyobs::covisibility_edge_t, skyobs::covisibility_graph_t, skyobs::dubins_segment_t,
               skyobs::error_model_prediction_t, skyobs::gp_hyperparameters_t, skyobs::gp_model_t,
               skyobs::gp_sample_t, skyobs::keyframe_pose_t, skyobs::keyframe_t,
               skyobs::mission_status_t, skyobs::wind_sample_t>;

/// Calls f(T{}) for every type of CatalogTypes.
template <class F>
void for_each_type(F&& f) {
  std::apply([&](auto... t) { (f(t), ...); }, CatalogTypes{});
}

inline const StructSchema& schema_of(std::int32_t index) {
  return catalog::kStructs[index];
}
inline const FieldSchema& field_of(const StructSchema& s, std::int32_t k) {
  return catalog::kFields[s.first_field + k];
}

/// Random valid encodings of catalog types, driven by the catalog: every field gets random
/// contents (all bit patterns for numbers, NaN and infinities included; random UTF-8 text),
/// every array a random length. Same seed, same bytes.
class RandomEncoder {
 public:
  explicit RandomEncoder(std::mt19937_64& rng, std::int64_t max_elements = 6,
                         std::int64_t max_primitive_elements = 24)
      : rng_(rng), max_elements_(max_elements), max_primitive_elements_(max_primitive_elements) {}

  template <class T>
  std::vector<std::uint8_t> encode() {
    out_.clear();
    put(static_cast<std::uint64_t>(T::getHash()), 8);
    put_struct(SchemaIndex<T>::value);
    return out_;
  }

 private:
  void put(std::uint64_t v, std::int32_t size) {
    for (std::int32_t k = size - 1; k >= 0; --k) {
      out_.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
    }
  }

  std::uint64_t random_bits() { return rng_(); }

  std::int64_t uniform(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng_);
  }

  // Random double bits: mostly ordinary values, sometimes the special ones.
  std::uint64_t random_double_bits() {
    double v = 0;
    switch (uniform(0, 7)) {
      case 0:
        return random_bits();  // anything, NaN payloads and denormals included
      case 1:
        v = std::numeric_limits<double>::infinity();
        break;
      case 2:
        v = -std::numeric_limits<double>::infinity();
        break;
      case 3:
        v = -0.0;
        break;
      default:
        v = std::uniform_real_distribution<double>(-1e4, 1e4)(rng_);
        break;
    }
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    return bits;
  }

  void put_text() {
    std::string text;
    const std::int64_t n = uniform(0, 12);
    for (std::int64_t k = 0; k < n; ++k) {
      std::uint32_t cp = 0;
      switch (uniform(0, 3)) {
        case 0:
          cp = static_cast<std::uint32_t>(uniform(1, 0x7F));
          break;
        case 1:
          cp = static_cast<std::uint32_t>(uniform(0x80, 0x7FF));
          break;
        case 2:
          do {
            cp = static_cast<std::uint32_t>(uniform(0x800, 0xFFFF));
          } while (cp >= 0xD800 && cp <= 0xDFFF);
          break;
        default:
          cp = static_cast<std::uint32_t>(uniform(0x10000, 0x10FFFF));
          break;
      }
      append_utf8(text, cp);
    }
    put(text.size() + 1, 4);
    out_.insert(out_.end(), text.begin(), text.end());
    out_.push_back(0);
  }

  static void append_utf8(std::string& s, std::uint32_t cp) {
    auto byte = [&](std::uint32_t b) { s.push_back(static_cast<char>(b)); };
    if (cp < 0x80) {
      byte(cp);
    } else if (cp < 0x800) {
      byte(0xC0 | (cp >> 6));
      byte(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      byte(0xE0 | (cp >> 12));
      byte(0x80 | ((cp >> 6) & 0x3F));
      byte(0x80 | (cp & 0x3F));
    } else {
      byte(0xF0 | (cp >> 18));
      byte(0x80 | ((cp >> 12) & 0x3F));
      byte(0x80 | ((cp >> 6) & 0x3F));
      byte(0x80 | (cp & 0x3F));
    }
  }

  // Largest random value for count field k of s: small when it sizes nested structs.
  std::int64_t max_count(const StructSchema& s, std::int32_t k) const {
    std::int64_t max = max_primitive_elements_;
    for (std::int32_t j = 0; j < s.num_fields; ++j) {
      const FieldSchema& f = field_of(s, j);
      for (std::int32_t d = 0; d < f.num_dims; ++d) {
        const Dim& dim = catalog::kDims[f.first_dim + d];
        if (dim.is_variable && dim.value == k &&
            (f.kind == Kind::kStruct || f.kind == Kind::kString || f.num_dims > 1)) {
          max = max_elements_;
        }
      }
    }
    return max;
  }

  void put_struct(std::int32_t index) {
    const StructSchema& s = schema_of(index);
    std::vector<std::int64_t> values(static_cast<std::size_t>(s.num_fields), 0);
    for (std::int32_t k = 0; k < s.num_fields; ++k) {
      const FieldSchema& f = field_of(s, k);
      std::int64_t count = 1;
      for (std::int32_t d = 0; d < f.num_dims; ++d) {
        const Dim& dim = catalog::kDims[f.first_dim + d];
        count *= dim.is_variable ? values[static_cast<std::size_t>(dim.value)] : dim.value;
      }
      if (f.is_count) {
        values[static_cast<std::size_t>(k)] = uniform(0, max_count(s, k));
        put(static_cast<std::uint64_t>(values[static_cast<std::size_t>(k)]), f.size);
        continue;
      }
      for (std::int64_t e = 0; e < count; ++e) {
        switch (f.kind) {
          case Kind::kStruct:
            put_struct(f.struct_index);
            break;
          case Kind::kString:
            put_text();
            break;
          case Kind::kBoolean:
            put(static_cast<std::uint64_t>(uniform(0, 1)), 1);
            break;
          case Kind::kDouble:
            put(random_double_bits(), 8);
            break;
          default:
            put(random_bits(), f.size);
            break;
        }
      }
    }
  }

  std::mt19937_64& rng_;
  std::int64_t max_elements_;
  std::int64_t max_primitive_elements_;
  std::vector<std::uint8_t> out_;
};

/// One primitive field (or string element) of a walked encoding: its path and its bytes.
struct RecordedField {
  std::string path;  ///< e.g. "samples[3].p_W"
  std::size_t offset;
  const FieldSchema* field;
  std::vector<std::uint8_t> bytes;
};

/// A walk visitor recording every primitive field with its path.
class FieldRecorder {
 public:
  explicit FieldRecorder(const std::uint8_t* base) : base_(base) {}

  void enter(const FieldSchema& f, std::int64_t index) {
    stack_.push_back(prefix() + f.name + (index >= 0 ? "[" + std::to_string(index) + "]" : ""));
  }
  void leave() { stack_.pop_back(); }
  void leaf(const FieldSchema& f, const std::uint8_t* bytes, std::size_t size) {
    fields_.push_back({prefix() + f.name, static_cast<std::size_t>(bytes - base_), &f,
                       std::vector<std::uint8_t>(bytes, bytes + size)});
  }

  const std::vector<RecordedField>& fields() const { return fields_; }

 private:
  std::string prefix() const { return stack_.empty() ? std::string() : stack_.back() + "."; }

  const std::uint8_t* base_;
  std::vector<std::string> stack_;
  std::vector<RecordedField> fields_;
};

/// The primitive fields of an encoding of T, in order, and validate<T>()'s verdict on it.
template <class T>
std::pair<std::string, std::vector<RecordedField>> record_fields(
    const std::vector<std::uint8_t>& bytes) {
  FieldRecorder recorder(bytes.data());
  std::string error =
      detail::validate_encoding(SchemaIndex<T>::value, static_cast<std::uint64_t>(T::getHash()),
                                bytes.data(), bytes.size(), recorder);
  return {std::move(error), recorder.fields()};
}

/// Stores a big-endian integer of size bytes at bytes[offset].
inline void patch(std::vector<std::uint8_t>& bytes, std::size_t offset, std::int64_t value,
                  std::int32_t size) {
  const auto v = static_cast<std::uint64_t>(value);
  for (std::int32_t k = 0; k < size; ++k) {
    bytes[offset + static_cast<std::size_t>(k)] =
        static_cast<std::uint8_t>(v >> (8 * (size - 1 - k)));
  }
}

/// Hand-written samples with known values: the gtest field checks and the Python round trip
/// (test/msgs/python_roundtrip.py checks the same values) use these.
namespace samples {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline skyobs::control_plan_t control_plan() {
  skyobs::control_plan_t m{};
  m.utime = 120'000'000;
  m.uav_id = 2;
  m.plan_id = 12;
  m.start_utime = 120'500'000;
  m.slice_duration_us = 1'000'000;
  m.airspeed = 15.0;
  m.num_slices = 3;
  m.turn_radius = {50.0, kInf, -35.0};
  m.p_in = {20.0, 35.5, 0.0};
  m.utility = 0.75;
  m.utility_energy = 0.5;
  m.utility_information = 0.875;
  m.utility_goal = -0.125;
  return m;
}

inline skyobs::aircraft_state_t aircraft_state() {
  skyobs::aircraft_state_t m{};
  m.utime = 61'000'000;
  m.uav_id = 1;
  m.p_WB[0] = 100.0;
  m.p_WB[1] = -250.5;
  m.p_WB[2] = 1200.0;
  m.v_WB_W[0] = 14.0;
  m.v_WB_W[1] = 3.0;
  m.v_WB_W[2] = 0.5;
  m.psi = 3.141592653589793;
  m.gamma = 0.03125;
  m.airspeed = 15.0;
  m.energy_j = 250000.0;
  m.command.utime = 60'000'000;
  m.command.uav_id = 1;
  m.command.plan_id = 6;
  m.command.slice_index = 0;
  m.command.turn_radius = kInf;
  m.command.p_in = 30.0;
  m.command.airspeed = 15.0;
  m.command.gamma_target = 0.0625;
  return m;
}

inline skyobs::gp_model_t gp_model() {
  skyobs::gp_model_t m{};
  m.utime = 600'000'000;
  m.model_id = 60;
  for (int c = 0; c < 3; ++c) {
    auto& h = m.hyperparameters[c];
    h.length_scale[0] = 35.0 + c;
    h.length_scale[1] = 45.0 + c;
    h.length_scale[2] = 150.0;
    h.length_scale_t = 60.0;
    h.sigma_f = 0.5 * (c + 1);
    h.sigma_n = 0.25;
    h.log_marginal_likelihood = -100.0 - c;
  }
  m.num_samples = 2;
  m.samples.resize(2);
  for (int k = 0; k < 2; ++k) {
    auto& s = m.samples[static_cast<std::size_t>(k)];
    s.utime = 599'000'000 + k * 1'000'000;
    s.uav_id = k;
    s.p_W[0] = 10.0 * k;
    s.p_W[1] = 20.0 * k;
    s.p_W[2] = 1000.0 + k;
    s.wind_W[0] = 1.5;
    s.wind_W[1] = -0.5;
    s.wind_W[2] = 2.0 + k;
  }
  return m;
}

/// A 4 x 2 RGB8 image: pixel (u, v) = (10 u + v, 100 + u, 200 + v).
inline skyobs::camera_image_t camera_image() {
  skyobs::camera_image_t m{};
  m.utime = 31'250;
  m.uav_id = 0;
  m.seq = 1;
  m.width = 4;
  m.height = 2;
  m.encoding = skyobs::camera_image_t::ENCODING_RGB8;
  m.step = 12;
  m.num_bytes = 24;
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 4; ++u) {
      m.data.push_back(static_cast<std::uint8_t>(10 * u + v));
      m.data.push_back(static_cast<std::uint8_t>(100 + u));
      m.data.push_back(static_cast<std::uint8_t>(200 + v));
    }
  }
  m.fx = 676.0;
  m.fy = 676.0;
  m.cx = 399.5;
  m.cy = 299.5;
  m.p_WC[0] = 5.0;
  m.p_WC[1] = 6.0;
  m.p_WC[2] = 150.0;
  m.q_WC[0] = 0.0;  // camera looking down: 180 deg about x
  m.q_WC[1] = 1.0;
  m.q_WC[2] = 0.0;
  m.q_WC[3] = 0.0;
  return m;
}

inline skyobs::mission_status_t mission_status() {
  skyobs::mission_status_t m{};
  m.utime = 900'000'000;
  m.mission = skyobs::mission_status_t::MISSION_CLOUD;
  m.phase = skyobs::mission_status_t::PHASE_MAPPING;
  m.iteration = 90;
  m.num_uavs = 3;
  m.energy_j = {200000.0, 190000.0, 210000.0};
  m.gp_sample_count = 1800;
  m.wind_rmse_W[0] = 0.5;
  m.wind_rmse_W[1] = 0.625;
  m.wind_rmse_W[2] = 1.0;
  m.keyframe_count = 0;
  m.slam_position_rmse = std::numeric_limits<double>::quiet_NaN();
  m.coverage_fraction = std::numeric_limits<double>::quiet_NaN();
  m.message =
      "updraft 3.5 m/s \xe2\x80\x93 UAV 2 r\xc3\xa9"
      "duit";  // UTF-8: en dash, e acute
  return m;
}

inline skyobs::error_model_prediction_t error_model_prediction() {
  skyobs::error_model_prediction_t m{};
  m.utime = 300'000'000;
  m.uav_id = 0;
  m.graph_id = 3;
  m.num_metrics = 2;
  m.num_pairs = 2;
  m.keyframe_k = {1, 1};
  m.keyframe_l = {2, 7};
  m.sigma = {1.5, 4.25};
  m.resistance = {{0.5, 0.0625}, {2.0, 0.25}};
  m.error_truth = {1.0, std::numeric_limits<double>::quiet_NaN()};
  return m;
}

}  // namespace samples
}  // namespace skyobs::msgs::testing
