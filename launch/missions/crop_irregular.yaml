# SPDX-License-Identifier: MIT
# An irregular polygon of fields about 2 x 1.6 km, with a re-entrant side.
mission: crop_irregular
seed: 505
area:   # [m] [ENU] vertices of the area to map, in order
  - [0.0, 0.0]
  - [900.0, -250.0]
  - [1650.0, -100.0]
  - [2000.0, 500.0]
  - [1700.0, 1100.0]
  - [1150.0, 900.0]
  - [800.0, 1350.0]
  - [250.0, 1200.0]
  - [-150.0, 650.0]
coverage:
  altitude: 150.0      # [m] thesis 3.5.1
  airspeed: 15.0       # [m/s] thesis 3.5.1
  overlap: 0.8         # [-] lateral ground overlap of adjacent legs (thesis runs: 0.3-0.9)
  turn_radius: 40.0    # [m] (thesis runs: 35-50 m)
camera: {width: 800, height: 600, hfov_deg: 61.0, rate_hz: 32.0}   # thesis 3.5.1
ground: {seed: 505, m_per_px: 0.25}   # procedural crop fields; or {image: PATH, m_per_px: R}
gusts: {w20: 7.7}   # [m/s] wind at 20 ft: light von Karman turbulence (MIL-F-8785C)
