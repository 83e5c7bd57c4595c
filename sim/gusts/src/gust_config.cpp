// SPDX-License-Identifier: MIT
#include "skyobs/sim/gusts/gust_config.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "skyobs/config/yaml_section.hpp"

namespace skyobs::sim::gusts {

VonKarmanParams read_gust_params(config::Section& gusts, double altitude) {
  double w20 = 0.0;
  const bool low_altitude = gusts.read("w20", w20, config::at_least(0.0));
  std::vector<double> sigma, length;
  const bool has_sigma = gusts.read("sigma", sigma, config::at_least(0.0));
  const bool has_length = gusts.read("length", length, config::positive());
  gusts.finish();  // a typo first: it may be why a key is missing
  if (low_altitude && (has_sigma || has_length)) {
    throw gusts.error(has_sigma ? "sigma" : "length",
                      "not with w20: the turbulence is w20 (MIL-F-8785C low altitude), or "
                      "sigma and length");
  }
  if (low_altitude || !gusts.present()) {
    try {
      return VonKarmanParams::low_altitude(altitude, w20);
    } catch (const std::invalid_argument& e) {
      throw gusts.error(low_altitude ? "w20" : "", e.what());
    }
  }
  if (!has_sigma) throw gusts.missing("sigma", "[su, sv, sw] in m/s, with length; or w20");
  if (!has_length) throw gusts.missing("length", "[Lu, Lv, Lw] in m, with sigma; or w20");
  for (const auto& [key, values] : {std::pair{"sigma", &sigma}, std::pair{"length", &length}}) {
    if (values->size() != 3) {
      throw gusts.error(key, std::to_string(values->size()) + " values, expected 3 (u, v, w)");
    }
  }
  VonKarmanParams p;
  for (int c = 0; c < 3; ++c) {
    p.sigma[c] = sigma[c];
    p.length[c] = length[c];
  }
  gusts.validate([&] { p.validate(); });
  return p;
}

}  // namespace skyobs::sim::gusts
