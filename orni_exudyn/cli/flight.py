"""The flight commands: fly (free flight), tethered (the wind tunnel), fsi-compare (the paper's
Figs. 5-6) and animate (a saved flight)."""
from __future__ import annotations

import json
import math
from pathlib import Path

from orni_exudyn.cli.common import (DESIGN_OPTION_NAMES, FLIGHT_OPTIONS, add_design_options,
                                  add_launch_options, design_args, exit_status,
                                  flight_option, launch_args, num, positive_int)
from orni_exudyn.errors import InputError
from orni_exudyn.vehicle.config import DEFAULT_DT, FSI_ORBIT_FREQUENCY, FSI_PITCH_DEG


def add(sub) -> dict:
    """The commands' parsers; returns {command: (handler, {API argument: CLI option})}."""
    f = sub.add_parser("fly", help="free flight of the default vehicle")
    flight_option(f, "--frequency", "frequency_hz", required=True)
    flight_option(f, "--tail-angle", "vehicle.tail_angle_deg", "default: the vehicle's")
    flight_option(f, "--duration", "duration", default=2.0)
    f.add_argument("--dt", type=num, default=None,
                   help=f"time step (s; default: {DEFAULT_DT:g}, docs/MODEL.md#time-step)")
    f.add_argument("--dof", default="longitudinal", choices=("longitudinal", "6dof"),
                   help="degrees of freedom of the free flight")
    add_launch_options(f)
    f.add_argument("--no-aero", action="store_true", help="no aerodynamic loads (vacuum)")
    f.add_argument("--no-gravity", action="store_true", help="switch gravity off")
    add_design_options(f)
    f.add_argument("--out", metavar="DIR", help="write time series, parameters and figure")
    f.add_argument("--animate", metavar="FILE", default=None,
                   help="write an animation of the last 2 flapping cycles (.gif, or .mp4 with "
                   "ffmpeg): deformed wings, tail and fuselage, 40 frames")
    f.add_argument("--solution-file", metavar="FILE", default=None,
                   help="write Exudyn's solution file (every coordinate each 1 ms) for its "
                   "SolutionViewer (docs/USER_GUIDE.md#free-flight-fly-and-animate)")
    f.add_argument("--json", action="store_true", help="print one JSON summary object")
    te = sub.add_parser("tethered", help="wind-tunnel run: fuselage held in a uniform inflow")
    flight_option(te, "--frequency", "frequency_hz", "0 = steady", required=True)
    flight_option(te, "--speed", "tether_speed", required=True)
    flight_option(te, "--pitch", "tether_pitch_deg", required=True)
    flight_option(te, "--amplitude", "vehicle.kappa_amplitude_deg", "default: the vehicle's")
    te.add_argument("--rigid", action="store_true", help="freeze the elastic modes")
    flight_option(te, "--duration", "duration", "default: 0.25 s + 14 cycles")
    flight_option(te, "--dt", "dt", f"default {DEFAULT_DT:g}")
    add_design_options(te)
    te.add_argument("--out", metavar="DIR", help="write time series, parameters and figure")
    te.add_argument("--json", action="store_true", help="print one JSON summary object")
    fc = sub.add_parser("fsi-compare", help="FSI on/off phases (paper Figs. 5-6)")
    flight_option(fc, "--frequency", "frequency_hz", default=FSI_ORBIT_FREQUENCY)
    flight_option(fc, "--pitch", "tether_pitch_deg", default=FSI_PITCH_DEG)
    fc.add_argument("--speed", type=num, default=None,
                    help=f"inflow speed (m/s; default: the mean speed of the vehicle's own "
                         f"{FSI_ORBIT_FREQUENCY:g} Hz orbit, trimmed first)")
    add_design_options(fc)
    fc.add_argument("--out", metavar="DIR", help="write Fig. 5 and Fig. 6 PNGs and a JSON")
    fc.add_argument("--json", action="store_true", help="print one JSON object")
    an = sub.add_parser("animate", help="animate a saved flight (the folder of fly --out)")
    an.add_argument("run_dir", metavar="RUN_DIR", help="folder written by `fly --out`")
    an.add_argument("--out", metavar="FILE", default=None,
                    help="animation file, .gif or .mp4 (default: RUN_DIR/flight.gif)")
    an.add_argument("--cycles", type=num, default=2.0, help="last flapping cycles shown")
    an.add_argument("--frames", type=positive_int, default=40, help="number of frames")
    return {"fly": (fly, {**FLIGHT_OPTIONS, **DESIGN_OPTION_NAMES, "dof": "--dof",
                          "solution_file": "--solution-file", "animate": "--animate"}),
            "tethered": (tethered, {**FLIGHT_OPTIONS, **DESIGN_OPTION_NAMES,
                                    "speed_mps": "--speed",
                                    "pitch_deg": "--pitch", "amplitude_deg": "--amplitude"}),
            "fsi-compare": (fsi_compare, {**FLIGHT_OPTIONS, **DESIGN_OPTION_NAMES,
                                          "speed_mps": "--speed",
                                          "pitch_deg": "--pitch"}),
            "animate": (animate, {})}


