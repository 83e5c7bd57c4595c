// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <string>

#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp {

/// A training set of one GP: inputs (x, y, z, t) and measured values.
struct Samples {
  Inputs X;           ///< [m, m, m, s] one row per sample
  Eigen::VectorXd y;  ///< [m/s] one value per sample
};

/// Reads CSV rows `x,y,z,t,value` (ENU metres, seconds, m/s). A first line that does not
/// parse as numbers is taken as a header; blank lines are skipped.
/// @throws std::runtime_error naming the source and line when a row has not 5 finite numbers.
Samples read_samples_csv(std::istream& in, const std::string& source_name);
/// Same, from a file. @throws std::runtime_error if the file cannot be opened.
Samples read_samples_csv_file(const std::string& path);

}  // namespace skyobs::gp
