"""Benchmark: cold FE build + Craig-Bampton reduction (+ Exudyn interface data) and cached
load of the default main wing. Prints one JSON object.

    python benchmarks/bench_fem.py [--repeat N] [--design main_wing]

Goals on the 2-core reference machine: cold <= 5 s, cached <= 0.3 s.
"""
import argparse
import json
import os
import statistics
import tempfile
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--design", default="main_wing")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        os.environ["ORNI_EXUDYN_CACHE_DIR"] = d
        from orni_exudyn import reduce_wing
        from orni_exudyn.versions import versions

        import exudyn  # noqa: F401  (import cost is not part of the measurement)

        cold, cached, parts = [], [], []
        for _ in range(a.repeat):
            for f in os.listdir(d):
                os.unlink(os.path.join(d, f))
            t = time.perf_counter()
            rw = reduce_wing(a.design)
            cold.append(time.perf_counter() - t)
            parts.append({k: rw.info.get(k) for k in ("t_fe_s", "t_cb_s")})
            t = time.perf_counter()
            hit = reduce_wing(a.design)
            cached.append(time.perf_counter() - t)
            assert hit.info["cache"] == "hit"
        print(json.dumps({
            "benchmark": "bench_fem", "design": a.design, "n_nodes": rw.n_nodes,
            "n_elements": int(rw.mesh.n_elements), "n_modes": rw.n_modes,
            "cold_build_reduce_s": statistics.median(cold), "cold_all_s": cold,
            "fe_assembly_s": statistics.median(p["t_fe_s"] for p in parts),
            "cb_reduction_s": statistics.median(p["t_cb_s"] for p in parts),
            "cached_load_s": statistics.median(cached), "cached_all_s": cached,
            "goal_cold_s": 5.0, "goal_cached_s": 0.3, "versions": versions(),
        }, indent=1))


if __name__ == "__main__":
    main()
