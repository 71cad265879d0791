"""Reduction-basis convergence of a main-wing design: tethered cycle means and the 12 Hz orbit
against a reference basis of >= 100 normal modes with static-correction shapes.

    python studies/mode_convergence.py [--designs main_wing,main_wing_flat_strips]
        [--bases 100+12+30,12+0+12,25+0+0] [--doubled] [--no-trim] [--out DIR]

A basis is ``modes+inertial+strip``: the design's ``[reduction] n_modes``, ``inertial_shapes``
and ``strip_shapes`` (fem/reduction.py), written into a copy of the design file (nothing else
changes; the tail keeps its own basis). The first basis is the reference. ``--doubled`` adds,
per design, a copy of the shipped design with twice its ``n_modes`` (its shapes kept). For every
basis: a tethered run at the reference orbit's condition (12 Hz, 11.7 m/s, 2.9 deg: the wings'
mean x- and z-force, power, tip amplitude) and, unless ``--no-trim``, the 12 Hz shooting trim.
A basis passes when its orbit is within 0.5 % of the reference in speed and pitch and 0.05 deg
in the tail angle (the criteria of docs/PERFORMANCE.md, "Reduction basis"). Rows are saved as
they finish (``DIR/points.json``, keyed by design, basis, the package's source hash and the
vehicle's content hash; a rerun reuses them); ``DIR/mode_convergence.json`` and ``.md`` at the end.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import orni_exudyn as o
from orni_exudyn.fem.design import write_design
from orni_exudyn.fem.design_settings import with_design_settings
from orni_exudyn.versions import source_hash, versions

TETHER = (12.0, 11.7, 2.9)      # f [Hz], U [m/s], pitch [deg]: the 12 Hz orbit's mean state
TETHER_KEYS = ("mean_wing_thrust_N", "mean_wing_lift_N", "mean_flapping_power_W",
               "p2p_tip_P1_dz_m")
REL_TOL = 0.005                 # orbit speed and pitch: 0.5 % of the reference
TAIL_TOL_DEG = 0.05             # orbit tail angle


def parse_basis(text: str) -> tuple[int, int, int]:
    m, i, s = (int(x) for x in text.split("+"))
    if m <= 0 or i < 0 or s < 0:
        raise ValueError(text)
    return m, i, s


def design_copy(name: str, basis: tuple[int, int, int], folder: Path) -> Path:
    """A copy of a design with its ``[reduction]`` counts replaced, as a design file."""
    m, i, s = basis
    d = with_design_settings(o.load_design(name), {
        "reduction.n_modes": m, "reduction.inertial_shapes": i, "reduction.strip_shapes": s})
    return write_design(d, folder / f"{Path(name).stem}_{m}_{i}_{s}.toml",
                        f"mode_convergence: {name} with the basis {m}+{i}+{s}")


def shipped_basis(name: str) -> tuple[int, int, int]:
    r = o.load_design(name).reduction
    return r["n_modes"], r.get("inertial_shapes", 0), r.get("strip_shapes", 0)


def point(name: str, basis, folder: Path, workers: int, trim: bool) -> dict:
    p = design_copy(name, basis, folder)
    row = {"design": name, "basis": "+".join(map(str, basis)),
           "coordinates": sum(basis), "design_hash": o.load_design(str(p)).content_hash()}
    t = o.tethered(*TETHER, main_wing=str(p))
    row["tethered"] = {k: t[k] for k in TETHER_KEYS}
    row["tethered_wall_s"] = t["wall_time_s"]
    if trim:
        s = o.trim(TETHER[0], workers=workers, main_wing=str(p), progress=True)
        row["trim"] = {k: s.get(k) for k in ("converged", "reason", "mean_speed_mps",
                                            "mean_pitch_deg", "tail_angle_deg",
                                            "mean_flapping_power_W", "wall_time_s")}
        row["trim"]["largest_modulus"] = max(
            (m["modulus"] for m in s.get("floquet_modes", [])), default=None)
    return row


def compare(rows: list[dict], ref: dict) -> None:
    for r in rows:
        t, rt = r["tethered"], ref["tethered"]
        r["tethered_rel_diff"] = {k: abs(t[k] - rt[k]) / abs(rt[k]) for k in TETHER_KEYS}
        a, b = r.get("trim"), ref.get("trim")
        if a and b and a["converged"] and b["converged"]:
            du = abs(a["mean_speed_mps"] - b["mean_speed_mps"]) / b["mean_speed_mps"]
            dth = abs(a["mean_pitch_deg"] - b["mean_pitch_deg"]) / abs(b["mean_pitch_deg"])
            dte = abs(a["tail_angle_deg"] - b["tail_angle_deg"])
            r["orbit_diff"] = {"speed_rel": du, "pitch_rel": dth, "tail_angle_deg": dte}
            r["passes"] = du <= REL_TOL and dth <= REL_TOL and dte <= TAIL_TOL_DEG
        elif a:
            r["passes"] = False


def table(rows: list[dict]) -> str:
    out = ["| design | basis (modes+inertial+strip) | coords | tethered X (N) | Z (N) | "
           "power (W) | tip p2p (mm) | orbit U (m/s) | θ (deg) | δe (deg) | |μ|max | "
           "ΔU / Δθ / Δδe | within 0.5 % / 0.05° |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = r["tethered"]
        cells = [r["design"], r["basis"], str(r["coordinates"]),
                 f"{t['mean_wing_thrust_N']:.5f}", f"{t['mean_wing_lift_N']:.4f}",
                 f"{t['mean_flapping_power_W']:.3f}", f"{1e3 * t['p2p_tip_P1_dz_m']:.3f}"]
        tr = r.get("trim")
        if tr and tr["converged"]:
            d = r.get("orbit_diff")
            cells += [f"{tr['mean_speed_mps']:.4f}", f"{tr['mean_pitch_deg']:.4f}",
                      f"{tr['tail_angle_deg']:.4f}", f"{tr['largest_modulus']:.4f}",
                      (f"{100 * d['speed_rel']:.2f} % / {100 * d['pitch_rel']:.2f} % / "
                       f"{d['tail_angle_deg']:.3f}°") if d else "",
                      "yes" if r.get("passes") else "no"]
        elif tr:
            cells += [f"no orbit: {tr['reason']}"] + [""] * 5
        else:
            cells += [""] * 6
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", default="main_wing,main_wing_flat_strips")
    ap.add_argument("--bases", default="100+12+30,12+0+12,25+0+0",
                    help="modes+inertial+strip counts; the first is the reference")
    ap.add_argument("--doubled", action="store_true",
                    help="add the shipped basis and a copy with twice its n_modes")
    ap.add_argument("--no-trim", action="store_true", help="tethered runs only")
    ap.add_argument("--out", default="results/studies/mode_convergence")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    try:
        bases = [parse_basis(b) for b in a.bases.split(",")]
    except ValueError:
        print(f"mode_convergence: --bases: expected modes+inertial+strip counts like "
              f"100+12+30,12+0+12, got {a.bases!r}", file=sys.stderr)
        return 2
    out = Path(a.out)
    (out / "designs").mkdir(parents=True, exist_ok=True)
    done_p = out / "points.json"
    done = json.loads(done_p.read_text()) if done_p.exists() else {}
    tag = f"{source_hash()[:16]}|{o.load_vehicle().content_hash()[:16]}"
    rows = []
    for name in a.designs.split(","):
        mine = list(bases)
        if a.doubled:
            m, i, s = shipped_basis(name)
            mine += [(m, i, s), (2 * m, i, s)]
        drows = []
        for b in dict.fromkeys(mine):
            key = f"{name}|{'+'.join(map(str, b))}|{int(not a.no_trim)}|{tag}"
            if key not in done:
                done[key] = point(name, b, out / "designs", a.workers, not a.no_trim)
                done_p.write_text(json.dumps(done, indent=1))   # progress kept as it goes
            drows.append(done[key])
        compare(drows, drows[0])
        rows += drows
    (out / "mode_convergence.json").write_text(json.dumps(
        {"rows": rows, "tethered_condition": TETHER, "rel_tol": REL_TOL,
         "tail_tol_deg": TAIL_TOL_DEG, "versions": versions()}, indent=1))
    (out / "mode_convergence.md").write_text(table(rows))
    print(table(rows))
    print(f"wrote {out / 'mode_convergence.json'} and {out / 'mode_convergence.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
