"""The public Python API: one function per flight command of the CLI, with the CLI's defaults.

Each function returns the object the command prints with ``--json`` (a dict; a list of dicts for
:func:`sweep`), and with ``record=True`` also the flight record (a
:class:`~orni_exudyn.io.results.FlightResult`). Errors are :class:`~orni_exudyn.errors.InputError`
naming the argument (the CLI renames it to its option).

    >>> import orni_exudyn as o
    >>> t = o.trim(12.0)                       # shooting trim, 2 worker processes
    >>> t["tail_angle_deg"], t["mean_speed_mps"], t["stability_verdict"]

The designs of a flight: ``vehicle`` (a vehicle file; default the shipped one), ``main_wing`` and
``tail_wing`` (a built-in design name, a design file or an FE-export folder; default the
vehicle's). ``launch`` overrides the hand-launch settings (``vehicle.parameters.LAUNCH_SETTINGS``).
Importing this module (and the package) loads neither Exudyn nor the model: each function
imports its layer when it is called.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from orni_exudyn.errors import InputError
from orni_exudyn.processes import DEFAULT_WORKERS
from orni_exudyn.trimming import DEFAULT_METHOD, TRIM_METHODS
from orni_exudyn.vehicle.config import FSI_ORBIT_FREQUENCY, FSI_PITCH_DEG


def load_vehicle(path=None, settings=None):
    """The vehicle of a vehicle file (default: the shipped one), validated, with ``settings``
    over the file's values (a dict {"mst.eta_s": 0.0, ...} or a list of "TABLE.KEY=VALUE",
    the CLI's ``--set``); ``.resolved()`` gives every setting, ``.content_hash()`` its hash."""
    from orni_exudyn.vehicle.vehicle_file import load_vehicle as _load

    return _load(path, _settings(settings))


#: the field of a bad setting in an error (the CLI names it ``--set TABLE.KEY``)
SETTINGS_FIELD = 'settings["{key}"]'


def settings_key(field) -> str | None:
    """The vehicle-setting key an error's field names when it is :data:`SETTINGS_FIELD`'s
    (``settings["mst.eta_s"]`` -> ``mst.eta_s``), else None."""
    head, tail = SETTINGS_FIELD.split("{key}")
    f = str(field)
    return f[len(head):len(f) - len(tail)] if f.startswith(head) and f.endswith(tail) else None


def _settings(settings) -> dict:
    """``settings`` checked by the vehicle file's declarations (vehicle_file.parse_settings)."""
    from orni_exudyn.vehicle.vehicle_file import parse_settings

    return parse_settings(settings, where=SETTINGS_FIELD)


def designs(vehicle=None, main_wing=None, tail_wing=None, settings=None) -> dict:
    """FlightConfig overrides ``vehicle_file`` / ``main_design`` / ``tail_design`` /
    ``vehicle_settings``, each checked (an InputError naming ``vehicle``, ``main_wing``,
    ``tail_wing`` or the setting) and files made absolute (worker processes may run
    elsewhere). ``settings``: vehicle settings over the vehicle file's (:func:`load_vehicle`)."""
    from orni_exudyn.fem.design import DesignError, load_design
    from orni_exudyn.vehicle.vehicle_file import load_vehicle as _load

    out = {}
    over = _settings(settings)
    if vehicle is not None or over:
        try:
            _load(vehicle, over)
        except DesignError as e:
            raise InputError(str(e), "vehicle") from None
    if vehicle is not None:
        out["vehicle_file"] = str(Path(vehicle).resolve())
    if over:
        out["vehicle_settings"] = over
    for name, key, value in (("main_wing", "main_design", main_wing),
                             ("tail_wing", "tail_design", tail_wing)):
        if value is None:
            continue
        try:
            load_design(value)
        except DesignError as e:
            raise InputError(str(e), name) from None
        p = Path(value)   # a file, an FE-export folder, or a name
        out[key] = str(p.resolve()) if p.is_file() or p.is_dir() else value
    return out


