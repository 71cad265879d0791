"""Benchmark: wall seconds per simulated second of 12 Hz free flight at the default step, with
FSI (aerodynamics on) and structure only (aero off), measured in the same run. Prints one JSON.

    python benchmarks/bench_fsi.py [--duration 1.0]

Goals (issue #10): ratio <= 1.25 (beyond: 1.10), real-time factor 1/wall_per_sim_s_fsi >= 1.5
(beyond: 2).
"""
import argparse
import json
import os
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=1.0)
    a = ap.parse_args()
    os.environ.setdefault("ORNI_EXUDYN_CACHE_DIR", tempfile.mkdtemp())
    from orni_exudyn import reduce_wing
    from orni_exudyn.flight import DEFAULT_DT, FlightConfig, FlightModel
    from orni_exudyn.wingmodel import versions

    mw, tw = reduce_wing("main_wing"), reduce_wing("tail_wing")
    res = {}
    for aero in (True, False):
        cfg = FlightConfig(frequency_hz=12.0, duration=a.duration, aero=aero,
                           vehicle={"tail_angle_deg": 20.0}, floor_altitude=-1e3)
        r = FlightModel(cfg, main=mw, tail=tw).run()
        res[aero] = (r.wall_time_s / float(r.t[-1]), r.status, float(r.t[-1]))
    print(json.dumps({
        "benchmark": "bench_fsi", "dt_s": DEFAULT_DT, "simulated_s": res[True][2],
        "wall_per_sim_s_fsi": res[True][0], "wall_per_sim_s_structure": res[False][0],
        "ratio": res[True][0] / res[False][0], "real_time_factor": 1.0 / res[True][0],
        "real_time_factor_fsi": 1.0 / res[True][0],
        "coupling_order": FlightConfig().coupling_order,
        "status_fsi": res[True][1], "goal_ratio": 1.25, "goal_real_time_factor": 1.5,
        "versions": versions()}, indent=1))


if __name__ == "__main__":
    main()
