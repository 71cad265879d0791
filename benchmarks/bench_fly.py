"""Benchmark: wall time per simulated second of free flight at 12 Hz, default step, structure
only (aerodynamics off), default designs. Prints one JSON object.

    python benchmarks/bench_fly.py [--duration 2] [--dt S]
"""
import argparse
import json
import os
import tempfile
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--dt", type=float, default=None)
    a = ap.parse_args()
    os.environ.setdefault("ORNI_EXUDYN_CACHE_DIR", tempfile.mkdtemp())
    from orni_exudyn import reduce_wing
    from orni_exudyn.multibody.flight import DEFAULT_DT, FlightConfig, FlightModel
    from orni_exudyn.versions import versions

    dt = a.dt or DEFAULT_DT
    main_w, tail_w = reduce_wing("main_wing"), reduce_wing("tail_wing")  # not timed
    t0 = time.perf_counter()
    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=a.duration, dt=dt, aero=False,
                                 launch={"launch_force": 0.0}, floor_altitude=-1e3),
                    main=main_w, tail=tail_w)
    t_build = time.perf_counter() - t0
    r = m.run()
    print(json.dumps({
        "benchmark": "bench_fly", "frequency_hz": 12.0, "dt_s": dt,
        "simulated_s": float(r.t[-1]), "steps": len(r.t) - 1,
        "build_s": t_build, "solve_wall_s": r.wall_time_s,
        "wall_per_sim_s": r.wall_time_s / float(r.t[-1]),
        "ms_per_step": 1e3 * r.wall_time_s / (len(r.t) - 1),
        "real_time_factor": float(r.t[-1]) / r.wall_time_s,
        "ok": r.status["ok"], "versions": versions(),
    }, indent=1))


if __name__ == "__main__":
    main()
