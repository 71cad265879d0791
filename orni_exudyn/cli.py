"""Command line: a thin layer over the Python API.

    orni-exudyn modes DESIGN [--modes N] [--json] [--plot DIR] [--no-cache]
    orni-exudyn run [--out DIR]          main job: the trimmed 12 Hz flight (Fig. 7) + wing modes
    orni-exudyn designs                  list the built-in designs
    orni-exudyn fly | tethered | fsi-compare | trim | sweep ...   see --help of each
    orni-exudyn study PLAN.toml --out DIR [--workers N] [--scheduler tcp://HOST:PORT]
    --set TABLE.KEY=VALUE (repeatable) on every command with --vehicle: a vehicle setting

Every user error prints one line ``orni-exudyn: error: ...`` and exits with status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from pathlib import Path

from orni_exudyn._version import __version__
from orni_exudyn.errors import InputError, OrniError
from orni_exudyn.processes import DEFAULT_WORKERS
from orni_exudyn.trimming import DEFAULT_METHOD, TRIM_METHODS
from orni_exudyn.vehicle.config import DEFAULT_DT, FSI_ORBIT_FREQUENCY, FSI_PITCH_DEG


class _Parser(argparse.ArgumentParser):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        # a value like -1e9 or -.5e-3 is a negative number, not an option (argparse's own
        # pattern knows -1 and -1.5 only: "--launch-force -1e9" said "expected one argument")
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def error(self, message):  # one line, exit 2 (argparse default prints usage too)
        raise InputError(message)


#: the hand-launch options: CLI option -> vehicle.LAUNCH_SETTINGS name (help from the declaration)
LAUNCH_OPTIONS = {"--launch-force": "launch_force", "--launch-angle": "launch_angle_deg",
                  "--launch-time": "launch_time", "--launch-speed": "launch_speed",
                  "--initial-pitch": "initial_pitch_deg"}
#: the CLI option of an API setting, per command (errors name what the user typed)
_FLIGHT_OPTIONS = {"frequency_hz": "--frequency", "dt": "--dt", "duration": "--duration",
                   "tail_angle_deg": "--tail-angle",
                   **{name: opt for opt, name in LAUNCH_OPTIONS.items()}}
_DESIGN_OPTIONS = {"vehicle": "--vehicle", "main_wing": "--main-wing", "tail_wing": "--tail-wing"}
_OPTION_OF = {"fly": {**_FLIGHT_OPTIONS, **_DESIGN_OPTIONS, "dof": "--dof",
                      "solution_file": "--solution-file", "animate": "--animate"},
              "tethered": {**_FLIGHT_OPTIONS, **_DESIGN_OPTIONS, "frequency": "--frequency",
                           "speed_mps": "--speed", "pitch_deg": "--pitch",
                           "amplitude_deg": "--amplitude"},
              "fsi-compare": {**_FLIGHT_OPTIONS, **_DESIGN_OPTIONS, "frequency": "--frequency",
                              "speed_mps": "--speed", "pitch_deg": "--pitch"},
              "trim": {**_FLIGHT_OPTIONS, **_DESIGN_OPTIONS, "duration": "--max-time",
                       "max_time_s": "--max-time", "initial_tail_deg": "--initial-tail",
                       "method": "--method", "floquet": "--floquet"},
              "sweep": {**_FLIGHT_OPTIONS, **_DESIGN_OPTIONS, "duration": "--max-time",
                        "max_time_s": "--max-time", "method": "--method",
                        "floquet": "--floquet"},
              "run": {**_DESIGN_OPTIONS, "duration": "--max-time", "max_time_s": "--max-time",
                      "method": "--method"},
              "study": {"plan": "PLAN", "out": "--out", "workers": "--workers",
                        "engine": "--engine", "scheduler": "--scheduler"},
              "tailor": {"plan": "PLAN", "out": "--out", "workers": "--workers",
                         "scheduler": "--scheduler"}}


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """--help shows every default (not the None of an option whose default lives elsewhere,
    e.g. the launch settings, nor of a required option)."""

    def _get_help_string(self, action):
        if action.default is None or action.required:
            return action.help
        return super()._get_help_string(action)


def _positive_int(s: str) -> int:
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {s!r}") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {v}")
    return v


def _num(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {s!r}")
    return v


def _exit_status(status: dict, what: str) -> int:
    """0 for a completed run; otherwise one line with the cause on stderr and status 3."""
    if status["ok"]:
        return 0
    print(f"orni-exudyn: {what} stopped: {status['reason']}", file=sys.stderr)
    return 3


def _fly(args) -> int:
    from orni_exudyn import api

    s, res = api.fly(args.frequency, tail_angle_deg=args.tail_angle, duration=args.duration,
                     dt=args.dt, dof=args.dof, launch=_launch_args(args), aero=not args.no_aero,
                     gravity=not args.no_gravity, out=args.out, animate=args.animate,
                     solution_file=args.solution_file, progress=args.duration >= 1.0,
                     record=True, **_design_args(args))
    files = s.get("files", [])
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        print(f"flew {s['duration_s']:.3f} s at {s['frequency_hz']:g} Hz in {s['wall_time_s']:.1f} s"
              f" wall: final position {s['final_position_m']}, pitch {s['final_pitch_deg']:.2f} deg")
        for f_ in files:
            print(f"  wrote {f_}")
    return _exit_status(res.status, "flight")


def _tethered(args) -> int:
    from orni_exudyn import api

    s, r = api.tethered(args.frequency, args.speed, args.pitch, amplitude_deg=args.amplitude,
                        rigid=args.rigid, duration=args.duration, dt=args.dt, out=args.out,
                        progress=True, record=True, **_design_args(args))
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        for k, v in s.items():
            if k.startswith("mean_"):
                print(f"  {k:32s} {v: .5g}")
    return _exit_status(r.status, "run")


def _fsi_compare(args) -> int:
    from orni_exudyn import api

    res = api.fsi_compare(args.frequency, args.pitch, args.speed, out=args.out, progress=True,
                          **_design_args(args))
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


def _launch_args(args) -> dict:
    """LAUNCH_SETTINGS overrides from the launch options given."""
    vals = {name: getattr(args, opt[2:].replace("-", "_"), None)
            for opt, name in LAUNCH_OPTIONS.items()}
    return {k: v for k, v in vals.items() if v is not None}


def _print_trim(s: dict) -> None:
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


def _trim(args) -> int:
    return _run_trim(args.frequency, _launch_args(args), args.max_time, args.initial_tail,
                     args.out, args.json, method=args.method, workers=args.workers,
                     designs=_design_args(args), floquet=args.floquet)


def _run_trim(f: float, launch: dict, max_time, initial_tail, out, as_json: bool,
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
        _print_trim(s)
        for f_ in s.get("files", []):
            print(f"  wrote {f_}")
    if not s["converged"]:
        print(f"orni-exudyn: error: no trim at {f:g} Hz: {s['reason']}", file=sys.stderr)
        return 2
    return 0


def _print_sweep(pts: list) -> None:
    for p in pts:
        if "mean_speed_mps" not in p:
            print(f"  {p['frequency_hz']:6.2f} Hz  NO  {p['reason']}")
            continue
        st = p.get("stable")
        print(f"  {p['frequency_hz']:6.2f} Hz  {'ok ' if p['converged'] else 'NO '}"
              f" delta_e {p['tail_angle_deg']:7.2f} deg  U {p['mean_speed_mps']:5.2f} m/s"
              f"  pitch {p['mean_pitch_deg']:6.2f} deg  p2p {p['p2p_pitch_deg']:5.2f} deg"
              f"  climb {p['mean_climb_rate_mps']:+.4f} m/s"
              + ("" if st is None else f"  {'stable' if st else 'UNSTABLE'}"))


def _sweep(args) -> int:
    from orni_exudyn import api

    files = []
    try:
        pts, _ = api.sweep_with_files(args.frequencies, method=args.method,
                                      workers=args.workers, launch=_launch_args(args),
                                      max_time_s=args.max_time, floquet=args.floquet,
                                      out=args.out, progress=not args.json, files=files,
                                      **_design_args(args))
    finally:
        if not args.json:
            for f_ in files:
                print(f"  wrote {f_}")
    if args.json:
        print(json.dumps(pts, indent=1))
    else:
        _print_sweep(pts)
    bad = [p for p in pts if not p["converged"]]
    if bad:
        names = ", ".join(f"{p['frequency_hz']:g}" for p in bad)
        print(f"orni-exudyn: error: no trim at {names} Hz ({bad[0]['reason']})",
              file=sys.stderr)
        return 2
    return 0


#: the vehicle and wing options of every flight command: (option, metavar, help)
DESIGN_OPTIONS = (
    ("--vehicle", "FILE", "vehicle file (.vehicle.toml; default: fem_models/default.vehicle."
     "toml; see `orni-exudyn vehicle show`)"),
    ("--main-wing", "DESIGN", "main-wing design: a built-in name, a design .toml file or an "
     "FE-export folder (default: the vehicle's, main_wing)"),
    ("--tail-wing", "DESIGN", "tail design, as --main-wing (default: the vehicle's, "
     "tail_wing)"))


def _add_design_options(sp) -> None:
    for opt, metavar, text in DESIGN_OPTIONS:
        sp.add_argument(opt, metavar=metavar, default=None, help=text)
    _add_set_option(sp)


def _add_set_option(sp) -> None:
    sp.add_argument("--set", metavar="TABLE.KEY=VALUE", action="append", dest="settings",
                    default=None, help="a vehicle setting over the vehicle file's, repeatable "
                    "(e.g. mst.eta_s=0, 'geometry.J1=[0.03,0,0.015]': quote the brackets; "
                    "the keys: `orni-exudyn vehicle show`)")


def _design_args(args) -> dict:
    """The API's vehicle / main_wing / tail_wing / settings from --vehicle / --main-wing /
    --tail-wing / --set."""
    return {k: getattr(args, k, None) for k in ("vehicle", "main_wing", "tail_wing", "settings")
            if getattr(args, k, None) is not None}


def _add_tailor_parser(sub, positive_int) -> None:
    t = sub.add_parser("tailor", help="fit or optimise a wing design's structure against "
                       "flight targets (a plan file; docs/USER_GUIDE.md#tailoring-a-wing-tailor)")
    t.add_argument("plan", metavar="PLAN", help="plan file (.toml: [tailor] base, [parameters] "
                   "bounds, [evaluate], [objective], [constraints], [search]; see "
                   "orni_exudyn/parametric/tailor.py)")
    t.add_argument("--out", metavar="DIR", required=True, help="designs, points (a rerun "
                   "resumes), results.csv and results.json")
    t.add_argument("--workers", type=positive_int, default=DEFAULT_WORKERS,
                   help="processes evaluating designs side by side")
    t.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="evaluate on an existing Dask scheduler (tcp://HOST:PORT; extra "
                   "[cluster])")
    t.add_argument("--json", action="store_true", help="print the rows and the best design")


def _tailor(args) -> int:
    from orni_exudyn import api
    from orni_exudyn.parametric.tailor import load_plan, run_tailor

    plan = load_plan(args.plan)
    out = api.out_dir(args.out)
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("dask distributed is not installed (pip install "
                             "'orni-exudyn[cluster]')", "--scheduler") from None
        try:
            client = Client(args.scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as e:
            raise InputError(f"cannot reach the scheduler {args.scheduler!r}: {e}",
                             "--scheduler") from None
    try:
        r = run_tailor(plan, out, workers=args.workers,
                       executor=client.get_executor(pure=False) if client else None,
                       progress=not args.json)
    finally:
        if client is not None:
            client.close()
    if args.json:
        print(json.dumps({k: r[k] for k in ("rows", "best", "files", "evaluated")}, indent=1,
                         default=str))
        return 0
    b = r["best"]
    if b is None:
        print(f"tailor: {r['evaluated']} designs evaluated, none feasible")
    else:
        xs = ", ".join(f"{k} = {b[k]:.6g}" for k in plan.parameters)
        print(f"tailor: {r['evaluated']} designs evaluated; best (objective {b['objective']:.6g}):"
              f" {xs}; design {b['design_hash'][:16]}")
    for f in r["files"]:
        print(f"wrote {f}")
    return 0 if b is not None else 3


def _study(args) -> int:
    from orni_exudyn import api

    r = api.study(args.plan, args.out, workers=args.workers, engine=args.engine,
                  scheduler=args.scheduler, progress=not args.json)
    if args.json:
        print(json.dumps({k: r[k] for k in ("rows", "files", "computed", "loaded", "engine",
                                            "grid")},
                         indent=1, default=str))
        return 0
    for row in r["rows"]:
        grid = ", ".join(f"{k}={json.dumps(row[k])}" for k in r["grid"])
        if not row["converged"]:
            print(f"  {row['frequency_hz']:6.2f} Hz  {grid}  NO  {row['reason']}")
            continue
        mu = row.get("max_floquet_modulus")
        print(f"  {row['frequency_hz']:6.2f} Hz  {grid}  ok  delta_e {row['tail_angle_deg']:6.2f}"
              f" deg  U {row['mean_speed_mps']:5.2f} m/s  pitch {row['mean_pitch_deg']:6.2f} deg"
              + ("" if mu is None else f"  |mu| {mu:.3f} {row['stability_verdict']}"))
    print(f"study: {len(r['rows'])} points, {r['loaded']} from the saved points"
          + (f", {r['computed']} trimmed on {r['engine']}" if r["computed"] else ""))
    for f_ in r["files"]:
        print(f"  wrote {f_}")
    return 0


def _animate(args) -> int:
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


def _vehicle(args) -> int:
    from orni_exudyn.vehicle.vehicle_file import load_vehicle, write_vehicle_file

    if args.action == "new":
        if args.settings:
            raise InputError("applies to `vehicle show`", "--set")
        if args.file is None:
            raise InputError("give the file to write, e.g. my.vehicle.toml", "file")
        p = Path(args.file)
        if p.exists():
            raise InputError(f"{str(p)!r} exists (not overwritten)", "file")
        if not p.name.endswith(".toml"):
            raise InputError("a vehicle file ends in .toml (e.g. my.vehicle.toml)", "file")
        try:
            write_vehicle_file(p, p.name.split(".")[0], "copy of the default vehicle")
        except OSError as e:
            raise InputError(f"cannot write {str(p)!r}: {e.strerror or e}", "file") from None
        print(f"wrote {p}: the default vehicle, every key with its unit; fly it with "
              f"--vehicle {p}")
        return 0
    veh = load_vehicle(args.file, args.settings)
    res = veh.resolved()
    res["source"] = veh.source
    res["content_hash"] = veh.content_hash()
    if veh.overrides:   # --set: the settings over the file's
        res["settings"] = veh.overrides
    if args.json:
        print(json.dumps(res, indent=1))
        return 0
    print(f"vehicle {veh.name} ({veh.source}), content hash {res['content_hash'][:16]}")
    if veh.overrides:
        print("  --set over the file: " + ", ".join(f"{k}={json.dumps(v)}"
                                                  for k, v in veh.overrides.items()))
    from orni_exudyn.vehicle.vehicle_file import VEHICLE_FILE_SCHEMA

    for sec, table in res.items():
        if not isinstance(table, dict) or sec == "settings":
            continue
        print(f"  [{sec}]")
        for k, v in table.items():
            unit = VEHICLE_FILE_SCHEMA[f"{sec}.{k}"][0].unit
            print(f"    {k:22s} {json.dumps(v):>24s}  {'' if unit == '-' else unit}")
    return 0


def _flight_option(sp, opt: str, name: str, note: str = "", **kw) -> None:
    """A numeric option whose help (unit, allowed range) comes from the declaration of
    ``name``: a FlightConfig field, or a vehicle setting as ``vehicle.NAME``; ``kw`` goes to
    add_argument (default None: the declared default applies)."""
    from orni_exudyn.vehicle.config import FlightConfig
    from orni_exudyn.settings import field_settings
    from orni_exudyn.vehicle.parameters import VEHICLE_SETTINGS

    table, _, key = name.partition(".")
    st = (VEHICLE_SETTINGS[key] if table == "vehicle" else field_settings(FlightConfig)[name])
    kw.setdefault("default", None)
    text = f"{st.description} ({st.unit}, {st.allowed()}{'; ' + note if note else ''})"
    sp.add_argument(opt, type=_num, help=text.replace("%", "%%"), **kw)


def _add_launch_options(sp) -> None:
    """The hand-launch options, generated from vehicle.LAUNCH_SETTINGS (unit, range, default)."""
    from orni_exudyn.vehicle.parameters import LAUNCH_SETTINGS

    for opt, name in LAUNCH_OPTIONS.items():
        st = LAUNCH_SETTINGS[name]
        sp.add_argument(opt, type=_num, default=None,
                        help=f"{st.description} ({st.unit}, {st.allowed()}; default "
                        f"{st.default:g})")


#: the shooting trim's Floquet methods (trimming.shooting, floquet_method)
FLOQUET_METHODS = ("subspace", "fit", "monodromy")
FLOQUET_HELP = ("Floquet multipliers of the shooting trim: subspace (5 flights of 6 periods, "
                "the declared default; the largest |mu| within 0.01 of the fit at 8-16 Hz), "
                "fit (8 flights of 16 periods) or monodromy (one-period monodromy: the largest "
                "|mu| up to 0.04 low)")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="orni-exudyn", description="Flexible-wing ornithopter simulator on Exudyn",
                formatter_class=_Help)
    p.add_argument("--version", action="version", version=f"orni-exudyn {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add = sub.add_parser

    def _sub(name, **kw):   # every --help shows the defaults
        return _add(name, formatter_class=_Help, **kw)

    sub.add_parser = _sub
    m = sub.add_parser("modes", help="FE model + Craig-Bampton modes of a wing design")
    m.add_argument("design", help="built-in design name (main_wing, tail_wing), a .toml path "
                   "or an FE-export folder (orni-exudyn export)")
    m.add_argument("--modes", type=_positive_int, default=None,
                   help="number of fixed-interface normal modes (default: the design's)")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    m.add_argument("--plot", metavar="DIR", help="write mesh and mode-shape PNGs to DIR")
    m.add_argument("--no-cache", action="store_true", help="do not read or write the cache")
    f = sub.add_parser("fly", help="free flight of the default vehicle")
    _flight_option(f, "--frequency", "frequency_hz", required=True)
    _flight_option(f, "--tail-angle", "vehicle.tail_angle_deg", "default: the vehicle's, 0")
    _flight_option(f, "--duration", "duration", default=2.0)
    from orni_exudyn.vehicle.config import DEFAULT_DT
    f.add_argument("--dt", type=_num, default=None,
                   help=f"time step (s; default: {DEFAULT_DT:g}, docs/MODEL.md#time-step)")
    f.add_argument("--dof", default="longitudinal", choices=("longitudinal", "6dof"),
                   help="degrees of freedom of the free flight")
    _add_launch_options(f)
    f.add_argument("--no-aero", action="store_true", help="no aerodynamic loads (vacuum)")
    f.add_argument("--no-gravity", action="store_true", help="switch gravity off")
    _add_design_options(f)
    f.add_argument("--out", metavar="DIR", help="write time series, parameters and figure")
    f.add_argument("--animate", metavar="FILE", default=None,
                   help="write an animation of the last 2 flapping cycles (.gif, or .mp4 with "
                   "ffmpeg): deformed wings, tail and fuselage, 40 frames")
    f.add_argument("--solution-file", metavar="FILE", default=None,
                   help="write Exudyn's solution file (every coordinate each 1 ms) for its "
                   "SolutionViewer (docs/USER_GUIDE.md#free-flight-fly-and-animate)")
    f.add_argument("--json", action="store_true", help="print one JSON summary object")
    te = sub.add_parser("tethered", help="wind-tunnel run: fuselage held in a uniform inflow")
    _flight_option(te, "--frequency", "frequency_hz", "0 = steady", required=True)
    _flight_option(te, "--speed", "tether_speed", required=True)
    _flight_option(te, "--pitch", "tether_pitch_deg", required=True)
    _flight_option(te, "--amplitude", "vehicle.kappa_amplitude_deg", "default: the vehicle's")
    te.add_argument("--rigid", action="store_true", help="freeze the elastic modes")
    _flight_option(te, "--duration", "duration", "default: 0.25 s + 14 cycles")
    _flight_option(te, "--dt", "dt", f"default {DEFAULT_DT:g}")
    _add_design_options(te)
    te.add_argument("--out", metavar="DIR", help="write time series, parameters and figure")
    te.add_argument("--json", action="store_true", help="print one JSON summary object")
    fc = sub.add_parser("fsi-compare", help="FSI on/off phases (paper Figs. 5-6)")
    _flight_option(fc, "--frequency", "frequency_hz", default=FSI_ORBIT_FREQUENCY)
    _flight_option(fc, "--pitch", "tether_pitch_deg", default=FSI_PITCH_DEG)
    fc.add_argument("--speed", type=_num, default=None,
                    help=f"inflow speed (m/s; default: the mean speed of the vehicle's own "
                         f"{FSI_ORBIT_FREQUENCY:g} Hz orbit, trimmed first)")
    _add_design_options(fc)
    fc.add_argument("--out", metavar="DIR", help="write Fig. 5 and Fig. 6 PNGs and a JSON")
    fc.add_argument("--json", action="store_true", help="print one JSON object")
    tr = sub.add_parser("trim", help="trimmed level flight at one flapping frequency")
    from orni_exudyn.trimming.time_marching import TRIM_FREQ_RANGE
    tr.add_argument("--frequency", type=_num, required=True,
                    help=f"flapping frequency f (Hz, {TRIM_FREQ_RANGE[0]:g} <= value <= "
                         f"{TRIM_FREQ_RANGE[1]:g}: the trims' model range)")
    _add_launch_options(tr)
    tr.add_argument("--initial-tail", type=_num, default=None,
                    help="first guess of the tail angle delta_e (deg)")
    tr.add_argument("--max-time", type=_num, default=None,
                    help="simulated-time limit of the time-marching search (s)")
    tr.add_argument("--method", choices=TRIM_METHODS, default=DEFAULT_METHOD,
                    help="shooting: periodic orbit by Newton + Floquet multipliers (default); "
                    "time: in-flight secant search waiting for the cycle means to settle")
    tr.add_argument("--workers", type=_positive_int, default=DEFAULT_WORKERS,
                    help="processes for the shooting Jacobian flights")
    tr.add_argument("--floquet", choices=FLOQUET_METHODS, default=None, help=FLOQUET_HELP)
    _add_design_options(tr)
    tr.add_argument("--out", metavar="DIR", help="write trim.json, time series and Fig. 7")
    tr.add_argument("--json", action="store_true", help="print the trim object as JSON")
    sw = sub.add_parser("sweep", help="trims over a frequency range (Figs. 9-12)")
    sw.add_argument("--frequencies", required=True, help="start:stop:step or f1,f2,...")
    sw.add_argument("--workers", type=_positive_int, default=DEFAULT_WORKERS, help="parallel processes")
    _add_launch_options(sw)
    sw.add_argument("--max-time", type=_num, default=None,
                    help="simulated-time limit per time-marching trim (s)")
    sw.add_argument("--method", choices=TRIM_METHODS, default=DEFAULT_METHOD,
                    help="trim method of every point (see trim --help)")
    sw.add_argument("--floquet", choices=FLOQUET_METHODS, default=None, help=FLOQUET_HELP)
    _add_design_options(sw)
    sw.add_argument("--out", metavar="DIR", help="points, sweep.csv/json and Figs. 9-12 "
                    "(a rerun resumes from the saved points)")
    sw.add_argument("--json", action="store_true", help="print the list of trim objects")
    r = sub.add_parser("run", help="main job: trimmed 12 Hz flight and the wing modes")
    _add_design_options(r)
    r.add_argument("--out", default="results", metavar="DIR", help="output folder")
    r.add_argument("--max-time", type=_num, default=None,
                   help="simulated-time limit of the time-marching 12 Hz trim search (s)")
    r.add_argument("--method", choices=TRIM_METHODS, default=DEFAULT_METHOD,
                   help="trim method of the 12 Hz flight (see trim --help)")
    sub.add_parser("designs", help="list the built-in designs")
    ve = sub.add_parser("vehicle", help="vehicle files: `vehicle show [FILE]` prints the resolved "
                        "vehicle, `vehicle new FILE` writes the default one to edit")
    ve.add_argument("action", choices=("show", "new"), help="show | new")
    ve.add_argument("file", nargs="?", default=None,
                    help="vehicle file (show: default fem_models/default.vehicle.toml)")
    ve.add_argument("--json", action="store_true", help="show: print one JSON object")
    _add_set_option(ve)
    st = sub.add_parser("study", help="trims over frequencies x a grid of vehicle settings "
                        "(a plan file; docs/USER_GUIDE.md#studies)")
    st.add_argument("plan", metavar="PLAN", help="plan file (.toml: [study] frequencies, [grid] "
                    "settings; see orni_exudyn/parametric/study.py)")
    st.add_argument("--out", metavar="DIR", required=True, help="points (a rerun resumes), "
                    "results.csv, results.json and figures")
    st.add_argument("--workers", type=_positive_int, default=DEFAULT_WORKERS, help="processes of the local "
                    "pool or cluster; also the chains per grid point (the same workers give "
                    "the same rows on every engine)")
    st.add_argument("--engine", choices=("auto", "processes", "dask"), default="auto",
                    help="processes: a local process pool; dask: a LocalCluster, or the "
                    "cluster of --scheduler (extra [cluster]); auto: dask when installed")
    st.add_argument("--scheduler", metavar="ADDRESS", default=None,
                    help="an existing Dask scheduler (tcp://HOST:PORT)")
    st.add_argument("--json", action="store_true", help="print the rows as JSON")
    _add_tailor_parser(sub, _positive_int)
    an = sub.add_parser("animate", help="animate a saved flight (the folder of fly --out)")
    an.add_argument("run_dir", metavar="RUN_DIR", help="folder written by `fly --out`")
    an.add_argument("--out", metavar="FILE", default=None,
                    help="animation file, .gif or .mp4 (default: RUN_DIR/flight.gif)")
    an.add_argument("--cycles", type=_num, default=2.0, help="last flapping cycles shown")
    an.add_argument("--frames", type=_positive_int, default=40, help="number of frames")
    ex = sub.add_parser("export", help="write a design's FE model as an FE tool's export "
                        "(Matrix Market matrices, node table, sets; fem/exchange.py)")
    ex.add_argument("design", help="built-in design name or a design .toml path")
    ex.add_argument("--format", choices=("matrix-market",), default="matrix-market",
                    help="export format")
    ex.add_argument("--out", metavar="DIR", required=True,
                    help="folder for wing.toml, stiffness.mtx, mass.mtx, nodes.csv, "
                    "shells.csv, beams.csv")
    return p


def _modes(design, n_modes, plot_dir, use_cache):
    from orni_exudyn.multibody.wingmodel import reduce_wing

    rw = reduce_wing(design, n_modes=n_modes, use_cache=use_cache)
    out = rw.summary()
    if plot_dir:
        from orni_exudyn.io.plots import plot_mesh, plot_modes

        d = Path(plot_dir)
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InputError(f"cannot create {d}: {e}", "--plot") from None
        from orni_exudyn.multibody.wingmodel import safe_file_name

        # a design file is named by its file (a copy of main_wing.toml keeps the name inside)
        src = Path(str(design))
        stem = safe_file_name(src.stem if src.suffix == ".toml" or src.is_dir()
                              else rw.design.name)
        label = rw.design.name if stem == rw.design.name else f"{stem} (design '{rw.design.name}')"
        out["figures"] = [str(plot_mesh(rw, d / f"{stem}_mesh.png", label=label)),
                          str(plot_modes(rw, d / f"{stem}_modes.png", label=label))]
    return out


def _print_modes_text(s: dict) -> None:
    print(f"design {s['design']} ({s['source']})")
    print(f"  mass {s['mass_kg'] * 1e3:.4f} g, centre of mass "
          f"({', '.join(f'{c:.5f}' for c in s['center_of_mass_m'])}) m")
    print(f"  {s['n_nodes']} nodes, {s['n_shell_elements']} shells + {s['n_beam_elements']} beams"
          f" = {s['n_elements']} elements, {s['n_dof']} DOF")
    extra = (f" + {s['n_static_shapes']} static-correction shapes (Ritz values)"
             if s.get("n_static_shapes") else "")
    print(f"  {s['n_normal_modes']} fixed-interface normal modes{extra} (first bending: mode "
          f"{s['first_bending_mode']}):")
    for i, (f, k) in enumerate(zip(s["frequencies_hz"], s["mode_kinds"]), 1):
        print(f"    {i:3d} {f:10.3f} Hz  {k}")
    if s.get("elastic_axis_x_over_c"):
        fmt = lambda v: "  -  " if v is None else f"{v:5.3f}"  # noqa: E731
        print("  elastic axis x/c per strip (root -> tip; 0 = LE, 1 = TE):")
        for lab, key in (("zero aero twist", "elastic_axis_x_over_c"),
                         ("tip-torque zero line", "elastic_axis_tip_torque_x_over_c"),
                         ("EA stiffeners", "ea_stiffener_x_over_c")):
            print(f"    {lab:21s} " + " ".join(fmt(v) for v in s[key]))
    for f in s.get("figures", []):
        print(f"  wrote {f}")


def _quiet_stdout() -> None:
    """The reader of stdout has gone (`orni-exudyn ... | head -1`): point the stdout file
    descriptor at os.devnull, so that the interpreter's flush at shutdown (of what is still
    buffered) cannot fail a second time (exit 120 with "Exception ignored ...")."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def main(argv=None) -> int:
    """The command line; returns the exit status (141 = 128 + SIGPIPE when the reader of
    stdout has gone)."""
    try:
        rc = _main(argv)
        sys.stdout.flush()   # now, inside the handler, not at interpreter shutdown
        return rc
    except BrokenPipeError:
        _quiet_stdout()
        return 141


