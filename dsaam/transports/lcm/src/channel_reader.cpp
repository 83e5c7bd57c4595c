// SPDX-License-Identifier: MIT
#include "dsaam/lcm/channel_reader.hpp"

#include <lcm/lcm.h>

#include <stdexcept>
#include <vector>

namespace dsaam::lcm {

std::string with_recv_buf(std::string url) {
  if (url.find("recv_buf_size") != std::string::npos || url.rfind("udpm://", 0) != 0) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") +
         "recv_buf_size=" + std::to_string(kDefaultRecvBuf);
}

ChannelReader::ChannelReader(const std::string& url, void* lcm,
                             std::map<std::string, Handler> routes)
    : lcm_(lcm), routes_(std::move(routes)) {
  if (const auto udpm = parse_udpm_url(with_recv_buf(url))) {
    std::vector<std::string> channels;
    for (const auto& [channel, handler] : routes_) channels.push_back(channel);
    udpm_ = std::make_unique<UdpmReceiver>(*udpm, channels);
    return;
  }
  // LCM channel names are regular expressions: escape the channel names.
  auto exact = [](const std::string& name) {
    std::string r;
    for (char c : name) {
      if (std::string(".[]{}()\\*+?^$|").find(c) != std::string::npos) r += '\\';
      r += c;
    }
    return r;
  };
  for (auto& [channel, handler] : routes_) {
    lcm_subscription_t* sub = lcm_subscribe(
        static_cast<lcm_t*>(lcm_), exact(channel).c_str(),
        [](const lcm_recv_buf_t* rb, const char*, void* u) {
          (*static_cast<Handler*>(u))(static_cast<const std::uint8_t*>(rb->data), rb->data_size);
        },
        &handler);
    if (!sub) throw std::runtime_error("cannot subscribe to LCM channel '" + channel + "'");
    lcm_subscription_set_queue_capacity(sub, 0);  // unbounded: the credits bound it
  }
}

ChannelReader::~ChannelReader() = default;

void ChannelReader::receive(std::chrono::microseconds timeout) {
  if (udpm_) {
    udpm_->receive(timeout,
                   [this](const std::string& channel, const std::uint8_t* d, std::size_t n) {
                     const auto it = routes_.find(channel);
                     if (it != routes_.end()) it->second(d, n);
                   });
    return;
  }
  auto* lcm = static_cast<lcm_t*>(lcm_);
  const int timeout_ms =
      static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(timeout).count());
  if (lcm_handle_timeout(lcm, timeout_ms) <= 0) return;
  ++datagrams_;
  // Drain what else is there, without blocking.
  for (int i = 0; i < 10000 && lcm_handle_timeout(lcm, 0) > 0; ++i) ++datagrams_;
}

std::uint64_t ChannelReader::datagrams() const {
  return udpm_ ? udpm_->datagrams() : datagrams_;
}

}  // namespace dsaam::lcm
