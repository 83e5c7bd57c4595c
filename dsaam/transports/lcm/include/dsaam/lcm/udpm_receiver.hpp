// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dsaam::lcm {

/// [bytes] The receive buffer DSAAM's processes ask for when a udpm URL gives none
/// (LCM's `recv_buf_size`): a burst of a simulation running faster than real time
/// waits there while its process computes; the system's default (about 200 KiB) holds
/// a few hundred datagrams.
constexpr int kDefaultRecvBuf = 4 << 20;

/// Where an LCM `udpm://GROUP:PORT?opts` URL receives.
struct UdpmAddress {
  std::string group = "239.255.76.67";
  int port = 7667;
  int recv_buf = 0;  ///< [bytes] SO_RCVBUF, 0: the system's default
};

/// The receive address of `url`, or nothing if `url` is not a udpm URL (another LCM
/// provider: mpudpm, memq, file, tcpq).
/// @throws std::invalid_argument on a udpm URL whose port or recv_buf_size is not a number.
std::optional<UdpmAddress> parse_udpm_url(const std::string& url);

/// Receives LCM's udpm wire format on a multicast group in the calling thread, for the
/// channels it is given only. It replaces LCM's receive path (a read thread per process
/// that copies each datagram into a ring buffer and wakes the handling thread through a
/// pipe) by one socket read per datagram, and it attaches a classic BPF filter to the
/// socket so that the kernel drops the datagrams of other channels before they are
/// queued: on a group that carries every flow of a simulation, a process otherwise
/// receives, and pays a system call for, every datagram of every other process.
///
/// Senders are unchanged (lcm_publish), so lcm-spy, lcm-logger and any other LCM
/// process on the group still see every channel.
///
/// Wire format (LCM's lcm_udpm.c): a short message is one datagram
///   "LC02" magic, u32 sequence number, channel, NUL, payload;
/// a longer one (> 65499 bytes) is fragmented, each fragment
///   "LC03" magic, u32 sequence number, u32 message size, u32 fragment offset,
///   u16 fragment number, u16 fragment count, [fragment 0: channel, NUL], data.
/// All integers are big-endian.
class UdpmReceiver {
 public:
  /// (channel, payload, payload size) of one complete message.
  using Handler = std::function<void(const std::string&, const std::uint8_t*, std::size_t)>;

  /// Joins the group and filters for `channels` (exact names).
  /// @throws std::runtime_error if the socket cannot be opened, bound or joined.
  UdpmReceiver(const UdpmAddress& address, const std::vector<std::string>& channels);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  /// Hands every complete message that has arrived to `handler`, waiting up to
  /// `timeout_ms` [ms] for the first datagram if none is there. Reads at most
  /// `max_datagrams`, so that a flood cannot starve the caller.
  /// @return the number of datagrams read.
  int receive(std::chrono::microseconds timeout, const Handler& handler, int max_datagrams = 4096);
  int receive(int timeout_ms, const Handler& handler, int max_datagrams = 4096) {
    return receive(std::chrono::milliseconds(timeout_ms), handler, max_datagrams);
  }

  /// Takes one datagram as if read from the socket: `sender` identifies the sending
  /// socket (fragments are put together per sender). For tests and fuzzing.
  void feed(const std::uint8_t* d, std::size_t len, std::uint64_t sender, const Handler& handler);

  /// True if the kernel filters by channel (else every datagram is read, then ignored).
  bool kernel_filter() const { return kernel_filter_; }
  std::uint64_t datagrams() const { return datagrams_; }  ///< read from the socket
  std::uint64_t ignored() const { return ignored_; }      ///< read, of no channel given

 private:
  struct Partial {  // a fragmented message being put together
    std::uint32_t seq = 0;
    std::string channel;
    std::vector<std::uint8_t> data;
    std::vector<bool> have;
    std::size_t missing = 0;
  };
  struct Batch;  // recvmmsg's headers and buffers, allocated once
  int fd_ = -1;
  bool kernel_filter_ = false;
  std::vector<std::string> channels_;  // sorted
  std::unique_ptr<Batch> batch_;
  std::map<std::uint64_t, Partial> partial_;  // by sender address and port
  std::uint64_t datagrams_ = 0, ignored_ = 0;
};

}  // namespace dsaam::lcm
