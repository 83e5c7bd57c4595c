// SPDX-License-Identifier: MIT
// `skyobs crop` as users run it: --fly-only (poses at the camera rate, frames, cross-track
// figures) and the whole mission (report, trajectories, snapshots, figure).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& args, std::string* out) {
  const std::string cmd = std::string(SKYOBS_CROP_BIN) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[512];
  out->clear();
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) *out += buf;
  return WEXITSTATUS(pclose(pipe));
}

TEST(CropCliTest, FliesAMissionAndWritesPosesAndFrames) {
  const fs::path dir = fs::temp_directory_path() / "skyobs_crop_cli_test";
  fs::remove_all(dir);
  const std::string mission = std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_boustrophedon.yaml";
  std::string out;
  ASSERT_EQ(run("--fly-only --config " + mission + " --out " + dir.string() +
                    " --frames 2 --max-duration 20",
                &out),
            0)
      << out;
  std::ifstream csv(dir / "poses.csv");
  std::string line;
  std::getline(csv, line);  // comment
  std::getline(csv, line);
  EXPECT_EQ(line, "utime,x,y,z,roll,pitch,yaw,distance");
  int rows = 0;
  long long last_utime = -1;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    long long utime = 0;
    char comma = 0;
    double x = 0, y = 0, z = 0;
    ss >> utime >> comma >> x >> comma >> y >> comma >> z;
    EXPECT_GT(utime, last_utime);
    EXPECT_NEAR(z, 150.0, 20.0);
    last_utime = utime;
    ++rows;
  }
  EXPECT_EQ(rows, 20 * 32 + 1);  // 32 Hz for 20 s
  EXPECT_EQ(last_utime, 20000000);
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") {
      const cv::Mat m = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
      EXPECT_EQ(m.cols, 800);
      EXPECT_EQ(m.rows, 600);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 2);
  // The path follower flew it (closed loop) and says how well.
  EXPECT_NE(out.find("path following (L1 25 m"), std::string::npos) << out;
  EXPECT_NE(out.find("cross-track rms"), std::string::npos) << out;
  std::ifstream track(dir / "tracking.csv");
  std::getline(track, line);  // comment
  std::getline(track, line);
  EXPECT_EQ(line, "utime,segment,arc,path_distance,cross_track,altitude_error,turn_radius,p_in");
  int steps = 0;
  while (std::getline(track, line)) {
    std::stringstream ss(line);
    long long utime = 0;
    int segment = -1;
    char comma = 0;
    ss >> utime >> comma >> segment;
    EXPECT_EQ(utime, steps * 100000LL);  // every 0.1 s
    EXPECT_EQ(segment, 0);               // 20 s of the first 1.6 km leg
    ++steps;
  }
  EXPECT_EQ(steps, 201);
}

