// SPDX-License-Identifier: MIT
#include "skyobs/link/link_signing.hpp"

#include <fcntl.h>
#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>
#include <openssl/sha.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "skyobs/math/seed.hpp"

namespace skyobs::link {

namespace {

constexpr std::uint8_t kMagic[4] = {'S', 'K', 'L', '1'};

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::uint64_t realtime_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

std::string mode_text(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

}  // namespace

// HMAC-SHA256 with one key: a context keyed once, duplicated per message.
class detail::Hmac {
 public:
  explicit Hmac(const LinkKey& key) {
    mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
    if (mac == nullptr) throw std::runtime_error("OpenSSL has no HMAC");
    keyed = EVP_MAC_CTX_new(mac);
    char digest[] = "SHA256";
    const OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                                 OSSL_PARAM_END};
    if (keyed == nullptr || EVP_MAC_init(keyed, key.bytes.data(), key.bytes.size(), params) != 1)
      throw std::runtime_error("OpenSSL: cannot key HMAC-SHA256");
  }
  ~Hmac() {
    EVP_MAC_CTX_free(keyed);
    EVP_MAC_free(mac);
  }
  Hmac(const Hmac&) = delete;
  Hmac& operator=(const Hmac&) = delete;
  // The tag of channel | 0 | data[0, n).
  std::array<std::uint8_t, kTagSize> tag(const std::string& channel, const std::uint8_t* data,
                                         std::size_t n) const {
    EVP_MAC_CTX* c = EVP_MAC_CTX_dup(keyed);
    std::uint8_t out[EVP_MAX_MD_SIZE];
    std::size_t len = 0;
    const std::uint8_t zero = 0;
    const bool ok = c != nullptr &&
                    EVP_MAC_update(c, reinterpret_cast<const unsigned char*>(channel.data()),
                                   channel.size()) == 1 &&
                    EVP_MAC_update(c, &zero, 1) == 1 && EVP_MAC_update(c, data, n) == 1 &&
                    EVP_MAC_final(c, out, &len, sizeof out) == 1 && len >= kTagSize;
    EVP_MAC_CTX_free(c);
    if (!ok) throw std::runtime_error("OpenSSL: HMAC-SHA256 failed");
    std::array<std::uint8_t, kTagSize> t{};
    std::memcpy(t.data(), out, kTagSize);
    return t;
  }

 private:
  EVP_MAC* mac = nullptr;
  EVP_MAC_CTX* keyed = nullptr;
};

LinkKey make_link_key(const std::array<std::uint8_t, 32>& bytes, const std::string& origin) {
  LinkKey k;
  k.bytes = bytes;
  k.path = origin;
  static const char kLabel[] = "skyobs link key id";
  std::vector<std::uint8_t> in(kLabel, kLabel + sizeof kLabel - 1);
  in.insert(in.end(), bytes.begin(), bytes.end());
  std::uint8_t h[SHA256_DIGEST_LENGTH];
  SHA256(in.data(), in.size(), h);
  k.id = get_u32(h);
  return k;
}

LinkKey load_link_key(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    throw std::invalid_argument("link key " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw std::invalid_argument("link key " + path + ": not a file");
  if ((st.st_mode & 077) != 0)
    throw std::invalid_argument("link key " + path + ": mode " + mode_text(st.st_mode) +
                                " lets its group or others read or write it; a key must be "
                                "its owner's only (chmod 600 " +
                                path + ")");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("link key " + path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  std::string text;
  for (char c : s.str())
    if (!std::isspace(static_cast<unsigned char>(c))) text += c;
  if (text.size() != 64)
    throw std::invalid_argument("link key " + path + ": expected 64 hexadecimal digits (32 " +
                                "bytes, e.g. `openssl rand -hex 32`), found " +
                                std::to_string(text.size()) + " characters");
  std::array<std::uint8_t, 32> bytes{};
  for (std::size_t i = 0; i < 32; ++i) {
    unsigned v = 0;
    for (std::size_t j = 0; j < 2; ++j) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[2 * i + j])));
      if (!std::isxdigit(static_cast<unsigned char>(c)))
        throw std::invalid_argument("link key " + path + ": '" + std::string(1, text[2 * i + j]) +
                                    "' is not a hexadecimal digit");
      v = v * 16 + static_cast<unsigned>(c <= '9' ? c - '0' : c - 'a' + 10);
    }
    bytes[i] = static_cast<std::uint8_t>(v);
  }
  bool zero = true;
  for (std::uint8_t b : bytes) zero = zero && b == 0;
  if (zero) throw std::invalid_argument("link key " + path + ": a key of zeros");
  return make_link_key(bytes, path);
}

