// SPDX-License-Identifier: MIT
#pragma once
// Signed links between a ground station and its vehicles, after MAVLink 2 message signing:
// every message carries an authenticator computed with a key both ends share, and a
// timestamp per sender that only goes forward, so that a forged, altered or replayed
// message is refused.
//
// A signed message is the plain LCM message followed by a trailer of kTrailerSize bytes
// (little endian), so that tools that do not verify (lcm-spy, lcm-logger) still decode it:
//
//   payload | "SKL1" | key id (u32) | sender id (u64) | timestamp (u64, us) | tag (16 bytes)
//
// - key id: the first 4 bytes of SHA-256("skyobs link key id" | key): tells a message of
//   another key apart from an altered one, and says nothing of the key;
// - sender id: hash_name-style FNV-1a of the sender's name (e.g. "firmware0");
// - timestamp: microseconds, strictly increasing per sender (MAVLink's rule): a receiver
//   refuses one not after the last it accepted from that sender;
// - tag: HMAC-SHA256(key, channel | 0 | payload | the trailer up to the tag), truncated to
//   128 bits. MAVLink 2 keeps 48 bits of a plain SHA-256 over key and message; an HMAC is
//   the construction made for a keyed authenticator, and 128 bits leaves a forger a chance
//   of 2^-128 per try while costing 10 bytes more per message than MAVLink's. The channel
//   is covered, so a message cannot be replayed onto another channel.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace skyobs::link {

namespace detail {
class Hmac;  // HMAC-SHA256 keyed once (OpenSSL)
}  // namespace detail

inline constexpr std::size_t kTagSize = 16;
inline constexpr std::size_t kTrailerSize = 4 + 4 + 8 + 8 + kTagSize;

/// A link key: 32 bytes.
struct LinkKey {
  std::array<std::uint8_t, 32> bytes{};
  std::uint32_t id = 0;  ///< key id, as the trailer carries it
  std::string path;      ///< where it was read from, for messages
};

/// Reads a key file: one line of 64 hexadecimal digits (`openssl rand -hex 32 > FILE`,
/// or `skyobs link-key FILE`). A file that its group or others may read or write is
/// refused, as ssh refuses such private keys. @throws std::invalid_argument naming the
/// file and what is wrong (missing, its mode, not 64 hex digits, all zeros).
LinkKey load_link_key(const std::string& path);
/// A key from its 32 bytes (tests, and the key generator).
LinkKey make_link_key(const std::array<std::uint8_t, 32>& bytes, const std::string& origin);
/// Writes a fresh random key (OpenSSL's RAND_bytes) to `path`, mode 0600, refusing to
/// overwrite a file. @throws std::runtime_error naming the file.
void write_new_link_key(const std::string& path);

/// FNV-1a of a sender's name: its id in the trailer.
std::uint64_t sender_id(const std::string& sender);

/// Signs the messages of one sender.
class LinkSigner {
 public:
  /// @param clock [us] the timestamp source (default: CLOCK_REALTIME); the signer keeps its
  ///        timestamps strictly increasing whatever it returns.
  LinkSigner(const LinkKey& key, const std::string& sender,
             std::function<std::uint64_t()> clock = {});
  ~LinkSigner();
  LinkSigner(const LinkSigner&) = delete;
  LinkSigner& operator=(const LinkSigner&) = delete;

  /// The signed message of `payload` on `channel`.
  std::vector<std::uint8_t> sign(const std::string& channel, const std::uint8_t* payload,
                                 std::size_t size);

 private:
  std::unique_ptr<detail::Hmac> mac_;
  std::uint32_t key_id_;
  std::uint64_t sender_;
  std::function<std::uint64_t()> clock_;
  std::uint64_t last_ = 0;
};

/// What goes on the wire for `payload` on `channel`: signed by `signer`, or `payload` itself
/// on a plain link (null signer).
std::vector<std::uint8_t> wire_bytes(LinkSigner* signer, const std::string& channel,
                                     std::vector<std::uint8_t> payload);

/// The size of the plain message at the start of `data`: `size` less the trailer when the
/// bytes end in one (its magic where a trailer would start), else `size`. For readers that
/// show a link's messages without verifying them.
std::size_t plain_size(const std::uint8_t* data, std::size_t size);

/// Why a message was refused, or that it was accepted.
enum class Verdict {
  kAccepted,
  kUnsigned,  ///< no trailer (too short, or no "SKL1" where the trailer starts)
  kWrongKey,  ///< signed with another key
  kTampered,  ///< the tag does not match: altered, or moved to another channel
  kReplayed,  ///< its timestamp is not after the last accepted from its sender
};
const char* to_string(Verdict v);

/// Verifies the messages of every sender on a link.
class LinkVerifier {
 public:
  explicit LinkVerifier(const LinkKey& key);
  ~LinkVerifier();
  LinkVerifier(const LinkVerifier&) = delete;
  LinkVerifier& operator=(const LinkVerifier&) = delete;

  /// Checks a signed message; when accepted, `*payload_size` is the size of the plain
  /// message at its start and `*sender` its sender id. Counts every verdict.
  Verdict verify(const std::string& channel, const std::uint8_t* data, std::size_t size,
                 std::size_t* payload_size, std::uint64_t* sender = nullptr);
  /// Messages per verdict so far.
  const std::map<Verdict, std::uint64_t>& counts() const { return counts_; }

 private:
  std::unique_ptr<detail::Hmac> mac_;
  std::uint32_t key_id_;
  std::map<std::uint64_t, std::uint64_t> last_;  // sender id -> last accepted timestamp
  std::map<Verdict, std::uint64_t> counts_;
};

}  // namespace skyobs::link
