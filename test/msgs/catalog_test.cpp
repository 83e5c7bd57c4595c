// SPDX-License-Identifier: MIT
// The catalog as a whole: every .lcm file is covered by the tests, and the files follow the
// message rules of docs/conventions.md (utime first, a unit in every field comment,
// num_* = counts).
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "msgs_test_support.hpp"
#include "skyobs/msgs/decode.hpp"

#ifndef SKYOBS_MSGS_SOURCE_DIR
#error "SKYOBS_MSGS_SOURCE_DIR must name the msgs/ source folder"
#endif

namespace {

namespace fs = std::filesystem;
using skyobs::msgs::catalog::kNumStructs;
using skyobs::msgs::testing::field_of;
using skyobs::msgs::testing::schema_of;

std::vector<fs::path> lcm_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(SKYOBS_MSGS_SOURCE_DIR)) {
    if (entry.path().extension() == ".lcm") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::set<std::string> covered_types() {
  std::set<std::string> names;
  skyobs::msgs::testing::for_each_type([&](auto t) { names.insert(decltype(t)::getTypeName()); });
  return names;
}

// True if the struct at index is a field of another struct (nested, not published alone).
bool is_nested(std::int32_t index) {
  for (std::int32_t s = 0; s < kNumStructs; ++s) {
    for (std::int32_t k = 0; k < schema_of(s).num_fields; ++k) {
      if (field_of(schema_of(s), k).struct_index == index) {
        return true;
      }
    }
  }
  return false;
}

TEST(MsgsCatalogTest, EveryLcmFileIsCovered) {
  const std::vector<fs::path> files = lcm_files();
  ASSERT_FALSE(files.empty()) << "no .lcm file in " << SKYOBS_MSGS_SOURCE_DIR;
  const std::set<std::string> covered = covered_types();
  std::set<std::string> in_catalog;
  for (std::int32_t s = 0; s < kNumStructs; ++s) {
    in_catalog.insert(schema_of(s).name);
  }
  std::set<std::string> on_disk;
  for (const fs::path& file : files) {
    const std::string type = file.stem().string();
    on_disk.insert(type);
    EXPECT_TRUE(covered.count(type) == 1)
        << "msgs/" << type << ".lcm is not covered by the msgs tests: add skyobs::" << type
        << " to CatalogTypes in test/msgs/msgs_test_support.hpp and pin its fingerprint in "
           "test/msgs/fingerprint_test.cpp";
    EXPECT_TRUE(in_catalog.count(type) == 1)
        << "msgs/" << type << ".lcm is not in the generated catalog.hpp: re-run CMake";
  }
  for (const std::string& type : covered) {
    EXPECT_TRUE(on_disk.count(type) == 1)
        << type << " is tested but msgs/" << type << ".lcm is gone: was a published type removed?";
  }
  EXPECT_EQ(static_cast<std::size_t>(kNumStructs), files.size());
}

TEST(MsgsCatalogTest, PublishedTypesStartWithUtime) {
  for (std::int32_t s = 0; s < kNumStructs; ++s) {
    if (is_nested(s)) {
      continue;  // a nested type carries no timestamp of its own (its parent does)
    }
    const auto& first = field_of(schema_of(s), 0);
    EXPECT_STREQ(first.name, "utime") << schema_of(s).name;
    EXPECT_STREQ(first.type_name, "int64_t") << schema_of(s).name;
  }
}

TEST(MsgsCatalogTest, NumPrefixMeansArrayCount) {
  for (std::int32_t s = 0; s < kNumStructs; ++s) {
    for (std::int32_t k = 0; k < schema_of(s).num_fields; ++k) {
      const auto& f = field_of(schema_of(s), k);
      const bool named_as_count = std::string(f.name).rfind("num_", 0) == 0;
      EXPECT_EQ(named_as_count, f.is_count)
          << schema_of(s).name << "." << f.name
          << (f.is_count ? " sizes an array but is not named num_*"
                         : " is named num_* but sizes no array: call it *_count");
    }
  }
}

// Each field's comment gives its unit (and frame): `// [m/s] [ENU] ...`, with
// [-] for ids, counts, flags and other dimensionless values.
TEST(MsgsCatalogTest, EveryFieldCommentGivesUnit) {
  for (const fs::path& file : lcm_files()) {
    std::ifstream in(file);
    ASSERT_TRUE(in) << file;
    std::string line;
    int number = 0;
    bool in_struct = false;
    while (std::getline(in, line)) {
      ++number;
      const std::size_t start = line.find_first_not_of(" \t");
      if (start == std::string::npos) {
        continue;
      }
      const std::string text = line.substr(start);
      if (text.rfind("{", 0) == 0) {
        in_struct = true;
        continue;
      }
      if (!in_struct || text.rfind("//", 0) == 0 || text.rfind("}", 0) == 0 ||
          text.rfind("const ", 0) == 0) {
        continue;
      }
      const std::size_t comment = text.find("//");
      ASSERT_NE(comment, std::string::npos)
          << file.filename().string() << ":" << number << ": field without a comment: " << text;
      const std::size_t unit = text.find_first_not_of(' ', comment + 2);
      EXPECT_TRUE(unit != std::string::npos && text[unit] == '[')
          << file.filename().string() << ":" << number
          << ": the comment must start with the unit in brackets, [-] if none: " << text;
    }
  }
}

TEST(MsgsCatalogTest, HistogramArraysHaveNumHistBins) {
  const skyobs::covisibility_edge_t e{};
  constexpr std::size_t kBins = skyobs::covisibility_edge_t::NUM_HIST_BINS;
  EXPECT_EQ(sizeof e.parallax_hist / sizeof e.parallax_hist[0], kBins);
  EXPECT_EQ(sizeof e.distance_hist / sizeof e.distance_hist[0], kBins);
  EXPECT_EQ(sizeof e.observations_hist / sizeof e.observations_hist[0], kBins);
  EXPECT_EQ(sizeof e.saliency_hist / sizeof e.saliency_hist[0], kBins);
}

}  // namespace
