// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "skyobs/sim/gusts/von_karman_gusts.hpp"

namespace skyobs::sim::gusts {

/// The `gusts:` section of a crop mission file (launch/missions/crop_*.yaml):
///   gusts: {w20: 7.7}                                  # MIL-F-8785C low altitude, [m/s]
///   gusts: {sigma: [su, sv, sw], length: [Lu, Lv, Lw]} # explicit, [m/s] and [m]
/// No section: calm (w20 = 0).
/// @param altitude [m] of the flight, for the low-altitude form.
/// @throws std::runtime_error naming the file and key on a missing or bad value, or
///   std::invalid_argument from VonKarmanParams.
VonKarmanParams load_gust_params(const std::string& mission_path, double altitude);

}  // namespace skyobs::sim::gusts
