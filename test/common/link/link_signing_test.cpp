// SPDX-License-Identifier: MIT
// Signed links: a signed message verifies; one forged without the key, altered, moved to
// another channel, signed with another key, replayed or older than the last accepted is
// refused and counted by reason; key files are read strictly and refused when others may
// read them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "skyobs/link/link_signing.hpp"

namespace {

namespace fs = std::filesystem;
using skyobs::link::LinkKey;
using skyobs::link::LinkSigner;
using skyobs::link::LinkVerifier;
using skyobs::link::Verdict;
using ::testing::HasSubstr;

LinkKey key(std::uint8_t seed) {
  std::array<std::uint8_t, 32> b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(seed * 31 + i);
  return skyobs::link::make_link_key(b, "test key " + std::to_string(seed));
}

// A clock the test sets.
struct Clock {
  std::uint64_t now = 1'000'000;
  std::function<std::uint64_t()> fn() {
    return [this] { return now; };
  }
};

const std::vector<std::uint8_t> kPayload = {1, 2, 3, 4, 5, 6, 7, 8, 9};

Verdict check(LinkVerifier& v, const std::string& channel, const std::vector<std::uint8_t>& m,
              std::size_t* n = nullptr) {
  std::size_t size = 0;
  const Verdict r = v.verify(channel, m.data(), m.size(), &size);
  if (n != nullptr) *n = size;
  return r;
}

TEST(LinkSigningTest, SignedMessageVerifiesAndKeepsItsPayload) {
  Clock c;
  LinkSigner s(key(1), "firmware0", c.fn());
  LinkVerifier v(key(1));
  const auto m = s.sign("firmware0/state", kPayload.data(), kPayload.size());
  ASSERT_EQ(m.size(), kPayload.size() + skyobs::link::kTrailerSize);
  EXPECT_TRUE(std::equal(kPayload.begin(), kPayload.end(), m.begin()));  // plain tools decode it
  std::size_t n = 0;
  std::uint64_t from = 0;
  EXPECT_EQ(v.verify("firmware0/state", m.data(), m.size(), &n, &from), Verdict::kAccepted);
  EXPECT_EQ(n, kPayload.size());
  EXPECT_EQ(from, skyobs::link::sender_id("firmware0"));
}

TEST(LinkSigningTest, EveryForgeryIsRefusedByReasonAndCounted) {
  Clock c;
  LinkSigner s(key(1), "firmware0", c.fn());
  LinkVerifier v(key(1));
  const std::string ch = "firmware0/state";
  const auto good = s.sign(ch, kPayload.data(), kPayload.size());

  // Unsigned: the plain message, and anything shorter than a trailer.
  EXPECT_EQ(check(v, ch, kPayload), Verdict::kUnsigned);
  EXPECT_EQ(check(v, ch, std::vector<std::uint8_t>(good.begin(), good.begin() + 10)),
            Verdict::kUnsigned);
  // Every single byte altered, payload and trailer: refused (a byte of the magic makes it
  // unsigned, of the key id another key, anything else a bad tag).
  for (std::size_t i = 0; i < good.size(); ++i) {
    auto bad = good;
    bad[i] ^= 0x40;
    const Verdict r = check(v, ch, bad);
    EXPECT_NE(r, Verdict::kAccepted) << "byte " << i;
    if (i < kPayload.size() || i >= kPayload.size() + 8) {
      EXPECT_EQ(r, Verdict::kTampered) << "byte " << i;
    }
  }
  // The right message on another channel.
  EXPECT_EQ(check(v, "firmware1/state", good), Verdict::kTampered);
  // Signed with another key.
  LinkSigner other(key(2), "firmware0", c.fn());
  EXPECT_EQ(check(v, ch, other.sign(ch, kPayload.data(), kPayload.size())), Verdict::kWrongKey);
  // A forger without the key who keeps the key id: a tag of its own making.
  auto forged = good;
  forged[kPayload.size() + 16] ^= 1;  // a later timestamp, the old tag
  EXPECT_EQ(check(v, ch, forged), Verdict::kTampered);

  // The good one, once; then replayed.
  EXPECT_EQ(check(v, ch, good), Verdict::kAccepted);
  EXPECT_EQ(check(v, ch, good), Verdict::kReplayed);
  // Nothing was accepted before, so nothing refused moved the sender's timestamp.
  const auto& n = v.counts();
  EXPECT_EQ(n.at(Verdict::kAccepted), 1u);
  EXPECT_EQ(n.at(Verdict::kReplayed), 1u);
  EXPECT_EQ(n.at(Verdict::kWrongKey), 1u + 4u);  // the other key, and the key id's 4 bytes
  EXPECT_EQ(n.at(Verdict::kUnsigned), 2u + 4u);  // the plain, the short, the magic's 4 bytes
  EXPECT_EQ(n.at(Verdict::kTampered), good.size() - 8 + 1 + 1);
}

TEST(LinkSigningTest, TimestampsOnlyGoForwardPerSender) {
  Clock c;
  LinkSigner a(key(1), "firmware0", c.fn());
  LinkSigner b(key(1), "firmware1", c.fn());
  LinkVerifier v(key(1));
  const auto a1 = a.sign("x", kPayload.data(), kPayload.size());
  const auto a2 = a.sign("x", kPayload.data(), kPayload.size());  // same clock: +1 us
  const auto b1 = b.sign("x", kPayload.data(), kPayload.size());
  EXPECT_EQ(check(v, "x", a2), Verdict::kAccepted);
  EXPECT_EQ(check(v, "x", a1), Verdict::kReplayed);  // older than the last of its sender
  EXPECT_EQ(check(v, "x", b1), Verdict::kAccepted);  // another sender has its own
  c.now -= 500'000;                                  // a clock stepped back: still forward
  EXPECT_EQ(check(v, "x", a.sign("x", kPayload.data(), kPayload.size())), Verdict::kAccepted);
}

class LinkKeyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("skyobs_link_key_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text, mode_t mode) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    chmod(p.c_str(), mode);
    return p;
  }
  static std::string error_of(const std::string& path) {
    try {
      skyobs::link::load_link_key(path);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(loaded)";
  }
  fs::path dir_;
};

TEST_F(LinkKeyFileTest, ReadsAKeyAndRefusesBadOnesNamingWhy) {
  const std::string hex = "00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF";
  const LinkKey k = skyobs::link::load_link_key(write("good", hex + "\n", 0600));
  EXPECT_EQ(k.bytes[1], 0x11);
  EXPECT_EQ(k.bytes[31], 0xff);
  EXPECT_EQ(skyobs::link::load_link_key(write("ro", hex, 0400)).id, k.id);

  EXPECT_THAT(error_of(write("shared", hex, 0644)),
              HasSubstr("shared: mode 0644 lets its group or others read or write it"));
  EXPECT_THAT(error_of(write("group", hex, 0660)), HasSubstr("mode 0660"));
  EXPECT_THAT(error_of((dir_ / "missing").string()), HasSubstr("missing: No such file"));
  EXPECT_THAT(error_of(write("short", hex.substr(0, 62), 0600)),
              HasSubstr("expected 64 hexadecimal digits (32 bytes, e.g. `openssl rand -hex 32`), "
                        "found 62 characters"));
  EXPECT_THAT(error_of(write("nothex", "zz" + hex.substr(2), 0600)),
              HasSubstr("'z' is not a hexadecimal digit"));
  EXPECT_THAT(error_of(write("zeros", std::string(64, '0'), 0600)), HasSubstr("a key of zeros"));
}

TEST_F(LinkKeyFileTest, NewKeysAreRandomPrivateAndNeverOverwrite) {
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string();
  skyobs::link::write_new_link_key(a);
  skyobs::link::write_new_link_key(b);
  struct stat st {};
  ASSERT_EQ(stat(a.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_NE(skyobs::link::load_link_key(a).bytes, skyobs::link::load_link_key(b).bytes);
  EXPECT_THROW(skyobs::link::write_new_link_key(a), std::runtime_error);
}

}  // namespace
