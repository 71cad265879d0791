"""Benchmark: wall seconds per simulated second of 12 Hz free flight at the default step, with
FSI (aerodynamics on) and structure only (aero off), measured in the same run. Prints one JSON.

    python benchmarks/bench_fsi.py [--duration 1.0] [--repeats 2]

Each case is flown ``--repeats`` times, alternating (FSI, structure, FSI, ...), and the fastest
run of each is reported (this machine's wall times vary by +-20 % between runs). A short
flight first loads the compiled coupling kernel (numba, a one-time cost per process, reported
as ``first_flight_overhead_s``) and the wing models, so that neither is timed.

Goals (issue #10): ratio <= 1.25 (beyond: 1.10), real-time factor 1/wall_per_sim_s_fsi >= 1.5
(beyond: 2).
"""
import argparse
import json
import os
import tempfile
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args()
    os.environ.setdefault("ORNI_EXUDYN_CACHE_DIR", tempfile.mkdtemp())
    from orni_exudyn import reduce_wing
    from orni_exudyn.multibody.flight import DEFAULT_DT, FlightConfig, FlightModel
    from orni_exudyn.versions import versions

    mw, tw = reduce_wing("main_wing"), reduce_wing("tail_wing")

    def flight(aero, duration):
        cfg = FlightConfig(frequency_hz=12.0, duration=duration, aero=aero,
                           vehicle={"tail_angle_deg": 20.0}, floor_altitude=-1e3)
        m = FlightModel(cfg, main=mw, tail=tw)
        return m, m.run()

    t0 = time.perf_counter()
    m0, r0 = flight(True, 0.01)
    t_first = time.perf_counter() - t0
    t0 = time.perf_counter()
    flight(True, 0.01)
    overhead = t_first - (time.perf_counter() - t0)
    res = {True: [], False: []}
    for _ in range(a.repeats):
        for aero in (True, False):
            _, r = flight(aero, a.duration)
            res[aero].append((r.wall_time_s / float(r.t[-1]), r.status, float(r.t[-1])))
    best = {k: min(v, key=lambda x: x[0]) for k, v in res.items()}
    cfg = m0.cfg
    print(json.dumps({
        "benchmark": "bench_fsi", "dt_s": DEFAULT_DT, "simulated_s": best[True][2],
        "wall_per_sim_s_fsi": best[True][0], "wall_per_sim_s_structure": best[False][0],
        "ratio": best[True][0] / best[False][0], "real_time_factor": 1.0 / best[True][0],
        "all_runs_fsi": [x[0] for x in res[True]], "all_runs_structure": [x[0] for x in res[False]],
        "coupling_order": cfg.coupling_order, "coupling_kernel": m0.aero.kernel_name,
        "rigid_nodes": cfg.rigid_nodes, "newton_tolerance": cfg.newton_tolerance,
        "first_flight_overhead_s": overhead,
        "status_fsi": best[True][1], "goal_ratio": 1.25, "goal_real_time_factor": 1.5,
        "versions": versions()}, indent=1))


if __name__ == "__main__":
    main()
