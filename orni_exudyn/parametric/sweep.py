"""Frequency sweep of trims (paper Sec. III.B, Figs. 9-12) with continuation, parallel chains
and resume.

The sorted frequencies are split into ``workers`` contiguous chains. Each chain is one task on a
``concurrent.futures.Executor`` (a process pool by default; any executor with ``submit`` works,
e.g. a Dask ``distributed`` client's ``get_executor()``) and trims its frequencies in order,
each from its neighbour's trim (continuation): first guess of delta_e = the neighbour's trim
delta_e, initial speed and pitch = the neighbour's mean speed and pitch, no launch force. The
first point of a chain starts cold, from the given hand launch.

Every finished point is written at once to ``OUT/points/`` (trim JSON + the last-window time
series CSV used by the phase portraits) under a key that hashes the parameters, the designs and
the versions; a rerun of the same sweep loads the finished points whose key matches (a stale
point is never used; a point that did not converge is kept as the finished result of that
search, delete its file to search again) and trims only the rest, so an interrupted sweep
loses at most the points in progress.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from concurrent.futures import Executor
from dataclasses import dataclass
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import numpy as np

from orni_exudyn.trimming import DEFAULT_METHOD
from orni_exudyn.fem.design import load_design
from orni_exudyn.errors import InputError
from orni_exudyn.io.results import write_json_atomic, write_rows_csv, written
from orni_exudyn.io.run_lock import RunLock
from orni_exudyn.processes import DEFAULT_WORKERS, process_pool
from orni_exudyn.trimming.request import TrimRequest
from orni_exudyn.trimming.time_marching import TRIM_FREQ_RANGE, TRIM_LAUNCH_DEFAULTS, trim_options
from orni_exudyn.dynamics.shooting import classify_gap
from orni_exudyn.trimming.shooting import Evaluator, shooting_options
from orni_exudyn.vehicle.parameters import LAUNCH_SETTINGS, VEHICLE_SETTINGS, check_settings
from orni_exudyn.vehicle.vehicle_file import load_vehicle
from orni_exudyn.versions import source_hash, versions

SWEEP_ROW_KEYS = ("frequency_hz", "converged", "tail_angle_deg", "mean_speed_mps",
                  "mean_pitch_deg", "rms_pitch_deg", "p2p_pitch_deg", "mean_climb_rate_mps",
                  "p2p_tail_tip_m", "p2p_tail_angle_deg", "mean_tail_elastic_angle_deg",
                  "p2p_speed_mps", "mean_flapping_power_W", "cycles_simulated",
                  "simulated_time_s", "wall_time_s", "reason")


#: most frequencies in one sweep (the paper's sweep has 20; 200 at ~20 s each is an hour)
MAX_SWEEP_POINTS = 200


def parse_frequencies(spec: str) -> list[float]:
    """'a:b:step' (inclusive of b when it lies on the grid) or 'f1,f2,...' -> sorted list."""
    s = str(spec).strip()
    if not s:
        raise InputError("empty frequency specification", "--frequencies")
    try:
        if ":" in s:
            parts = [float(p) for p in s.split(":")]
            if len(parts) != 3:
                raise ValueError
            a, b, h = parts
            if not all(math.isfinite(v) for v in parts):
                raise InputError(f"start, stop and step must be finite numbers in {s!r}",
                                 "--frequencies")
            if h <= 0:
                raise InputError(f"step must be > 0 in {s!r}", "--frequencies")
            if b < a:
                raise InputError(f"reversed range {s!r} (start > stop)", "--frequencies")
            n = int(math.floor((b - a) / h + 1e-9))
            if n + 1 > MAX_SWEEP_POINTS:
                raise InputError(f"{s!r} has {n + 1:.3g} points (at most {MAX_SWEEP_POINTS})",
                                 "--frequencies")
            freqs = [round(a + i * h, 9) for i in range(n + 1)]
        else:
            freqs = [float(p) for p in s.split(",") if p.strip()]
            if len(freqs) > MAX_SWEEP_POINTS:
                raise InputError(f"{len(freqs)} frequencies (at most {MAX_SWEEP_POINTS})",
                                 "--frequencies")
    except ValueError:
        raise InputError(f"cannot read {s!r}: use start:stop:step or f1,f2,...",
                         "--frequencies") from None
    if not freqs:
        raise InputError(f"no frequency in {s!r}", "--frequencies")
    lo, hi = TRIM_FREQ_RANGE
    bad = [f for f in freqs if not (math.isfinite(f) and lo <= f <= hi)]
    if bad:
        raise InputError(f"{bad[0]:g} Hz is outside the model's range [{lo:g}, {hi:g}] Hz",
                         "--frequencies")
    if len(set(freqs)) != len(freqs):
        raise InputError(f"repeated frequency in {s!r}", "--frequencies")
    return sorted(freqs)


def chains(freqs: list[float], workers: int, by_period: bool = False) -> list[list[float]]:
    """Split sorted frequencies into at most `workers` contiguous chains, each ordered to start
    next to the middle of the range and run outwards (chains below the median descend, the
    others ascend): the cold start of a chain is then at a mid-range frequency, where the trims
    settle fastest, and the continuation carries it to the ends. Chains of nearly equal
    length, or with ``by_period`` of nearly equal summed flapping period (a shooting point
    flies a set number of periods: its cost goes as 1/f; 6.5-16 Hz on 2 workers splits
    6.5-10 | 10.5-16 instead of 6.5-11 | 11.5-16)."""
    k = max(1, min(int(workers), len(freqs)))
    f = np.asarray(freqs, float)
    if by_period and k > 1:
        cum = np.cumsum(1.0 / f)
        cuts = [int(np.argmin(np.abs(cum - cum[-1] * j / k))) + 1 for j in range(1, k)]
        cuts = sorted(set(min(max(c, 1), len(f) - 1) for c in cuts))
        parts = np.split(f, cuts)
    else:
        parts = np.array_split(f, k)
    blocks = [[float(x) for x in c] for c in parts if len(c)]
    med = float(np.median(freqs))
    return [b[::-1] if b[-1] < med else b for b in blocks]


def saved_points(out_dir, key: str) -> dict:
    """Converged points saved in out_dir under `key`: {frequency: trim object}."""
    pts = (read_point(p, key) for p in sorted((Path(out_dir) / "points").glob("f_*.json")))
    return {float(t["frequency_hz"]): t for t in pts if t is not None and t.get("converged")}


def trim_source_hash() -> str:
    """Hash of every module that takes part in a trim (versions.NOT_IN_A_TRIM aside): a saved
    point made by other code is stale."""
    return source_hash()[:16]


def sweep_key(launch: dict, vehicle: dict, options: dict, method: str = DEFAULT_METHOD,
              config_overrides: dict | None = None) -> str:
    """Key of a sweep's points: the resolved launch, vehicle and trim settings (defaults
    included), the designs' and the vehicle file's content hashes (``config_overrides``
    vehicle_file / main_design / tail_design, default the shipped vehicle), the other flight-setting overrides, the library versions and
    the source hash: a point flown with another wing or setting is never reused."""
    launch = check_settings({**TRIM_LAUNCH_DEFAULTS, **launch}, LAUNCH_SETTINGS)
    over = dict(config_overrides or {})
    veh = load_vehicle(over.get("vehicle_file") or None)
    # the vehicle file's settings under the explicit ones, as FlightConfig.validated resolves
    vehicle = check_settings({**veh.settings, **vehicle}, VEHICLE_SETTINGS)
    designs = (over.get("main_design") or veh.main_wing, over.get("tail_design") or veh.tail_wing)
    if method == "shooting":
        opts = shooting_options(options)
    else:
        opts = trim_options(options)
    blob = json.dumps({"launch": launch, "vehicle": vehicle, "options": opts, "method": method,
                       "source": trim_source_hash(),
                       "designs": [load_design(n).content_hash() for n in designs],
                       "vehicle_file": veh.content_hash(),
                       "overrides": {k: v for k, v in over.items()
                                     if k not in ("main_design", "tail_design", "vehicle_file")},
                       "versions": versions()}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def point_path(out_dir: Path, f: float) -> Path:
    return Path(out_dir) / "points" / f"f_{f:07.3f}.json"


def point_checksum(payload: dict) -> str:
    """The checksum a point file carries: sha256 of its payload's canonical JSON (keys sorted;
    a JSON round trip gives the same text, so any edit or cut shows)."""
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def write_point(path: Path, payload: dict) -> Path:
    """A point file, written once and atomically (a temporary name, then a rename: complete
    or absent), with the checksum of its payload."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps({**payload, "checksum": point_checksum(payload)}, indent=1,
                                  default=str))
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)       # a full disk or an interrupt leaves no partial file
        raise
    return path


