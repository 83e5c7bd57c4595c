// SPDX-License-Identifier: MIT
// msgs_sample_writer DIR: writes C++ encodings for python_roundtrip.py to read.
//   DIR/known/<type>.bin       the hand-written samples of msgs_test_support.hpp
//   DIR/random/<type>_<k>.bin  random valid encodings of every catalog type, k = 0..4
//   DIR/types.txt              the catalog's type names, one per line
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "msgs_test_support.hpp"
#include "skyobs/msgs/decode.hpp"

namespace {

namespace fs = std::filesystem;
namespace samples = skyobs::msgs::testing::samples;

constexpr int kRandomPerType = 5;

void write(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "msgs_sample_writer: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: msgs_sample_writer DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir / "known");
  fs::create_directories(dir / "random");

  write(dir / "known" / "control_plan_t.bin", skyobs::msgs::encode(samples::control_plan()));
  write(dir / "known" / "aircraft_state_t.bin", skyobs::msgs::encode(samples::aircraft_state()));
  write(dir / "known" / "gp_model_t.bin", skyobs::msgs::encode(samples::gp_model()));
  write(dir / "known" / "camera_image_t.bin", skyobs::msgs::encode(samples::camera_image()));
  write(dir / "known" / "mission_status_t.bin", skyobs::msgs::encode(samples::mission_status()));
  write(dir / "known" / "error_model_prediction_t.bin",
        skyobs::msgs::encode(samples::error_model_prediction()));

  std::ofstream types(dir / "types.txt");
  std::mt19937_64 rng(0x9e7'0000u);
  skyobs::msgs::testing::RandomEncoder random(rng);
  bool ok = true;
  skyobs::msgs::testing::for_each_type([&](auto t) {
    using T = decltype(t);
    types << T::getTypeName() << "\n";
    for (int k = 0; k < kRandomPerType; ++k) {
      const std::vector<std::uint8_t> bytes = random.encode<T>();
      if (const std::string error = skyobs::msgs::validate<T>(bytes.data(), bytes.size());
          !error.empty()) {
        std::fprintf(stderr, "msgs_sample_writer: %s\n", error.c_str());
        ok = false;
      }
      write(dir / "random" / (std::string(T::getTypeName()) + "_" + std::to_string(k) + ".bin"),
            bytes);
    }
  });
  return ok ? 0 : 1;
}
