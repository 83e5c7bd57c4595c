// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <vector>

namespace dsaam {

/// How a flow's payload type crosses a process boundary. In process, payloads are shared
/// pointers and the codec only names the type (both ends of a flow must agree); transports
/// such as LCM use encode/decode. Obtain one with `codec_for<T>()`.
struct Codec {
  std::string type_name;      ///< same on every process for the same type
  std::uint64_t fingerprint;  ///< changes whenever the encoding changes
  /// Appends the encoding of `*payload` to `out`; nothing for a null payload (a grant of an
  /// event flow, which no type encodes in zero bytes: LCM types hold their fingerprint).
  void (*encode)(const void* payload, std::vector<std::uint8_t>& out);
  /// Decodes `len` bytes; returns nullptr if they are not a valid encoding of the type,
  /// with the reason in `*error` when it is not null. Never allocates more than a fixed
  /// multiple of `len` (see codec_for).
  std::shared_ptr<const void> (*decode)(const std::uint8_t* data, std::size_t len,
                                        std::string* error);
};

namespace internal {

template <class T, class = void>
struct IsLcmType : std::false_type {};
template <class T>
struct IsLcmType<T, std::void_t<decltype(T::getHash()), decltype(T::getTypeName()),
                                decltype(std::declval<const T&>().getEncodedSize())>>
    : std::true_type {};

// The two ways an LCM type says how its bytes are decoded (see codec_for), found by
// argument-dependent lookup in the type's namespace.
template <class T, class = void>
struct HasBoundedDecode : std::false_type {};
template <class T>
struct HasBoundedDecode<
    T, std::void_t<decltype(dsaam_decode(static_cast<const T*>(nullptr),
                                         static_cast<const std::uint8_t*>(nullptr), std::size_t{},
                                         std::declval<std::string&>()))>> : std::true_type {};
template <class T, class = void>
struct IsFixedSize : std::false_type {};
template <class T>
struct IsFixedSize<T, std::void_t<decltype(dsaam_fixed_size(static_cast<const T*>(nullptr)))>>
    : std::bool_constant<dsaam_fixed_size(static_cast<const T*>(nullptr))> {};

template <class T>
std::uint64_t fnv1a(const char* s) {
  std::uint64_t h = 14695981039346656037ull;
  for (; *s; ++s) h = (h ^ static_cast<unsigned char>(*s)) * 1099511628211ull;
  return h ^ sizeof(T);
}

}  // namespace internal

/// The codec of T: LCM types (lcm-gen output) use their LCM encoding and fingerprint, so
/// lcm-spy and lcm-logger decode them; trivially copyable types are copied byte for byte
/// (same-architecture hosts only; their fingerprint is a hash of the C++ type name and size).
///
/// Bytes from a network or a log are untrusted, and the decoders lcm-gen writes size a
/// variable-length array from its count before checking that the bytes hold it (a forged
/// count of 2^31 allocates gigabytes). So an LCM type's bytes are decoded by one of two
/// functions the type's namespace declares, found by argument-dependent lookup:
///  - `std::shared_ptr<const T> dsaam_decode(const T*, const std::uint8_t* data,
///    std::size_t len, std::string& error)`: checks every count against the bytes that
///    remain before anything is allocated, nullptr and the reason on bad bytes (the skyobs
///    message catalog's skyobs/msgs/decode.hpp declares it for every catalog type);
///  - `constexpr bool dsaam_fixed_size(const T*)` returning true, for a type without
///    strings or variable-length arrays: its bytes must then be exactly its size, which
///    LCM's decoder checks field by field.
/// A translation unit that makes a flow of an LCM type without either does not compile:
/// no two translation units can decode one type differently.
template <class T>
const Codec& codec_for() {
  static_assert(internal::IsLcmType<T>::value || std::is_trivially_copyable_v<T>,
                "DSAAM payloads are LCM types or trivially copyable");
  if constexpr (internal::IsLcmType<T>::value) {
    static_assert(internal::HasBoundedDecode<T>::value || internal::IsFixedSize<T>::value,
                  "this LCM type has no bounded decoder in scope: include the header that "
                  "declares its dsaam_decode (skyobs/msgs/decode.hpp for the message catalog) "
                  "or declare dsaam_fixed_size for it (see dsaam::codec_for)");
  }
  static const Codec codec = [] {
    Codec c;
    if constexpr (internal::IsLcmType<T>::value) {
      c.type_name = T::getTypeName();
      c.fingerprint = static_cast<std::uint64_t>(T::getHash());
      c.encode = [](const void* p, std::vector<std::uint8_t>& out) {
        if (!p) return;
        const T& v = *static_cast<const T*>(p);
        const std::size_t old = out.size();
        const int n = v.getEncodedSize();
        out.resize(old + static_cast<std::size_t>(n));
        v.encode(out.data() + old, 0, n);
      };
      c.decode = [](const std::uint8_t* data, std::size_t len,
                    std::string* error) -> std::shared_ptr<const void> {
        if constexpr (internal::HasBoundedDecode<T>::value) {
          std::string why;
          std::shared_ptr<const T> v = dsaam_decode(static_cast<const T*>(nullptr), data, len, why);
          if (!v && error) *error = std::move(why);
          return v;
        } else {
          static const std::size_t size = static_cast<std::size_t>(T().getEncodedSize());
          if (len != size) {
            if (error)
              *error = std::to_string(len) + " bytes where " + T::getTypeName() + " has " +
                       std::to_string(size);
            return nullptr;
          }
          auto v = std::make_shared<T>();
          const int n = v->decode(data, 0, static_cast<int>(len));
          if (n < 0 || static_cast<std::size_t>(n) != len) {
            if (error) *error = std::string("fingerprint is not ") + T::getTypeName() + "'s";
            return nullptr;
          }
          return v;
        }
      };
    } else {
      c.type_name = typeid(T).name();
      c.fingerprint = internal::fnv1a<T>(typeid(T).name());
      c.encode = [](const void* p, std::vector<std::uint8_t>& out) {
        if (!p) return;
        const auto* b = static_cast<const std::uint8_t*>(p);
        out.insert(out.end(), b, b + sizeof(T));
      };
      c.decode = [](const std::uint8_t* data, std::size_t len,
                    std::string* error) -> std::shared_ptr<const void> {
        if (len != sizeof(T)) {
          if (error)
            *error = std::to_string(len) + " bytes where the type has " + std::to_string(sizeof(T));
          return nullptr;
        }
        auto v = std::make_shared<T>();
        std::memcpy(static_cast<void*>(v.get()), data, sizeof(T));
        return v;
      };
    }
    return c;
  }();
  return codec;
}

}  // namespace dsaam
