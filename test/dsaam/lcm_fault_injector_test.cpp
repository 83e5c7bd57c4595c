// SPDX-License-Identifier: MIT
// The LCM transport's fault injector: the fractions it is asked for, and nothing lost but drops.
#include "dsaam/lcm/fault_injector.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

TEST(FaultInjectorTest, InjectsTheRequestedFractionsAndLosesOnlyDrops) {
  dsaam::lcm::FaultOptions o;
  o.drop = 0.1;
  o.duplicate = 0.1;
  o.reorder = 0.1;
  o.seed = 3;
  std::vector<int> seen;
  dsaam::lcm::FaultInjector fi(o, [&](const std::string&, const std::vector<std::uint8_t>& d) {
    seen.push_back(d[0] | d[1] << 8);
  });
  const int n = 20000;
  for (int i = 0; i < n; ++i)
    fi.send("c", {static_cast<std::uint8_t>(i & 0xff), static_cast<std::uint8_t>(i >> 8)});
  fi.flush_due();
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  fi.flush_due();
  EXPECT_NEAR(static_cast<double>(fi.dropped()) / n, 0.1, 0.01);
  EXPECT_NEAR(static_cast<double>(fi.reordered()) / n, 0.09, 0.01);
  EXPECT_NEAR(static_cast<double>(fi.duplicated()) / n, 0.081, 0.01);
  EXPECT_EQ(seen.size(), n - fi.dropped() + fi.duplicated());
  int out_of_order = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) out_of_order += seen[i] < seen[i - 1];
  EXPECT_GT(out_of_order, 1000);
  o.drop = 1.5;
  EXPECT_THROW(
      dsaam::lcm::FaultInjector(o, [](const std::string&, const std::vector<std::uint8_t>&) {}),
      std::invalid_argument);
}

}  // namespace
