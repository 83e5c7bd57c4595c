// SPDX-License-Identifier: MIT
// Safe decoding and checked encoding of the skyobs LCM types.
//
// Why not call T::decode() directly on bytes from the network or a log: the C++ code that
// lcm-gen 1.3.1 generates trusts the counts it reads (checked on this Debian, and by
// test/msgs/decode_safety_test.cpp):
//   - a variable-length array is sized with std::vector::resize(num_x) before any check that
//     the bytes are there. A negative count throws std::length_error out of decode(); a huge
//     one (2^31 - 1) allocates and zero-fills gigabytes first, or throws std::bad_alloc.
//   - the primitive decoders of lcm_coretypes.h compute `int total_size = sizeof(T) * n`,
//     which wraps for large n: with num_x = 2^30 on an int16_t array (or 2^29 on a double
//     array) total_size is 0 or negative, the length check passes, and the loop reads
//     gigabytes past the end of the buffer (AddressSanitizer: heap-buffer-overflow).
//   - a string length <= 0 passes the `len > remaining` check and reaches
//     std::string::assign(p, len - 1): std::length_error out of decode().
//   - decode() returns the number of bytes it used and does not reject trailing bytes; it
//     keeps a string's bytes after an embedded NUL, which encode() then drops (strlen), so
//     getEncodedSize() and encode() disagree; it keeps a boolean byte of 7 as 7.
//   - decoding into a reused object leaves stale elements in an array whose new count is 0
//     (the resize is skipped); encode() reads num_x elements whatever the vector's size.
//   - lcm_coretypes.h accesses double fields through int64_t* casts (strict-aliasing UB):
//     GCC 12 -O2 then decodes fixed double arrays into a fresh local message as zeros.
//     msgs/CMakeLists.txt gives every user of skyobs::msgs -fno-strict-aliasing.
// So decode<T>() below first walks the buffer along the type's layout (the generated
// skyobs/msgs/catalog.hpp, written by msgs/gen_catalog.py from `lcm-gen -d`): it checks the
// fingerprint, every count against the bytes that remain (before anything is allocated),
// string lengths, terminators and UTF-8, booleans, and that the message ends exactly at the
// end of the buffer. Only a buffer that passes reaches LCM's decoder, into a fresh object.
// Every accepted buffer re-encodes to the same bytes, in C++ and in Python.
// encode<T>() checks that every num_* count matches its vectors, strings hold no NUL and are
// UTF-8, and booleans are 0 or 1, before LCM's encoder reads anything.
#pragma once

#include <array>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skyobs/msgs/catalog.hpp"
#include "skyobs/msgs/schema.hpp"

namespace skyobs::msgs {

/// The outcome of decode<T>(): a message, or an error naming the type, the field and what
/// was wrong with the bytes.
template <class T>
class Decoded {
 public:
  static Decoded success(T message) {
    Decoded d;
    d.message_.emplace(std::move(message));
    return d;
  }
  static Decoded failure(std::string error) {
    Decoded d;
    d.error_ = std::move(error);
    return d;
  }

  bool ok() const { return message_.has_value(); }
  explicit operator bool() const { return ok(); }

  /// The decoded message. @throws std::logic_error if !ok(), with the decode error.
  const T& value() const& { return checked(); }
  T& value() & { return const_cast<T&>(checked()); }
  T value() && { return std::move(const_cast<T&>(checked())); }

  /// Empty when ok().
  const std::string& error() const { return error_; }

 private:
  const T& checked() const {
    if (!message_) {
      throw std::logic_error("Decoded::value() on a failed decode: " + error_);
    }
    return *message_;
  }

  std::optional<T> message_;
  std::string error_;
};

namespace detail {

/// The signed big-endian integer of size 1, 2, 4 or 8 bytes at p.
inline std::int64_t read_integer(const std::uint8_t* p, std::int32_t size) {
  std::uint64_t v = 0;
  for (std::int32_t k = 0; k < size; ++k) {
    v = (v << 8) | p[k];
  }
  if (size < 8 && ((v >> (8 * size - 1)) & 1u) != 0) {
    v |= ~std::uint64_t{0} << (8 * size);  // sign extension
  }
  return static_cast<std::int64_t>(v);
}

inline bool is_integer(Kind k) {
  return k == Kind::kInt8 || k == Kind::kInt16 || k == Kind::kInt32 || k == Kind::kInt64;
}

/// A walk visitor that does nothing: what decode<T>() uses.
struct NoVisitor {
  void enter(const FieldSchema& /*field*/, std::int64_t /*index*/) {}
  void leave() {}
  void leaf(const FieldSchema& /*field*/, const std::uint8_t* /*bytes*/, std::size_t /*size*/) {}
};

/// Walks the encoding of one struct (without fingerprint) along catalog::kStructs, checking
/// every length before reading. Visitor gets enter(field, index) / leave() around each
/// nested struct (index -1 for a scalar field), and leaf(field, bytes, size) for every
/// primitive field (a whole array at once) and every string element (length included).
class Walker {
 public:
  Walker(const std::uint8_t* data, std::size_t size, std::size_t pos)
      : data_(data), size_(size), pos_(pos) {}

