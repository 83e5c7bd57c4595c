// SPDX-License-Identifier: MIT
#include "dsaam/lcm/udpm_receiver.hpp"

#include <arpa/inet.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace dsaam::lcm {
namespace {

constexpr std::uint32_t kShortMagic = 0x4c433032;     // "LC02"
constexpr std::uint32_t kFragmentMagic = 0x4c433033;  // "LC03"
constexpr std::size_t kShortHeader = 8;               // magic, sequence number
constexpr std::size_t kFragmentHeader = 20;
constexpr std::size_t kUdpHeader = 8;  // a UDP socket's filter sees the UDP header first
constexpr std::size_t kMaxDatagram = 65536;
constexpr std::size_t kBatch = 32;  // datagrams per recvmmsg
constexpr std::size_t kMaxChannel = 256;
constexpr std::size_t kMaxMessage = 64u << 20;  // [bytes] larger fragmented sizes are bogus
constexpr std::size_t kMaxFilterChannel = 400;  // [bytes] longer names: no kernel filter

std::uint32_t be32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 |
         std::uint32_t{p[3]};
}
std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] << 8 | p[1]);
}

int parse_int(const std::string& s, const std::string& what, const std::string& url) {
  std::size_t used = 0;
  int v = -1;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
  }
  if (used != s.size() || v < 0)
    throw std::invalid_argument("LCM URL '" + url + "': " + what + " '" + s +
                                "' is not a non-negative integer");
  return v;
}

// A classic BPF program that accepts a datagram iff it is an LCM fragment (the channel is
// in the first fragment only), or a short message of one of `channels` (NUL included).
// Channels are tried shortest first: a load beyond the datagram's end rejects it, and a
// datagram long enough for channel c is long enough for every shorter one.
std::vector<sock_filter> channel_filter(std::vector<std::string> channels) {
  std::sort(channels.begin(), channels.end(),
            [](const std::string& a, const std::string& b) { return a.size() < b.size(); });
  auto stmt = [](std::uint16_t code, std::uint32_t k) { return sock_filter{code, 0, 0, k}; };
  auto jeq = [](std::uint32_t k, std::uint8_t jt, std::uint8_t jf) {
    return sock_filter{BPF_JMP | BPF_JEQ | BPF_K, jt, jf, k};
  };
  const sock_filter accept = stmt(BPF_RET | BPF_K, 0xffffffffu);
  const sock_filter reject = stmt(BPF_RET | BPF_K, 0);
  std::vector<sock_filter> p = {
      stmt(BPF_LD | BPF_W | BPF_ABS, kUdpHeader),  // magic
      jeq(kFragmentMagic, 0, 1),
      accept,
      jeq(kShortMagic, 1, 0),
      reject,
  };
  for (const auto& c : channels) {
    std::string bytes = c;
    bytes.push_back('\0');
    // One block: load and compare 4, 2, then 1 bytes at a time; on a mismatch jump to the
    // next block (just past this block's accept).
    std::vector<std::pair<std::uint16_t, std::uint32_t>> loads;  // (size code, value)
    std::size_t at = 0;
    while (at < bytes.size()) {
      const std::size_t n = bytes.size() - at >= 4 ? 4 : bytes.size() - at >= 2 ? 2 : 1;
      std::uint32_t v = 0;
      for (std::size_t i = 0; i < n; ++i) v = v << 8 | static_cast<std::uint8_t>(bytes[at + i]);
      loads.push_back({static_cast<std::uint16_t>(n == 4 ? BPF_W : n == 2 ? BPF_H : BPF_B), v});
      at += n;
    }
    std::size_t offset = kUdpHeader + kShortHeader;
    for (std::size_t i = 0; i < loads.size(); ++i) {
      p.push_back(stmt(static_cast<std::uint16_t>(BPF_LD | loads[i].first | BPF_ABS),
                       static_cast<std::uint32_t>(offset)));
      // Instructions left in the block after this jump: 2 per later load, then accept.
      const auto to_next = static_cast<std::uint8_t>(2 * (loads.size() - 1 - i) + 1);
      p.push_back(jeq(loads[i].second, 0, to_next));
      offset += loads[i].first == BPF_W ? 4 : loads[i].first == BPF_H ? 2 : 1;
    }
    p.push_back(accept);
  }
  p.push_back(reject);
  return p;
}

}  // namespace