def _reject(path: Path, why: str) -> None:
    """Move a point file that cannot be a result aside (``NAME.rejected``, numbered when that
    exists) with one warning; the point is then computed again."""
    dest = path.with_name(path.name + ".rejected")
    i = 1
    while dest.exists():
        i += 1
        dest = path.with_name(f"{path.name}.rejected{i}")
    try:
        os.replace(path, dest)
    except FileNotFoundError:
        return                            # moved by another chain meanwhile
    print(f"orni-exudyn: warning: point file {path} {why}: moved to {dest.name}, computing the "
          f"point again", file=sys.stderr, flush=True)


def read_point(path: Path, key: str) -> dict | None:
    """The trim object of a saved point file if it was made under `key` (converged or not:
    a finished point; delete its file to retry it), else None. A file that is not a complete
    point (cut short, edited: its checksum does not match) or was made under another key
    (other settings, vehicle, options or code) is moved aside with a warning (``_reject``)."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    except OSError as e:
        _reject(path, f"cannot be read ({e.strerror or e})")
        return None
    try:
        d = json.loads(text)
    except ValueError:
        _reject(path, "is not valid JSON (cut short?)")
        return None
    if not isinstance(d, dict) or "trim" not in d or "sweep_key" not in d:
        _reject(path, "is not a point file")
        return None
    payload = {k: v for k, v in d.items() if k != "checksum"}
    if d.get("checksum") != point_checksum(payload):
        _reject(path, "does not match its checksum (edited or cut short)")
        return None
    if d["sweep_key"] != key:
        _reject(path, "was made with other settings, vehicle, options or code")
        return None
    return d["trim"]


def load_point(out_dir, f: float, key: str) -> dict | None:
    return read_point(point_path(out_dir, f), key)


#: the FlightResult series a point keeps of its trim's last window (``points/f_*_window.csv``)
WINDOW_SERIES = ("pitch_deg", "pitch_rate_deg_s", "vx_mps", "vz_mps", "tail_tip_dz_m",
                 "tail_elastic_angle_deg")


@dataclass(frozen=True)
class PointRecord:
    """What a saved point keeps of its trim's flight: the time and :data:`WINDOW_SERIES` over
    the last ``window_cycles`` cycles, and the flight's parameters, designs and vehicle. Small
    and picklable: a study's worker sends it back instead of the whole flight."""

    time_s: np.ndarray
    series: dict
    window_cycles: int
    parameters: dict
    designs: dict | None
    vehicle: dict | None

    @classmethod
    def of(cls, summary: dict, res) -> "PointRecord":
        n = summary["window_cycles"]
        w = res.window_last_cycles(n)
        return cls(np.asarray(res.t[w]), {k: np.asarray(res[k][w]) for k in WINDOW_SERIES}, n,
                   res.config, res.extra.get("designs"), res.extra.get("vehicle"))


