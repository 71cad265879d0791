"""The trim commands: trim (one frequency), sweep (Figs. 9-12) and run (the main job)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from orni_exudyn.cli.common import (DESIGN_OPTION_NAMES, FLIGHT_OPTIONS, FLOQUET_HELP,
                                  FLOQUET_METHODS, add_design_options, add_launch_options,
                                  design_args, launch_args, num, positive_int)
from orni_exudyn.cli.wings import modes, print_modes_text
from orni_exudyn.errors import InputError
from orni_exudyn.processes import DEFAULT_WORKERS
from orni_exudyn.trimming import DEFAULT_METHOD, TRIM_METHODS
from orni_exudyn.trimming.time_marching import TRIM_FREQ_RANGE


def add(sub) -> dict:
    """The commands' parsers; returns {command: (handler, {API argument: CLI option})}."""
    tr = sub.add_parser("trim", help="trimmed level flight at one flapping frequency")
    tr.add_argument("--frequency", type=num, required=True,
                    help=f"flapping frequency f (Hz, {TRIM_FREQ_RANGE[0]:g} <= value <= "
                         f"{TRIM_FREQ_RANGE[1]:g}: the trims' model range)")
    add_launch_options(tr)
    tr.add_argument("--initial-tail", type=num, default=None,
                    help="first guess of the tail angle delta_e (deg)")
    tr.add_argument("--max-time", type=num, default=None,
                    help="simulated-time limit of the time-marching search (s)")
    tr.add_argument("--method", choices=TRIM_METHODS, default=DEFAULT_METHOD,
                    help="shooting: periodic orbit by Newton + Floquet multipliers (default); "
                    "time: in-flight secant search waiting for the cycle means to settle")
    tr.add_argument("--workers", type=positive_int, default=DEFAULT_WORKERS,
                    help="processes for the shooting Jacobian flights")
    tr.add_argument("--floquet", choices=FLOQUET_METHODS, default=None, help=FLOQUET_HELP)
    add_design_options(tr)
    tr.add_argument("--out", metavar="DIR", help="write trim.json, time series and Fig. 7")
    tr.add_argument("--json", action="store_true", help="print the trim object as JSON")
    sw = sub.add_parser("sweep", help="trims over a frequency range (Figs. 9-12)")
    sw.add_argument("--frequencies", required=True, help="start:stop:step or f1,f2,...")
    sw.add_argument("--workers", type=positive_int, default=DEFAULT_WORKERS, help="parallel processes")
    add_launch_options(sw)
    sw.add_argument("--max-time", type=num, default=None,
                    help="simulated-time limit per time-marching trim (s)")
    sw.add_argument("--method", choices=TRIM_METHODS, default=DEFAULT_METHOD,
                    help="trim method of every point (see trim --help)")
    sw.add_argument("--floquet", choices=FLOQUET_METHODS, default=None, help=FLOQUET_HELP)
    add_design_options(sw)
    sw.add_argument("--out", metavar="DIR", help="points, sweep.csv/json and Figs. 9-12 "
                    "(a rerun resumes from the saved points)")
    sw.add_argument("--json", action="store_true", help="print the list of trim objects")
    r = sub.add_parser("run", help="main job: trimmed 12 Hz flight and the wing modes")
    add_design_options(r)
    r.add_argument("--out", default="results", metavar="DIR", help="output folder")
    r.add_argument("--max-time", type=num, default=None,
                   help="simulated-time limit of the time-marching 12 Hz trim search (s)")
    r.add_argument("--method", choices=TRIM_METHODS, default=DEFAULT_METHOD,
                   help="trim method of the 12 Hz flight (see trim --help)")
    trims = {**FLIGHT_OPTIONS, **DESIGN_OPTION_NAMES, "duration": "--max-time",
             "max_time_s": "--max-time", "method": "--method", "floquet": "--floquet",
             "workers": "--workers"}
    return {"trim": (trim, {**trims, "initial_tail_deg": "--initial-tail"}),
            "sweep": (sweep, trims),
            "run": (run, {**DESIGN_OPTION_NAMES, "duration": "--max-time",
                          "max_time_s": "--max-time", "method": "--method"})}


