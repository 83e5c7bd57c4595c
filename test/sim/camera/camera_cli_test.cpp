// SPDX-License-Identifier: MIT
// `skyobs camera render` end to end: the image it writes and its exit status.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

namespace {

namespace fs = std::filesystem;

int run(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = std::string(SKYOBS_CAMERA_BIN) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) text += buf;
  const int status = pclose(pipe);
  if (out != nullptr) *out = text;
  return WEXITSTATUS(status);
}

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / "skyobs_camera_cli_test";
  fs::create_directories(dir);
  return dir;
}

TEST(CameraCliTest, RendersAnImageAndPrintsItsPose) {
  const fs::path img = scratch() / "frame.png";
  fs::remove(img);
  std::string out;
  ASSERT_EQ(run("render --pose 120,-40,150,0.02,-0.01,0.5 --out " + img.string(), &out), 0) << out;
  const cv::Mat m = cv::imread(img.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.cols, 800);
  EXPECT_EQ(m.rows, 600);
  EXPECT_EQ(m.channels(), 3);
  EXPECT_NE(out.find("\"p_WC\": [120.000000, -40.000000, 150.000000]"), std::string::npos) << out;
}

TEST(CameraCliTest, UsesTheConfigAndGreyFlag) {
  const fs::path dir = scratch();
  std::ofstream(dir / "scene.yaml") << "camera: {width: 320, height: 240}\nground: {seed: 5}\n";
  const fs::path img = dir / "small.png";
  std::string out;
  ASSERT_EQ(run("render --pose 0,0,100,0,0,90 --degrees --grey --config " +
                    (dir / "scene.yaml").string() + " --out " + img.string(),
                &out),
            0)
      << out;
  const cv::Mat m = cv::imread(img.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.cols, 320);
  EXPECT_EQ(m.channels(), 1);
}

TEST(CameraCliTest, FailsWithAMessageOnBadInput) {
  std::string out;
  EXPECT_NE(run("render --pose 1,2,3 --out /dev/null", &out), 0);
  EXPECT_NE(out.find("expected X,Y,Z,ROLL,PITCH,YAW"), std::string::npos) << out;
  EXPECT_NE(run("render --pose 0,0,-5,0,0,0 --out " + (scratch() / "under.png").string(), &out), 0);
  EXPECT_NE(out.find("does not see the ground"), std::string::npos) << out;
}

}  // namespace
