"""The trimmed orbit against the time step (docs/MODEL.md#time-step, "The orbit against the
step"): shooting trims at each frequency and step, and at 12 Hz with one modelling choice
switched at a time.

    python studies/timestep_orbit.py [--frequencies 6.5,12,16] [--steps 5e-4,2.5e-4]
        [--switches] [--out DIR]

6.5 Hz starts from delta_e 9.53 deg (its orbit in the sweep); from there, as from the default
cold start, the shooting stalls on a fast nose-down state (21 m/s, 0.7 deg; measured
2026-12-22 at 0.5 and 0.25 ms), so its rows are not orbits: the sweep's continuation reaches it.
``--switches``: 12 Hz at 0.5 and 0.25 ms with the tail blind to its elastic incidence
and with coupling scheme 1. Rows are saved as they finish (``DIR/timestep_orbit.json``, with
the versions); a rerun skips the rows it has.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from orni_exudyn.trimming.shooting import shooting_trim
from orni_exudyn.versions import source_hash, versions

START_TAIL_DEG = {6.5: 9.53}
SWITCHES = {"tail_blind": {"tail_params": {"elastic_flow": False}},
            "scheme_1": {"coupling_order": 1}}


def row(f: float, dt: float, over: dict) -> dict:
    s, _, _ = shooting_trim(f, workers=2, initial_tail_deg=START_TAIL_DEG.get(f),
                            config_overrides={"dt": dt, **over})
    mods = [m["modulus"] for m in s.get("floquet_modes") or []]
    return {**{k: s.get(k) for k in ("converged", "reason", "tail_angle_deg",
                                     "mean_speed_mps", "mean_pitch_deg", "wall_time_s")},
            "max_floquet_modulus": max(mods) if mods else None}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frequencies", default="6.5,12,16")
    ap.add_argument("--steps", default="5e-4,2.5e-4")
    ap.add_argument("--switches", action="store_true")
    ap.add_argument("--out", default="results/studies/timestep_orbit")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "timestep_orbit.json"
    done = json.loads(path.read_text()).get("rows", {}) if path.exists() else {}
    freqs = [float(x) for x in a.frequencies.split(",")]
    steps = [float(x) for x in a.steps.split(",")]
    jobs = [(f"{f:g}@{dt:g}", f, dt, {}) for f in freqs for dt in steps]
    if a.switches:
        jobs += [(f"{name}@{dt:g}", 12.0, dt, over)
                 for name, over in SWITCHES.items() for dt in steps]
    tag = source_hash()
    for label, f, dt, over in jobs:
        if done.get(label, {}).get("source") == tag:
            continue
        done[label] = {**row(f, dt, over), "frequency_hz": f, "dt_s": dt, "source": tag}
        r = done[label]
        print(f"{label:22s} U {r['mean_speed_mps']:.3f} m/s  theta {r['mean_pitch_deg']:.3f} deg"
              f"  delta_e {r['tail_angle_deg']:.3f} deg  |mu| {r['max_floquet_modulus']}",
              flush=True)
        path.write_text(json.dumps({"rows": done, "versions": versions()}, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
