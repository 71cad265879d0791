"""The calibration map: shooting trims over a grid of two vehicle settings at a few flapping
frequencies; the 12 Hz mean pitch, the signs of the frequency trends (Fig. 12) and the
stability (Floquet multipliers) over the grid. The default vehicle is chosen on it
(docs/MODEL.md, "Calibrations").

    python studies/calibration_map.py [--x 'geometry.J1[0]=0.03,0.04,0.05']
        [--y 'fuselage.drag_area=0,0.0004,0.0007,0.001'] [--frequencies 8,12,16]
        [--vehicle FILE] [--workers 2] [--out results/studies/calibration_map]

Each grid point is a vehicle file written from --vehicle (default: the shipped one) with the
two settings replaced (``TABLE.KEY`` or ``TABLE.KEY[i]`` for a component of a vector) under
DIR/vehicles/, and an ``orni-exudyn sweep --method shooting`` over the frequencies into
DIR/sweeps/<point>/ (a rerun resumes from the saved points; an interrupted point is not
saved; ``--saved`` only redraws the map from what the sweeps saved). After every grid point DIR/map.csv and DIR/map.json (rows, parameters, versions) and
DIR/calibration_map.png are rewritten. The trend signs are those of the paper: mean speed
strictly rising, mean pitch and tail angle strictly falling with frequency.
"""
import argparse
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np

from orni_exudyn.io.results import write_rows_csv
from orni_exudyn.vehicle.vehicle_file import default_vehicle_path
from orni_exudyn.versions import versions

PITCH_TARGET_DEG = 3.21     # the paper's 12 Hz mean trim attitude (Sec. II.D, Figs. 5-6)


def parse_axis(spec: str) -> tuple[str, list[float]]:
    """'TABLE.KEY[i]=v1,v2,...' -> (key, values)."""
    try:
        key, vals = spec.split("=", 1)
        return key.strip(), [float(v) for v in vals.split(",")]
    except ValueError:
        raise SystemExit(f"calibration_map: bad axis {spec!r} (expected TABLE.KEY=v1,v2,...)")


def set_value(raw: dict, key: str, value: float) -> None:
    """Set TABLE.KEY or TABLE.KEY[i] in a vehicle-file dict (the default where absent)."""
    table, rest = key.split(".", 1)
    idx = None
    if rest.endswith("]"):
        rest, i = rest[:-1].split("[")
        idx = int(i)
    t = raw.setdefault(table, {})
    if idx is None:
        t[rest] = value
    else:
        t[rest] = list(t[rest])
        t[rest][idx] = value


def dump_toml(raw: dict) -> str:
    """A vehicle-file dict as TOML (flat tables of strings, numbers, booleans and lists)."""
    lines = []
    for table, kv in raw.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in kv.items()]
        lines.append("")
    return "\n".join(lines)


def _label(v: float) -> str:
    return f"{v:g}".replace("-", "m")


def point_vehicle(base: Path, out: Path, kx, vx, ky, vy) -> Path:
    raw = tomllib.loads(base.read_text())
    set_value(raw, kx, vx)
    set_value(raw, ky, vy)
    name = f"x{_label(vx)}_y{_label(vy)}"
    raw["vehicle"]["name"] = name
    raw["vehicle"]["description"] = f"calibration map point {kx}={vx}, {ky}={vy} from {base}"
    for k in ("main_wing", "tail_wing"):        # design paths relative to the base file
        cand = base.parent / raw["vehicle"][k]
        if cand.exists():
            raw["vehicle"][k] = str(cand.resolve())
    p = out / "vehicles" / f"{name}.vehicle.toml"
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(dump_toml(raw))
    return p


def max_modulus(trim: dict):
    mu = trim.get("floquet_multipliers") or []
    vals = [abs(complex(m["re"], m["im"])) if isinstance(m, dict) else abs(complex(*m))
            if isinstance(m, (list, tuple)) else abs(m) for m in mu]
    return max(vals) if vals else None


