"""Parameter studies: trims over frequencies x a grid of vehicle settings (x designs), on a
process pool or Dask distributed, saved point by point, resumed, tabulated.

A plan (TOML)::

    [study]
    name = "suction"
    frequencies = [11.0, 12.0]          # or "8:16:1"
    method = "shooting"                 # optional (default: the CLI's, shooting); or "time"
    vehicle = "my.vehicle.toml"         # optional, relative to the plan (default: the shipped)

    [grid]                              # optional: any vehicle-file key (`vehicle show`)
    "mst.eta_s" = [0.5, 0.98]
    "geometry.J1" = [[0.03, 0.0, 0.015], [0.05, 0.0, 0.015]]
    "vehicle.main_wing" = ["main_wing", "my_wing.toml"]   # designs: a grid over the wing

    [options]                           # optional: the trim method's settings (docs/SETTINGS.md)
    [launch]                            # optional: hand-launch settings

The grid points are the Cartesian product of the grid's values (plan order); every grid point
is flown at every frequency. A grid point's frequencies form chains (``sweep.chains``; as many
per grid point as fit the workers): the time-marching trim continues along its chain as the
sweep does; the shooting trim starts each chain at the frequency nearest 12 Hz and continues
down and up from it, each point from its neighbour's orbit (a linear predictor from the last
two). A point waits only for the neighbour it continues from, so grid points run side by side;
the same plan and ``workers`` give the same points on every engine.

Each finished point is saved at once under ``OUT/grid/<id>/points/`` by the sweep's files and
keys (``sweep.sweep_key``: a point flown with another setting, vehicle, option or code is never
reused); a rerun loads them and trims only the rest. A point is saved by this process when its
result has arrived, so an interrupted point (Ctrl-C, a lost worker) is never saved, and workers
need no shared folder. A point without an orbit is a row with ``converged`` false and its
``reason``.

Engines (:func:`run_study`): ``processes`` (a local process pool of ``workers``, the engine
without Dask), ``dask`` (a ``LocalCluster`` of ``workers`` processes, or an existing cluster at
``scheduler``; extra ``[cluster]``); ``auto``: Dask when installed. Workers of a local pool or
cluster end when this process dies (``orni_exudyn.processes``).
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import sys
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

from orni_exudyn.errors import DesignError, InputError
from orni_exudyn.fem.design_schema import read_toml
from orni_exudyn.io.results import write_json_atomic, write_json_stream, write_rows_csv, written
from orni_exudyn.io.run_lock import RunLock
from orni_exudyn.io.plots import plot_study
from orni_exudyn.parametric.sweep import (SHOOTING_START_HZ, PointRecord, chains,
                                          continuation_start, load_point, parse_frequencies,
                                          point_path, save_point, sweep_key, trim_source_hash,
                                          write_point)
from orni_exudyn.processes import DEFAULT_WORKERS, process_pool, watch_parent
from orni_exudyn.trimming import DEFAULT_METHOD, TRIM_METHODS
from orni_exudyn.trimming.request import TrimRequest
from orni_exudyn.trimming.shooting import shooting_options
from orni_exudyn.trimming.time_marching import trim_options
from orni_exudyn.vehicle.parameters import LAUNCH_SETTINGS, check_settings
from orni_exudyn.vehicle.vehicle_file import VEHICLE_FILE_SCHEMA, load_vehicle, parse_settings
from orni_exudyn.versions import versions

#: the columns of results.csv after the grid keys (the grid keys follow frequency_hz)
ROW_KEYS = ("converged", "tail_angle_deg", "mean_speed_mps", "mean_pitch_deg", "p2p_pitch_deg",
            "mean_flapping_power_W", "stable", "stability_verdict", "max_floquet_modulus",
            "vehicle_hash", "reason")
#: most points of one study (200 frequencies at most, as a sweep; 2000 trims are days)
MAX_STUDY_POINTS = 2000
PLAN_TABLES = {"study": ("name", "frequencies", "method", "vehicle", "description"),
               "grid": None, "options": None, "launch": None}
ENGINES = ("auto", "processes", "dask")


@dataclass
class Plan:
    """A checked study plan."""

    name: str
    source: str
    frequencies: list
    method: str = DEFAULT_METHOD
    vehicle_file: str = ""                   # absolute path, "" = the shipped vehicle
    grid: dict = field(default_factory=dict)  # TABLE.KEY -> list of checked values
    options: dict = field(default_factory=dict)
    launch: dict = field(default_factory=dict)
    description: str = ""

    def points(self) -> list[dict]:
        """The grid points: {TABLE.KEY: value} each, the Cartesian product in plan order."""
        keys = list(self.grid)
        return [dict(zip(keys, vals)) for vals in itertools.product(*self.grid.values())]


def _flat(table: dict, prefix: str = "") -> dict:
    """{"mst": {"eta_s": [...]}} (unquoted keys in TOML) -> {"mst.eta_s": [...]}."""
    out = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, name + "."))
        else:
            out[name] = v
    return out


def load_plan(path) -> Plan:
    """Read and check a plan; a bad field raises one DesignError line naming it
    (``plan.toml: field 'grid.mst.eta_s': ...``)."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"plan file not found: {p}", "plan")
    src = str(p)
    raw = read_toml(p, src, None)
    for sec, tab in raw.items():
        if sec not in PLAN_TABLES:
            raise DesignError(f"unknown table (allowed: {', '.join(PLAN_TABLES)})", sec, src)
        if not isinstance(tab, dict):
            raise DesignError("must be a table", sec, src)
    st = raw.get("study", {})
    for k in st:
        if k not in PLAN_TABLES["study"]:
            raise DesignError(f"unknown key (allowed: {', '.join(PLAN_TABLES['study'])})",
                              f"study.{k}", src)
    name = st.get("name", p.name.split(".")[0])
    if not isinstance(name, str) or not name.strip():
        raise DesignError("expected a non-empty text", "study.name", src)
    plan = Plan(name=name, source=str(p.resolve()), frequencies=_frequencies(st, src),
                description=str(st.get("description", "")))
    plan.method = st.get("method", DEFAULT_METHOD)
    if plan.method not in TRIM_METHODS:
        raise DesignError(f"{plan.method!r} is not a trim method (shooting or time)",
                          "study.method", src)
    if "vehicle" in st:
        v = st["vehicle"]
        vp = p.parent / v if isinstance(v, str) else None
        if vp is None or not vp.is_file():
            raise DesignError(f"vehicle file not found: {v!r} (relative to the plan)",
                              "study.vehicle", src)
        plan.vehicle_file = str(vp.resolve())
    plan.grid = _grid(raw.get("grid", {}), p.parent, src)
    plan.options = _checked(raw.get("options", {}), "options", src,
                            shooting_options if plan.method == "shooting" else trim_options)
    plan.launch = _checked(raw.get("launch", {}), "launch", src,
                           lambda d: {k: v for k, v in check_settings(d, LAUNCH_SETTINGS).items()
                                      if k in d})
    n = len(plan.frequencies) * math.prod(len(v) for v in plan.grid.values())
    if n > MAX_STUDY_POINTS:
        raise DesignError(f"{n} points (at most {MAX_STUDY_POINTS})", "grid", src)
    for g in plan.points():   # every grid point is a valid vehicle (designs found)
        try:
            load_vehicle(plan.vehicle_file or None, g)
        except (DesignError, InputError) as e:
            raise DesignError(f"{e} ({_label(g)})", "grid", src) from None
    return plan