def save_point(out_dir, f, key, summary, rec: PointRecord) -> None:
    """The point file of a trim (``points/f_*.json``, checksummed) and its window CSV."""
    d = Path(out_dir) / "points"
    d.mkdir(parents=True, exist_ok=True)
    t, sr = rec.time_s, rec.series
    dz = sr["tail_tip_dz_m"]
    rows = [{"time_s": a, "pitch_deg": b, "pitch_rate_deg_s": c, "speed_mps": e,
             "climb_rate_mps": g, "tail_tip_dz_m": h, "tail_tip_vz_mps": i,
             "tail_elastic_angle_deg": j}
            for a, b, c, e, g, h, i, j in zip(
                t, sr["pitch_deg"], sr["pitch_rate_deg_s"], sr["vx_mps"], sr["vz_mps"], dz,
                np.gradient(dz, t) if len(t) > 1 else 0 * t, sr["tail_elastic_angle_deg"])]
    write_rows_csv(d / f"f_{f:07.3f}_window.csv", rows,
                   f"last {rec.window_cycles} cycles of the trim at {f} Hz")
    write_point(point_path(out_dir, f), {"sweep_key": key, "trim": summary,
                                          "parameters": rec.parameters,
                                          "designs": rec.designs, "vehicle": rec.vehicle})


