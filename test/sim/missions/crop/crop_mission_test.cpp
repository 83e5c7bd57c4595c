// SPDX-License-Identifier: MIT
// The crop mission as a library call (run_crop_mission): a short flight over a launch area
// through the camera and gs/slam, its report, the error-model snapshots, and the same
// options giving the same keyframes, report and snapshots.
#include "skyobs/sim/missions/crop_mission.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/graph_sample.hpp"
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

CropMissionOptions short_flight(const fs::path& out) {
  CropMissionOptions o;
  o.config_path = mission("crop_boustrophedon.yaml");
  o.max_duration_s = 3.0;  // 97 images
  o.snapshot_every = 3;
  o.hessian_baseline_max_keyframes =
      5;  // the first snapshot (3 keyframes) has it, the last (6) not
  o.overlap = 0.7;
  o.turn_radius = 45.0;
  o.out_dir = out.string();
  return o;
}

TEST(CropMissionTest, AShortRunReportsSnapshotsAndRepeatsBitForBit) {
  const fs::path a_dir = fs::temp_directory_path() / "skyobs_crop_mission_test_a";
  const fs::path b_dir = fs::temp_directory_path() / "skyobs_crop_mission_test_b";
  fs::remove_all(a_dir);
  fs::remove_all(b_dir);
  const CropRunResult a = run_crop_mission(short_flight(a_dir));
  CropMissionOptions ob = short_flight(b_dir);
  ob.executor = dsaam::Executor::kSingle;  // another schedule, the same bits
  const CropRunResult b = run_crop_mission(ob);

  const nlohmann::json& r = a.report;
  EXPECT_EQ(r["mission"], "crop_boustrophedon");
  EXPECT_EQ(r["overlap"], 0.7);
  EXPECT_EQ(r["turn_radius_m"], 45.0);
  EXPECT_EQ(r["images"], 97);
  EXPECT_EQ(r["flight_duration_s"], 3.0);
  EXPECT_FALSE(r["flight_complete"].get<bool>());
  EXPECT_GE(r["keyframes"].get<int>(), 4);
  EXPECT_EQ(r["keyframes"].get<std::size_t>(), a.keyframes.size());
  EXPECT_EQ(r["covisibility_components"].get<int>(), 1);
  EXPECT_GT(r["map_points"].get<int>(), 500);
  EXPECT_EQ(r["loop_closures"], 0);
  EXPECT_EQ(r["lost_images"], 0);
  // 3 s at 15 m/s: some 40 m of keyframes, tracked to well under the 0.5 % target.
  EXPECT_NEAR(r["trajectory_length_m"].get<double>(), 40.0, 10.0);
  EXPECT_LT(r["ate_rmse_m"].get<double>(), 0.005 * r["trajectory_length_m"].get<double>());
  EXPECT_LT(r["rpe_trans_rmse_m"].get<double>(), 0.5);
  EXPECT_GT(r["sim3_scale"].get<double>(), 50.0);
  EXPECT_GT(r["frames_per_second"].get<double>(), 0.0);
  EXPECT_EQ(r["keyframe_messages"].get<int>(), r["keyframes_made"].get<int>() - 1);
  EXPECT_GT(a.timing["slam_track_s"].get<double>(), 0.0);
  EXPECT_TRUE(a.timing.contains("load_average_end"));
  // The stages' CPU times: those the run went through are counted, and together they are
  // the SLAM's CPU time (the rest of a track() call, the image checks, is next to nothing).
  const auto& stages = a.timing["slam_stages_cpu_s"];
  for (const char* stage : {"extraction", "initialisation", "tracking", "local_mapping"}) {
    EXPECT_GT(stages[stage].get<double>(), 0.0) << stage;
  }
  EXPECT_EQ(stages["loop_correction"].get<double>(), 0.0);  // no loop closed
  EXPECT_LE(stages["total"].get<double>(), a.timing["slam_track_cpu_s"].get<double>());
  EXPECT_GT(stages["total"].get<double>(), 0.9 * a.timing["slam_track_cpu_s"].get<double>());
  // Its parts: within their stages, and the run went through each.
  const auto& parts = stages["parts"];
  EXPECT_GT(parts["tracking_pose_optimisation"].get<double>(), 0.0);
  EXPECT_GT(parts["tracking_local_map_search"].get<double>(), 0.0);
  EXPECT_LE(parts["tracking_pose_optimisation"].get<double>() +
                parts["tracking_local_map_search"].get<double>(),
            stages["tracking"].get<double>());
  EXPECT_GT(parts["local_mapping_bundle_adjustment"].get<double>(), 0.0);
  EXPECT_LE(parts["local_mapping_bundle_adjustment"].get<double>(),
            stages["local_mapping"].get<double>());
  EXPECT_EQ(parts["loop_correction_global_ba_thread"].get<double>(), 0.0);  // no loop, no global BA
  EXPECT_EQ(a.timing["slam_global_ba_thread_cpu_s"].get<double>(), 0.0);
  // One window per graph published, the last one at the last image.
  const auto& windows = a.timing["slam_stage_windows"];
  ASSERT_TRUE(windows.is_array());
  ASSERT_FALSE(windows.empty());
  EXPECT_EQ(windows.back()["images"], r["images"]);
  EXPECT_EQ(windows.back()["keyframes"], r["keyframes"]);
  // Every tracked image searched a local map of at least one keyframe and its points.
  const auto& final_window = windows.back();
  EXPECT_GT(final_window["local_map_frames"].get<long>(), 0);
  EXPECT_GE(final_window["local_map_keyframes_sum"].get<long>(),
            final_window["local_map_frames"].get<long>());
  EXPECT_GT(final_window["local_map_points_sum"].get<long>(),
            100 * final_window["local_map_frames"].get<long>());

  // Same options, same simulation: keyframe poses bit for bit, the report but its one
  // wall-time figure, and the snapshot files byte for byte.
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (std::size_t k = 0; k < a.keyframes.size(); ++k) {
    EXPECT_EQ(a.keyframes[k].utime, b.keyframes[k].utime);
    EXPECT_TRUE(a.keyframes[k].X_MC.matrix() == b.keyframes[k].X_MC.matrix()) << "keyframe " << k;
  }
  nlohmann::json ra = a.report, rb = b.report;
  ra.erase("frames_per_second");
  rb.erase("frames_per_second");
  EXPECT_EQ(ra.dump(), rb.dump());
  EXPECT_EQ(a.graph.dump(), b.graph.dump());

  // Snapshots: every 3 keyframes made and at the end, readable by the error model.
  ASSERT_GE(a.snapshots.size(), 2u);
  EXPECT_LE(a.snapshots.front().keyframes, 5);  // one snapshot on each side of the baseline's limit
  EXPECT_GT(a.snapshots.back().keyframes, 5);
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  ASSERT_EQ(r["snapshots"].size(), a.snapshots.size());
  for (std::size_t s = 0; s < a.snapshots.size(); ++s) {
    const CropSnapshot& snap = a.snapshots[s];
    EXPECT_EQ(fs::path(snap.path).parent_path(), a_dir / "snapshots");
    EXPECT_EQ(slurp(snap.path), slurp(b.snapshots[s].path)) << snap.path;
    const error_model::NamedSample read = error_model::read_graph(snap.path);
    EXPECT_EQ(read.mission, "crop_boustrophedon");
    EXPECT_EQ(read.sample.num_keyframes(), snap.keyframes);
    EXPECT_EQ(static_cast<int>(read.sample.edges.size()), snap.edges);
    EXPECT_EQ(snap.dropped_edges, 0);
    EXPECT_EQ(snap.dropped_keyframes, 0);  // the map's graph stays in one piece
    EXPECT_NO_THROW(error_model::validate(read.sample, error_model::EdgeFeatures::kSize));
    // The Hessian baseline up to 5 keyframes; above, none, and the snapshot says why.
    const bool small = snap.keyframes <= 5;
    EXPECT_EQ(snap.baseline, small) << snap.path;
    EXPECT_EQ(read.sample.has_baseline(), small) << snap.path;
    if (!small) {
      EXPECT_NE(snap.baseline_message.find(std::to_string(snap.keyframes) +
                                           " keyframes, more than the 5"),
                std::string::npos)
          << snap.baseline_message;
    }
    // The estimate is aligned on W: metres, within a few decimetres of the truth here.
    for (int k = 0; k < read.sample.num_keyframes(); ++k) {
      EXPECT_LT((read.sample.p_WK_estimate[k] - read.sample.p_WK_truth[k]).norm(), 0.5)
          << snap.path << " " << k;
    }
  }
  const error_model::NamedSample last = error_model::read_graph(a.snapshots.back().path);
  EXPECT_EQ(last.sample.num_keyframes(), r["keyframes"].get<int>());

  // The outputs on disk: TUM trajectories with one line per keyframe.
  write_crop_outputs(a_dir.string(), a);
  for (const char* name : {"keyframes_slam.tum", "keyframes_truth.tum", "keyframes_aligned.tum"}) {
    std::ifstream in(a_dir / name);
    int lines = 0;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ss(line);
      int fields = 0;
      double v = 0;
      while (ss >> v) ++fields;
      EXPECT_EQ(fields, 8) << name << ": " << line;
      ++lines;
    }
    EXPECT_EQ(lines, r["keyframes"].get<int>()) << name;
  }
  EXPECT_EQ(nlohmann::json::parse(slurp(a_dir / "report.json")), a.report);
}