#: the options that name a file or folder to write: attribute -> (option, what it names)
_OUTPUT_PATHS = {"out": ("--out", "folder"), "plot": ("--plot", "folder"),
                 "animate": ("--animate", "file"), "solution_file": ("--solution-file", "file")}


def _check_output_paths(args) -> None:
    """An output path starting with '-' is a mistyped option (`--out --help` once wrote a
    folder named --help): one line naming the option, before anything is written."""
    for attr, (opt, what) in _OUTPUT_PATHS.items():
        v = getattr(args, attr, None)
        if isinstance(v, str) and v.startswith("-"):
            if args.command == "animate" and attr == "out":
                what = "file"
            raise InputError(f"{v!r} starts with '-': an option, not a {what} name (for such "
                             f"a name write ./{v})", opt)


def _main(argv=None) -> int:
    from orni_exudyn import api

    args = None
    try:
        args = _parser().parse_args(argv)
        _check_output_paths(args)
        if getattr(args, "out", None) is not None and args.command not in ("modes", "animate"):
            args.out = api.out_dir(args.out, "--out")
        if getattr(args, "plot", None) is not None:
            args.plot = api.out_dir(args.plot, "--plot")
        if args.command == "designs":
            from orni_exudyn.fem.design import builtin_designs

            print("\n".join(builtin_designs()))
        elif args.command == "animate":
            return _animate(args)
        elif args.command == "vehicle":
            return _vehicle(args)
        elif args.command == "export":
            from orni_exudyn.fem.design import load_design
            from orni_exudyn.fem.exchange import export_matrix_market

            design = load_design(args.design)
            if design.fe:
                raise InputError("is already an FE export", "design")
            path = export_matrix_market(design, args.out)
            print(f"wrote {path} and its matrices and tables (fly it with "
                  f"--main-wing/--tail-wing {path.parent}, or `orni-exudyn modes "
                  f"{path.parent}`)")
        elif args.command == "modes":
            s = _modes(args.design, args.modes, args.plot, not args.no_cache)
            if args.json:
                print(json.dumps(s, indent=1))
            else:
                _print_modes_text(s)
        elif args.command == "fly":
            return _fly(args)
        elif args.command == "tethered":
            return _tethered(args)
        elif args.command == "fsi-compare":
            return _fsi_compare(args)
        elif args.command == "trim":
            return _trim(args)
        elif args.command == "sweep":
            return _sweep(args)
        elif args.command == "study":
            return _study(args)
        elif args.command == "tailor":
            return _tailor(args)
        elif args.command == "run":
            if args.method == "shooting" and args.max_time is not None:   # before computing
                raise InputError("--max-time applies to the time-marching trim only",
                                 "--max-time")
            res = {}
            designs = _design_args(args)
            api.designs(**designs)   # checked before the modes are computed
            veh = api.load_vehicle(designs.get("vehicle"), designs.get("settings"))
            for name in ("main_wing", "tail_wing"):
                s = _modes(designs.get(name, getattr(veh, name)), None, args.out, True)
                _print_modes_text(s)
                res[name] = s
            out = Path(args.out) / "modes_summary.json"
            out.write_text(json.dumps(res, indent=1))
            print(f"wrote {out}")
            return _run_trim(12.0, {}, args.max_time, None, str(Path(args.out) / "trim_12Hz"),
                             False, method=args.method, designs=designs)
        return 0
    except OrniError as e:
        from orni_exudyn.api import settings_key
        if isinstance(e, InputError) and settings_key(e.field) is not None:
            e = e.renamed(f"--set {settings_key(e.field)}")
        if isinstance(e, InputError) and e.field in _OPTION_OF.get(
                getattr(args, "command", None), {}):
            e = e.renamed(_OPTION_OF[args.command][e.field])
        print(f"orni-exudyn: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("orni-exudyn: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