def run_chain(freqs: list[float], req: TrimRequest, out_dir, key: str,
              seed: dict | None = None) -> list[dict]:
    """Trim the frequencies of one chain in order with continuation (module level: picklable
    for process pools and distributed executors)."""
    out = []
    if seed is None and out_dir:   # continue from the nearest saved trim (e.g. another chain's)
        have = saved_points(out_dir, key)
        near = [g for g in have if g not in freqs]
        if near:
            seed = have[min(near, key=lambda g: abs(g - freqs[0]))]
    for f in freqs:
        got = load_point(out_dir, f, key) if out_dir else None
        if got is None:
            la, d0, _ = continuation_start(f, req.launch, [], seed, "time")
            summary, res, _ = req.run(f, launch=la, initial_tail_deg=d0)
            summary["continuation_from_hz"] = seed["frequency_hz"] if seed else None
            if out_dir:
                save_point(out_dir, f, key, summary, PointRecord.of(summary, res))
            got = summary
            if req.progress:
                print(f"  {f:g} Hz: {'converged' if got['converged'] else got['reason']}, "
                      f"delta_e {got['tail_angle_deg']:.2f} deg, wall {got['wall_time_s']:.0f} s",
                      flush=True)
        out.append(got)
        if got["converged"]:
            seed = got
    return out


#: the shooting sweep starts at the frequency nearest to this one (the paper's 12 Hz trim,
#: where the cold-start guess of delta_e is calibrated) and continues down, then up from it
SHOOTING_START_HZ = 12.0


def run_shooting_sweep(freqs: list[float], req: TrimRequest, out_dir, key: str,
                       workers: int) -> list[dict]:
    """Shooting trims of the frequencies by continuation, on ``workers`` processes.

    One worker: :func:`run_shooting_chain` in this process. More: the frequencies split into
    ``workers`` contiguous chains (:func:`chains`), each a continuation of its own in a worker
    process with an in-process evaluator. Most Newton iterations fly a single period (Broyden
    updates), which would leave the other worker idle if the workers shared one trim's
    Jacobian flights; side by side chains keep every worker busy."""
    fs = sorted(freqs)
    parts = chains(fs, workers, by_period=True) if workers > 1 else [fs]
    if len(parts) == 1:
        return run_shooting_chain(fs, req, out_dir, key, workers)
    pool = process_pool(len(parts))   # workers end with this process
    try:
        futs = [pool.submit(run_shooting_chain, sorted(c), req,
                            str(out_dir) if out_dir else None, key, 1)
                for c in parts]
        results = [fu.result() for fu in futs]
    except BrokenProcessPool:
        raise LostWorker() from None
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    return sorted((p for c in results for p in c), key=lambda p: p["frequency_hz"])


def run_shooting_chain(freqs: list[float], req: TrimRequest, out_dir, key: str,
                       workers: int) -> list[dict]:
    """Shooting trims of one chain by continuation: from the frequency nearest
    ``SHOOTING_START_HZ`` down to the lowest, then from it up to the highest, each point from its
    neighbour's orbit with a linear predictor from the last two orbits; the Jacobian flights of
    every point run on ``workers`` processes (1: in this process). A point loaded from
    ``out_dir`` (resume) seeds the next one through its delta_e, mean speed and pitch (a cold
    start from that state). Module level: picklable for process pools."""
    ev = Evaluator(workers)    # one evaluator for the whole chain: workers keep their models
    try:
        return _shooting_branches(sorted(freqs), req, out_dir, key, ev)
    finally:
        ev.close()


class LostWorker(InputError):
    """A worker process of the pool died (killed, out of memory): a clean stop, every point
    finished before it saved (a rerun resumes)."""

    def __init__(self):
        super().__init__("a worker process was lost (killed, out of memory?); the points "
                         "finished are saved: rerun to resume", "workers")


