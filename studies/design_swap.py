"""Fly your own wing: the default main wing and two variants through the
same 12 Hz shooting trim, tabulated (mass, first frequencies, trim delta_e, speed, pitch,
power, phugoid multiplier).

    python studies/design_swap.py [--out results/studies/design_swap] [--workers 2]

Variants (written as design files into --out, then flown with FlightConfig.main_design, the
same path as `--main-wing FILE`):
- ``thick_le1``: the LE1 rod 3 mm instead of Table 1's 2 mm (stiffer inner leading edge);
- ``rectangle``: the quarter-ellipse planform replaced by a rectangle of the same root chord
  and span (27 % more area; the same stiffeners and calibrated line mass).
Writes design_swap.csv and design_swap.json (with the designs' content hashes).
"""
import argparse
import json
from pathlib import Path

import orni_exudyn as o


def variants(out: Path) -> dict:
    from orni_exudyn.fem.design import design_dir

    src = (design_dir() / "main_wing.toml").read_text()
    i = src.index('name = "LE1"')
    j = src.index("[[stiffeners]]", i)
    thick = (src[:i] + src[i:j].replace("thickness = 2.0e-3", "thickness = 3.0e-3") + src[j:])
    thick = thick.replace('name = "main_wing"', 'name = "thick_le1"', 1)
    rect = src.replace('family = "quarter_ellipse"', 'family = "rectangle"', 1)
    rect = rect.replace('name = "main_wing"', 'name = "rectangle"', 1)
    files = {"default": "main_wing"}
    for name, text in (("thick_le1", thick), ("rectangle", rect)):
        p = out / f"{name}.toml"
        p.write_text(text)
        files[name] = str(p.resolve())
    return files


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/studies/design_swap")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--frequency", type=float, default=12.0)
    a = ap.parse_args()
    from orni_exudyn.io.results import write_rows_csv
    from orni_exudyn.multibody.wingmodel import reduce_wing

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name, design in variants(out).items():
        rw = reduce_wing(design)
        s = o.trim(a.frequency, workers=a.workers, main_wing=design)
        mu = max((m["modulus"] for m in s.get("floquet_modes", [])), default=None)
        row = {"variant": name, "design_hash": rw.design.content_hash()[:16],
               "mass_g": 1e3 * rw.mass, "f1_hz": float(rw.frequencies_hz[0]),
               "first_bending_hz": float(rw.frequencies_hz[rw.first_bending_mode() - 1])
               if rw.first_bending_mode() else None,
               "converged": s["converged"], "tail_angle_deg": s.get("tail_angle_deg"),
               "mean_speed_mps": s.get("mean_speed_mps"),
               "mean_pitch_deg": s.get("mean_pitch_deg"),
               "mean_flapping_power_W": s.get("mean_flapping_power_W"),
               "phugoid_modulus": mu, "reason": s.get("reason")}
        rows.append(row)
        print(json.dumps(row), flush=True)
    write_rows_csv(out / "design_swap.csv", rows, f"design swap at {a.frequency} Hz")
    (out / "design_swap.json").write_text(json.dumps(rows, indent=1))
    print("\n| variant | mass [g] | f1 / first bending [Hz] | δe [°] | U [m/s] | θ [°] | "
          "power [W] | phugoid |μ| |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        if not r["converged"]:
            fb = r["first_bending_hz"]
            print(f"| {r['variant']} | {r['mass_g']:.2f} | {r['f1_hz']:.1f} / "
                  f"{'-' if fb is None else f'{fb:.1f}'} | no orbit: {r['reason']} |||||")
            continue
        print(f"| {r['variant']} | {r['mass_g']:.2f} | {r['f1_hz']:.1f} / "
              f"{r['first_bending_hz']:.1f} | {r['tail_angle_deg']:.2f} | "
              f"{r['mean_speed_mps']:.2f} | {r['mean_pitch_deg']:.2f} | "
              f"{r['mean_flapping_power_W']:.2f} | {r['phugoid_modulus']:.3f} |")


if __name__ == "__main__":
    main()
