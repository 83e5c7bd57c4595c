// SPDX-License-Identifier: MIT
// The catalog as a GoogleTest type list, for the typed msgs tests.
#pragma once

#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "msgs_test_support.hpp"

namespace skyobs::msgs::testing {

template <class Tuple>
struct ToGtestTypes;
template <class... T>
struct ToGtestTypes<std::tuple<T...>> {
  using type = ::testing::Types<T...>;
};

/// Every catalog type, for TYPED_TEST_SUITE.
using AllTypes = ToGtestTypes<CatalogTypes>::type;

/// Names typed tests after the LCM type: MsgsRoundTripTest/control_plan_t.
struct TypeNames {
  template <class T>
  static std::string GetName(int /*index*/) {
    return T::getTypeName();
  }
};

}  // namespace skyobs::msgs::testing
