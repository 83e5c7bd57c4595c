# SPDX-License-Identifier: MIT
"""The Python bindings read what the C++ encoder writes (ctest msgs_python_roundtrip).

    PYTHONPATH=<build>/msgs/lcmgen/python python3 python_roundtrip.py WRITER DIR

Runs msgs_sample_writer (WRITER) into DIR, then, with the lcm-gen Python modules only (they
need the standard library's struct, not the lcm runtime, which Debian does not package):
decodes every sample, re-encodes it to the same bytes, checks the fields of the hand-written
samples (test/msgs/msgs_test_support.hpp), and that bad bytes raise instead of decoding.
"""
import math
import pathlib
import struct
import subprocess
import sys

import skyobs

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)


def check_eq(got, expected, what):
    check(got == expected, f"{what}: got {got!r}, expected {expected!r}")


def main():
    writer, out = sys.argv[1], pathlib.Path(sys.argv[2])
    subprocess.run([writer, str(out)], check=True)

    # Every type of the catalog, random contents: decode then encode gives the same bytes.
    types = out.joinpath("types.txt").read_text().split()
    check(len(types) > 0, "types.txt lists no type")
    for name in types:
        cls = getattr(skyobs, name, None)
        check(cls is not None, f"no Python module for {name}")
        if cls is None:
            continue
        files = sorted(out.joinpath("random").glob(f"{name}_[0-9]*.bin"))
        check(len(files) == 5, f"{name}: {len(files)} random samples, expected 5")
        for path in files:
            data = path.read_bytes()
            msg = cls.decode(data)
            check_eq(msg.encode(), data, f"{path.name} re-encoded")

    known = {p.stem: p.read_bytes() for p in out.joinpath("known").glob("*.bin")}
    inf = float("inf")

    m = skyobs.control_plan_t.decode(known["control_plan_t"])
    check_eq((m.utime, m.uav_id, m.plan_id), (120_000_000, 2, 12), "control_plan_t ids")
    check_eq((m.start_utime, m.slice_duration_us), (120_500_000, 1_000_000), "control_plan_t times")
    check_eq(m.num_slices, 3, "control_plan_t.num_slices")
    check_eq(list(m.turn_radius), [50.0, inf, -35.0], "control_plan_t.turn_radius")
    check_eq(list(m.p_in), [20.0, 35.5, 0.0], "control_plan_t.p_in")
    check_eq((m.utility, m.utility_goal), (0.75, -0.125), "control_plan_t utilities")

    m = skyobs.aircraft_state_t.decode(known["aircraft_state_t"])
    check_eq(list(m.p_WB), [100.0, -250.5, 1200.0], "aircraft_state_t.p_WB")
    check_eq((m.psi, m.gamma, m.energy_j), (3.141592653589793, 0.03125, 250000.0), "aircraft_state_t")
    check_eq((m.command.utime, m.command.plan_id, m.command.turn_radius, m.command.p_in),
             (60_000_000, 6, inf, 30.0), "aircraft_state_t.command")

    m = skyobs.gp_model_t.decode(known["gp_model_t"])
    check_eq(m.model_id, 60, "gp_model_t.model_id")
    check_eq(list(m.hyperparameters[2].length_scale), [37.0, 47.0, 150.0], "hyperparameters[2]")
    check_eq((m.hyperparameters[0].sigma_f, m.hyperparameters[0].sigma_n), (0.5, 0.25), "sigmas")
    check_eq(len(m.samples), 2, "gp_model_t.samples")
    s = m.samples[1]
    check_eq((s.utime, s.uav_id, list(s.p_W), list(s.wind_W)),
             (600_000_000, 1, [10.0, 20.0, 1001.0], [1.5, -0.5, 3.0]), "gp_model_t.samples[1]")

    m = skyobs.camera_image_t.decode(known["camera_image_t"])
    check_eq((m.width, m.height, m.step, m.num_bytes), (4, 2, 12, 24), "camera_image_t size")
    check_eq(m.encoding, skyobs.camera_image_t.ENCODING_RGB8, "camera_image_t.encoding")
    pixel = lambda u, v: tuple(m.data[v * m.step + 3 * u: v * m.step + 3 * u + 3])
    check_eq(pixel(3, 1), (31, 103, 201), "camera_image_t pixel (3, 1)")
    check_eq((m.fx, m.cx, m.cy), (676.0, 399.5, 299.5), "camera_image_t intrinsics")
    check_eq((list(m.p_WC), list(m.q_WC)), ([5.0, 6.0, 150.0], [0.0, 1.0, 0.0, 0.0]), "X_WC")

    m = skyobs.mission_status_t.decode(known["mission_status_t"])
    check_eq(m.message, "updraft 3.5 m/s \u2013 UAV 2 r\u00e9duit", "mission_status_t.message")
    check_eq((m.mission, m.phase), (skyobs.mission_status_t.MISSION_CLOUD,
                                    skyobs.mission_status_t.PHASE_MAPPING), "mission and phase")
    check_eq(list(m.energy_j), [200000.0, 190000.0, 210000.0], "mission_status_t.energy_j")
    check(math.isnan(m.slam_position_rmse), "mission_status_t.slam_position_rmse is not NaN")

    m = skyobs.error_model_prediction_t.decode(known["error_model_prediction_t"])
    check_eq([list(r) for r in m.resistance], [[0.5, 0.0625], [2.0, 0.25]], "resistance")
    check_eq((list(m.keyframe_k), list(m.keyframe_l)), ([1, 1], [2, 7]), "keyframe pairs")
    check(math.isnan(m.error_truth[1]), "error_truth[1] is not NaN")

    for name, data in known.items():
        check_eq(getattr(skyobs, name).decode(data).encode(), data, f"known {name} re-encoded")

    # Bad bytes raise: another type's fingerprint, truncation, a negative count.
    plan = known["control_plan_t"]
    for what, data in [("fingerprint of another type", known["gp_model_t"]),
                       ("truncated", plan[:-1]),
                       ("num_slices = -1", plan[:52] + struct.pack(">i", -1) + plan[56:])]:
        try:
            skyobs.control_plan_t.decode(data)
            failures.append(f"control_plan_t decoded bytes with {what}")
        except (ValueError, struct.error):
            pass

    for failure in failures:
        print("FAIL:", failure)
    print(f"python_roundtrip: {len(types)} types, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
