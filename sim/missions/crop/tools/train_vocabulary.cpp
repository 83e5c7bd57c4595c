// SPDX-License-Identifier: MIT
// Trains the crop mission's ORB vocabulary (tools/vocabulary_recipe.hpp) and writes it:
//   slam_train_vocabulary [out.bin]   (default: ground_station/slam/data/orb_vocabulary.bin)
#include <cstdio>
#include <ctime>
#include <exception>

#include <opencv2/core.hpp>

#include "vocabulary_recipe.hpp"

namespace {
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  using namespace skyobs::slam;
  try {
    cv::setNumThreads(1);
    const std::string out = argc > 1 ? argv[1] : default_vocabulary_path();
    double t0 = cpu_seconds();
    const auto images = vocabulary_recipe::training_images();
    const double render = cpu_seconds() - t0;
    std::size_t n = 0;
    for (const auto& im : images) n += im.size();
    t0 = cpu_seconds();
    const Vocabulary v = Vocabulary::train(images, vocabulary_recipe::training_config());
    const double train = cpu_seconds() - t0;
    v.save(out);
    std::printf(
        "%zu images, %zu descriptors (rendering and ORB %.1f CPU s); %d words, %d nodes, trained "
        "in %.1f CPU s; wrote %s\n",
        images.size(), n, render, v.num_words(), v.num_nodes(), train, out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slam_train_vocabulary: %s\n", e.what());
    return 1;
  }
}