struct UdpmReceiver::Batch {
  std::vector<std::vector<std::uint8_t>> bufs =
      std::vector<std::vector<std::uint8_t>>(kBatch, std::vector<std::uint8_t>(kMaxDatagram));
  std::vector<mmsghdr> msgs = std::vector<mmsghdr>(kBatch);
  std::vector<iovec> iov = std::vector<iovec>(kBatch);
  std::vector<sockaddr_in> from = std::vector<sockaddr_in>(kBatch);
};

std::optional<UdpmAddress> parse_udpm_url(const std::string& url) {
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) return std::nullopt;
  UdpmAddress a;
  const std::size_t q = url.find('?');
  const std::string where =
      url.substr(scheme.size(), q == std::string::npos ? q : q - scheme.size());
  const std::size_t colon = where.find(':');
  if (!where.empty()) a.group = where.substr(0, colon);
  if (colon != std::string::npos) a.port = parse_int(where.substr(colon + 1), "port", url);
  if (a.port == 0 || a.port > 65535)
    throw std::invalid_argument("LCM URL '" + url + "': port " + std::to_string(a.port) +
                                " is not in [1, 65535]");
  if (q == std::string::npos) return a;
  std::size_t at = q + 1;
  while (at <= url.size()) {
    const std::size_t amp = std::min(url.find('&', at), url.size());
    const std::string kv = url.substr(at, amp - at);
    const std::size_t eq = kv.find('=');
    if (eq != std::string::npos && kv.substr(0, eq) == "recv_buf_size")
      a.recv_buf = parse_int(kv.substr(eq + 1), "recv_buf_size", url);
    at = amp + 1;
  }
  return a;
}

UdpmReceiver::UdpmReceiver(const UdpmAddress& address, const std::vector<std::string>& channels)
    : channels_(channels), batch_(std::make_unique<Batch>()) {
  std::sort(channels_.begin(), channels_.end());
  const std::string where = address.group + ":" + std::to_string(address.port);
  auto fail = [&](const std::string& what) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) close(fd_);
    throw std::runtime_error("LCM udpm receive on " + where + ": " + what + ": " + why);
  };
  in_addr group{};
  if (inet_aton(address.group.c_str(), &group) == 0) {
    errno = EINVAL;
    fail("'" + address.group + "' is not an IPv4 address");
  }
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket");
  // As LCM: every process on the host binds the same port, any address.
  const int one = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) fail("SO_REUSEADDR");
  if (address.recv_buf > 0) {
    // Beyond net.core.rmem_max only with CAP_NET_ADMIN; otherwise as large as allowed.
    if (setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &address.recv_buf, sizeof address.recv_buf) !=
        0)
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &address.recv_buf, sizeof address.recv_buf);
  }
  sockaddr_in bind_to{};
  bind_to.sin_family = AF_INET;
  bind_to.sin_addr.s_addr = htonl(INADDR_ANY);
  bind_to.sin_port = htons(static_cast<std::uint16_t>(address.port));
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&bind_to), sizeof bind_to) != 0) fail("bind");
  ip_mreq join{};
  join.imr_multiaddr = group;
  join.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &join, sizeof join) != 0)
    fail("joining the group");
  const bool filterable = std::all_of(channels_.begin(), channels_.end(), [](const std::string& c) {
    return c.size() <= kMaxFilterChannel;
  });
  if (filterable) {
    std::vector<sock_filter> program = channel_filter(channels_);
    sock_fprog prog{static_cast<unsigned short>(program.size()), program.data()};
    // Without the filter (an old kernel, too long a program) this is only slower.
    kernel_filter_ = program.size() <= BPF_MAXINSNS &&
                     setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog) == 0;
  }
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) close(fd_);
}

