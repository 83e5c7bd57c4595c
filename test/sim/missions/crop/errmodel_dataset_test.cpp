// SPDX-License-Identifier: MIT
// The error model's dataset from crop missions (make_errmodel_dataset, `skyobs errmodel
// dataset`): runs over the areas in turn with overlap and radius drawn in the thesis' ranges,
// graphs readable by the error model and named by area, byte-identical when made again,
// resumed when made again in the same folder, bad options named.
#include "skyobs/sim/missions/errmodel_dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/model_io.hpp"

namespace skyobs::mission {
namespace {

namespace fs = std::filesystem;

std::string mission(const std::string& name) {
  return std::string(SKYOBS_LAUNCH_DIR) + "/missions/" + name;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ErrmodelDatasetOptions small(const fs::path& out) {
  ErrmodelDatasetOptions o;
  // Two areas whose SLAM initialises within the first seconds (crop_l_shape's does not
  // within 4 s: its first images see little texture).
  o.mission_files = {mission("crop_boustrophedon.yaml"), mission("crop_hammer.yaml")};
  o.runs = 2;
  o.seed = 5;
  o.max_duration_s = 3.0;
  o.snapshot_every = 3;
  o.out_dir = out.string();
  return o;
}

TEST(ErrmodelDatasetTest, RunParametersAreDrawnInTheThesisRangesFromTheSeedAndIndexOnly) {
  ErrmodelDatasetOptions o = small("/unused");
  o.mission_files = {mission("crop_boustrophedon.yaml"), mission("crop_hammer.yaml"),
                     mission("crop_ring.yaml")};
  std::set<double> overlaps;
  for (int k = 0; k < 30; ++k) {
    const ErrmodelDatasetRun r = errmodel_dataset_run_parameters(o, k);
    EXPECT_EQ(r.area, std::string(k % 3 == 0   ? "crop_boustrophedon"
                                  : k % 3 == 1 ? "crop_hammer"
                                               : "crop_ring"));
    EXPECT_GE(r.overlap, 0.3);
    EXPECT_LT(r.overlap, 0.9);
    EXPECT_GE(r.turn_radius, 35.0);
    EXPECT_LT(r.turn_radius, 50.0);
    overlaps.insert(r.overlap);
    // Independent of the number of runs: a dataset can be extended.
    ErrmodelDatasetOptions more = o;
    more.runs = 100;
    const ErrmodelDatasetRun again = errmodel_dataset_run_parameters(more, k);
    EXPECT_EQ(again.overlap, r.overlap);
    EXPECT_EQ(again.seed, r.seed);
  }
  EXPECT_EQ(overlaps.size(), 30u);
  ErrmodelDatasetOptions other = o;
  other.seed = 6;
  EXPECT_NE(errmodel_dataset_run_parameters(other, 0).overlap,
            errmodel_dataset_run_parameters(o, 0).overlap);
}

TEST(ErrmodelDatasetTest, MakesReadableGraphsByAreaRepeatsBitForBitAndResumes) {
  const fs::path a = fs::temp_directory_path() / "skyobs_errmodel_dataset_a";
  const fs::path b = fs::temp_directory_path() / "skyobs_errmodel_dataset_b";
  fs::remove_all(a);
  fs::remove_all(b);
  const std::vector<ErrmodelDatasetRun> runs = make_errmodel_dataset(small(a));
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].area, "crop_boustrophedon");
  EXPECT_EQ(runs[1].area, "crop_hammer");
  const std::vector<error_model::NamedSample> dataset = error_model::read_dataset(a.string());
  std::size_t listed = 0;
  for (const ErrmodelDatasetRun& r : runs) {
    EXPECT_FALSE(r.resumed);
    EXPECT_GE(r.graphs.size(), 2u) << r.area;
    EXPECT_GT(r.keyframes, 3);
    listed += r.graphs.size();
    for (const std::string& g : r.graphs) EXPECT_EQ(g.rfind(r.area + "_run", 0), 0u) << g;
  }
  ASSERT_EQ(dataset.size(), listed);  // DIR holds the graphs only (the index is in runs/)
  for (const error_model::NamedSample& s : dataset) {
    EXPECT_TRUE(s.mission == "crop_boustrophedon" || s.mission == "crop_hammer") << s.name;
    EXPECT_NO_THROW(error_model::validate(s.sample, error_model::EdgeFeatures::kSize)) << s.name;
    // The Hessian baseline rides along, a positive sigma for every pair.
    ASSERT_TRUE(s.sample.has_baseline()) << s.name;
    EXPECT_GT(s.sample.baseline_sigma(0, s.sample.num_keyframes() - 1), 0.0) << s.name;
  }
  EXPECT_TRUE(fs::exists(a / "runs" / "dataset.json"));

