// SPDX-License-Identifier: MIT
// gs/slam on DSAAM flows: image messages checked and decoded, bad ones (wrong size or
// encoding, inconsistent sizes, blank frames, a pose jump) give a status and the SLAM goes on
// or relocalises; keyframes and the covisibility graph leave on their flows.
#include "skyobs/slam/slam_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "dsaam/system.hpp"
#include "rendered_sequence.hpp"

namespace skyobs::slam {
namespace {

using test_data::Renderer;
using test_data::Shot;

camera_image_t message(std::int64_t utime, const cv::Mat& grey, const Eigen::Isometry3d& X_WC) {
  camera_image_t m{};
  m.utime = utime;
  m.width = grey.cols;
  m.height = grey.rows;
  m.encoding = camera_image_t::ENCODING_MONO8;
  m.step = grey.cols;
  m.num_bytes = grey.cols * grey.rows;
  m.data.assign(grey.datastart, grey.dataend);
  const Eigen::Quaterniond q(X_WC.rotation());
  for (int i = 0; i < 3; ++i) m.p_WC[i] = X_WC.translation()[i];
  m.q_WC[0] = q.w();
  m.q_WC[1] = q.x();
  m.q_WC[2] = q.y();
  m.q_WC[3] = q.z();
  return m;
}

camera_image_t rgb(std::int64_t utime, const cv::Mat& grey, const Eigen::Isometry3d& X_WC) {
  cv::Mat rgb;
  cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
  camera_image_t m = message(utime, grey, X_WC);
  m.encoding = camera_image_t::ENCODING_RGB8;
  m.step = 3 * grey.cols;
  m.num_bytes = m.step * grey.rows;
  m.data.assign(rgb.datastart, rgb.dataend);
  return m;
}

TEST(SlamNodeTest, DecodesGoodMessagesAndNamesWhatIsWrongWithBadOnes) {
  PinholeCamera cam;  // only the size matters here
  cam.width = 8;
  cam.height = 6;
  cv::Mat grey(6, 8, CV_8UC1);
  for (int v = 0; v < 6; ++v) {
    for (int u = 0; u < 8; ++u) grey.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(10 * v + u);
  }
  const camera_image_t mono = message(0, grey, Eigen::Isometry3d::Identity());
  DecodedImage d = decode_image(mono, cam);
  ASSERT_TRUE(d.ok) << d.message;
  EXPECT_EQ(cv::norm(d.image, grey, cv::NORM_INF), 0.0);

  // A padded row (step > width) is read through its step.
  camera_image_t padded = mono;
  padded.step = 10;
  padded.num_bytes = 60;
  padded.data.assign(60, 0);
  for (int v = 0; v < 6; ++v) std::copy(grey.ptr(v), grey.ptr(v) + 8, padded.data.begin() + 10 * v);
  d = decode_image(padded, cam);
  ASSERT_TRUE(d.ok) << d.message;
  EXPECT_EQ(cv::norm(d.image, grey, cv::NORM_INF), 0.0);

  d = decode_image(rgb(0, grey, Eigen::Isometry3d::Identity()), cam);
  ASSERT_TRUE(d.ok) << d.message;
  EXPECT_LE(cv::norm(d.image, grey, cv::NORM_INF), 1.0);  // RGB -> grey rounding

  camera_image_t bad = mono;
  bad.encoding = 7;
  EXPECT_NE(decode_image(bad, cam).message.find("encoding 7"), std::string::npos);
  bad = mono;
  bad.width = 6;
  bad.step = 6;
  bad.num_bytes = 36;
  bad.data.resize(36);
  d = decode_image(bad, cam);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("6x6 px, expected 8x6"), std::string::npos) << d.message;
  bad = mono;
  bad.step = 7;
  EXPECT_NE(decode_image(bad, cam).message.find("step 7 B"), std::string::npos);
  bad = mono;
  bad.data.resize(47);
  d = decode_image(bad, cam);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("data 47 B"), std::string::npos) << d.message;
  EXPECT_TRUE(d.image.empty());
}

