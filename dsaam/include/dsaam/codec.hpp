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
  /// Decodes `len` bytes; returns nullptr if they are not a valid encoding of the type.
  std::shared_ptr<const void> (*decode)(const std::uint8_t* data, std::size_t len);
};

namespace internal {

template <class T, class = void>
struct IsLcmType : std::false_type {};
template <class T>
struct IsLcmType<T, std::void_t<decltype(T::getHash()), decltype(T::getTypeName()),
                                decltype(std::declval<const T&>().getEncodedSize())>>
    : std::true_type {};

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
template <class T>
const Codec& codec_for() {
  static_assert(internal::IsLcmType<T>::value || std::is_trivially_copyable_v<T>,
                "DSAAM payloads are LCM types or trivially copyable");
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
      c.decode = [](const std::uint8_t* data, std::size_t len) -> std::shared_ptr<const void> {
        auto v = std::make_shared<T>();
        const int n = v->decode(data, 0, static_cast<int>(len));
        if (n < 0 || static_cast<std::size_t>(n) != len) return nullptr;
        return v;
      };
    } else {
      c.type_name = typeid(T).name();
      c.fingerprint = internal::fnv1a<T>(typeid(T).name());
      c.encode = [](const void* p, std::vector<std::uint8_t>& out) {
        if (!p) return;
        const auto* b = static_cast<const std::uint8_t*>(p);
        out.insert(out.end(), b, b + sizeof(T));
      };
      c.decode = [](const std::uint8_t* data, std::size_t len) -> std::shared_ptr<const void> {
        if (len != sizeof(T)) return nullptr;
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