def continuation_start(f: float, launch: dict, orbits: list, seed: dict | None,
                       method: str) -> tuple[dict, float | None, object]:
    """How a point of a frequency continuation starts: (launch, initial delta_e, initial
    state). A shooting point whose branch has orbits starts from the last one, moved by the
    linear predictor in f of the slow states and delta_e when there are two; otherwise (and for
    the time-marching trim) a converged neighbour ``seed`` makes the hand launch start at its
    mean speed and pitch without a launch force, at its delta_e; else the plain launch.
    The one rule of the sweep and the study."""
    la, d0, st = dict(launch), None, None
    if method == "shooting" and orbits:
        st = orbits[-1][1].copy()
        if len(orbits) >= 2:
            (f1, a), (f2, b) = orbits[-2], orbits[-1]
            w = (f - f2) / (f2 - f1)
            st.y = b.y + w * (b.y - a.y)
            st.tail_angle_deg = b.tail_angle_deg + w * (b.tail_angle_deg - a.tail_angle_deg)
    elif seed is not None:
        la.update({"launch_force": 0.0, "launch_speed": seed["mean_speed_mps"],
                   "initial_pitch_deg": seed["mean_pitch_deg"]})
        d0 = seed["tail_angle_deg"]
    return la, d0, st


def _shooting_branches(freqs, req: TrimRequest, out_dir, key, ev) -> list[dict]:
    """The chain's points by continuation down, then up from the point nearest
    SHOOTING_START_HZ; then each point that failed between two orbits of the chain once more,
    from the interpolation of its neighbours' orbits (:func:`retry_between`)."""
    fs = sorted(freqs)
    c = min(range(len(fs)), key=lambda i: abs(fs[i] - SHOOTING_START_HZ))
    branches = [fs[c::-1], fs[c + 1:]]
    done: dict = {}
    orbit_of: dict = {}   # f -> OrbitState of each orbit found in this chain
    start_orbits: list = []

    def trim_point(f, orbits, seed, source):
        la, d0, st = continuation_start(f, req.launch, orbits, seed, "shooting")
        summary, res, orbit = req.run(f, launch=la, initial_tail_deg=d0, initial_state=st,
                                      evaluator=ev)
        summary["continuation_from_hz"] = source
        if out_dir and res is not None:
            save_point(out_dir, f, key, summary, PointRecord.of(summary, res))
        if orbit is not None:
            orbit_of[f] = orbit
        if req.progress:
            print(f"  {f:g} Hz: {'orbit found' if summary['converged'] else summary['reason']}"
                  f", delta_e {summary['tail_angle_deg']:.2f} deg, stable "
                  f"{summary.get('stable')}, wall {summary['wall_time_s']:.0f} s",
                  file=sys.stderr, flush=True)
        return summary, orbit

    for b_i, branch in enumerate(branches):
        orbits = list(start_orbits) if b_i else []
        seed = done.get(fs[c]) if b_i else None
        if seed is not None and not seed.get("converged"):
            seed = None
        for f in branch:
            got = load_point(out_dir, f, key) if out_dir else None
            if got is None:
                got, orbit = trim_point(f, orbits, seed, orbits[-1][0] if orbits else
                                        (seed["frequency_hz"] if seed else None))
                orbits = (orbits + [(f, orbit)])[-2:] if orbit is not None else []
                if f == fs[c]:
                    start_orbits = list(orbits)
            done[f] = got
            if got["converged"]:
                seed = got
    for f, (lo, hi) in retry_between(fs, done, orbit_of).items():
        got, _ = trim_point(f, [(lo, orbit_of[lo]), (hi, orbit_of[hi])], None, lo)
        got["retried_between_hz"] = [lo, hi]
        if not got["converged"]:   # the first failure's record, with the retry's reason
            got = {**done[f], "retry": {"between_hz": [lo, hi], "reason": got["reason"]}}
        done[f] = got
    return [done[f] for f in fs]


def retry_between(fs: list, done: dict, orbit_of: dict) -> dict:
    """f -> (lower, upper): the failed points with an orbit of the chain on either side, and
    those neighbours. Along the continuation such a point was started from one side only,
    extrapolated; an orbit bracketed by two is started from their interpolation."""
    out = {}
    for f in fs:
        if done[f].get("converged"):
            continue
        lo = max((g for g in orbit_of if g < f), default=None)
        hi = min((g for g in orbit_of if g > f), default=None)
        if lo is not None and hi is not None:
            out[f] = (lo, hi)
    return out


