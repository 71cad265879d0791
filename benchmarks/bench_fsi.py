"""Benchmark: wall seconds per simulated second of 12 Hz free flight at the default step, with
FSI (aerodynamics on) and structure only (aero off), and the same FSI flight with 6 degrees of
freedom, measured in the same run. Prints one JSON.

    python benchmarks/bench_fsi.py [--duration 1.0] [--repeats 2]

Each case is flown ``--repeats`` times, alternating (FSI, structure, 6-DOF FSI, FSI, ...), and
the fastest run of each is reported (this machine's wall times vary by +-20 % between runs). A
short flight first loads the compiled coupling kernel (numba, a one-time cost per process,
reported as ``first_flight_overhead_s``) and the wing models, so that neither is timed.

The default free flight is longitudinal with the symmetric half vehicle (one main-wing body for
the pair, ``FlightConfig.half_vehicle``); the 6-DOF flight has both wings.
``longitudinal_over_6dof`` is the ratio of their fastest wall times per simulated second.

Goals: ratio <= 1.25 (beyond: 1.10), real-time factor 1/wall_per_sim_s_fsi >= 1.5 (beyond: 2),
longitudinal_over_6dof <= 0.65.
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

    def flight(aero, duration, dof="longitudinal"):
        cfg = FlightConfig(frequency_hz=12.0, duration=duration, aero=aero, dof=dof,
                           vehicle={"tail_angle_deg": 20.0}, floor_altitude=-1e3)
        m = FlightModel(cfg, main=mw, tail=tw)
        return m, m.run()

    t0 = time.perf_counter()
    m0, r0 = flight(True, 0.01)
    t_first = time.perf_counter() - t0
    t0 = time.perf_counter()
    flight(True, 0.01)
    overhead = t_first - (time.perf_counter() - t0)
    flight(True, 0.01, "6dof")
    cases = {True: (True, "longitudinal"), False: (False, "longitudinal"), "6dof": (True, "6dof")}
    res = {k: [] for k in cases}
    for _ in range(a.repeats):
        for k, (aero, dof) in cases.items():
            _, r = flight(aero, a.duration, dof)
            res[k].append((r.wall_time_s / float(r.t[-1]), r.status, float(r.t[-1])))
    best = {k: min(v, key=lambda x: x[0]) for k, v in res.items()}
    cfg = m0.cfg
    print(json.dumps({
        "benchmark": "bench_fsi", "dt_s": DEFAULT_DT, "simulated_s": best[True][2],
        "wall_per_sim_s_fsi": best[True][0], "wall_per_sim_s_structure": best[False][0],
        "ratio": best[True][0] / best[False][0], "real_time_factor": 1.0 / best[True][0],
        "all_runs_fsi": [x[0] for x in res[True]], "all_runs_structure": [x[0] for x in res[False]],
        "wall_per_sim_s_6dof": best["6dof"][0],
        "longitudinal_over_6dof": best[True][0] / best["6dof"][0],
        "all_runs_6dof": [x[0] for x in res["6dof"]], "half_vehicle": m0.half,
        "coupling_order": cfg.coupling_order, "coupling_kernel": m0.aero.kernel_name,
        "rigid_nodes": cfg.rigid_nodes, "newton_tolerance": cfg.newton_tolerance,
        "first_flight_overhead_s": overhead,
        "status_fsi": best[True][1], "status_6dof": best["6dof"][1], "goal_ratio": 1.15,
        "goal_real_time_factor": 1.5, "goal_longitudinal_over_6dof": 0.65,
        "versions": versions()}, indent=1))


if __name__ == "__main__":
    main()