  template <class Visitor>
  bool walk(std::int32_t struct_index, Visitor& visitor) {
    const StructSchema& s = catalog::kStructs[struct_index];
    std::array<std::int64_t, catalog::kMaxFields> values{};  // scalar integers, for counts
    for (std::int32_t k = 0; k < s.num_fields; ++k) {
      const FieldSchema& f = catalog::kFields[s.first_field + k];
      const std::int64_t min_element =
          f.kind == Kind::kStruct ? catalog::kStructs[f.struct_index].min_size : f.size;
      // Number of elements, bounded at each step by what the rest of the buffer can hold,
      // so that it never overflows (each factor < 2^31, the bound < 2^31).
      std::int64_t count = 1;
      for (std::int32_t d = 0; d < f.num_dims; ++d) {
        const Dim& dim = catalog::kDims[f.first_dim + d];
        std::int64_t n = dim.value;
        if (dim.is_variable) {
          n = values[static_cast<std::size_t>(dim.value)];
          if (n < 0 || n > INT32_MAX) {
            return fail(f, std::string(catalog::kFields[s.first_field + dim.value].name) + " = " +
                               std::to_string(n) + " is not a count in [0, 2^31)");
          }
        }
        count *= n;
        if (!fits(count, min_element)) {
          return fail(f, dims_text(s, f, values) + " = " + std::to_string(count) +
                             " elements of at least " + std::to_string(min_element) +
                             " bytes do not fit in the " + std::to_string(size_ - pos_) +
                             " bytes left at offset " + std::to_string(pos_));
        }
      }
      if (!fits(count, min_element)) {
        return fail(f, "needs " + std::to_string(min_element) + " bytes at offset " +
                           std::to_string(pos_) + ", but only " + std::to_string(size_ - pos_) +
                           " remain");
      }
      bool ok = true;
      switch (f.kind) {
        case Kind::kStruct:
          for (std::int64_t e = 0; ok && e < count; ++e) {
            visitor.enter(f, f.num_dims == 0 ? -1 : e);
            ok = walk(f.struct_index, visitor);
            if (!ok) {
              where_ = std::string(f.name) + index_text(f, values, e) + "." + where_;
            }
            visitor.leave();
          }
          break;
        case Kind::kString:
          for (std::int64_t e = 0; ok && e < count; ++e) {
            ok = walk_string(f, values, e, visitor);
          }
          break;
        case Kind::kBoolean:
          for (std::int64_t e = 0; ok && e < count; ++e) {
            const std::uint8_t b = data_[pos_ + static_cast<std::size_t>(e)];
            if (b > 1) {
              ok = fail(f, "boolean" + index_text(f, values, e) + " is " + std::to_string(b) +
                               ", not 0 or 1");
            }
          }
          if (ok) {
            leaf(f, static_cast<std::size_t>(count), visitor);
          }
          break;
        default:
          if (f.num_dims == 0 && is_integer(f.kind)) {
            values[static_cast<std::size_t>(k)] = read_integer(data_ + pos_, f.size);
          }
          leaf(f, static_cast<std::size_t>(count * f.size), visitor);
          break;
      }
      if (!ok) {
        return false;
      }
    }
    return true;
  }

  std::size_t pos() const { return pos_; }
  /// Path of the field that failed, e.g. "samples[3].p_W".
  const std::string& where() const { return where_; }
  /// What was wrong with it.
  const std::string& reason() const { return reason_; }

 private:
  // True if count elements of at least min_element bytes fit in what remains.
  bool fits(std::int64_t count, std::int64_t min_element) const {
    return min_element == 0 || count <= static_cast<std::int64_t>(size_ - pos_) / min_element;
  }

