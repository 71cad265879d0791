"""Mode-count convergence of the 12 Hz orbit: means, main-wing tip amplitude and Floquet
multipliers against the number of main-wing and tail modes (the paper's 25 + 3 the reference).

    python studies/mode_convergence.py [--pairs 25:3,18:3,12:3,8:3,12:2] [--out DIR]

Each pair is a shooting trim at 12 Hz with copies of the vehicle's wing designs whose
``[reduction] n_modes`` is changed (nothing else). Writes ``DIR/mode_convergence.json`` and a
Markdown table ``DIR/mode_convergence.md``; a rerun reuses the finished pairs (saved as they
finish, keyed by the mode counts, the package's source hash and the vehicle's content hash). A pair passes when its
cycle means (speed, pitch, tail angle, flapping power) and the main-wing tip amplitude are within
0.5 % of the reference and every |mu| within 0.01 (the criteria of the mode-count choice,
docs/PERFORMANCE.md).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import orni_exudyn as o
from orni_exudyn.versions import source_hash, versions

MEANS = ("mean_speed_mps", "mean_pitch_deg", "tail_angle_deg", "mean_flapping_power_W",
         "p2p_tip_P1_m")
REL_TOL = 0.005     # means and amplitude: 0.5 % of the reference
MU_TOL = 0.01       # Floquet moduli


def _design_copy(name: str, n_modes: int, folder: Path) -> Path:
    """A copy of a shipped design file with ``[reduction] n_modes`` replaced."""
    src = Path(o.load_design(name).source)
    text = src.read_text()
    new, k = re.subn(r"(?m)^n_modes\s*=\s*\d+", f"n_modes = {n_modes}", text)
    if k != 1:
        sys.exit(f"mode_convergence: {src} has {k} 'n_modes =' lines, expected 1")
    p = folder / f"{name}_m{n_modes}.toml"
    p.write_text(new)
    return p


def _point(main_n: int, tail_n: int, folder: Path, workers: int) -> dict:
    veh = o.load_vehicle()
    mw = _design_copy(veh.main_wing, main_n, folder)
    tw = _design_copy(veh.tail_wing, tail_n, folder)
    s, res = o.trim(12.0, workers=workers, main_wing=str(mw), tail_wing=str(tw), progress=True,
                    record=True)
    row = {"main_modes": main_n, "tail_modes": tail_n, "converged": s["converged"],
           "reason": s["reason"], "wall_time_s": s["wall_time_s"],
           "designs": [o.load_design(str(mw)).content_hash(), o.load_design(str(tw)).content_hash()]}
    if res is not None:
        row.update({k: s.get(k) for k in MEANS if k in s})
        row["p2p_tip_P1_m"] = res.stats("tip_P1_left_dz_m", s["window_cycles"])["p2p"]
    row["moduli"] = sorted((m["modulus"] for m in s.get("floquet_modes", [])), reverse=True)
    return row


def _compare(rows: list[dict], ref: dict) -> None:
    for r in rows:
        if not (r["converged"] and ref["converged"]):
            r["passes"] = False
            continue
        rel = {k: abs(r[k] - ref[k]) / abs(ref[k]) for k in MEANS}
        dmu = [abs(a - b) for a, b in zip(r["moduli"], ref["moduli"])]
        r["relative_difference"] = rel
        r["max_modulus_difference"] = max(dmu) if dmu else None
        r["passes"] = (max(rel.values()) <= REL_TOL and dmu and max(dmu) <= MU_TOL
                       and len(r["moduli"]) == len(ref["moduli"]))


def _table(rows: list[dict]) -> str:
    head = ("| main + tail modes | U (m/s) | θ (deg) | δe (deg) | power (W) | tip p2p (mm) | "
            "largest rel. diff. | |μ| | max Δ|μ| | trim wall (s) | within 0.5 % / 0.01 |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n")
    out = []
    for r in rows:
        if not r["converged"]:
            out.append(f"| {r['main_modes']} + {r['tail_modes']} | no orbit: {r['reason']} |"
                       + " |" * 9)
            continue
        rel = r.get("relative_difference", {})
        out.append(
            f"| {r['main_modes']} + {r['tail_modes']} | {r['mean_speed_mps']:.4f} | "
            f"{r['mean_pitch_deg']:.4f} | {r['tail_angle_deg']:.4f} | "
            f"{r['mean_flapping_power_W']:.4f} | {1e3 * r['p2p_tip_P1_m']:.3f} | "
            f"{100 * max(rel.values()) if rel else 0:.3f} % | "
            f"{' / '.join(f'{m:.3f}' for m in r['moduli'])} | "
            f"{r.get('max_modulus_difference') or 0:.4f} | {r['wall_time_s']:.0f} | "
            f"{'yes' if r.get('passes') else 'no'} |")
    return head + "\n".join(out) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", default="25:3,18:3,12:3,8:3,12:2",
                    help="main:tail mode counts; the first is the reference")
    ap.add_argument("--out", default="results/studies/mode_convergence")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    try:
        pairs = [tuple(int(x) for x in p.split(":")) for p in a.pairs.split(",")]
        assert pairs and all(len(p) == 2 and min(p) > 0 for p in pairs)
    except (ValueError, AssertionError):
        print(f"mode_convergence: --pairs: expected main:tail counts like 25:3,12:3, got "
              f"{a.pairs!r}", file=sys.stderr)
        return 2
    out = Path(a.out)
    (out / "designs").mkdir(parents=True, exist_ok=True)
    done_p = out / "points.json"
    done = json.loads(done_p.read_text()) if done_p.exists() else {}
    rows = []
    for m, t in pairs:
        key = f"{m}:{t}|{source_hash()[:16]}|{o.load_vehicle().content_hash()[:16]}"
        if key not in done:
            done[key] = _point(m, t, out / "designs", a.workers)
            done_p.write_text(json.dumps(done, indent=1))   # progress kept as it goes
        rows.append(done[key])
    _compare(rows, rows[0])
    (out / "mode_convergence.json").write_text(json.dumps(
        {"rows": rows, "reference": f"{pairs[0][0]} + {pairs[0][1]}", "rel_tol": REL_TOL,
         "modulus_tol": MU_TOL, "versions": versions()}, indent=1))
    (out / "mode_convergence.md").write_text(_table(rows))
    print(_table(rows))
    print(f"wrote {out / 'mode_convergence.json'} and {out / 'mode_convergence.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