def out_dir(path, name: str = "out"):
    """The output folder, created now (before any computation): an InputError naming ``name``
    when it is a file or cannot be created."""
    if path is None:
        return None
    d = Path(path)
    if d.exists() and not d.is_dir():
        raise InputError(f"{str(d)!r} is a file, not a folder", name)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create {str(d)!r}: {e.strerror or e}", name) from None
    return str(d)


def write_flight(res, out) -> list[str]:
    """A flight's files (FlightResult.write) and its figure flight.png."""
    files = res.write(out)
    if len(res.t) > 1:
        from orni_exudyn.io.plots import plot_flight

        files.append(str(plot_flight(res, Path(out) / "flight.png")))
    return files


def _json_object(s: dict, drop=("options",)) -> dict:
    """What ``--json`` prints: the dict without ``drop``, every value a JSON value."""
    return json.loads(json.dumps({k: v for k, v in s.items() if k not in drop}, default=str))


def fly(frequency_hz: float, *, tail_angle_deg: float | None = None, duration: float = 2.0,
        dt: float | None = None, dof: str = "longitudinal", launch: dict | None = None,
        aero: bool = True, gravity: bool = True, vehicle=None, main_wing=None, tail_wing=None,
        settings=None, out=None, animate=None, solution_file=None, progress: bool = False,
        record: bool = False):
    """A free flight from the hand launch (``orni-exudyn fly``); returns its summary (and the
    FlightResult with ``record=True``). ``out``: a folder for the time series, the parameters and
    the figure (the data so far is written every 0.5 s: a killed run keeps it); ``animate``: an
    animation file (.gif/.mp4) of the last two cycles; ``solution_file``: Exudyn's solution
    file. ``tail_angle_deg`` None: the vehicle's (``tail.tail_angle_deg``, 8.3 deg for the default
    vehicle); ``settings``: vehicle settings over the vehicle file's (:func:`load_vehicle`)."""
    from orni_exudyn.multibody.flight import DEFAULT_DT, FlightConfig, FlightModel

    if dof not in ("longitudinal", "6dof"):
        raise InputError(f"unknown dof {dof!r} (choose longitudinal or 6dof)", "dof")
    if not frequency_hz > 0:
        raise InputError(f"must be > 0 Hz for free flight, got {frequency_hz:g}", "frequency_hz")
    veh = {} if tail_angle_deg is None else {"tail_angle_deg": tail_angle_deg}
    if not gravity:
        veh["gravity"] = 0.0
    sol = {}
    if solution_file:
        sp = Path(solution_file)
        if sp.is_dir() or not sp.parent.is_dir():
            raise InputError(f"{str(sp)!r} is a folder or its folder does not exist",
                             "solution_file")
        sol = {"solution_file": str(sp)}
    cfg = FlightConfig(frequency_hz=frequency_hz, duration=duration,
                       dt=DEFAULT_DT if dt is None else dt, dof=dof, vehicle=veh,
                       launch=dict(launch or {}), aero=aero, progress=progress,
                       floor_altitude=0.0 if gravity else -1e3, **sol,
                       **designs(vehicle, main_wing, tail_wing, settings))
    cfg.validated()
    if animate:
        from orni_exudyn.io.plots import check_animation_path

        check_animation_path(animate)
    out = out_dir(out)
    model = FlightModel(cfg)
    if out:
        model.checkpoint_to(out)
    res = model.run()
    files = write_flight(res, out) if out else []
    if animate and len(res.t) > 1:
        from orni_exudyn.io.plots import animate_flight

        p, _ = animate_flight(res, model.wing_models, animate)
        files.append(str(p))
    s = res.summary()
    if files:
        s["files"] = files
    return (s, res) if record else s


