// SPDX-License-Identifier: MIT
#include "dsaam/executor.hpp"

#include <pthread.h>
#include <sched.h>

#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace dsaam {

Executor parse_executor(const std::string& name) {
  if (name == "threads") return Executor::kThreads;
  if (name == "single") return Executor::kSingle;
  throw std::invalid_argument("unknown executor '" + name + "' (expected threads or single)");
}

const char* to_string(Executor executor) {
  return executor == Executor::kThreads ? "threads" : "single";
}

void run_node(Node& node, const WaitPolicy& wait, const std::atomic<bool>& abort) {
  Signal& sig = node.signal();
  while (!abort.load(std::memory_order_acquire)) {
    if (node.run() == RunStatus::kFinished) return;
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
        break;
      }
      sig.commit_wait(epoch);
    }
  }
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
      const std::uint64_t before = n.consumed() + n.emitted();
      if (n.run() == RunStatus::kFinished) {
        done[i] = true;
        --remaining;
        progress = true;
      } else if (n.consumed() + n.emitted() != before) {
        progress = true;
      }
    }
    if (!progress) {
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
  std::atomic<bool> abort{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::vector<std::thread> threads;
  threads.reserve(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    threads.emplace_back([&, i] {
      try {
        run_node(*nodes[i], wait, abort);
      } catch (...) {
        {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
        abort.store(true, std::memory_order_seq_cst);
        for (Node* n : nodes) n->signal().notify();
      }
    });
    if (!cpus.empty()) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(cpus[i % cpus.size()], &set);
      pthread_setaffinity_np(threads.back().native_handle(), sizeof(set), &set);
    }
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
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