def print_trim(s: dict) -> None:
    state = "converged" if s["converged"] else f"NOT converged ({s['reason']})"
    print(f"trim at {s['frequency_hz']:g} Hz ({s.get('method', 'time')}): {state}")
    for k in ("tail_angle_deg", "mean_speed_mps", "mean_pitch_deg", "rms_pitch_deg",
              "p2p_pitch_deg", "mean_climb_rate_mps", "p2p_tail_tip_m", "cycles_simulated",
              "wall_time_s"):
        if isinstance(s.get(k), (int, float)):
            print(f"  {k:24s} {s[k]: .5g}")
    if s.get("floquet_modes"):
        print(f"  Floquet multipliers (stable: {s['stable']}; {s.get('stability_verdict')}):")
        for m in s["floquet_modes"]:
            re_, im_ = m["multiplier"]
            print(f"    {re_:+.4f}{im_:+.4f}i  |mu| {m['modulus']:.4f}  period "
                  f"{m['period_s']:.3g} s  damping {m['damping_ratio']:+.3f}  {m['label']}")


def trim(args) -> int:
    return run_trim(args.frequency, launch_args(args), args.max_time, args.initial_tail,
                     args.out, args.json, method=args.method, workers=args.workers,
                     designs=design_args(args), floquet=args.floquet)


def run_trim(f: float, launch: dict, max_time, initial_tail, out, as_json: bool,
              method: str, workers: int = DEFAULT_WORKERS, designs: dict | None = None,
              floquet: str | None = None) -> int:
    from orni_exudyn import api

    s = api.trim(f, method=method, launch=launch, initial_tail_deg=initial_tail,
                 max_time_s=max_time, workers=workers, floquet=floquet, out=out,
                 progress=True,       # on stderr, --json or not (stdout keeps the JSON)
                 **(designs or {}))
    if as_json:
        print(json.dumps(s, indent=1))
    else:
        print_trim(s)
        for f_ in s.get("files", []):
            print(f"  wrote {f_}")
    if not s["converged"]:
        print(f"orni-exudyn: error: no trim at {f:g} Hz: {s['reason']}", file=sys.stderr)
        return 2
    return 0


def print_sweep(pts: list) -> None:
    for p in pts:
        c = p.get("classification")
        why = (f" [{c['kind']}, from the orbits at "
               f"{' and '.join(f'{g:g}' for g in c['neighbours'])} Hz]" if c else "")
        if "mean_speed_mps" not in p:
            print(f"  {p['frequency_hz']:6.2f} Hz  NO  {p['reason']}{why}")
            continue
        st = p.get("stable")
        print(f"  {p['frequency_hz']:6.2f} Hz  {'ok ' if p['converged'] else 'NO '}{why}"
              f" delta_e {p['tail_angle_deg']:7.2f} deg  U {p['mean_speed_mps']:5.2f} m/s"
              f"  pitch {p['mean_pitch_deg']:6.2f} deg  p2p {p['p2p_pitch_deg']:5.2f} deg"
              f"  climb {p['mean_climb_rate_mps']:+.4f} m/s"
              + ("" if st is None else f"  {'stable' if st else 'UNSTABLE'}"))


def sweep(args) -> int:
    from orni_exudyn import api

    files = []
    try:
        pts, _ = api.sweep_with_files(args.frequencies, method=args.method,
                                  workers=args.workers, launch=launch_args(args),
                                  max_time_s=args.max_time, floquet=args.floquet,
                                  out=args.out, progress=not args.json, files=files,
                                  **design_args(args))
    finally:
        if not args.json:
            for f_ in files:
                print(f"  wrote {f_}")
    if args.json:
        print(json.dumps(pts, indent=1))
    else:
        print_sweep(pts)
    bad = [p for p in pts if not p["converged"]]
    if bad:
        names = ", ".join(f"{p['frequency_hz']:g}" for p in bad)
        print(f"orni-exudyn: error: no trim at {names} Hz ({bad[0]['reason']})",
              file=sys.stderr)
        return 2
    return 0


def run(args) -> int:
    """The main job: the wing modes and the trimmed 12 Hz flight."""
    from orni_exudyn import api

    if args.method == "shooting" and args.max_time is not None:   # before computing
        raise InputError("--max-time applies to the time-marching trim only",
                         "--max-time")
    res = {}
    designs = design_args(args)
    api.designs(**designs)   # checked before the modes are computed
    veh = api.load_vehicle(designs.get("vehicle"), designs.get("settings"))
    for name in ("main_wing", "tail_wing"):
        print(f"  run: the {name.replace('_', ' ')}'s modes and figures", file=sys.stderr,
              flush=True)
        s = modes(designs.get(name, getattr(veh, name)), None, args.out, True)
        print_modes_text(s)
        res[name] = s
    out = Path(args.out) / "modes_summary.json"
    out.write_text(json.dumps(res, indent=1))
    print(f"wrote {out}")
    return run_trim(12.0, {}, args.max_time, None, str(Path(args.out) / "trim_12Hz"),
                     False, method=args.method, designs=designs)