def _frequencies(st: dict, src: str) -> list:
    if "frequencies" not in st:
        raise DesignError("missing (a list of frequencies in Hz, or 'start:stop:step')",
                          "study.frequencies", src)
    fr = st["frequencies"]
    if isinstance(fr, list) and fr and all(isinstance(x, (int, float)) and not isinstance(
            x, bool) for x in fr):
        spec = ",".join(repr(float(x)) for x in fr)
    elif isinstance(fr, str):
        spec = fr
    else:
        raise DesignError(f"expected a list of numbers or 'start:stop:step', got {fr!r}",
                          "study.frequencies", src)
    try:
        return parse_frequencies(spec)
    except InputError as e:
        raise DesignError(e.message, "study.frequencies", src) from None


def _grid(table: dict, base: Path, src: str) -> dict:
    grid = {}
    for k, vals in _flat(table).items():
        field_ = f"grid.{k}"
        if k not in VEHICLE_FILE_SCHEMA:
            raise DesignError("not a vehicle setting (`orni-exudyn vehicle show` lists them; "
                              "quote dotted keys: \"mst.eta_s\" = [...])", field_, src)
        if k == "tail.tail_angle_deg":
            raise DesignError("the tail angle is the trim unknown, not a study parameter",
                              field_, src)
        if not isinstance(vals, list) or not vals:
            raise DesignError("expected a non-empty list of values", field_, src)
        checked = []
        for v in vals:
            try:
                checked.append(parse_settings({k: v}, base=base, where="{key}")[k])
            except InputError as e:
                raise DesignError(e.message, field_, src) from None
        if len({json.dumps(v) for v in checked}) != len(checked):
            raise DesignError("repeated value", field_, src)
        grid[k] = checked
    return grid


