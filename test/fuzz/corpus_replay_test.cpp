// SPDX-License-Identifier: MIT
// Replays a fuzz target's corpus (test/fuzz/corpus/NAME: the inputs its fuzzing kept,
// each a path it found) through the target, as the test suite's `fuzz` label: what
// fuzzing once covered stays covered, under the sanitizers too, without a fuzzing compiler.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

TEST(SKYOBS_FUZZ_SUITE, EveryInputOfTheCorpusRunsThroughTheTarget) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (const auto& e : fs::directory_iterator(SKYOBS_FUZZ_CORPUS))
    if (e.is_regular_file()) inputs.push_back(e.path());
  std::sort(inputs.begin(), inputs.end());
  ASSERT_GE(inputs.size(), 2u) << "no corpus in " << SKYOBS_FUZZ_CORPUS;
  for (const fs::path& p : inputs) {
    std::ifstream in(p, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    SCOPED_TRACE(p.filename().string());
    EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0);
  }
}