TEST(CropMissionTest, RejectsBadOptionsNamingThem) {
  CropMissionOptions o;
  o.config_path = mission("crop_ring.yaml");
  auto message = [](const CropMissionOptions& opt) {
    try {
      run_crop_mission(opt);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  CropMissionOptions bad = o;
  bad.overlap = 1.2;
  EXPECT_NE(message(bad).find("overlap 1.2"), std::string::npos) << message(bad);
  bad = o;
  bad.turn_radius = -3.0;
  EXPECT_NE(message(bad).find("turn radius -3"), std::string::npos) << message(bad);
  bad = o;
  bad.max_duration_s = 0.0;
  EXPECT_NE(message(bad).find("max duration 0"), std::string::npos) << message(bad);
  bad = o;
  bad.hessian_baseline_max_keyframes = 2;
  EXPECT_NE(message(bad).find("Hessian baseline up to 2 keyframes"), std::string::npos)
      << message(bad);
  bad = o;
  bad.config_path = "/nonexistent/crop.yaml";
  EXPECT_NE(message(bad).find("/nonexistent/crop.yaml"), std::string::npos) << message(bad);
  bad = CropMissionOptions{};
  EXPECT_NE(message(bad).find("no mission file"), std::string::npos) << message(bad);
}

}  // namespace
}  // namespace skyobs::mission