def _checked(table: dict, name: str, src: str, check) -> dict:
    try:
        check(table)
    except InputError as e:
        raise DesignError(e.message, f"{name}.{e.field}" if e.field else name, src) from None
    return dict(table)


def _label(settings: dict) -> str:
    return ", ".join(f"{k}={json.dumps(v)}" for k, v in settings.items()) or "the vehicle"


def point_id(settings: dict) -> str:
    """The folder name of a grid point: a hash of its settings ("base": no setting)."""
    if not settings:
        return "base"
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:12]


def overrides(plan: Plan, settings: dict) -> dict:
    """FlightConfig overrides of a grid point (the sweep's ``config_overrides``)."""
    over = {}
    if plan.vehicle_file:
        over["vehicle_file"] = plan.vehicle_file
    if settings:
        over["vehicle_settings"] = dict(settings)
    return over


# ---------------------------------------------------------------------------- the task graph
@dataclass
class Node:
    """One point: grid point ``g``, frequency ``f``, the node it continues from (``parent``)."""

    g: int
    f: float
    parent: int | None
    result: dict | None = None     # trim summary
    orbits: list = field(default_factory=list)   # [(f, OrbitState)], the last two of its branch
    seed: dict | None = None       # the last converged summary of its branch


def task_graph(freqs: list, n_grid: int, method: str, workers: int) -> list[Node]:
    """The points in dependency order: per grid point ``k = ceil(workers / n_grid)`` chains
    (``sweep.chains``); a time chain continues in its order, a shooting chain from its
    frequency nearest ``SHOOTING_START_HZ`` down, then up."""
    k = max(1, min(len(freqs), -(-int(workers) // max(n_grid, 1))))
    nodes = []
    for g in range(n_grid):
        for c in chains(sorted(freqs), k, by_period=method == "shooting"):   # time: in order
            branches = [c]
            if method == "shooting":
                c = sorted(c)
                i = min(range(len(c)), key=lambda j: abs(c[j] - SHOOTING_START_HZ))
                branches = [c[i::-1], c[i + 1:]]
            start = None
            for b_i, br in enumerate(branches):
                prev = start if b_i else None
                for f in br:
                    nodes.append(Node(g, f, prev))
                    prev = len(nodes) - 1
                    if start is None:
                        start = prev
    return nodes


def run_point(f: float, req: TrimRequest, seed: dict | None, orbits: list,
              guard_pid: int | None = None, label: str = "", source: str | None = None) -> tuple:
    """Trim one point of a grid point's request (a worker's task; module level: picklable).
    ``orbits``: the last orbits of the branch (shooting continuation), ``seed``: its last
    converged trim (continuation through the hand launch); ``source``: the study's source hash
    (a worker running other code refuses). The request's ``progress``: the trim's own progress
    lines on the worker's stderr (inside a point, which takes a minute). Returns (summary,
    sweep.PointRecord or None, OrbitState or None)."""
    if guard_pid and os.getppid() == guard_pid:   # a LocalCluster worker: end with the study
        watch_parent(guard_pid)
    if source is not None and source != trim_source_hash():
        raise InputError(f"the worker in process {os.getpid()} runs other orni-exudyn code "
                         f"than this study (source hash {trim_source_hash()}, the study's "
                         f"{source}): install the same version on every worker")
    # one write (workers share the stream: print's separate newline would interleave)
    sys.stderr.write(f"study: {f:g} Hz ({label}) started in process {os.getpid()}\n")
    sys.stderr.flush()
    la, d0, st = continuation_start(f, req.launch, orbits, seed, req.method)
    s, res, orbit = req.run(f, launch=la, initial_tail_deg=d0, initial_state=st)
    s["continuation_from_hz"] = (orbits[-1][0] if st is not None else
                                 seed["frequency_hz"] if seed is not None else None)
    return s, (PointRecord.of(s, res) if res is not None else None), orbit


def save_failed(out_dir, f, key, summary) -> None:
    """A point without a flight (no orbit, no record) saved as the sweep's point file."""
    write_point(point_path(out_dir, f), {"sweep_key": key, "trim": summary})


# ---------------------------------------------------------------------------- the runner
@dataclass
class GridPoint:
    """A grid point's settings, its folder, the key of its points and its vehicle's hash."""

    settings: dict
    folder: Path
    request: TrimRequest
    key: str
    vehicle_hash: str


def grid_points(plan: Plan, out_dir, progress: bool = False) -> list[GridPoint]:
    """Each grid point's folder, :class:`TrimRequest` (``progress``: the trims' own lines)
    and point key."""
    out = []
    for g in plan.points():
        over = overrides(plan, g)
        veh = load_vehicle(plan.vehicle_file or None, g)
        out.append(GridPoint(g, Path(out_dir) / "grid" / point_id(g),
                             TrimRequest(plan.method, plan.launch, {}, plan.options, over,
                                         progress),
                             sweep_key(plan.launch, {}, plan.options, plan.method, over),
                             veh.content_hash()))
    return out


#: seconds the study waits for a lost scheduler to come back before it stops
SCHEDULER_GRACE_S = 20.0
#: times a point is run again after the process pool lost its worker (killed, out of memory)
POOL_RESTARTS = 3


@dataclass
class Engine:
    """Where the points run: ``executor`` (submit), ``guard`` (the pid LocalCluster workers
    watch, or None), ``close()``, its name ``used``; ``lost()`` says why the engine can no longer
    run points (a scheduler gone for ``SCHEDULER_GRACE_S``), else None; ``restart()`` a new
    executor after a worker of a process pool was lost (None: the engine reschedules by itself,
    as Dask does)."""

    executor: object
    guard: int | None
    close: object
    used: str
    lost: object = lambda now=False: None
    restart: object = None


def _dask_lost(client, address: str):
    """A check of the Dask client's connection: the reason once it has not been running for
    SCHEDULER_GRACE_S seconds (Dask reconnects meanwhile; ``now``: at once), else None."""
    since = {"t": None}

    def lost(now: bool = False):
        import time
        if client.status == "running":
            since["t"] = None
            return None
        since["t"] = since["t"] or time.monotonic()
        waited = time.monotonic() - since["t"]
        if not now and waited < SCHEDULER_GRACE_S:
            return None
        import logging   # the client's reconnection, cancelled by the close: no traceback
        for name in ["distributed"] + [n for n in logging.root.manager.loggerDict
                                       if n.startswith("distributed.")]:
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        return (f"lost the scheduler {address} (no connection for {waited:.0f} s)" if not now
                else f"lost the scheduler {address} (its connection closed)")
    return lost


def make_engine(engine: str, workers: int, scheduler: str | None) -> Engine:
    """The engine of a study (see :class:`Engine`)."""
    if engine == "auto":
        try:
            import distributed  # noqa: F401
            engine = "dask"
        except ImportError:
            engine = "processes"
    if engine == "processes":
        if scheduler:
            raise InputError("a scheduler needs the dask engine", "scheduler")
        box = {"ex": process_pool(workers)}

        def restart():
            box["ex"].shutdown(wait=False, cancel_futures=True)
            box["ex"] = process_pool(workers)
            return box["ex"]

        return Engine(box["ex"], None,
                      lambda: box["ex"].shutdown(wait=False, cancel_futures=True),
                      "processes", restart=restart)
    try:
        import logging

        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("dask distributed is not installed (pip install "
                         "'orni-exudyn[cluster]')", "scheduler" if scheduler else "engine") \
            from None
    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as e:
            raise InputError(f"cannot reach the scheduler {scheduler!r}: {e}",
                             "scheduler") from None
        return Engine(client.get_executor(pure=False), None,
                      lambda: client.close(timeout=5), f"dask at {scheduler}",
                      lost=_dask_lost(client, scheduler))
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0",   # its HTTP server on a free port
                           silence_logs=logging.ERROR)
    client = Client(cluster)

    def close():
        client.close()
        cluster.close()

    return Engine(client.get_executor(pure=False), os.getpid(), close,
                  f"dask LocalCluster of {workers}",
                  lost=_dask_lost(client, cluster.scheduler_address))


def _resume(nodes: list, grids: list) -> int:
    """Load the saved points; the seeds of the loaded ones. Returns how many were loaded."""
    n = 0
    for nd in nodes:
        got = load_point(grids[nd.g].folder, nd.f, grids[nd.g].key)
        if got is not None:
            nd.result, n = slim(got), n + 1
            _settle(nd, nodes, None)
    return n


#: what the driver keeps of a finished point (its row, the continuation's seed); the whole
#: trim object stays in its point file, read back one at a time for results.json
SLIM_KEYS = set(ROW_KEYS) | {"frequency_hz", "method", "mean_speed_mps", "mean_pitch_deg",
                             "tail_angle_deg", "wall_time_s"}


def slim(s: dict) -> dict:
    """A finished point's summary reduced to SLIM_KEYS (its multipliers to their moduli), so
    that the driver's memory does not grow with the points' budgets, logs and records."""
    out = {k: v for k, v in s.items() if k in SLIM_KEYS}
    out["floquet_modes"] = [{"modulus": m["modulus"]} for m in s.get("floquet_modes") or []]
    return out


def _settle(nd: Node, nodes: list, orbit) -> None:
    """A finished node's continuation state: the last orbits of its branch, its seed."""
    p = nodes[nd.parent] if nd.parent is not None else None
    nd.orbits = ((p.orbits if p else []) + [(nd.f, orbit)])[-2:] if orbit is not None else []
    nd.seed = nd.result if nd.result.get("converged") else (p.seed if p else None)


def _finished(nodes: list) -> str:
    n = sum(nd.result is not None for nd in nodes)
    return f"{n} finished point{'' if n == 1 else 's'} saved"


def _schedule(plan: Plan, nodes: list, grids: list, eng: Engine, progress: bool) -> None:
    """Submit every point whose neighbour has finished; save each result as it arrives. A
    point whose process-pool worker was lost is submitted again on a new pool (at most
    POOL_RESTARTS times); Dask runs a lost worker's point again by itself; a lost scheduler
    stops the study (InputError of ``scheduler``), the finished points saved."""
    children = {i: [] for i in range(len(nodes))}
    for i, nd in enumerate(nodes):
        if nd.parent is not None:
            children[nd.parent].append(i)
    pending: dict = {}
    total, done_n = sum(nd.result is None for nd in nodes), 0
    src = trim_source_hash()

    def submit(i):
        nd = nodes[i]
        if nd.result is not None or (nd.parent is not None and nodes[nd.parent].result is None):
            return
        p = nodes[nd.parent] if nd.parent is not None else None
        fu = box["ex"].submit(run_point, nd.f, grids[nd.g].request, p.seed if p else None,
                              p.orbits if p else [], eng.guard,
                              _label(grids[nd.g].settings), src)
        pending[fu] = i

    box, restarts = {"ex": eng.executor}, 0
    for i in range(len(nodes)):
        submit(i)
    while pending:
        finished, _ = wait(list(pending), timeout=2.0, return_when=FIRST_COMPLETED)
        why = eng.lost()
        if why:
            raise InputError(f"{why}; {_finished(nodes)} (rerun to resume)", "scheduler")
        for fu in finished:
            i = pending.pop(fu)
            nd, gp = nodes[i], grids[nodes[i].g]
            try:
                s, win, orbit = fu.result()   # Ctrl-C, an error: raised, nothing saved
            except BrokenProcessPool:
                if eng.restart is None or restarts >= POOL_RESTARTS:
                    raise InputError(f"a worker process of the pool was lost {restarts + 1} "
                                     f"times (killed, out of memory?); {_finished(nodes)} "
                                     f"(rerun to resume)", "workers") from None
                restarts += 1
                print(f"study: a worker process was lost at {nd.f:g} Hz "
                      f"({_label(gp.settings)}): running its points again on a new pool",
                      file=sys.stderr, flush=True)
                lost = [i] + list(pending.values())
                pending.clear()
                box["ex"] = eng.restart()
                for j in lost:
                    submit(j)
                break                         # the rest of `finished` was resubmitted
            except Exception as e:
                why = eng.lost(True)          # a future cancelled by a lost scheduler
                if why:
                    raise InputError(f"{why}; {_finished(nodes)} (rerun to resume)",
                                     "scheduler") from None
                raise e
            if win is not None:
                save_point(gp.folder, nd.f, gp.key, s, win)
            else:
                save_failed(gp.folder, nd.f, gp.key, s)
            nd.result = slim(s)      # the driver keeps a row's worth; the point is on disk
            _settle(nd, nodes, orbit)
            done_n += 1
            if progress:
                state = "converged" if s["converged"] else f"NOT converged ({s['reason']})"
                print(f"study: [{done_n}/{total}] {nd.f:g} Hz, {_label(gp.settings)}: {state}"
                      f", wall {s.get('wall_time_s', float('nan')):.0f} s", file=sys.stderr,
                      flush=True)
            for c in children[i]:
                submit(c)


def run_study(plan: Plan, out_dir, workers: int = DEFAULT_WORKERS, engine: str = "auto",
              scheduler: str | None = None, progress: bool = False,
              executor=None) -> dict:
    """Run (or resume) a study into ``out_dir``; returns {"rows", "files", "computed",
    "loaded", "engine", "grid" (its keys)}. ``workers``: processes of the local pool or cluster, and
    the chains per grid point (the same ``workers`` give the same rows on every engine).
    ``executor``: any ``concurrent.futures.Executor`` instead of the engine (not closed)."""
    if engine not in ENGINES:
        raise InputError(f"unknown engine {engine!r} (choose {', '.join(ENGINES)})", "engine")
    if scheduler and engine == "auto":
        engine = "dask"
    out = Path(out_dir)
    with RunLock(out, f"study {plan.source}"), written(out):
        return _run_study(plan, out, workers, engine, scheduler, progress, executor)


def _run_study(plan, out, workers, engine, scheduler, progress, executor) -> dict:
    grids = grid_points(plan, out, progress)
    for gp in grids:
        gp.folder.mkdir(parents=True, exist_ok=True)
        write_json_atomic(gp.folder / "settings.json", {"settings": gp.settings,
                                                        "vehicle_hash": gp.vehicle_hash})
    nodes = task_graph(plan.frequencies, len(grids), plan.method, workers)
    loaded = _resume(nodes, grids)
    used = "none (every point saved)"
    if loaded < len(nodes):
        eng = (Engine(executor, None, lambda: None, type(executor).__name__)
               if executor is not None else make_engine(engine, workers, scheduler))
        used = eng.used
        if progress:
            print(f"study {plan.name}: {len(nodes)} points, {loaded} saved, "
                  f"{len(nodes) - loaded} to trim on {used}", file=sys.stderr, flush=True)
        try:
            _schedule(plan, nodes, grids, eng, progress)
        finally:
            eng.close()
    points = sorted(nodes, key=lambda nd: (nd.g, nd.f))
    rows = [study_row(plan, grids[nd.g], nd) for nd in points]
    files = write_study(out, plan, grids, points, rows)
    return {"rows": rows, "files": files, "computed": len(nodes) - loaded, "loaded": loaded,
            "engine": used, "grid": list(plan.grid)}


def study_row(plan: Plan, gp: GridPoint, nd: Node) -> dict:
    """One row of results.csv (the columns of ``ROW_KEYS`` after frequency and grid keys)."""
    s = nd.result
    r = {"frequency_hz": nd.f}
    r.update({k: gp.settings[k] for k in plan.grid})
    for k in ROW_KEYS:
        r[k] = s.get(k)
    r["converged"] = bool(s.get("converged"))
    mods = [m["modulus"] for m in s.get("floquet_modes") or []]
    r["max_floquet_modulus"] = max(mods) if mods else None
    r["vehicle_hash"] = gp.vehicle_hash
    return r


def write_study(out: Path, plan: Plan, grids: list, points: list, rows: list) -> list[str]:
    """results.csv (one row per point), results.json (the plan, every point's trim object) and
    the figures (``plots.plot_study``)."""
    csv_rows = [{k: (json.dumps(v) if isinstance(v, (list, tuple)) else v)
                 for k, v in r.items()} for r in rows]
    # a plain CSV, header first; the plan and the versions are in results.json
    files = [str(write_rows_csv(out / "results.csv", csv_rows, None))]
    def objs():    # one point's trim object at a time, from its point file
        for nd in points:
            gp = grids[nd.g]
            t = load_point(gp.folder, nd.f, gp.key) or nd.result
            yield {"frequency_hz": nd.f, "settings": gp.settings,
                   "vehicle_hash": gp.vehicle_hash, "folder": str(gp.folder.relative_to(out)),
                   "trim": {k: v for k, v in t.items() if k not in ("search", "options")}}

    plan_d = {"name": plan.name, "source": plan.source, "description": plan.description,
              "frequencies": plan.frequencies, "method": plan.method,
              "vehicle_file": plan.vehicle_file, "grid": plan.grid, "options": plan.options,
              "launch": plan.launch}
    files.append(str(write_json_stream(out / "results.json",
                                       {"study": plan_d, "rows": rows,
                                        "versions": versions()}, "points", objs())))
    files += plot_study(out, rows, list(plan.grid))
    return files
