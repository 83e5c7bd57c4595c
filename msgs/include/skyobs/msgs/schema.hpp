// SPDX-License-Identifier: MIT
// The layout of an LCM type as data: what the generated skyobs/msgs/catalog.hpp is made of
// (msgs/gen_catalog.py writes it from `lcm-gen -d`). decode.hpp walks an encoded buffer
// along these tables before it lets LCM's generated decoder near it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace skyobs::msgs {

/// How a field is encoded (LCM 1.3 wire format: big-endian, no padding).
enum class Kind : std::uint8_t {
  kInt8,
  kInt16,
  kInt32,
  kInt64,
  kFloat,
  kDouble,
  kBoolean,  ///< one byte, 0 or 1
  kByte,
  kString,  ///< int32 length L >= 1, then L bytes ending with the only NUL
  kStruct,  ///< a nested type, encoded without its fingerprint
};

/// One array dimension: a fixed size, or the index (within its struct) of the earlier
/// scalar integer field that holds the size.
struct Dim {
  bool is_variable;
  std::int32_t value;
};

/// One field of a struct, in encoding order.
struct FieldSchema {
  const char* name;
  const char* type_name;  ///< as in the .lcm file, nested types as skyobs.name_t
  Kind kind;
  std::int32_t size;          ///< encoded size of one element, 0 for kStruct
  std::int32_t struct_index;  ///< index in catalog::kStructs for kStruct, else -1
  std::int32_t first_dim;     ///< dims are catalog::kDims[first_dim, first_dim + num_dims)
  std::int32_t num_dims;      ///< 0 for a scalar
  bool is_count;              ///< true if some array of the struct takes its size from it
};

/// One type: its fields are catalog::kFields[first_field, first_field + num_fields).
struct StructSchema {
  const char* name;
  std::int32_t first_field;
  std::int32_t num_fields;
  std::int64_t min_size;  ///< smallest encoding without fingerprint: all variable sizes 0
};

/// SchemaIndex<T>::value is the index of LCM type T in catalog::kStructs; the generated
/// catalog specialises it for every skyobs type, so other types do not compile.
template <class T>
struct SchemaIndex;

namespace detail {

/// Sets error to "path: reason" and returns false (for the generated check_fields).
inline bool fail(std::string& error, const std::string& path, const std::string& reason) {
  error = path + ": " + reason;
  return false;
}

/// Prefixes error with "path." and returns false (for the generated check_fields).
inline bool nest(std::string& error, const std::string& path) {
  error = path + "." + error;
  return false;
}

/// Length in bytes of the valid UTF-8 sequence starting at s[0], or 0 if none does (overlong
/// forms, surrogates and code points above U+10FFFF are invalid, as in RFC 3629).
inline std::size_t utf8_sequence_length(const unsigned char* s, std::size_t n) {
  const unsigned char c = s[0];
  if (c < 0x80) {
    return 1;
  }
  std::size_t len = 0;
  unsigned char lo = 0x80;
  unsigned char hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    lo = c == 0xE0 ? 0xA0 : 0x80;
    hi = c == 0xED ? 0x9F : 0xBF;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    lo = c == 0xF0 ? 0x90 : 0x80;
    hi = c == 0xF4 ? 0x8F : 0xBF;
  } else {
    return 0;
  }
  if (n < len || s[1] < lo || s[1] > hi) {
    return 0;
  }
  for (std::size_t k = 2; k < len; ++k) {
    if (s[k] < 0x80 || s[k] > 0xBF) {
      return 0;
    }
  }
  return len;
}

/// Why the n bytes at s cannot be the text of an LCM string ("" if they can): LCM strings
/// end at their first NUL, and Python's decoder reads them as UTF-8.
inline std::string text_problem(const unsigned char* s, std::size_t n) {
  for (std::size_t k = 0; k < n;) {
    if (s[k] == 0) {
      return "contains a NUL byte at index " + std::to_string(k);
    }
    const std::size_t len = utf8_sequence_length(s + k, n - k);
    if (len == 0) {
      return "is not valid UTF-8 at byte " + std::to_string(k);
    }
    k += len;
  }
  return {};
}

/// text_problem() for a std::string (for the generated check_fields).
inline std::string string_problem(const std::string& s) {
  return text_problem(reinterpret_cast<const unsigned char*>(s.data()), s.size());
}

}  // namespace detail
}  // namespace skyobs::msgs
