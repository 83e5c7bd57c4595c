// SPDX-License-Identifier: MIT
#include "dsaam/tap.hpp"

namespace dsaam {

Tap::Tap(TapCallback callback) : callback_(std::move(callback)), thread_([this] { loop(); }) {}

Tap::~Tap() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void Tap::push(const std::string* flow, const Message& m) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.emplace_back(flow, m);
  }
  cv_.notify_one();
}

void Tap::loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return done_ || !queue_.empty(); });
    if (queue_.empty()) return;  // done and drained
    auto item = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    try {
      if (!error_) callback_(*item.first, item.second);
    } catch (...) {
      error_ = std::current_exception();
    }
    lock.lock();
    ++delivered_;
  }
}

void Tap::finish() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
}

std::size_t Tap::delivered() const {
  std::lock_guard<std::mutex> lock(mu_);
  return delivered_;
}

}  // namespace dsaam