def sweep(freqs: list[float], workers: int = DEFAULT_WORKERS, executor: Executor | None = None,
          out_dir=None, launch: dict | None = None, vehicle: dict | None = None,
          options: dict | None = None, progress: bool = False,
          method: str = DEFAULT_METHOD, config_overrides: dict | None = None,
          request: TrimRequest | None = None) -> list[dict]:
    """Trims of every frequency (sorted), as a list of trim objects. With ``out_dir`` the points
    are saved as they finish and a rerun resumes; ``executor`` defaults to a process pool of
    ``workers`` processes (``workers=1`` and no executor: in this process).

    ``method='shooting'``: ``workers`` continuations side by side over contiguous parts of the
    frequencies, each in a process of its own (``run_shooting_sweep``); ``executor`` unused.

    ``config_overrides``: FlightConfig settings of every flight, e.g. ``main_design`` and
    ``tail_design`` (a built-in name or a design file); part of the resume key. ``request``:
    the :class:`TrimRequest` itself (the API's), instead of ``launch`` ... ``config_overrides``."""
    req = request or TrimRequest(method, launch, vehicle, options, config_overrides, progress)
    key = sweep_key(req.launch, req.vehicle, req.options, req.method, req.designs)
    if out_dir:   # one writer per folder; a failed write stops with one line
        with RunLock(out_dir, f"sweep {', '.join(f'{f:g}' for f in sorted(freqs))} Hz"), \
                written(out_dir):
            pts = _sweep(freqs, workers, executor, out_dir, req, key)
    else:
        pts = _sweep(freqs, workers, executor, out_dir, req, key)
    return classify_gaps(pts)


def classify_gaps(pts: list[dict]) -> list[dict]:
    """Each point without an orbit gets ``classification`` (dynamics.shooting.classify_gap)
    from the nearest converged shooting orbits below and above it."""
    ok = [p for p in pts if p.get("converged") and p.get("floquet_modes")]
    for p in pts:
        if p.get("converged") or p.get("method") != "shooting":
            continue
        f = p["frequency_hz"]
        below = max((q for q in ok if q["frequency_hz"] < f), key=lambda q: q["frequency_hz"],
                    default=None)
        above = min((q for q in ok if q["frequency_hz"] > f), key=lambda q: q["frequency_hz"],
                    default=None)
        p["classification"] = classify_gap(f, below, above)
    return pts


def _sweep(freqs, workers, executor, out_dir, req: TrimRequest, key) -> list[dict]:
    if req.method == "shooting":
        return run_shooting_sweep(sorted(freqs), req, out_dir, key, workers)
    parts = chains(sorted(freqs), workers)
    if executor is None and workers <= 1:
        results = [run_chain(c, req, out_dir, key) for c in parts]
    else:
        own = executor is None
        if own:
            executor = process_pool(len(parts))   # workers end with this process
        try:
            futs = [executor.submit(run_chain, c, req, str(out_dir) if out_dir else None, key)
                    for c in parts]
            results = [fu.result() for fu in futs]
        except BrokenProcessPool:
            raise LostWorker() from None
        finally:
            if own:
                executor.shutdown(wait=False, cancel_futures=True)
    return sorted((p for c in results for p in c), key=lambda p: p["frequency_hz"])


def write_sweep(out_dir, points: list[dict]) -> list[str]:
    """sweep.csv (one row per frequency, issue keys) + sweep.json (Figs. 9-12: the CLI draws
    them with ``plots.plot_sweep_figures(out_dir, points, load_windows(out_dir, points))``)."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    rows = [{k: p.get(k) for k in SWEEP_ROW_KEYS} for p in points]
    files = [str(write_rows_csv(d / "sweep.csv", rows, "trimmed level flight per frequency"))]
    files.append(str(write_json_atomic(d / "sweep.json", points)))
    return files


def load_windows(out_dir, points: list[dict]) -> dict:
    """frequency -> last-window series of the converged points that have one saved."""
    wins = {p["frequency_hz"]: load_window(out_dir, p["frequency_hz"])
            for p in points if p.get("converged")}
    return {f: w for f, w in wins.items() if w is not None}


def load_window(out_dir, f: float) -> dict | None:
    """Last-window time series of a saved point (for the phase portraits)."""
    p = Path(out_dir) / "points" / f"f_{f:07.3f}_window.csv"
    if not p.exists():
        return None
    lines = [ln for ln in p.read_text().splitlines() if ln and not ln.startswith("#")]
    names = lines[0].split(",")
    a = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]]).reshape(-1, len(names))
    return {n: a[:, i] for i, n in enumerate(names)}
