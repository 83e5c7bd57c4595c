// SPDX-License-Identifier: MIT
// Counts global operator new calls while counting is on, for the no-allocation tests of
// the firmware's event path (docs/conventions.md "Errors"). allocation_counter.cpp
// replaces the global operators: link it into a test executable once, never with ASan.
#pragma once

#include <atomic>

namespace skyobs::firmware::test {

extern std::atomic<bool> g_counting;
extern std::atomic<long> g_allocations;

}  // namespace skyobs::firmware::test