def strictly(xs, sign) -> bool:
    return len(xs) > 1 and all(sign * (b - a) > 0 for a, b in zip(xs, xs[1:]))


def summarise(rows: list[dict], freqs: list[float]) -> dict:
    """Per grid point: every frequency converged, the trend signs, all stable."""
    ok = [r for r in rows if r["converged"]]
    ok.sort(key=lambda r: r["frequency_hz"])
    full = len(ok) == len(freqs)
    U = [r["mean_speed_mps"] for r in ok]
    th = [r["mean_pitch_deg"] for r in ok]
    de = [r["tail_angle_deg"] for r in ok]
    p12 = [r["mean_pitch_deg"] for r in ok if r["frequency_hz"] == 12.0]
    two = len(ok) >= 2      # the trend signs over the frequencies that have an orbit
    return {"all_converged": full, "orbits": len(ok),
            "speed_rising": two and strictly(U, +1), "pitch_falling": two and strictly(th, -1),
            "tail_falling": two and strictly(de, -1),
            "all_stable": full and all(r["stable"] for r in ok),
            "pitch_12hz_deg": p12[0] if p12 else None}


def saved_trims(sweep_dir: Path, freqs) -> list[dict]:
    """The trims a sweep saved (points/f_*.json), for the frequencies asked."""
    out = []
    for f in freqs:
        p = sweep_dir / "points" / f"f_{f:07.3f}.json"
        if p.is_file():
            out.append(json.loads(p.read_text())["trim"])
    return out


def run_point(vfile: Path, sweep_dir: Path, freqs, workers: int) -> list[dict]:
    """The sweep of one grid point (resumes from its saved points); a point without an orbit
    makes the sweep exit non-zero, but its converged points and the failed one's reason are
    saved and read back."""
    cmd = ["orni-exudyn", "sweep", "--frequencies", ",".join(f"{f:g}" for f in freqs),
           "--method", "shooting", "--workers", str(workers), "--vehicle", str(vfile),
           "--out", str(sweep_dir), "--json"]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        last = (p.stderr.strip().splitlines() or ["?"])[-1]
        print(f"calibration_map: sweep of {vfile.name} exit {p.returncode}: {last}",
              file=sys.stderr)
        if p.returncode < 0 or p.returncode in (130, 143):
            raise KeyboardInterrupt     # interrupted: nothing of this point is summarised
    return saved_trims(sweep_dir, freqs)