void write_new_link_key(const std::string& path) {
  std::array<std::uint8_t, 32> bytes{};
  if (RAND_bytes(bytes.data(), static_cast<int>(bytes.size())) != 1)
    throw std::runtime_error("link key " + path + ": OpenSSL's RAND_bytes failed");
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw std::runtime_error("link key " + path + ": " + std::strerror(errno));
  std::string hex;
  for (std::uint8_t b : bytes) {
    char two[3];
    std::snprintf(two, sizeof two, "%02x", b);
    hex += two;
  }
  hex += "\n";
  const bool ok = ::write(fd, hex.data(), hex.size()) == static_cast<ssize_t>(hex.size());
  OPENSSL_cleanse(hex.data(), hex.size());
  if (::close(fd) != 0 || !ok) throw std::runtime_error("link key " + path + ": write failed");
}

std::uint64_t sender_id(const std::string& sender) {
  return math::fnv1a64(sender);
}

LinkSigner::LinkSigner(const LinkKey& key, const std::string& sender,
                       std::function<std::uint64_t()> clock)
    : mac_(std::make_unique<detail::Hmac>(key)),
      key_id_(key.id),
      sender_(sender_id(sender)),
      clock_(clock ? std::move(clock) : realtime_us) {}

LinkSigner::~LinkSigner() = default;

std::size_t plain_size(const std::uint8_t* data, std::size_t size) {
  if (size < kTrailerSize || std::memcmp(data + size - kTrailerSize, kMagic, 4) != 0) return size;
  return size - kTrailerSize;
}

std::vector<std::uint8_t> LinkSigner::sign(const std::string& channel, const std::uint8_t* payload,
                                           std::size_t size) {
  last_ = std::max(last_ + 1, clock_());
  std::vector<std::uint8_t> m(payload, payload + size);
  m.resize(size + kTrailerSize);
  std::uint8_t* t = m.data() + size;
  std::memcpy(t, kMagic, 4);
  put_u32(t + 4, key_id_);
  put_u64(t + 8, sender_);
  put_u64(t + 16, last_);
  const auto tag = mac_->tag(channel, m.data(), size + kTrailerSize - kTagSize);
  std::memcpy(t + 24, tag.data(), kTagSize);
  return m;
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kUnsigned:
      return "unsigned";
    case Verdict::kWrongKey:
      return "wrong_key";
    case Verdict::kTampered:
      return "tampered";
    case Verdict::kReplayed:
      return "replayed";
  }
  return "?";
}

LinkVerifier::LinkVerifier(const LinkKey& key)
    : mac_(std::make_unique<detail::Hmac>(key)), key_id_(key.id) {}

LinkVerifier::~LinkVerifier() = default;

Verdict LinkVerifier::verify(const std::string& channel, const std::uint8_t* data, std::size_t size,
                             std::size_t* payload_size, std::uint64_t* sender) {
  auto verdict = [this](Verdict v) {
    ++counts_[v];
    return v;
  };
  if (size < kTrailerSize) return verdict(Verdict::kUnsigned);
  const std::size_t n = size - kTrailerSize;
  const std::uint8_t* t = data + n;
  if (std::memcmp(t, kMagic, 4) != 0) return verdict(Verdict::kUnsigned);
  if (get_u32(t + 4) != key_id_) return verdict(Verdict::kWrongKey);
  const auto tag = mac_->tag(channel, data, size - kTagSize);
  if (CRYPTO_memcmp(tag.data(), t + 24, kTagSize) != 0) return verdict(Verdict::kTampered);
  const std::uint64_t from = get_u64(t + 8), stamp = get_u64(t + 16);
  const auto it = last_.find(from);
  if (it != last_.end() && stamp <= it->second) return verdict(Verdict::kReplayed);
  last_[from] = stamp;
  *payload_size = n;
  if (sender != nullptr) *sender = from;
  return verdict(Verdict::kAccepted);
}

std::vector<std::uint8_t> wire_bytes(LinkSigner* signer, const std::string& channel,
                                     std::vector<std::uint8_t> payload) {
  if (!signer) return payload;
  return signer->sign(channel, payload.data(), payload.size());
}

}  // namespace skyobs::link