TEST(CropCliTest, FliesAWholeMissionAndPrintsTheCrossTrackFigures) {
  const fs::path dir = fs::temp_directory_path() / "skyobs_crop_cli_test_whole";
  fs::remove_all(dir);
  const std::string mission = std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_boustrophedon.yaml";
  std::string out;
  ASSERT_EQ(run("--fly-only --mission " + mission + " --out " + dir.string() +
                    " --frames 0 --l1-distance 20",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("path following (L1 20 m, von Karman sigma 0.96/0.96/0.77 m/s)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("45/45 segments in order, complete"), std::string::npos) << out;
  // An L1 too long for the 40 m turns is refused with the reason.
  EXPECT_NE(run("--fly-only --mission " + mission + " --out " + dir.string() +
                    " --frames 0 --l1-distance 90",
                &out),
            0);
  EXPECT_NE(out.find("L1 / 2 = 45 m"), std::string::npos) << out;
}

TEST(CropCliTest, FailsWithAMessageOnAMissingMission) {
  std::string out;
  EXPECT_NE(run("--fly-only --mission /nonexistent/m.yaml --out /tmp/skyobs_crop_cli_none", &out),
            0);
  EXPECT_NE(out.find("/nonexistent/m.yaml"), std::string::npos) << out;
}

// The whole mission, briefly: every output where the README says it is.
TEST(CropCliTest, RunsTheMissionAndWritesReportTrajectoriesSnapshotsAndFigure) {
  const fs::path dir = fs::temp_directory_path() / "skyobs_crop_cli_test_mission";
  fs::remove_all(dir);
  fs::create_directories(dir / "snapshots");
  std::ofstream(dir / "snapshots" / "snapshot_999.json") << "{}";  // an earlier run's: removed
  const std::string mission = std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_hammer.yaml";
  std::string out;
  ASSERT_EQ(run("--config " + mission + " --out " + dir.string() +
                    " --max-duration 2 --seed 5 --overlap 0.5 --radius 38 --snapshot-every 3",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("crop crop_hammer: 65 images over 2.0 s"), std::string::npos) << out;
  EXPECT_NE(out.find("ATE "), std::string::npos) << out;
  std::ifstream report_in(dir / "report.json");
  std::stringstream report;
  report << report_in.rdbuf();
  for (const char* key :
       {"\"ate_rmse_m\"", "\"trajectory_length_m\"", "\"keyframes\"", "\"loop_closures\"",
        "\"frames_per_second\"", "\"rpe_trans_rmse_m\"", "\"map_points\"", "\"seed\": 5",
        "\"overlap\": 0.5", "\"turn_radius_m\": 38.0"}) {
    EXPECT_NE(report.str().find(key), std::string::npos) << key << " in " << report.str();
  }
  for (const char* name :
       {"timing.json", "graph.json", "keyframes_slam.tum", "keyframes_truth.tum",
        "keyframes_aligned.tum", "figures/covisibility.png", "snapshots/snapshot_000.json"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "snapshots" / "snapshot_999.json"));

  // Paced at twice the wall clock: at least 1 s for the 2 s, the same map, snapshot and
  // report but for its one wall-time figure, and the timing of every flow in timing.json.
  const fs::path paced = dir / "paced";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run("--config " + mission + " --out " + paced.string() +
                    " --max-duration 2 --seed 5 --overlap 0.5 --radius 38 --snapshot-every 3"
                    " --no-figures --realtime 2",
                &out),
            0)
      << out;
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_NE(out.find("timing: realtime factor 2"), std::string::npos) << out;
  for (const char* name : {"keyframes_slam.tum", "graph.json", "snapshots/snapshot_000.json"})
    EXPECT_EQ(slurp(paced / name), slurp(dir / name)) << name;
  auto without_wall = [](const fs::path& p) {
    nlohmann::json j = nlohmann::json::parse(slurp(p));
    j.erase("frames_per_second");
    return j.dump();
  };
  EXPECT_EQ(without_wall(paced / "report.json"), without_wall(dir / "report.json"));
  const nlohmann::json timing = nlohmann::json::parse(slurp(paced / "timing.json"));
  ASSERT_TRUE(timing.contains("realtime")) << timing.dump();
  EXPECT_EQ(timing["realtime"]["factor"], 2.0);
  EXPECT_EQ(timing["realtime"]["outputs"]["dropped"], 0);
}

// SIGINT (as SIGTERM): exit 130, every output of the part flown but report.json, whose
// figures go to partial.json with the time flown; and the part flown is exactly the flight
// of that duration (its keyframes, to the bit; not its final graph, which the SLAM sends at
// the end of a whole run: graph.json has the keyframes and no edges).
TEST(CropCliTest, AnInterruptedRunWritesThePartFlownAndNoReport) {
  const fs::path dir = fs::temp_directory_path() / "skyobs_crop_cli_test_interrupt";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "report.json") << "{}";  // an earlier run's: removed
  const std::string mission = std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_hammer.yaml";
  const std::string log = (dir / "run.log").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (std::freopen(log.c_str(), "w", stderr) == nullptr) _exit(126);
    dup2(STDERR_FILENO, STDOUT_FILENO);
    execl(SKYOBS_CROP_BIN, SKYOBS_CROP_BIN, "--config", mission.c_str(), "--out",
          (dir / "part").string().c_str(), "--max-duration", "60", "--seed", "5",
          "--snapshot-every", "3", "--no-figures", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupted once the SLAM has made a few keyframes (its first snapshot, at 3).
  for (int i = 0; i < 1200 && !fs::exists(dir / "part" / "snapshots" / "snapshot_000.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(log);
  const fs::path part = dir / "part";
  EXPECT_FALSE(fs::exists(part / "report.json"));
  const nlohmann::json partial = nlohmann::json::parse(slurp(part / "partial.json"));
  EXPECT_EQ(partial["partial"], true);
  EXPECT_EQ(partial["exact"], true);
  EXPECT_EQ(partial["why"], "interrupted (Interrupt)");
  EXPECT_TRUE(partial["report"].contains("ate_rmse_m")) << partial.dump();
  const int flown = partial["stopped_at_s"].get<int>();
  ASSERT_GE(flown, 1);
  EXPECT_LT(flown, 60);
  EXPECT_NE(slurp(log).find("interrupted (Interrupt) at t = " + std::to_string(flown) + " s"),
            std::string::npos)
      << slurp(log);
  std::string out;
  ASSERT_EQ(run("--config " + mission + " --out " + (dir / "whole").string() + " --max-duration " +
                    std::to_string(flown) + " --seed 5 --snapshot-every 3 --no-figures",
                &out),
            0)
      << out;
  for (const char* name : {"keyframes_slam.tum", "keyframes_truth.tum", "keyframes_aligned.tum"})
    EXPECT_EQ(slurp(part / name), slurp(dir / "whole" / name)) << name;
}

TEST(CropCliTest, FailsWithAMessageOnABadOption) {
  std::string out;
  const std::string mission = std::string(SKYOBS_LAUNCH_DIR) + "/missions/crop_hammer.yaml";
  EXPECT_NE(run("--config " + mission + " --out /tmp/skyobs_crop_cli_bad --overlap 1.5", &out), 0);
  EXPECT_NE(out.find("overlap 1.5"), std::string::npos) << out;

  // A misspelt key of the mission file's `slam:` section fails before the flight, naming it,
  // and writes no report.
  const fs::path dir = fs::temp_directory_path() / "skyobs_crop_cli_bad_slam";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path bad = dir / "mission.yaml";
  {
    std::ifstream in(mission);
    std::ofstream o(bad);
    o << in.rdbuf() << "\nslam:\n  loop_closer: {max_corection_per_path: 0.003}\n";
  }
  EXPECT_NE(
      run("--config " + bad.string() + " --out " + (dir / "out").string() + " --max-duration 5",
          &out),
      0);
  EXPECT_NE(out.find("mission.yaml: slam.loop_closer.max_corection_per_path: unknown key"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "report.json"));
}

}  // namespace
