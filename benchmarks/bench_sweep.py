"""Benchmark: wall time of the frequency sweep of trims on 2 workers (fresh output folder, so
nothing is resumed), and of one 12 Hz trim. Prints one JSON object.

    python benchmarks/bench_sweep.py [--frequencies 6.5:16:0.5] [--workers 2]
                                     [--method shooting|time] [--skip-single]

Goal: the full 20-point 6.5-16 Hz sweep with ``--method shooting`` <= 2 min on this 2-core
machine (nothing else running, the wing cache warm), every point with an orbit and its
multipliers or a named reason; ``--floquet fit`` / ``monodromy`` measure the 16-period fit or
the one-period monodromy instead of the declared slow-subspace multipliers. With ``--method time`` the 5-point default (10.5:12.5:0.5) is the
sensible size (each point may fly its 60 s limit); ``projected_full_sweep_min`` scales the
measured time to 20 points.
"""
import argparse
import json
import os
import tempfile
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequencies", default=None,
                    help="default: 6.5:16:0.5 (shooting), 10.5:12.5:0.5 (time)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--method", choices=("shooting", "time"), default="shooting")
    ap.add_argument("--skip-single", action="store_true")
    ap.add_argument("--floquet", choices=("subspace", "fit", "monodromy"), default=None,
                    help="Floquet multipliers of every shooting point (default: the declared "
                         "subspace)")
    ap.add_argument("--out", default=None, help="sweep folder (default: a fresh temporary one;"
                    " an existing folder resumes and the time is then not a benchmark)")
    a = ap.parse_args()
    os.environ.setdefault("ORNI_EXUDYN_CACHE_DIR", tempfile.mkdtemp())
    from orni_exudyn import reduce_wing
    from orni_exudyn.parametric.sweep import parse_frequencies, sweep
    from orni_exudyn.versions import versions

    reduce_wing("main_wing"), reduce_wing("tail_wing")   # fill the cache, not timed
    out = {"benchmark": "trim_sweep", "method": a.method, "floquet": a.floquet or "subspace"}
    if not a.skip_single:
        t0 = time.perf_counter()
        if a.method == "shooting":
            from orni_exudyn.trimming.shooting import shooting_trim

            s, _, _ = shooting_trim(12.0, workers=a.workers, options=(
                {"floquet_method": a.floquet} if a.floquet else None))
        else:
            from orni_exudyn.trimming.time_marching import trim

            s, _ = trim(12.0)
        out["single_trim_12hz"] = {"wall_s": time.perf_counter() - t0,
                                   "converged": s["converged"],
                                   "simulated_s": s["simulated_time_s"],
                                   "tail_angle_deg": s["tail_angle_deg"]}
    spec = a.frequencies or ("6.5:16:0.5" if a.method == "shooting" else "10.5:12.5:0.5")
    freqs = parse_frequencies(spec)
    t0 = time.perf_counter()
    opts = {"floquet_method": a.floquet} if a.floquet else {}
    pts = sweep(freqs, workers=a.workers, out_dir=a.out or tempfile.mkdtemp(), method=a.method,
                options=opts, progress=True)
    if a.out:
        from orni_exudyn.parametric.sweep import write_sweep

        write_sweep(a.out, pts)
    wall = time.perf_counter() - t0
    out["sweep"] = {"frequencies_hz": freqs, "workers": a.workers, "wall_s": wall,
                    "converged": [p["converged"] for p in pts],
                    "stable": [p.get("stable") for p in pts],
                    "wall_per_point_s": [p.get("wall_time_s") for p in pts],
                    "simulated_s": [p.get("simulated_time_s") for p in pts]}
    out["full_sweep_min"] = wall / 60 if len(freqs) == 20 else None
    out["projected_full_sweep_min"] = wall * 20 / len(freqs) / 60
    out["goal_full_sweep_min"] = 2.0
    out["cpu_count"] = os.cpu_count()
    out["versions"] = versions()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
