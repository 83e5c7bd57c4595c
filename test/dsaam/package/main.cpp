// SPDX-License-Identifier: MIT
// Two nodes in a loop, as in thesis fig. 2.6, built against an installed DSAAM.
#include <dsaam/system.hpp>

#include <atomic>
#include <cstdio>

int main() {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  std::atomic<long> sum{0};  // both nodes' threads add to it
  a.publish<long>("a", [](dsaam::Time t, long& v) {
    v = t;
    return t + 1;
  });
  b.publish<long>("b", [](dsaam::Time t, long& v) {
    v = 10 * t;
    return t + 2;
  });
  a.subscribe<long>("b", [&](const long& v, dsaam::Time, dsaam::Time) { sum += v; });
  b.subscribe<long>("a", [&](const long& v, dsaam::Time, dsaam::Time) { sum += v; });
  dsaam::RunOptions o;
  o.stop = 10;
  const auto st = sys.run(o);
  std::printf("messages=%llu sum=%ld\n", static_cast<unsigned long long>(st.messages), sum.load());
  return 0;
}