TEST(SlamNodeTest, RejectsBadOptions) {
  SlamNodeOptions o;
  o.graph_every = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = SlamNodeOptions{};
  o.first_image_us = 10;
  o.last_image_us = 5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// A rendered leg through DSAAM with bad messages in it, then a pose jump: the camera is
// suddenly 20 images back and turned by half a turn (as MonocularSlamTest's).
TEST(SlamNodeTest, BadInputGivesAStatusAndTheSlamRelocalisesOverDsaam) {
  const std::vector<Shot> shots = test_data::fly(70.0, 0.0, 3);
  Renderer renderer;
  std::vector<camera_image_t> messages;
  std::int64_t utime = 0;
  const std::int64_t period = 93750;  // [us] every third image of the 32 Hz camera
  for (std::size_t k = 0; k < 34; ++k) {
    const cv::Mat image = renderer.render(shots[k]);
    camera_image_t m = message(utime, image, shots[k].X_WC);
    if (k == 22)
      m = message(utime, cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), shots[k].X_WC);  // wrong size
    if (k == 23) m.encoding = 5;       // unknown encoding
    if (k == 24) m.data.resize(1000);  // truncated
    if (k == 25)
      m = message(utime, cv::Mat(600, 800, CV_8UC1, cv::Scalar(0)), shots[k].X_WC);  // blank
    if (k == 26) m = rgb(utime, image, shots[k].X_WC);                               // colour: fine
    messages.push_back(std::move(m));
    utime += period;
  }
  for (std::size_t k = 12; k < 22; ++k) {  // the jump
    cv::Mat turned;
    cv::rotate(renderer.render(shots[k]), turned, cv::ROTATE_180);
    Eigen::Isometry3d X_WC = shots[k].X_WC;
    X_WC.linear() =
        X_WC.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    messages.push_back(message(utime, turned, X_WC));
    utime += period;
  }

  SlamConfig config;
  config.camera = renderer.pinhole();
  SlamNodeOptions options;
  options.graph_every = 4;
  options.last_image_us = messages.back().utime;
  SlamNode slam(config, options);

  dsaam::System system;
  dsaam::Node& camera = system.add_node("camera");
  std::size_t next = 0;
  camera.publish<camera_image_t>("camera/image", [&](dsaam::Time t, camera_image_t& msg) {
    msg = messages[next++];
    EXPECT_EQ(msg.utime, t);
    return t + period;
  });
  std::vector<std::string> statuses;
  int relocalised = -1;
  wire_slam_node(system.add_node("slam"), slam, SlamFlows{},
                 [&](const camera_image_t&, const SlamNode& node, double, double) {
                   statuses.push_back(to_string(node.last().status));
                   if (node.last().relocalised && relocalised < 0)
                     relocalised = static_cast<int>(statuses.size()) - 1;
                 });
  std::vector<keyframe_t> keyframes;
  std::vector<covisibility_graph_t> graphs;
  system.tap<keyframe_t>("slam/keyframe", [&](const keyframe_t& m, dsaam::Time t, dsaam::Time) {
    EXPECT_EQ(m.utime, t);
    keyframes.push_back(m);
  });
  system.tap<covisibility_graph_t>("slam/covisibility_graph",
                                   [&](const covisibility_graph_t& m, dsaam::Time t, dsaam::Time) {
                                     EXPECT_EQ(m.utime, t);
                                     graphs.push_back(m);
                                   });
  dsaam::RunOptions run;
  run.stop = messages.back().utime + 1;
  ASSERT_NO_THROW(system.run(run));

  ASSERT_EQ(statuses.size(), messages.size());
  EXPECT_EQ(statuses[21], "tracking");
  EXPECT_EQ(statuses[22], "bad_image");
  EXPECT_EQ(statuses[23], "bad_image");
  EXPECT_EQ(statuses[24], "bad_image");
  EXPECT_EQ(statuses[25], "too_few_features");
  EXPECT_EQ(statuses[26], "tracking");  // the motion model bridged the four missing images
  EXPECT_EQ(statuses[33], "tracking");
  EXPECT_EQ(statuses[34], "lost");  // the jump
  ASSERT_GT(relocalised, 34);
  EXPECT_LE(relocalised, 36);
  EXPECT_EQ(statuses.back(), "tracking");
  EXPECT_EQ(slam.status_counts().at("bad_image"), 3);
  EXPECT_EQ(slam.relocalisations(), 1);

  // Event flows: a message only for an image that made a keyframe (or completed a graph),
  // none for the others; keyframes carry the image's truth.
  ASSERT_LT(keyframes.size(), messages.size() / 2);
  for (const auto& k : keyframes) EXPECT_GE(k.pose.keyframe_id, 0);
  EXPECT_EQ(static_cast<int>(keyframes.size()),
            slam.keyframes_made() - 1);  // the first comes with the second
  std::map<std::int64_t, const camera_image_t*> by_utime;
  for (const auto& m : messages) by_utime[m.utime] = &m;
  for (const auto& k : keyframes) {
    EXPECT_EQ(k.utime, k.pose.utime);
    const camera_image_t& image = *by_utime.at(k.pose.utime);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(k.pose.p_WC[i], image.p_WC[i]);
    EXPECT_GT(k.landmark_count, 50);
  }
  // Graphs every 4 keyframes and one at the end: the whole map.
  ASSERT_GE(graphs.size(), 2u);
  const covisibility_graph_t& last = graphs.back();
  EXPECT_EQ(last.utime, messages.back().utime);
  EXPECT_EQ(last.graph_id, static_cast<std::int64_t>(graphs.size()) - 1);
  EXPECT_EQ(static_cast<std::size_t>(last.num_keyframes), slam.slam().map().num_keyframes());
  EXPECT_EQ(static_cast<std::size_t>(last.num_edges),
            slam.slam().map().covisibility_edges().size());
  ASSERT_GT(last.num_edges, 0);
  for (const auto& e : last.edges) {
    EXPECT_LT(e.keyframe_i, e.keyframe_j);
    EXPECT_GE(e.weight, 1);
    int sum = 0;
    for (int b = 0; b < covisibility_edge_t::NUM_HIST_BINS; ++b) sum += e.parallax_hist[b];
    EXPECT_GT(sum, 0);
  }
}

}  // namespace
}  // namespace skyobs::slam
