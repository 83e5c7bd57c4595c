// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "dsaam/lcm/udpm_receiver.hpp"

namespace dsaam::lcm {

/// `url` asking for DSAAM's receive buffer (kDefaultRecvBuf), unless it is not a udpm URL
/// or sets recv_buf_size itself.
std::string with_recv_buf(std::string url);

/// Reads a fixed set of LCM channels in the calling thread and hands each message to its
/// channel's handler, whatever the provider of the URL: on udpm, the group's socket itself
/// (UdpmReceiver: no LCM read thread, and the kernel drops other channels); on any other
/// provider, LCM subscriptions with unbounded queues, dispatched by lcm_handle.
class ChannelReader {
 public:
  using Handler = std::function<void(const std::uint8_t* data, std::size_t size)>;

  /// @param lcm the process' lcm_t (it reads for the non-udpm providers).
  /// @param routes channel (exact name) -> its handler.
  /// @throws std::runtime_error if the socket cannot be joined or a channel subscribed.
  ChannelReader(const std::string& url, void* lcm, std::map<std::string, Handler> routes);
  ~ChannelReader();
  ChannelReader(const ChannelReader&) = delete;
  ChannelReader& operator=(const ChannelReader&) = delete;

  /// Hands every message that has arrived to its handler, waiting up to `timeout_ms` [ms]
  /// for the first.
  void receive(std::chrono::microseconds timeout);
  /// Datagrams read from the network.
  std::uint64_t datagrams() const;

 private:
  void* lcm_;  // lcm_t*
  std::map<std::string, Handler> routes_;
  std::unique_ptr<UdpmReceiver> udpm_;  // udpm URLs; else LCM subscriptions of routes_
  std::uint64_t datagrams_ = 0;         // through LCM subscriptions
};

}  // namespace dsaam::lcm
