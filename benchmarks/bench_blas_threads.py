"""Benchmark: wall time per step of 12 Hz free flight (aerodynamics on, 0.5 s) with numpy's BLAS
on 1 thread and on 2 threads, two such flights at once on the 2 cores (as the two workers of a
sweep or a shooting trim run), alternating (the variable must be set before numpy is imported
in each subprocess), medians over ``--repeat`` rounds. Prints one JSON object.

    python benchmarks/bench_blas_threads.py [--repeat 3] [--duration 0.5]

orni_exudyn sets OPENBLAS_NUM_THREADS=1 by default (``orni_exudyn/__init__.py``); this measures
why.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

CHILD = """
import time, json
from orni_exudyn.multibody.flight import FlightConfig, FlightModel
cfg = FlightConfig(frequency_hz=12.0, duration={d}, vehicle={{"tail_angle_deg": 16.5}},
                   floor_altitude=-1e3)
m = FlightModel(cfg)
r = m.run()
print(json.dumps({{"ms_per_step": 1e3 * r.wall_time_s / (len(r.t) - 1)}}))
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=0.5)
    a = ap.parse_args()
    res = {"1": [], "2": []}
    for _ in range(a.repeat):
        for n in ("1", "2"):
            env = dict(os.environ, OPENBLAS_NUM_THREADS=n, MKL_NUM_THREADS=n)
            # two flights at once, as the sweep's and the shooting trim's two workers run
            ps = [subprocess.Popen([sys.executable, "-c", CHILD.format(d=a.duration)], env=env,
                                   stdout=subprocess.PIPE, text=True) for _ in range(2)]
            for p in ps:
                out, _ = p.communicate()
                res[n].append(json.loads(out.strip().splitlines()[-1])["ms_per_step"])
    m1, m2 = statistics.median(res["1"]), statistics.median(res["2"])
    print(json.dumps({"benchmark": "blas_threads", "ms_per_step_1_thread": res["1"],
                      "ms_per_step_2_threads": res["2"], "median_1": m1, "median_2": m2,
                      "ratio_1_over_2": m1 / m2, "cpu_count": os.cpu_count()}, indent=1))


if __name__ == "__main__":
    main()
