// SPDX-License-Identifier: MIT
// OpenCvOnOneThread: OpenCV's thread count is process-wide, and concurrent crop missions
// (`skyobs errmodel dataset --jobs 2`) each hold a scope; only the first sets it, only the last
// restores it.
#include "skyobs/sim/missions/opencv_threads.hpp"

#include <optional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

namespace skyobs::mission {
namespace {

TEST(OpenCvOnOneThreadTest, OverlappingScopesRestoreTheCountWhenTheLastEnds) {
  const int original = cv::getNumThreads();
  cv::setNumThreads(3);
  ASSERT_EQ(cv::getNumThreads(), 3);
  std::optional<OpenCvOnOneThread> first, second;
  first.emplace();
  EXPECT_EQ(cv::getNumThreads(), 1);
  second.emplace();
  EXPECT_EQ(OpenCvOnOneThread::active(), 2);
  first.reset();  // the first mission ends while the second runs: still one thread
  EXPECT_EQ(cv::getNumThreads(), 1);
  EXPECT_EQ(OpenCvOnOneThread::active(), 1);
  second.reset();
  EXPECT_EQ(cv::getNumThreads(), 3);
  EXPECT_EQ(OpenCvOnOneThread::active(), 0);
  cv::setNumThreads(original);
}

// Threads that start and end scopes while the others filter images: every result equals the
// one made alone, and nothing crashes. The uncounted guard (each scope restoring the count it
// found) tore TBB's arena down under a running call: a program doing this with it crashed in
// one of three runs.
TEST(OpenCvOnOneThreadTest, ConcurrentScopesAroundOpenCvCalls) {
  const int original = cv::getNumThreads();
  cv::setNumThreads(4);
  cv::Mat image(1200, 1600, CV_8UC1);
  cv::randu(image, 0, 255);  // cv::theRNG() default state: the same image every run
  cv::Mat reference;
  cv::GaussianBlur(image, reference, cv::Size(7, 7), 1.5);
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 200; ++k) {
        const OpenCvOnOneThread scope;
        cv::Mat out;
        cv::GaussianBlur(image, out, cv::Size(7, 7), 1.5);
        if (cv::norm(out, reference, cv::NORM_INF) != 0.0) ++mismatches[static_cast<size_t>(t)];
      }
    });
  }
  for (std::thread& th : threads) th.join();
  EXPECT_EQ(mismatches, std::vector<int>(4, 0));
  EXPECT_EQ(OpenCvOnOneThread::active(), 0);
  EXPECT_EQ(cv::getNumThreads(), 4);
  cv::setNumThreads(original);
}

}  // namespace
}  // namespace skyobs::mission
