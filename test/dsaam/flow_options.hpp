// SPDX-License-Identifier: MIT
// The option structs of outputs and inputs in one expression, for the tests' declarations.
#pragma once

#include <cstddef>

#include "dsaam/node.hpp"

namespace dsaam::test {

inline OutputOptions out_opts(Time start, FlowType type = FlowType::kPrediction) {
  OutputOptions o;
  o.start = start;
  o.type = type;
  return o;
}

inline InputOptions queue(std::size_t q) {
  InputOptions o;
  o.queue = q;
  return o;
}

}  // namespace dsaam::test
