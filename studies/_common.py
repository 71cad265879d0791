"""Shared by the studies/ scripts: the sweep folder (resumable) and argument helpers."""
import argparse
from pathlib import Path

SWEEP_DIR = "results/studies/sweep"
PAPER_SWEEP = "6.5:16:0.5"   # the paper's frequencies (Sec. III)


def sweep_args(description: str) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--frequencies", default=PAPER_SWEEP, help="start:stop:step or f1,f2,...")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--method", choices=("shooting", "time"), default="shooting",
                    help="trim method of every point (orni-exudyn trim --help)")
    ap.add_argument("--sweep-dir", default=SWEEP_DIR,
                    help="saved trim points (shared by Figs. 8-12; a rerun resumes)")
    return ap.parse_args()


def run_sweep(a):
    """Trims of the requested frequencies, reusing every saved point of the same parameters."""
    import orni_exudyn as o

    pts, files = o.api.sweep_with_files(a.frequencies, workers=a.workers, out=a.sweep_dir,
                                        progress=True, method=getattr(a, "method", "shooting"))
    return pts, files, Path(a.sweep_dir)


def figure_main(doc: str, plot_fn) -> None:
    """main() of a Figs. 9-12 script: run/resume the sweep, draw one figure, print where."""
    a = sweep_args(doc.splitlines()[0])
    pts, files, d = run_sweep(a)
    from orni_exudyn.parametric.sweep import load_windows

    fig = plot_fn(d, pts, load_windows(d, pts))
    for f in files + ([fig] if fig else []):
        print(f"wrote {f}")
    bad = [p["frequency_hz"] for p in pts if not p["converged"]]
    if bad:
        print(f"no converged trim at {bad} Hz (see sweep.json for the residuals)")