def tethered(frequency_hz: float, speed_mps: float, pitch_deg: float, *,
             amplitude_deg: float | None = None, rigid: bool = False,
             duration: float | None = None, dt: float | None = None, vehicle=None,
             main_wing=None, tail_wing=None, settings=None, out=None, progress: bool = False,
             record: bool = False):
    """A wind-tunnel run (``orni-exudyn tethered``): the fuselage held at ``pitch_deg`` in a
    uniform inflow of ``speed_mps``; returns the cycle means (and the FlightResult with
    ``record=True``). ``amplitude_deg`` None: the vehicle's flapping amplitude; ``duration``
    None: 0.25 s + 14 cycles."""
    from orni_exudyn.multibody.flight import DEFAULT_DT
    from orni_exudyn.multibody.tunnel import tethered as _tethered, tethered_summary

    dz = designs(vehicle, main_wing, tail_wing, settings)
    out = out_dir(out)
    m, r = _tethered(frequency_hz, speed_mps, pitch_deg, amplitude_deg, rigid=rigid,
                     duration=duration, dt=DEFAULT_DT if dt is None else dt, progress=progress,
                     **dz)
    s = tethered_summary(m, r)
    if out:
        s["files"] = write_flight(r, out)
    return (s, r) if record else s


def fsi_compare(frequency_hz: float = FSI_ORBIT_FREQUENCY, pitch_deg: float = FSI_PITCH_DEG, speed_mps=None, *,
                vehicle=None, main_wing=None, tail_wing=None, settings=None, out=None,
                progress: bool = False) -> dict:
    """The FSI on/off comparison of the paper's Figs. 5-6 (``orni-exudyn fsi-compare``):
    bending and twist phases and amplitudes with and without the aerodynamic loads acting on
    the wing's deformation, and the wings' own propulsion (``propulsion``: thrust, power and
    their ratio with FSI and for the rigid wing, the thrust by tenth of the cycle).
    ``speed_mps`` None: the mean speed of the vehicle's own 12 Hz shooting orbit (a trim is
    run first)."""
    from orni_exudyn.multibody.tunnel import check_fsi_compare, fsi_compare as _fsi, fsi_snapshots

    check_fsi_compare(frequency_hz, pitch_deg)
    dz = designs(vehicle, main_wing, tail_wing, settings)
    out = out_dir(out)
    source = "given"
    if speed_mps is None:   # the vehicle's own orbit speed at FSI_ORBIT_FREQUENCY
        orbit = trim(FSI_ORBIT_FREQUENCY, vehicle=vehicle, main_wing=main_wing,
                     tail_wing=tail_wing, settings=settings, progress=progress)
        if not orbit["converged"]:
            raise InputError(f"no {FSI_ORBIT_FREQUENCY:g} Hz orbit to take the speed from "
                             f"({orbit['reason']}): give the speed", "speed_mps")
        speed_mps = orbit["mean_speed_mps"]
        source = f"the vehicle's {FSI_ORBIT_FREQUENCY:g} Hz orbit (shooting trim)"
    res, runs, series = _fsi(frequency_hz, pitch_deg, speed_mps, progress=progress, **dz)
    res["speed_source"] = source
    if out:
        from orni_exudyn.io.plots import write_fsi_figures

        res["files"] = write_fsi_figures(res, fsi_snapshots(runs), series, out)
        p = Path(out) / "fsi_compare.json"
        p.write_text(json.dumps(res, indent=1))
        res["files"].append(str(p))
    return res


def screen(frequency_hz: float = 12.0, *, neighbour_hz: float | None = 1.0,
           workers: int = DEFAULT_WORKERS, vehicle=None, main_wing=None, tail_wing=None,
           settings=None, progress: bool = False) -> dict:
    """The trend criterion at the vehicle's orbit of ``frequency_hz`` (parametric/trend.py):
    a shooting trim, 9 tethered runs about its mean state for N and D (the paper's trends
    need N > 0 and D < 0: ``passes``), and with ``neighbour_hz`` the trims at f -+ that and a
    tethered run at each for the free-flight residual's trend dR/df (None: skipped)."""
    from orni_exudyn.parametric.trend import screen as _screen

    if neighbour_hz is not None and not (0 < neighbour_hz <= 4):
        raise InputError(f"must be in (0, 4] Hz or None, got {neighbour_hz!r}", "neighbour_hz")
    dz = _trim_designs(vehicle, main_wing, tail_wing, settings)
    return _screen(frequency_hz, neighbour_hz=neighbour_hz, workers=workers, over=dz,
                   progress=progress)