  // Both runs at once, into another folder: the same bytes as one after the other.
  ErrmodelDatasetOptions ob = small(b);
  ob.jobs = 2;
  const std::vector<ErrmodelDatasetRun> again = make_errmodel_dataset(ob);
  ASSERT_EQ(again.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_EQ(again[r].index, static_cast<int>(r));
    ASSERT_EQ(again[r].graphs, runs[r].graphs);
    for (const std::string& g : again[r].graphs) EXPECT_EQ(slurp(a / g), slurp(b / g)) << g;
  }
  EXPECT_EQ(slurp(a / "runs" / "dataset.json"), slurp(b / "runs" / "dataset.json"));

  // Made again in the same folder: nothing is flown again, nothing changes.
  const std::string index = slurp(a / "runs" / "dataset.json");
  const std::vector<ErrmodelDatasetRun> resumed = make_errmodel_dataset(small(a));
  for (const ErrmodelDatasetRun& r : resumed) EXPECT_TRUE(r.resumed) << r.index;
  EXPECT_EQ(slurp(a / "runs" / "dataset.json"), index);
  // A run whose record is gone is flown again, to the same bytes.
  const std::string first = slurp(a / runs[0].graphs[0]);
  fs::remove(a / "runs" / "run000" / "dataset_run.json");
  const std::vector<ErrmodelDatasetRun> redone = make_errmodel_dataset(small(a));
  EXPECT_FALSE(redone[0].resumed);
  EXPECT_TRUE(redone[1].resumed);
  EXPECT_EQ(slurp(a / runs[0].graphs[0]), first);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(ErrmodelDatasetTest, BadOptionsAreNamed) {
  auto message = [](const ErrmodelDatasetOptions& o) {
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  ErrmodelDatasetOptions o = small("/tmp/x");
  ErrmodelDatasetOptions bad = o;
  bad.runs = 0;
  EXPECT_NE(message(bad).find("runs = 0"), std::string::npos) << message(bad);
  bad = o;
  bad.overlap_max = 1.2;
  EXPECT_NE(message(bad).find("overlap range"), std::string::npos) << message(bad);
  bad = o;
  bad.jobs = 0;
  EXPECT_NE(message(bad).find("jobs = 0"), std::string::npos) << message(bad);
  bad = o;
  bad.mission_files.clear();
  EXPECT_NE(message(bad).find("no mission file"), std::string::npos) << message(bad);
  bad = o;
  bad.mission_files = {"/nonexistent/crop.yaml"};
  EXPECT_THROW(errmodel_dataset_run_parameters(bad, 0), std::invalid_argument);
}

// A run's mission file is read whole before anything flies; its `mission` key, which names
// the area of the graphs, is required.
TEST(ErrmodelDatasetTest, MissionFilesAreReadWholeAndNameTheirArea) {
  const fs::path dir = fs::temp_directory_path() / "skyobs_errmodel_dataset_files";
  fs::create_directories(dir);
  const fs::path unnamed = dir / "unnamed.yaml";
  std::ofstream(unnamed) << "area: [[0, 0], [400, 0], [400, 300]]\n";
  const fs::path typo = dir / "typo.yaml";
  std::ofstream(typo) << "mission: t\narea: [[0, 0], [400, 0], [400, 300]]\ngust: {w20: 1}\n";
  auto message = [](const std::string& file) {
    ErrmodelDatasetOptions o;
    o.mission_files = {file};
    try {
      errmodel_dataset_run_parameters(o, 0);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message(unnamed.string()),
            unnamed.string() + ": mission: missing key (the area's name, for the graphs)");
  EXPECT_NE(message(typo.string()).find(typo.string() + ": gust: unknown key"), std::string::npos)
      << message(typo.string());
  ErrmodelDatasetOptions o;
  o.mission_files = {mission("crop_ring.yaml")};
  EXPECT_EQ(errmodel_dataset_run_parameters(o, 0).area, "crop_ring");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skyobs::mission
