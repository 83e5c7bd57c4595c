# SPDX-License-Identifier: MIT
# Thesis 3.5.3 example A: a plain boustrophedon over one rectangle of fields, 1.6 x 0.9 km.
mission: crop_boustrophedon
seed: 101
area:   # [m] [ENU] vertices of the area to map, in order
  - [0.0, 0.0]
  - [1600.0, 0.0]
  - [1600.0, 900.0]
  - [0.0, 900.0]
coverage:
  altitude: 150.0      # [m] thesis 3.5.1
  airspeed: 15.0       # [m/s] thesis 3.5.1
  overlap: 0.6         # [-] lateral ground overlap of adjacent legs (thesis runs: 0.3-0.9)
  turn_radius: 40.0    # [m] (thesis runs: 35-50 m)
camera: {width: 800, height: 600, hfov_deg: 61.0, rate_hz: 32.0}   # thesis 3.5.1
ground: {seed: 101, m_per_px: 0.25}   # procedural crop fields; or {image: PATH, m_per_px: R}
gusts: {w20: 7.7}   # [m/s] wind at 20 ft: light von Karman turbulence (MIL-F-8785C)