def _trim_options(method: str, max_time_s, floquet=None) -> dict:
    """The trim options of ``method`` from the arguments (each checked by its declaration)."""
    if method not in TRIM_METHODS:
        raise InputError(f"unknown trim method {method!r} (choose {' or '.join(TRIM_METHODS)})",
                         "method")
    if max_time_s is not None and method == "shooting":
        raise InputError("applies to the time-marching trim only (method='time')",
                         "max_time_s")
    if floquet is not None and method == "time":
        raise InputError("applies to the shooting trim only (method='shooting')", "floquet")
    if floquet is not None:
        from orni_exudyn.trimming.shooting import shooting_options

        try:
            shooting_options({"floquet_method": floquet})
        except InputError as e:
            raise e.renamed("floquet") from None
        return {"floquet_method": floquet}
    return {} if max_time_s is None else {"max_time_s": max_time_s}


def _trim_designs(vehicle, main_wing, tail_wing, settings) -> dict:
    """:func:`designs` of a trim: the tail angle is the trim's unknown, not a setting."""
    dz = designs(vehicle, main_wing, tail_wing, settings)
    if "tail.tail_angle_deg" in dz.get("vehicle_settings", {}):
        raise InputError("the tail angle is the trim unknown (give its first guess instead)",
                         SETTINGS_FIELD.format(key="tail.tail_angle_deg"))
    return dz


def _trim_request(method, launch, max_time_s, floquet, vehicle, main_wing, tail_wing, settings,
                  progress):
    """The ``trimming.request.TrimRequest`` of a trim or sweep call, every argument checked."""
    from orni_exudyn.trimming.request import TrimRequest

    options = _trim_options(method, max_time_s, floquet)
    return TrimRequest(method, launch or {}, {}, options,
                       _trim_designs(vehicle, main_wing, tail_wing, settings), progress)


def trim(frequency_hz: float, *, method: str = DEFAULT_METHOD, launch: dict | None = None,
         initial_tail_deg: float | None = None, max_time_s: float | None = None,
         workers: int = DEFAULT_WORKERS, floquet: str | None = None, vehicle=None,
         main_wing=None, tail_wing=None, settings=None, out=None, progress: bool = False,
         record: bool = False):
    """Trimmed level flight at one flapping frequency (``orni-exudyn trim``); returns the trim
    object (and the FlightResult of the trimmed flight with ``record=True``).

    ``method='shooting'`` (default): the periodic orbit by Newton on the one-period map, with
    its Floquet multipliers, the Jacobian flights on ``workers`` processes; ``'time'``: the
    in-flight secant search waiting for the cycle means to settle (``max_time_s`` its
    simulated-time limit). ``floquet``: how the shooting trim's Floquet multipliers are
    computed, 'subspace' (the declared default: 8 central-difference flights of 5 periods,
    the largest |mu| within 0.006 of the fit at 8, 12 and 16 Hz), 'fit' (8 flights of 16 periods) or 'monodromy'
    (one-period monodromy at the orbit, |mu| up to 0.04 low; docs/MODEL.md). ``out``:
    trim.json, the time series and Fig. 7."""
    req = _trim_request(method, launch, max_time_s, floquet, vehicle, main_wing, tail_wing,
                        settings, progress)
    out = out_dir(out)
    s, res, _ = req.run(frequency_hz, initial_tail_deg=initial_tail_deg, workers=workers)
    if out and res is not None:
        if progress:
            print(f"  trim {frequency_hz:g} Hz: writing trim.json, the time series and Fig. 7",
                  file=sys.stderr, flush=True)
        from orni_exudyn.io.plots import plot_fig7
        from orni_exudyn.trimming.time_marching import write_trim

        s["files"] = write_trim(out, s, res)
        if len(res.t) > 1:   # Fig. 7 with the trim values (the main job's flight.png)
            s["files"].append(str(plot_fig7(res, s, Path(out) / "flight.png")))
    s = _json_object(s)
    return (s, res) if record else s