def plot(rows, kx, xs, ky, ys, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    P = np.full((len(ys), len(xs)), np.nan)
    T = np.zeros((len(ys), len(xs)))
    S = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        i, j = ys.index(r["y"]), xs.index(r["x"])
        if r["pitch_12hz_deg"] is not None:
            P[i, j] = r["pitch_12hz_deg"]
        T[i, j] = r["speed_rising"] + r["pitch_falling"] + r["tail_falling"]
        S[i, j] = r["max_modulus"] if r["max_modulus"] is not None else np.nan
    fig, ax = plt.subplots(1, 3, figsize=(13, 4.2), constrained_layout=True)
    ext = dict(origin="lower", aspect="auto")
    im = ax[0].imshow(P, cmap="coolwarm", vmin=PITCH_TARGET_DEG - 4,
                      vmax=PITCH_TARGET_DEG + 4, **ext)
    fig.colorbar(im, ax=ax[0], label="12 Hz mean pitch (deg)")
    ax[0].set_title(f"12 Hz mean pitch (paper {PITCH_TARGET_DEG} deg)")
    im = ax[1].imshow(T, cmap="Greens", vmin=0, vmax=3, **ext)
    fig.colorbar(im, ax=ax[1], label="trends with the paper's sign (of 3)")
    ax[1].set_title("paper's trends held (of 3; over the orbits found)")
    im = ax[2].imshow(S, cmap="RdYlGn_r", vmin=0.8, vmax=1.2, **ext)
    fig.colorbar(im, ax=ax[2], label="largest |mu| over the frequencies")
    ax[2].set_title("stability (|mu| < 1 stable)")
    for a, M, fmt in ((ax[0], P, "{:.2f}"), (ax[1], T, "{:.0f}"), (ax[2], S, "{:.3f}")):
        a.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
        a.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
        a.set_xlabel(kx)
        a.set_ylabel(ky)
        for i in range(len(ys)):
            for j in range(len(xs)):
                if np.isfinite(M[i, j]):
                    a.text(j, i, fmt.format(M[i, j]), ha="center", va="center", fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--x", default="geometry.J1[0]=0.03,0.04,0.05")
    ap.add_argument("--y", default="fuselage.drag_area=0,0.0004,0.0007,0.001")
    ap.add_argument("--frequencies", default="8,12,16")
    ap.add_argument("--vehicle", default="")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/studies/calibration_map")
    ap.add_argument("--saved", action="store_true",
                    help="only redraw the map from the sweeps saved under --out (no new trims)")
    a = ap.parse_args(argv)
    kx, xs = parse_axis(a.x)
    ky, ys = parse_axis(a.y)
    try:
        freqs = [float(f) for f in a.frequencies.split(",")]
    except ValueError:
        sys.exit(f"calibration_map: bad --frequencies {a.frequencies!r}")
    base = Path(a.vehicle) if a.vehicle else default_vehicle_path()
    if not base.is_file():
        sys.exit(f"calibration_map: --vehicle: file not found: {base}")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    points, grid = [], []
    for vy in ys:
        for vx in xs:
            vfile = point_vehicle(base, out, kx, vx, ky, vy)
            sdir = out / "sweeps" / vfile.name[:-len(".vehicle.toml")]
            trims = (saved_trims(sdir, freqs) if a.saved else
                     run_point(vfile, sdir, freqs, a.workers))
            rows = []
            for t in trims:
                rows.append({"x": vx, "y": vy, "frequency_hz": t["frequency_hz"],
                             "converged": bool(t.get("converged")),
                             "reason": t.get("reason"),
                             "tail_angle_deg": t.get("tail_angle_deg"),
                             "mean_speed_mps": t.get("mean_speed_mps"),
                             "mean_pitch_deg": t.get("mean_pitch_deg"),
                             "p2p_pitch_deg": t.get("p2p_pitch_deg"),
                             "stable": bool(t.get("stable")),
                             "stability_verdict": t.get("stability_verdict"),
                             "max_floquet_modulus": max_modulus(t)})
            points += rows
            mods = [r["max_floquet_modulus"] for r in rows if r["max_floquet_modulus"]]
            g = {"x": vx, "y": vy, "vehicle": str(vfile), **summarise(rows, freqs),
                 "max_modulus": max(mods) if mods else None}
            grid.append(g)
            print(f"{kx}={vx:g} {ky}={vy:g}: " + ", ".join(
                f"{r['frequency_hz']:g} Hz U {r['mean_speed_mps'] or math.nan:.2f} "
                f"th {r['mean_pitch_deg'] or math.nan:.2f} de {r['tail_angle_deg'] or math.nan:.2f}"
                f" {r['stability_verdict']}" for r in rows) + f" | trends U+ {g['speed_rising']}"
                f" th- {g['pitch_falling']} de- {g['tail_falling']}", flush=True)
            meta = {"x": kx, "x_values": xs, "y": ky, "y_values": ys, "frequencies": freqs,
                    "base_vehicle": str(base), "pitch_target_deg": PITCH_TARGET_DEG,
                    "complete": len(grid) == len(xs) * len(ys), "versions": versions()}
            write_rows_csv(out / "map.csv", grid, f"calibration map {kx} x {ky} at {freqs} Hz")
            write_rows_csv(out / "points.csv", points, f"calibration map points {kx} x {ky}")
            (out / "map.json").write_text(json.dumps({**meta, "grid": grid, "points": points},
                                                     indent=1))
            plot(grid, kx, xs, ky, ys, out / "calibration_map.png")


if __name__ == "__main__":
    main()
