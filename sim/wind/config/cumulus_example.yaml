# SPDX-License-Identifier: MIT
# The synthetic cumulus of the cloud mission, every key at its default (CumulusConfig in
# sim/wind/include/sim/wind/cumulus_config.hpp documents each one). Only `seed` is required;
# an unknown key is an error. Try:
#   skyobs windfield export --config sim/wind/config/cumulus_example.yaml --out cloud.nc \
#       --grid -500:500:10,-500:500:10,600:1400:10,0:300:10
wind_field:
  seed: 1                    # seeds thermal placement and turbulence
  mean_wind: [0.0, 0.0]      # [m/s] (east, north); advects thermals and eddies
  ring_exponent: 2.0         # [-] 1..4; edge downdraft peak = -n exp(-(1 + 1/n)) peak_w
  # thermals:                # explicit thermals instead of random ones, e.g.
  #   - {x: 0, y: 0, radius: 200, peak_w: 4.5, z_center: 1000, half_height: 350,
  #      rise_speed: 0.5, t_birth: -300, growth_time: 120, mature_time: 600, decay_time: 240}
  random_thermals:
    count: 3                 # [-] 0..32
    center: [0.0, 0.0]       # [m] centre of the disk the thermal axes are drawn in
    spread_radius: 700.0     # [m]
    min_spacing: 600.0       # [m] between axes, keeps edge downdrafts from stacking
    first_at_center: true    # the first thermal, the cloud's main updraft, on `center`
    radius: [150.0, 250.0]   # [m] R: updraft core out to 0.84 R, downdraft ring 0.84-1.5 R
    peak_w: [3.5, 4.5]       # [m/s] W, on the axis at the bubble centre
    z_center: [950.0, 1050.0]    # [m] bubble centre at birth (cloud base near 800 m)
    half_height: [300.0, 400.0]  # [m] H, vertical e-folding half-height
    rise_speed: [0.1, 0.4]   # [m/s] ascent of the bubble centre
    t_birth: [-400.0, 200.0] # [s]
    growth_time: [60.0, 180.0]   # [s]
    mature_time: [300.0, 900.0]  # [s]
    decay_time: [120.0, 300.0]   # [s]
  turbulence:
    sigma: 0.4               # [m/s] std of each component (0: none)
    length_scale: 100.0      # [m] von Karman L
    min_wavelength: 10.0     # [m]
    max_wavelength: 4000.0   # [m]
    num_shells: 32           # [-] log-spaced wavenumber shells
    modes_per_shell: 4       # [-] random directions per shell
    correlation_time: 120.0  # [s] (.inf: frozen turbulence)