def sweep(frequencies, *, method: str = DEFAULT_METHOD, workers: int = DEFAULT_WORKERS,
          launch: dict | None = None, max_time_s: float | None = None,
          floquet: str | None = None, vehicle=None, main_wing=None, tail_wing=None,
          settings=None, out=None, progress: bool = False) -> list[dict]:
    """Trims over a frequency range (``orni-exudyn sweep``, Figs. 9-12); returns the list of
    trim objects, sorted by frequency. ``frequencies``: a list, or the CLI's text
    ``start:stop:step`` / ``f1,f2,...``. With ``out`` the points are saved as they finish (a
    rerun resumes from them), then sweep.csv/json and Figs. 9-12 are written, also when the
    sweep stops early with the points it has. ``floquet``: as :func:`trim`."""
    return sweep_with_files(frequencies, method=method, workers=workers, launch=launch,
                            max_time_s=max_time_s, floquet=floquet, vehicle=vehicle,
                            main_wing=main_wing,
                            tail_wing=tail_wing, settings=settings, out=out,
                            progress=progress)[0]


def sweep_with_files(frequencies, *, method: str = DEFAULT_METHOD,
                     workers: int = DEFAULT_WORKERS, launch: dict | None = None,
                     max_time_s: float | None = None, floquet: str | None = None,
                     vehicle=None, main_wing=None, tail_wing=None, settings=None, out=None,
                     progress: bool = False,
                     files: list | None = None) -> tuple[list[dict], list[str]]:
    """:func:`sweep`, and the files it wrote (appended to ``files`` as they are written, so
    that a caller sees them also when the sweep stops with an exception)."""
    from orni_exudyn.parametric.sweep import parse_frequencies, sweep as _sweep, write_sweep

    freqs = parse_frequencies(frequencies) if isinstance(frequencies, str) else \
        [float(f) for f in frequencies]
    req = _trim_request(method, launch, max_time_s, floquet, vehicle, main_wing, tail_wing,
                        settings, progress)
    out = out_dir(out)
    files = [] if files is None else files
    pts = []
    try:
        pts = _sweep(freqs, workers=workers, out_dir=out, request=req)
    finally:
        if out and pts:
            from orni_exudyn.io.plots import plot_sweep_figures
            from orni_exudyn.parametric.sweep import load_windows

            files += write_sweep(out, pts)
            files += plot_sweep_figures(out, pts, load_windows(out, pts))
    return [_json_object(p, drop=("options", "search")) for p in pts], files


def study(plan, out, *, workers: int = DEFAULT_WORKERS, engine: str = "auto",
          scheduler: str | None = None, progress: bool = False) -> dict:
    """A parameter study (``orni-exudyn study``): the trims of a plan file's frequencies x
    grid of vehicle settings, saved point by point into ``out`` (a rerun resumes), with
    results.csv, results.json and the figures; returns {"rows": [...], "files": [...],
    "computed", "loaded", "engine"}. ``engine``: ``processes`` (a local process pool),
    ``dask`` (a LocalCluster of ``workers``, or the cluster at ``scheduler``,
    ``tcp://HOST:PORT``), ``auto`` (dask when installed). ``workers`` also sets the chains per
    grid point: the same ``workers`` give the same rows on every engine."""
    from orni_exudyn.parametric.study import load_plan, run_study

    p = load_plan(plan)
    out = out_dir(out)
    if out is None:
        raise InputError("a study needs an output folder", "out")
    return run_study(p, out, workers=workers, engine=engine, scheduler=scheduler,
                     progress=progress)
