"""The trimmed orbit against the time step (docs/MODEL.md#time-step, "The orbit against the
step"): shooting trims at each frequency and step, and at 12 Hz with one modelling choice
switched at a time.

    python studies/timestep_orbit.py [--frequencies 6.5,12,16] [--steps 5e-4,2.5e-4]
        [--switches] [--cross] [--locate 5] [--out DIR]

6.5 Hz starts from delta_e 9.53 deg (its orbit in the sweep); from there, as from the default
cold start, the shooting stalls on a fast nose-down state (21 m/s, 0.7 deg; measured
2026-12-22 at 0.5 and 0.25 ms), so its rows are not orbits: the sweep's continuation reaches it.
``--switches``: 12 Hz at 0.5 and 0.25 ms with the tail blind to its elastic incidence
and with coupling scheme 1. ``--cross``: each frequency trimmed again at the first two steps,
each from the other's orbit (two starts of one step: the location's spread). ``--locate K``
(default 5): every orbit located to 1/K of the shooting trim's residual and distance
tolerances, because the step's effect (0.01-0.03 deg) is the size of the default location
(0.01 deg of pitch and delta_e; ``--frequencies 16 --steps 3.125e-4,2.777778e-4 --cross
--locate 1`` shows the spread at the defaults, docs/MODEL.md#time-step). Rows are saved as
they finish (``DIR/timestep_orbit.json``, with the versions); a rerun skips the rows it has.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from orni_exudyn.trimming.shooting import SHOOTING_SETTINGS, shooting_trim
from orni_exudyn.versions import source_hash, versions

START_TAIL_DEG = {6.5: 9.53}
SWITCHES = {"tail_blind": {"tail_params": {"elastic_flow": False}},
            "scheme_1": {"coupling_order": 1}}


#: the shooting tolerances divided by --locate (the elastic periodicity is not: at 1/5 of
#: it the 16 Hz orbits are unchanged to 1e-4 deg)
LOCATE_KEYS = ("tol_speed_mps", "tol_pitch_rate_deg_s", "tol_pitch_deg", "tol_climb_mps",
               "tol_distance_speed_mps", "tol_distance_pitch_deg",
               "tol_distance_pitch_rate_deg_s", "tol_distance_tail_deg")


def locate_options(k: float) -> dict:
    """The shooting options with the residual and distance tolerances divided by k."""
    return {key: SHOOTING_SETTINGS[key].default / k for key in LOCATE_KEYS}


def row(f: float, dt: float, over: dict, locate: float = 5.0, start=None):
    """One trim at step dt (from the default cold start, or from the orbit ``start`` of
    another step): (row dict, its OrbitState)."""
    s, _, orbit = shooting_trim(f, workers=2, initial_state=start,
                                initial_tail_deg=None if start else START_TAIL_DEG.get(f),
                                options=locate_options(locate),
                                config_overrides={"dt": dt, **over})
    mods = [m["modulus"] for m in s.get("floquet_modes") or []]
    return {**{k: s.get(k) for k in ("converged", "reason", "tail_angle_deg",
                                     "mean_speed_mps", "mean_pitch_deg", "wall_time_s")},
            "max_floquet_modulus": max(mods) if mods else None}, orbit


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frequencies", default="6.5,12,16")
    ap.add_argument("--steps", default="5e-4,2.5e-4")
    ap.add_argument("--switches", action="store_true")
    ap.add_argument("--locate", type=float, default=5.0,
                    help="locate every orbit to 1/LOCATE of the default tolerances")
    ap.add_argument("--cross", action="store_true",
                    help="also trim each frequency at the first two steps from the other "
                         "step's orbit: how far two starts of one step end apart (the location)")
    ap.add_argument("--out", default="results/studies/timestep_orbit")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "timestep_orbit.json"
    done = json.loads(path.read_text()).get("rows", {}) if path.exists() else {}
    freqs = [float(x) for x in a.frequencies.split(",")]
    steps = [float(x) for x in a.steps.split(",")]
    if not a.locate >= 1.0:
        print(f"timestep_orbit: --locate must be >= 1, got {a.locate:g}", file=sys.stderr)
        return 2
    jobs = [(f"{f:g}@{dt:g}", f, dt, {}) for f in freqs for dt in steps]
    if a.switches:
        jobs += [(f"{name}@{dt:g}", 12.0, dt, over)
                 for name, over in SWITCHES.items() for dt in steps]
    if a.cross and len(steps) >= 2:    # (label, f, dt, over, the step whose orbit starts it)
        jobs += [(f"{f:g}@{dt:g} from {o:g}", f, dt, {}, o) for f in freqs
                 for dt, o in ((steps[0], steps[1]), (steps[1], steps[0]))]
    tag = source_hash()
    orbits = {}
    for label, f, dt, over, *frm in jobs:
        if done.get(label, {}).get("source") == tag and done[label].get("locate") == a.locate:
            continue
        start = None
        if frm:
            key = f"{f:g}@{frm[0]:g}"
            if key not in orbits:      # resumed: the starting orbit is flown again
                orbits[key] = row(f, frm[0], {}, a.locate)[1]
            start = orbits[key]
        r, orbits[label] = row(f, dt, over, a.locate, start)
        done[label] = {**r, "frequency_hz": f, "dt_s": dt, "locate": a.locate,
                       "started_from_dt_s": frm[0] if frm else None, "source": tag}
        r = done[label]
        print(f"{label:22s} U {r['mean_speed_mps']:.3f} m/s  theta {r['mean_pitch_deg']:.3f} deg"
              f"  delta_e {r['tail_angle_deg']:.3f} deg  |mu| {r['max_floquet_modulus']}",
              flush=True)
        path.write_text(json.dumps({"rows": done, "versions": versions()}, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
