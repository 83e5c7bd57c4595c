# SPDX-License-Identifier: MIT
# An L of two arms 500 m wide, 2.5 km and 2 km long.
mission: crop_l_shape
seed: 404
area:   # [m] [ENU] vertices of the area to map, in order
  - [0.0, 0.0]
  - [2500.0, 0.0]
  - [2500.0, 500.0]
  - [500.0, 500.0]
  - [500.0, 2000.0]
  - [0.0, 2000.0]
coverage:
  altitude: 150.0      # [m] thesis 3.5.1
  airspeed: 15.0       # [m/s] thesis 3.5.1
  overlap: 0.6         # [-] lateral ground overlap of adjacent legs (thesis runs: 0.3-0.9)
  turn_radius: 35.0    # [m] (thesis runs: 35-50 m)
camera: {width: 800, height: 600, hfov_deg: 61.0, rate_hz: 32.0}   # thesis 3.5.1
ground: {seed: 404, m_per_px: 0.25}   # procedural crop fields; or {image: PATH, m_per_px: R}
gusts: {w20: 7.7}   # [m/s] wind at 20 ft: light von Karman turbulence (MIL-F-8785C)
