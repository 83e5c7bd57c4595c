# SPDX-License-Identifier: MIT
# The cloud mapping mission of thesis 1.4.1 (skyobs cloud). Every key but wind_field is
# optional, at the thesis' value; an unknown key is an error.
mission: cloud
seed: 1               # headings, sensors, sample noise and both optimisers derive from it
duration: 300         # [s] 5 min
uavs: 3
scenario: all         # all | no-info | no-energy (thesis 1.4.1.4)
box:                  # goal box b of eq. 1.9, [m] ENU
  center: [0.0, 0.0, 1000.0]
  size: [400.0, 400.0, 20.0]
start:
  position: [0.0, 0.0, 800.0]   # [m] every UAV, under the box centre
  headings: random              # or [deg, ...] one per UAV, from +x counter-clockwise
planner:
  replan_period: 10     # [s] a model and a plan every 10 s; each UAV flies half its plan
  horizon_slices: 20    # Delta T = 20 x 1 s
  dt: 1.0               # [s] slice and sampling period
  airspeed: 15.0        # [m/s] V
  random_samples: 200   # thesis 1.4.1.4
  spsa_iterations: 400
  max_conditioning_samples: 100
mapper:
  retention_h_tol: 0.1      # thesis 1.2.2
  retention_min_age: 60     # [s]
  max_samples: 400          # the newest 400 at most (0: no cap): the model step grows as n^3,
                            # and a live station must answer within its plan lead
  restarts: 1               # online: warm start + 1 basin-hopping restart
  log_length_scale_bounds: [0.0, 5.0]    # l in [1, e^5] m (s for l_t), thesis 1.4.1.3
  log_sigma_bounds: [-10.0, 10.0]        # sigma_f, sigma_n in [e^-10, e^10] m/s
sampling:
  mode: kalman          # kalman: noisy sensors + wind triangle + Kalman filter (sample error
                        # std ~0.25 m/s); ideal: true wind + N(0, noise^2), the thesis' model
  noise: 0.25           # [m/s] ideal mode
wind_field:             # the synthetic cumulus (sim/wind/config/cumulus_example.yaml), or
  seed: 1               #   netcdf: FILE.nc   for a gridded (e.g. LES) field