  bool fail(const FieldSchema& f, std::string reason) {
    where_ = f.name;
    reason_ = std::move(reason);
    return false;
  }

  template <class Visitor>
  void leaf(const FieldSchema& f, std::size_t bytes, Visitor& visitor) {
    visitor.leaf(f, data_ + pos_, bytes);
    pos_ += bytes;
  }

  template <class Visitor>
  bool walk_string(const FieldSchema& f,
                   const std::array<std::int64_t, catalog::kMaxFields>& values, std::int64_t e,
                   Visitor& visitor) {
    const std::string what = "string" + index_text(f, values, e);
    const std::size_t left = size_ - pos_;
    if (left < 4) {
      return fail(f, what + " length needs 4 bytes at offset " + std::to_string(pos_) +
                         ", but only " + std::to_string(left) + " remain");
    }
    const std::int64_t len = read_integer(data_ + pos_, 4);
    if (len < 1) {
      return fail(f, what + " has length " + std::to_string(len) +
                         "; LCM counts the NUL terminator, so it is at least 1");
    }
    if (static_cast<std::uint64_t>(len) > left - 4) {
      return fail(f, what + " of " + std::to_string(len) + " bytes at offset " +
                         std::to_string(pos_ + 4) + " does not fit in the " +
                         std::to_string(left - 4) + " bytes left");
    }
    const std::uint8_t* text = data_ + pos_ + 4;
    const std::size_t n = static_cast<std::size_t>(len);
    if (text[n - 1] != 0) {
      return fail(f, what + " is not NUL-terminated");
    }
    if (const std::string problem = text_problem(text, n - 1); !problem.empty()) {
      return fail(f, what + " " + problem);
    }
    leaf(f, 4 + n, visitor);
    return true;
  }

  // "[num_pairs = 5][num_metrics = 3]" or "[3]": the dimensions of f, for error messages.
  static std::string dims_text(const StructSchema& s, const FieldSchema& f,
                               const std::array<std::int64_t, catalog::kMaxFields>& values) {
    std::string text;
    for (std::int32_t d = 0; d < f.num_dims; ++d) {
      const Dim& dim = catalog::kDims[f.first_dim + d];
      text += "[";
      if (dim.is_variable) {
        text += std::string(catalog::kFields[s.first_field + dim.value].name) + " = " +
                std::to_string(values[static_cast<std::size_t>(dim.value)]);
      } else {
        text += std::to_string(dim.value);
      }
      text += "]";
    }
    return text;
  }