int UdpmReceiver::receive(std::chrono::microseconds timeout, const Handler& handler,
                          int max_datagrams) {
  auto& [bufs, msgs, iov, from] = *batch_;
  if (timeout.count() > 0) {
    // Called to wait: the caller has usually just drained the socket, so poll first
    // (one system call less per wait than trying to read first). To the microsecond: the
    // repair timers of a lossy link are fractions of a millisecond.
    pollfd p{fd_, POLLIN, 0};
    const timespec ts{static_cast<time_t>(timeout.count() / 1000000),
                      static_cast<long>(timeout.count() % 1000000) * 1000};
    if (ppoll(&p, 1, &ts, nullptr) <= 0) return 0;
  }
  int total = 0;
  while (total < max_datagrams) {
    for (std::size_t i = 0; i < kBatch; ++i) {
      iov[i] = {bufs[i].data(), bufs[i].size()};
      msgs[i] = {};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
      msgs[i].msg_hdr.msg_name = &from[i];
      msgs[i].msg_hdr.msg_namelen = sizeof(sockaddr_in);
    }
    const unsigned want =
        static_cast<unsigned>(std::min<int>(static_cast<int>(kBatch), max_datagrams - total));
    const int n = recvmmsg(fd_, msgs.data(), want, MSG_DONTWAIT, nullptr);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const std::uint64_t sender =
          std::uint64_t{ntohl(from[static_cast<std::size_t>(i)].sin_addr.s_addr)} << 16 |
          ntohs(from[static_cast<std::size_t>(i)].sin_port);
      feed(bufs[static_cast<std::size_t>(i)].data(), msgs[static_cast<std::size_t>(i)].msg_len,
           sender, handler);
    }
    datagrams_ += static_cast<std::uint64_t>(n);
    total += n;
    if (static_cast<unsigned>(n) < want) break;  // drained
  }
  return total;
}

void UdpmReceiver::feed(const std::uint8_t* d, std::size_t len, std::uint64_t sender,
                        const Handler& handler) {
  auto wanted = [&](const std::string& c) {
    return std::binary_search(channels_.begin(), channels_.end(), c);
  };
  // A channel: NUL-terminated, at most kMaxChannel bytes, starting at d[at].
  auto channel_at = [&](std::size_t at, std::size_t& end) -> bool {
    const std::size_t limit = std::min(len, at + kMaxChannel + 1);
    const void* nul = at < limit ? std::memchr(d + at, 0, limit - at) : nullptr;
    if (!nul) return false;
    end = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - d);
    return true;
  };
  if (len < kShortHeader) return void(++ignored_);
  const std::uint32_t magic = be32(d);
  if (magic == kShortMagic) {
    std::size_t end = 0;
    if (!channel_at(kShortHeader, end)) return void(++ignored_);
    const std::string channel(reinterpret_cast<const char*>(d + kShortHeader), end - kShortHeader);
    if (!wanted(channel)) return void(++ignored_);
    handler(channel, d + end + 1, len - end - 1);
    return;
  }
  if (magic != kFragmentMagic || len < kFragmentHeader) return void(++ignored_);
  const std::uint32_t seq = be32(d + 4);
  const std::size_t size = be32(d + 8), offset = be32(d + 12);
  const std::size_t number = be16(d + 16), count = be16(d + 18);
  std::size_t at = kFragmentHeader;
  Partial& p = partial_[sender];
  if (p.seq != seq || p.have.size() != count || p.data.size() != size) {
    // A new message from this sender: what was left of the previous one is lost (the
    // transport's retransmission repairs it, as for any lost datagram).
    if (count == 0 || number >= count || size == 0 || size > kMaxMessage) {
      partial_.erase(sender);
      return void(++ignored_);
    }
    p = Partial{};
    p.seq = seq;
    p.data.assign(size, 0);
    p.have.assign(count, false);
    p.missing = count;
  }
  if (number >= count) return void(++ignored_);
  if (number == 0) {
    std::size_t end = 0;
    if (!channel_at(at, end)) return void(++ignored_);
    p.channel.assign(reinterpret_cast<const char*>(d + at), end - at);
    at = end + 1;
    if (!wanted(p.channel)) {
      partial_.erase(sender);
      return void(++ignored_);
    }
  }
  const std::size_t n = len - at;
  if (offset > size || n > size - offset) {
    partial_.erase(sender);
    return void(++ignored_);
  }
  if (p.have[number]) return;  // a duplicate fragment
  std::memcpy(p.data.data() + offset, d + at, n);
  p.have[number] = true;
  if (--p.missing > 0) return;
  const Partial done = std::move(p);
  partial_.erase(sender);
  if (wanted(done.channel)) handler(done.channel, done.data.data(), done.data.size());
}

}  // namespace dsaam::lcm
