"""Paper Fig. 12: mean trimmed states (tail angle, speed, pitch, p2p pitch) vs frequency.

    python studies/fig12_means.py [--frequencies 6.5:14:0.5] [--workers 2]
                      [--sweep-dir results/studies/sweep]

Trims every frequency (or reuses the points saved in --sweep-dir by any Fig. 8-12 script:
the first of them pays for the sweep, README "Studies"), writes sweep.csv / sweep.json and the
figure into the sweep folder and prints where.
"""
from _common import run_sweep, sweep_args

from orni_exudyn.plots import plot_fig12


def main():
    a = sweep_args(__doc__.splitlines()[0])
    pts, files, d = run_sweep(a)
    fig = plot_fig12(d, pts)
    for f in files + ([fig] if fig else []):
        print(f"wrote {f}")
    bad = [p["frequency_hz"] for p in pts if not p["converged"]]
    if bad:
        print(f"no converged trim at {bad} Hz (see sweep.json for the residuals)")


if __name__ == "__main__":
    main()
