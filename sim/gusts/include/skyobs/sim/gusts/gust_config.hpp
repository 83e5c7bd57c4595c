// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "skyobs/sim/gusts/von_karman_gusts.hpp"

namespace skyobs::config {
class Section;
}

namespace skyobs::sim::gusts {

/// The `gusts:` section of a crop mission file (launch/missions/crop_*.yaml), one of:
///   gusts: {w20: 7.7}                                  # MIL-F-8785C low altitude, [m/s]
///   gusts: {sigma: [su, sv, sw], length: [Lu, Lv, Lw]} # explicit, [m/s] and [m]
/// No section: calm (w20 = 0).
/// @param altitude [m] of the flight, for the low-altitude form.
/// @throws std::invalid_argument naming the file, the section and the key on a missing,
///   malformed or out-of-range value, w20 given with sigma or length, or an altitude
///   outside the low-altitude model's.
VonKarmanParams read_gust_params(config::Section& gusts, double altitude);

}  // namespace skyobs::sim::gusts
