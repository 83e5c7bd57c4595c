// SPDX-License-Identifier: MIT
#include "dsaam/executor.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "dsaam/error.hpp"

namespace dsaam {

Executor parse_executor(const std::string& name) {
  if (name == "threads") return Executor::kThreads;
  if (name == "single") return Executor::kSingle;
  throw std::invalid_argument("unknown executor '" + name + "' (expected threads or single)");
}

const char* to_string(Executor executor) {
  return executor == Executor::kThreads ? "threads" : "single";
}

void RunControl::fail(std::exception_ptr error) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!error_) error_ = error;
  }
  abort.store(true, std::memory_order_seq_cst);
  for (Node* n : nodes) n->signal().notify();
}

std::exception_ptr RunControl::error() const {
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

void wait_until_ready(Node& node, const WaitPolicy& wait, const std::atomic<bool>& abort) {
  Signal& sig = node.signal();
  const Pacer::Clock::time_point wake = node.wake_time();
  if (wake != Pacer::Clock::time_point::max()) {
    // A paced node: sleep on the signal (a message, buffer space or the abort may come
    // first) to shortly before the deadline, then spin to it (Pacer::sleep_until).
    while (!node.ready()) {
      if (abort.load(std::memory_order_acquire)) return;
      const auto left = wake - Pacer::Clock::now();
      if (left <= Pacer::kSpin) {
        cpu_relax();
        continue;
      }
      const std::uint32_t epoch = sig.prepare_wait();
      if (node.ready() || abort.load(std::memory_order_seq_cst)) {
        sig.cancel_wait();
        return;
      }
      sig.commit_wait_for(epoch, left - Pacer::kSpin);
    }
    return;
  }
  for (int spins = 0; !node.ready();) {
    if (abort.load(std::memory_order_acquire)) return;
    if (spins < wait.spin) {
      cpu_relax();
      ++spins;
      continue;
    }
    if (spins < wait.spin + wait.yield) {
      sched_yield();
      ++spins;
      continue;
    }
    const std::uint32_t epoch = sig.prepare_wait();
    if (node.ready() || abort.load(std::memory_order_seq_cst)) {
      sig.cancel_wait();
      return;
    }
    sig.commit_wait(epoch);
  }
}

void run_node(Node& node, const WaitPolicy& wait, const std::atomic<bool>& abort) {
  while (!abort.load(std::memory_order_acquire)) {
    const RunStatus st = node.run();
    if (st == RunStatus::kFinished) return;
    if (st == RunStatus::kOutputDue)
      throw TopologyError("node '" + node.name() +
                          "' has manual outputs (publish_manual): drive it with next()/send() "
                          "on a thread of yours after System::start()");
    wait_until_ready(node, wait, abort);
  }
}

bool Node::next(Time* t) {
  static const std::atomic<bool> never{false};
  const WaitPolicy wait = control_ ? control_->wait : WaitPolicy{};
  const std::atomic<bool>& abort = control_ ? control_->abort : never;
  if (!manual()) throw TopologyError("node '" + name_ + "': next() needs a manual output");
  try {
    for (;;) {
      if (abort.load(std::memory_order_acquire))
        throw NodeError("node '" + name_ + "': the simulation stopped (another node failed)");
      switch (run()) {
        case RunStatus::kFinished:
          return false;
        case RunStatus::kOutputDue:
          if (t) *t = outputs_[due_].next_t;
          return true;
        case RunStatus::kBlocked:
          wait_until_ready(*this, wait, abort);
          break;
      }
    }
  } catch (...) {
    if (control_) control_->fail(std::current_exception());  // the first error is kept
    throw;
  }
}

ThreadGroup::ThreadGroup(const std::vector<Node*>& nodes, RunControl& control,
                         const std::vector<int>& cpus)
    : control_(control) {
  threads_.reserve(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Node* node = nodes[i];
    threads_.emplace_back([this, node] {
      try {
        run_node(*node, control_.wait, control_.abort);
      } catch (...) {
        control_.fail(std::current_exception());
      }
    });
    if (!cpus.empty()) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(cpus[i % cpus.size()], &set);
      pthread_setaffinity_np(threads_.back().native_handle(), sizeof(set), &set);
    }
  }
}

ThreadGroup::~ThreadGroup() {
  if (threads_.empty()) return;
  control_.abort.store(true);
  for (Node* n : control_.nodes) n->signal().notify();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
}

void ThreadGroup::join() {
  for (auto& t : threads_) t.join();
  threads_.clear();
  if (auto e = control_.error()) std::rethrow_exception(e);
}

namespace {

void execute_single(const std::vector<Node*>& nodes) {
  std::size_t remaining = nodes.size();
  std::vector<bool> done(nodes.size(), false);
  while (remaining > 0) {
    bool progress = false;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (done[i]) continue;
      Node& n = *nodes[i];
      const std::uint64_t before = n.progress();
      const RunStatus st = n.run();
      if (st == RunStatus::kOutputDue)
        throw TopologyError("node '" + n.name() +
                            "' has manual outputs (publish_manual): it needs a thread of its "
                            "own (System::start with the threads executor)");
      if (st == RunStatus::kFinished) {
        done[i] = true;
        --remaining;
        progress = true;
      } else if (n.progress() != before) {
        progress = true;
      }
    }
    if (!progress) {
      // Paced nodes wait for the clock: sleep to the first of their deadlines.
      auto wake = Pacer::Clock::time_point::max();
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (!done[i]) wake = std::min(wake, nodes[i]->wake_time());
      if (wake != Pacer::Clock::time_point::max()) {
        Pacer::sleep_until(wake);
        continue;
      }
      std::string what = "DSAAM stalled (no node can progress; this is a bug):";
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (!done[i])
          what += "\n  node '" + nodes[i]->name() + "' waits for " + nodes[i]->blocked_on();
      throw std::logic_error(what);
    }
  }
}

void execute_threads(const std::vector<Node*>& nodes, const WaitPolicy& wait,
                     const std::vector<int>& cpus) {
  RunControl control;
  control.wait = wait;
  control.nodes = nodes;
  ThreadGroup group(nodes, control, cpus);
  group.join();
}

}  // namespace

void execute(const std::vector<Node*>& nodes, Executor executor, const WaitPolicy& wait,
             const std::vector<int>& cpus) {
  if (executor == Executor::kSingle)
    execute_single(nodes);
  else
    execute_threads(nodes, wait, cpus);
}

}  // namespace dsaam
