// SPDX-License-Identifier: MIT
// Fuzz target: any bytes as a gridded wind field (NetCDF, classic or NetCDF-4): read or
// refused with a std::runtime_error naming the file, never a crash or another exception;
// a field that is read answers at its domain's corners. The memory limit is 64 MiB, so that
// a long dimension is refused rather than exhausting the fuzzer. In process (not in the
// reading child that load_netcdf_wind_field forks), so that libFuzzer sees the coverage.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "skyobs/sim/wind/gridded_wind_field.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const int fd = memfd_create("netcdf_fuzz", 0);
  if (fd < 0) __builtin_trap();
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
    __builtin_trap();
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    const skyobs::sim::GriddedWindField f =
        skyobs::sim::load_netcdf_wind_field_in_process(path, std::size_t{64} << 20);
    const skyobs::sim::GridAxes& a = f.axes();
    for (const double t : {a.time.front(), a.time.back()}) {
      const Eigen::Vector3d low(a.x.front(), a.y.front(), a.z.front());
      const Eigen::Vector3d high(a.x.back(), a.y.back(), a.z.back());
      if (!f.wind(low, t).allFinite() || !f.wind(high, t).allFinite()) __builtin_trap();
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path) == std::string::npos) __builtin_trap();
  }
  return 0;
}