def fly(args) -> int:
    from orni_exudyn import api

    s, res = api.fly(args.frequency, tail_angle_deg=args.tail_angle, duration=args.duration,
                     dt=args.dt, dof=args.dof, launch=launch_args(args), aero=not args.no_aero,
                     gravity=not args.no_gravity, out=args.out, animate=args.animate,
                     solution_file=args.solution_file, progress=args.duration >= 1.0,
                     record=True, **design_args(args))
    files = s.get("files", [])
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        print(f"flew {s['duration_s']:.3f} s at {s['frequency_hz']:g} Hz in {s['wall_time_s']:.1f} s"
              f" wall: final position {s['final_position_m']}, pitch {s['final_pitch_deg']:.2f} deg")
        for f_ in files:
            print(f"  wrote {f_}")
    return exit_status(res.status, "flight")


def tethered(args) -> int:
    from orni_exudyn import api

    s, r = api.tethered(args.frequency, args.speed, args.pitch, amplitude_deg=args.amplitude,
                        rigid=args.rigid, duration=args.duration, dt=args.dt, out=args.out,
                        progress=True, record=True, **design_args(args))
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        for k, v in s.items():
            if k.startswith("mean_"):
                print(f"  {k:32s} {v: .5g}")
    return exit_status(r.status, "run")


def fsi_compare(args) -> int:
    from orni_exudyn import api

    res = api.fsi_compare(args.frequency, args.pitch, args.speed, out=args.out, progress=True,
                          **design_args(args))
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        print(f"{'':24s} {'orni-exudyn':>12s} {'paper':>8s}")
        for k in ("bending_phase_deg_fsi_on", "bending_phase_deg_fsi_off",
                  "twist_phase_deg_fsi_on", "twist_phase_deg_fsi_off", "max_twist_strip"):
            print(f"{k:26s} {res[k]:12.1f} {res['paper'][k]:8.1f}")
        print(f"{'twist amplitude on / off':26s} {res['twist_amplitude_deg_fsi_on']:6.2f} / "
              f"{res['twist_amplitude_deg_fsi_off']:.2f} deg (paper: the same), inflow "
              f"{res['speed_mps']:g} m/s")
    return 0


def animate(args) -> int:
    from orni_exudyn.io.plots import animate_flight, check_animation_path
    from orni_exudyn.io.results import load_run
    from orni_exudyn.multibody.wingmodel import run_wings

    d = Path(args.run_dir)
    if not d.is_dir():
        raise InputError(f"{str(d)!r} is not a folder", "RUN_DIR")
    out = Path(args.out) if args.out else d / "flight.gif"
    check_animation_path(out)
    if not (args.cycles > 0 and math.isfinite(args.cycles)):
        raise InputError(f"must be > 0, got {args.cycles:g}", "--cycles")
    if args.frames < 2 or args.frames > 2000:
        raise InputError(f"must be 2-2000, got {args.frames}", "--frames")
    res = load_run(d)
    if len(res.t) < 2:
        raise InputError("the run has fewer than two samples", "RUN_DIR")
    p, n = animate_flight(res, run_wings(res), out, frames=args.frames, cycles=args.cycles)
    print(f"wrote {p} ({n} frames)")
    return 0
