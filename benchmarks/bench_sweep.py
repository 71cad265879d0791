"""Benchmark: wall time of one trim at 12 Hz (cold start from the default hand launch) and of a
5-point sweep on 2 workers (fresh output folder, so nothing is resumed). Prints one JSON object.

    python benchmarks/bench_sweep.py [--frequencies 10.5:12.5:0.5] [--workers 2] [--skip-single]

Goal (issue #5): the full 20-point 6.5-16 Hz sweep <= 15 min on this 2-core machine
(ultimately <= 5 min); `projected_full_sweep_min` scales the 5-point time to 20 points.
"""
import argparse
import json
import os
import tempfile
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequencies", default="10.5:12.5:0.5")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-single", action="store_true")
    a = ap.parse_args()
    os.environ.setdefault("ORNI_EXUDYN_CACHE_DIR", tempfile.mkdtemp())
    from orni_exudyn import reduce_wing
    from orni_exudyn.sweep import parse_frequencies, sweep
    from orni_exudyn.trim import trim
    from orni_exudyn.wingmodel import versions

    reduce_wing("main_wing"), reduce_wing("tail_wing")   # fill the cache, not timed
    out = {"benchmark": "trim_sweep"}
    if not a.skip_single:
        t0 = time.perf_counter()
        s, _ = trim(12.0)
        out["single_trim_12hz"] = {"wall_s": time.perf_counter() - t0,
                                   "converged": s["converged"],
                                   "simulated_s": s["simulated_time_s"],
                                   "tail_angle_deg": s["tail_angle_deg"]}
    freqs = parse_frequencies(a.frequencies)
    t0 = time.perf_counter()
    pts = sweep(freqs, workers=a.workers, out_dir=tempfile.mkdtemp())
    wall = time.perf_counter() - t0
    out["sweep"] = {"frequencies_hz": freqs, "workers": a.workers, "wall_s": wall,
                    "converged": [p["converged"] for p in pts],
                    "simulated_s": [p["simulated_time_s"] for p in pts]}
    out["projected_full_sweep_min"] = wall * 20 / len(freqs) / 60
    out["goal_full_sweep_min"] = 15.0
    out["cpu_count"] = os.cpu_count()
    out["versions"] = versions()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
