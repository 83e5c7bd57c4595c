// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_mission.hpp"

#include <stdexcept>
#include <string>

#include "skyobs/config/yaml_section.hpp"

namespace skyobs::coverage {

CoverageMission read_coverage_mission(config::Section& top) {
  using config::kDeg;
  CoverageMission m;
  top.read("mission", m.name);

  config::List area = top.list("area");
  if (!area.present()) {
    throw top.missing("area", "[[x, y], ...], the vertices of the area to map [m]");
  }
  if (area.size() < 3) {
    throw area.error(std::to_string(area.size()) + " vertices, expected at least 3 [x, y]");
  }
  for (std::size_t i = 0; i < area.size(); ++i) {
    Eigen::Vector2d xy;
    area.read_vector(i, xy, "[x, y]");
    m.area.push_back(xy);
  }

  config::Section c = top.section("coverage");
  c.read("altitude", m.coverage.altitude, config::positive());
  c.read("airspeed", m.airspeed, config::positive());
  // Beyond 0.95 the leg spacing falls under a tenth of the footprint and the legs explode.
  c.read("overlap", m.coverage.overlap, config::in_closed(0.0, 0.95));
  c.read("turn_radius", m.coverage.turn_radius, config::positive());
  double sweep_deg = 0.0;
  if (c.read("sweep_angle_deg", sweep_deg, config::finite())) {
    m.coverage.sweep_angle = sweep_deg * kDeg;
  }

  // The footprint the legs are spaced for: the camera that flies (sim/camera reads the rest
  // of the section).
  config::Section cam = top.section("camera");
  if (cam.present()) {
    cam.read("width", m.coverage.width_px, config::positive());
    cam.read("height", m.coverage.height_px, config::positive());
    double hfov_deg = m.coverage.hfov / kDeg;
    cam.read("hfov_deg", hfov_deg, config::in_open(0.0, 180.0));
    m.coverage.hfov = hfov_deg * kDeg;
  }
  c.finish();  // a typo first: it may be why the values disagree
  c.validate([&] { m.coverage.validate(); });
  return m;
}

}  // namespace skyobs::coverage
