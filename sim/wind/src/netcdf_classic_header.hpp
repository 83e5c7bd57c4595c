// SPDX-License-Identifier: MIT
#pragma once

#include <string>

namespace skyobs::sim {

/// Walks the header of a classic NetCDF file (CDF-1, CDF-2 or CDF-5: the magic, then the
/// dimension, global attribute and variable lists) and checks every count in it against the
/// bytes left in the file. Empty if the file does not start as a classic NetCDF file (it is
/// NetCDF-4, or not NetCDF: nc_open says which) or its header is within its bytes; else what
/// is wrong, and where.
///
/// Why: libnetcdf's classic reader (4.9) allocates what the header's counts say before it
/// checks them, so a forged count of dimensions of one variable made it ask for 6.5 GB (found
/// by fuzzing). Past this check every array the header describes fits in the file, so what
/// libnetcdf allocates for the header is bounded by a small multiple of the file's size.
std::string classic_header_error(const std::string& path);

}  // namespace skyobs::sim
