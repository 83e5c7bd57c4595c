# SPDX-License-Identifier: MIT
# Thesis 3.5.3 example B, the hammer: "a single, long back and forth trajectory that links to a
# well connected rectangle". A 2.4 km shaft 220 m wide (two legs at 70 % overlap) and a
# 1.2 x 0.9 km head; legs along the shaft.
mission: crop_hammer
seed: 202
area:   # [m] [ENU] vertices of the area to map, in order
  - [0.0, 0.0]
  - [2400.0, 0.0]
  - [2400.0, -340.0]
  - [3600.0, -340.0]
  - [3600.0, 560.0]
  - [2400.0, 560.0]
  - [2400.0, 220.0]
  - [0.0, 220.0]
coverage:
  altitude: 150.0      # [m] thesis 3.5.1
  airspeed: 15.0       # [m/s] thesis 3.5.1
  overlap: 0.7         # [-] lateral ground overlap of adjacent legs (thesis runs: 0.3-0.9)
  turn_radius: 45.0    # [m] (thesis runs: 35-50 m)
  sweep_angle_deg: 0.0  # legs along this heading (else the narrowest direction)
camera: {width: 800, height: 600, hfov_deg: 61.0, rate_hz: 32.0}   # thesis 3.5.1
ground: {seed: 202, m_per_px: 0.25}   # procedural crop fields; or {image: PATH, m_per_px: R}
gusts: {w20: 7.7}   # [m/s] wind at 20 ft: light von Karman turbulence (MIL-F-8785C)