  // "[i][j]" for the flat element index e of f, "" for a scalar.
  static std::string index_text(const FieldSchema& f,
                                const std::array<std::int64_t, catalog::kMaxFields>& values,
                                std::int64_t e) {
    std::string text;
    for (std::int32_t d = f.num_dims - 1; d >= 0; --d) {
      const Dim& dim = catalog::kDims[f.first_dim + d];
      const std::int64_t n =
          dim.is_variable ? values[static_cast<std::size_t>(dim.value)] : dim.value;
      text = "[" + std::to_string(n == 0 ? 0 : e % n) + "]" + text;
      e = n == 0 ? 0 : e / n;
    }
    return text;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_;
  std::string where_;
  std::string reason_;
};

/// Checks that buf[0, len) is exactly one canonical encoding of catalog::kStructs[index]
/// with fingerprint hash; "" if it is, else the reason, naming the type and the field.
template <class Visitor>
std::string validate_encoding(std::int32_t index, std::uint64_t hash, const void* buf,
                              std::size_t len, Visitor& visitor) {
  const std::string prefix =
      std::string("skyobs::msgs::decode<") + catalog::kStructs[index].name + ">: ";
  if (buf == nullptr && len > 0) {
    return prefix + "null buffer of " + std::to_string(len) + " bytes";
  }
  if (len > static_cast<std::size_t>(INT_MAX)) {
    return prefix + std::to_string(len) + " bytes is more than LCM's decoder takes (2^31 - 1)";
  }
  if (len < 8) {
    return prefix + "truncated: " + std::to_string(len) +
           " bytes, too short for the 8-byte fingerprint";
  }
  const auto* data = static_cast<const std::uint8_t*>(buf);
  const auto got = static_cast<std::uint64_t>(read_integer(data, 8));
  if (got != hash) {
    char text[96];
    std::snprintf(text, sizeof text, "fingerprint 0x%016llx is not 0x%016llx",
                  static_cast<unsigned long long>(got), static_cast<unsigned long long>(hash));
    return prefix + text + ": the bytes are another type, or another version of this one";
  }
  Walker walker(data, len, 8);
  if (!walker.walk(index, visitor)) {
    return prefix + "field " + walker.where() + ": " + walker.reason();
  }
  if (walker.pos() != len) {
    return prefix + std::to_string(len - walker.pos()) + " trailing bytes after the " +
           std::to_string(walker.pos()) + "-byte message";
  }
  return {};
}

[[noreturn]] inline void invariant_failure(const std::string& what) {
  std::fprintf(stderr, "skyobs::msgs internal error: %s\n", what.c_str());
  std::abort();
}

}  // namespace detail

/// Checks that buf[0, len) holds exactly one well-formed encoding of T, without decoding it.
/// @return "" if so, else an error naming T, the field and what is wrong with the bytes.
template <class T>
std::string validate(const void* buf, std::size_t len) {
  detail::NoVisitor visitor;
  return detail::validate_encoding(SchemaIndex<T>::value, static_cast<std::uint64_t>(T::getHash()),
                                   buf, len, visitor);
}

/// Decodes the len bytes at buf as one T: never reads outside them, never allocates more
/// than they justify, never throws for bad bytes. Rejected: wrong fingerprint, truncation,
/// a count that is negative or larger than the remaining bytes, a bad string, a boolean
/// other than 0 or 1, trailing bytes.
template <class T>
Decoded<T> decode(const void* buf, std::size_t len) {
  std::string error = validate<T>(buf, len);
  if (!error.empty()) {
    return Decoded<T>::failure(std::move(error));
  }
  T message{};
  int used = -1;
  try {
    used = message.decode(buf, 0, static_cast<int>(len));
  } catch (const std::exception& e) {  // std::bad_alloc only: the counts fit the buffer
    return Decoded<T>::failure(std::string("skyobs::msgs::decode<") + T::getTypeName() +
                               ">: LCM decode threw: " + e.what());
  }
  if (used != static_cast<int>(len)) {
    detail::invariant_failure(std::string("LCM decoded ") + std::to_string(used) + " bytes of " +
                              T::getTypeName() + " where the catalog walk took " +
                              std::to_string(len) + ": catalog.hpp out of step with lcm-gen");
  }
  return Decoded<T>::success(std::move(message));
}

/// decode<T>() of a whole byte vector.
template <class T>
Decoded<T> decode(const std::vector<std::uint8_t>& bytes) {
  return decode<T>(bytes.data(), bytes.size());
}

/// Why msg cannot be encoded: "" if it can, else "field: reason", e.g.
/// "turn_radius: has 4 elements but num_slices is 5". Allocates only on failure.
template <class T>
std::string check(const T& msg) {
  std::string error;
  detail::check_fields(msg, error);
  return error;
}

/// Encodes msg with its fingerprint, after check(msg).
/// @pre the encoding is shorter than 2 GiB (LCM's sizes are int).
/// @throws std::invalid_argument if check(msg) fails, with its message.
template <class T>
std::vector<std::uint8_t> encode(const T& msg) {
  if (std::string error = check(msg); !error.empty()) {
    throw std::invalid_argument(std::string("skyobs::msgs::encode<") + T::getTypeName() +
                                ">: " + error);
  }
  const int size = msg.getEncodedSize();
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  const int written = msg.encode(bytes.data(), 0, size);
  if (written != size) {
    detail::invariant_failure(std::string("LCM encoded ") + std::to_string(written) + " bytes of " +
                              T::getTypeName() + ", announced " + std::to_string(size));
  }
  return bytes;
}

}  // namespace skyobs::msgs

namespace skyobs {

/// DSAAM's decoder of a catalog type (found by argument-dependent lookup from
/// dsaam::codec_for, so that every flow, log and transport of these types decodes through
/// msgs::decode): the message, or nullptr and the reason naming the field.
template <class T, std::int32_t = msgs::SchemaIndex<T>::value>
std::shared_ptr<const T> dsaam_decode(const T* /*type*/, const std::uint8_t* data, std::size_t len,
                                      std::string& error) {
  msgs::Decoded<T> d = msgs::decode<T>(data, len);
  if (!d) {
    error = d.error();
    return nullptr;
  }
  return std::make_shared<const T>(std::move(d).value());
}

}  // namespace skyobs
