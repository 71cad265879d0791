"""Aeroelastic tailoring: a wing design's structure fitted or optimised against flight targets
(``orni-exudyn tailor PLAN.toml --out DIR``).

A plan (TOML)::

    [tailor]
    name = "thrust"
    base = "main_wing"                  # a built-in design or a design file (relative to the plan)

    [parameters]                        # design settings by key (fem/design_settings.py): bounds
    "stiffeners.CS*.width" = [2e-3, 8e-3]         # a group: one value for CS1-CS4
    "skin.nonstructural_mass" = [0.0, 0.025]

    [closure]                           # optional: the wing keeps this mass (kg) by re-solving
    mass_kg = 3.84e-3                   # one line mass on the stiffeners named
    on = ["LE*"]

    [evaluate]                          # any of (each output named KIND.KEY, e.g. modes.mass_kg)
    modes = true                        # mass_kg, first_frequency_hz, axis_distance_c (strips 3-25)
    tethered = {frequency_hz = 12.0, speed_mps = 12.3, pitch_deg = 3.25}
    fsi_compare = {frequency_hz = 12.0, pitch_deg = 3.21, speed_mps = 12.3}
    trim = {frequency_hz = 12.0}

    [objective]                         # minimised: the targets' ((y - value)/tol)^2, minus
    maximise = ["fsi_compare.propulsion.thrust_to_power_N_per_W"]   # each maximised output over
    minimise = []                                                  # its scale (default 1), plus
    scale = {"fsi_compare.propulsion.thrust_to_power_N_per_W" = 0.001}   # each minimised one
    targets = {"fsi_compare.twist_phase_deg_fsi_on" = {value = 65.0, tol = 20.0}}

    [constraints]                       # a design outside them is infeasible
    "modes.mass_kg" = {min = 3.80e-3, max = 3.88e-3}
    "modes.axis_distance_c" = {max = 0.03}

    [search]
    method = "grid"                     # or "de": scipy's differential_evolution
    points = 3                          # grid: values per parameter
    budget = 40                         # most designs evaluated (de: population x generations)
    seed = 1                            # de: the same plan gives the same rows on any workers
    polish = false                      # least_squares on the targets from the best design

Numerical design keys (``design_settings.NUMERICAL``: mesh size, mode counts) are refused as
parameters: an optimiser would exploit their truncation error.

Every evaluated design is written as a complete design file under ``OUT/designs/`` and its
outputs as ``OUT/points/<design hash>.json`` (atomic, with a checksum, keyed by the evaluation
and the code: a rerun reuses it and never evaluates a design twice), ``OUT/results.csv`` (one
row per design: parameters, outputs, objective, feasibility, design hash) and
``OUT/results.json`` (the plan, the rows, the best design, the versions) after every batch.
The differential evolution defers its updates (``updating="deferred"``), so its populations do
not depend on the order in which the workers finish.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import sys
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from orni_exudyn.errors import DesignError, InputError, OrniError
from orni_exudyn.fem.design import load_design, write_design
from orni_exudyn.fem.design_schema import read_toml
from orni_exudyn.fem.design_settings import NUMERICAL, close_mass, with_design_settings
from orni_exudyn.fem.model import build_fe_model, mass_properties
from orni_exudyn.io.plots import plot_tailor
from orni_exudyn.io.results import write_json_atomic, write_rows_csv, written
from orni_exudyn.io.run_lock import RunLock
from orni_exudyn.multibody.tunnel import fsi_compare, tethered, tethered_summary
from orni_exudyn.multibody.wingmodel import reduce_wing
from orni_exudyn.parametric.sweep import LostWorker, read_point, trim_source_hash, write_point
from orni_exudyn.parametric.study import make_engine
from orni_exudyn.processes import DEFAULT_WORKERS
from orni_exudyn.trimming.shooting import shooting_trim
from orni_exudyn.versions import versions

TABLES = ("tailor", "parameters", "closure", "evaluate", "objective", "constraints", "search")
KINDS = {"modes": (), "tethered": ("frequency_hz", "speed_mps", "pitch_deg"),
         "fsi_compare": ("frequency_hz", "pitch_deg", "speed_mps"), "trim": ("frequency_hz",)}
METHODS = ("grid", "de")
#: this module's own source (its outputs are part of a point's key)
_OWN_HASH = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
#: the outputs of the modes evaluation
MODES_OUTPUTS = ("modes.mass_kg", "modes.first_frequency_hz", "modes.first_bending_frequency_hz",
                 "modes.axis_distance_c")
#: objective of a design that failed or broke a constraint: above any feasible one
INFEASIBLE = 1e6


@dataclass
class TailorPlan:
    name: str
    source: str
    base: str
    parameters: dict                       # key -> (lo, hi)
    evaluate: dict                         # kind -> {arg: value}
    closure: dict | None = None            # {"mass_kg", "on"}
    targets: dict = field(default_factory=dict)    # output -> (value, tol)
    maximise: list = field(default_factory=list)
    minimise: list = field(default_factory=list)
    scale: dict = field(default_factory=dict)
    constraints: dict = field(default_factory=dict)   # output -> (min or None, max or None)
    search: dict = field(default_factory=dict)

    def key(self) -> str:
        """The evaluation's key: what a design's outputs depend on besides the design."""
        return hashlib.sha256(json.dumps({"evaluate": self.evaluate,
                                          "code": trim_source_hash(), "outputs": _OWN_HASH},
                                         sort_keys=True).encode()).hexdigest()[:16]


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def load_plan(path) -> TailorPlan:
    """Read and check a tailoring plan; a bad field raises one DesignError naming it."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"plan file not found: {p}", "plan")
    src = str(p)
    raw = read_toml(p, src, None)
    for sec in raw:
        if sec not in TABLES:
            raise DesignError(f"unknown table (allowed: {', '.join(TABLES)})", sec, src)
    t = raw.get("tailor", {})
    base = t.get("base", "main_wing")
    if not isinstance(base, str):
        raise DesignError("expected a design name or file", "tailor.base", src)
    bp = p.parent / base
    base = str(bp.resolve()) if bp.suffix == ".toml" or bp.is_dir() else base
    try:
        base_design = load_design(base)
    except (DesignError, InputError) as e:
        raise DesignError(str(e), "tailor.base", src) from None
    params = {}
    for k, b in (raw.get("parameters") or {}).items():
        f = f"parameters.{k}"
        if k in NUMERICAL:
            raise DesignError("a numerical setting (the model's resolution) is not a search "
                              "variable", f, src)
        if not (isinstance(b, list) and len(b) == 2 and all(_num(x) for x in b) and b[0] < b[1]):
            raise DesignError("expected [lower, upper] bounds, lower < upper", f, src)
        for x in b:                      # each bound is a valid design (schema, units, bounds)
            try:
                with_design_settings(base_design, {k: float(x)})
            except DesignError as e:
                raise DesignError(f"bound {x!r}: {e}", f, src) from None
        params[k] = (float(b[0]), float(b[1]))
    if not params:
        raise DesignError("no parameter to vary", "parameters", src)
    ev = {}
    for kind, args in (raw.get("evaluate") or {}).items():
        f = f"evaluate.{kind}"
        if kind not in KINDS:
            raise DesignError(f"unknown evaluation (allowed: {', '.join(KINDS)})", f, src)
        if kind == "modes":
            if args is not True:
                raise DesignError("expected true", f, src)
            ev[kind] = {}
            continue
        if not isinstance(args, dict) or set(args) != set(KINDS[kind]) or not all(
                _num(v) for v in args.values()):
            raise DesignError(f"expected {{{', '.join(f'{a} = number' for a in KINDS[kind])}}}",
                              f, src)
        ev[kind] = {a: float(v) for a, v in args.items()}
    if not ev:
        raise DesignError("nothing to evaluate", "evaluate", src)
    clo = raw.get("closure")
    if clo is not None:
        if set(clo) != {"mass_kg", "on"} or not _num(clo["mass_kg"]) or clo["mass_kg"] <= 0 \
                or not (isinstance(clo["on"], list) and clo["on"]):
            raise DesignError("expected mass_kg = number > 0 and on = [stiffener names]",
                              "closure", src)
    ob = raw.get("objective") or {}
    plan = TailorPlan(name=str(t.get("name", p.name.split(".")[0])), source=str(p.resolve()),
                      base=base, parameters=params, evaluate=ev, closure=clo)
    for k, v in (ob.get("targets") or {}).items():
        if not (isinstance(v, dict) and _num(v.get("value")) and _num(v.get("tol"))
                and v["tol"] > 0):
            raise DesignError("expected {value = number, tol = number > 0}",
                              f"objective.targets.{k}", src)
        plan.targets[k] = (float(v["value"]), float(v["tol"]))
    for which in ("maximise", "minimise"):
        v = ob.get(which, [])
        if not (isinstance(v, list) and all(isinstance(x, str) for x in v)):
            raise DesignError("expected a list of output names", f"objective.{which}", src)
        setattr(plan, which, list(v))
    plan.scale = {k: float(v) for k, v in (ob.get("scale") or {}).items()}
    if not (plan.targets or plan.maximise or plan.minimise):
        raise DesignError("no target, maximise or minimise term", "objective", src)
    for k, v in (raw.get("constraints") or {}).items():
        if not (isinstance(v, dict) and v and set(v) <= {"min", "max"}
                and all(_num(x) for x in v.values())):
            raise DesignError("expected {min = number} and/or {max = number}",
                              f"constraints.{k}", src)
        plan.constraints[k] = (v.get("min"), v.get("max"))
    named = ([("objective.targets", k) for k in plan.targets]
             + [(f"objective.{w}", k) for w in ("maximise", "minimise")
                for k in getattr(plan, w)]
             + [("constraints", k) for k in plan.constraints])
    for where, k in named:
        kind = k.split(".")[0]
        if kind not in ev:
            raise DesignError(f"names an output of {kind!r}, which [evaluate] does not run "
                              f"(outputs are KIND.KEY with KIND one of {', '.join(ev)})",
                              f"{where}.{k}", src)
        if kind == "modes" and k not in MODES_OUTPUTS:
            raise DesignError(f"not an output of modes (they are {', '.join(MODES_OUTPUTS)})",
                              f"{where}.{k}", src)
    if clo is not None and len(params) <= 4:   # the closure at every corner of the box
        for corner in itertools.product(*params.values()):
            try:
                make_design(plan, corner)
            except DesignError as e:
                raise DesignError(f"cannot be met at the corner {list(corner)} of the "
                                  f"parameters: {e}", "closure", src) from None
    se = {"method": "grid", "points": 3, "budget": 40, "seed": 1, "polish": False,
          **(raw.get("search") or {})}
    if se["method"] not in METHODS:
        raise DesignError(f"expected one of {', '.join(METHODS)}", "search.method", src)
    for k in ("points", "budget", "seed"):
        if not (isinstance(se[k], int) and not isinstance(se[k], bool) and se[k] >= 1):
            raise DesignError("expected an integer >= 1", f"search.{k}", src)
    if se["method"] == "grid" and se["points"] ** len(params) > se["budget"]:
        raise DesignError(f"the grid has {se['points'] ** len(params)} designs, more than the "
                          f"budget {se['budget']}", "search.budget", src)
    plan.search = se
    return plan


# ---------------------------------------------------------------------------- one design
def _fe_mass(d) -> float:
    fe = build_fe_model(d)
    return mass_properties(fe.M, fe.nodes)["mass"]


def make_design(plan: TailorPlan, x) -> object:
    """The design of parameter vector ``x`` (plan order): settings applied, mass closed."""
    base = load_design(plan.base)
    d = with_design_settings(base, dict(zip(plan.parameters, map(float, x))),
                             name=f"{base.name}_tailored")
    if plan.closure:
        d = close_mass(d, plan.closure["mass_kg"], plan.closure["on"], _fe_mass)
    return d


def _flat(prefix: str, d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(f"{prefix}{k}.", v))
        elif isinstance(v, bool) or _num(v):
            out[f"{prefix}{k}"] = v
    return out


def evaluate_design(path: str, evaluate: dict) -> dict:
    """The outputs of the design file ``path`` (module level: a worker's task): the commands'
    JSON objects (``modes``, ``tethered``, ``fsi-compare``, ``trim``) flattened."""
    over = {"main_design": path}
    out = {}
    for kind, args in evaluate.items():
        if kind == "modes":
            s = reduce_wing(load_design(path)).summary()
            ea, st = (np.array([np.nan if v is None else v for v in s[k]], float)
                      for k in ("elastic_axis_x_over_c", "ea_stiffener_x_over_c"))
            fb = s.get("first_bending_mode")     # by shape (mode kinds), not by index
            out.update({"modes.mass_kg": s["mass_kg"],
                        "modes.first_frequency_hz": float(s["frequencies_hz"][0]),
                        **({"modes.first_bending_frequency_hz":
                            float(s["frequencies_hz"][fb - 1])} if fb else {}),
                        "modes.axis_distance_c": float(np.nanmax(np.abs(ea - st)[2:25]))})
        elif kind == "tethered":
            s = tethered_summary(*tethered(args["frequency_hz"], args["speed_mps"],
                                           args["pitch_deg"], **over))
            out.update(_flat("tethered.", s))
        elif kind == "fsi_compare":
            s, _, _ = fsi_compare(args["frequency_hz"], args["pitch_deg"], args["speed_mps"],
                                  **over)
            out.update(_flat("fsi_compare.", s))
        else:
            s, _, _ = shooting_trim(args["frequency_hz"], workers=1, config_overrides=over)
            out.update(_flat("trim.", s))
    return out


def score(plan: TailorPlan, outputs: dict | None) -> tuple[float, bool, list]:
    """(objective, feasible, violated constraint names) of a design's outputs."""
    if outputs is None:
        return INFEASIBLE, False, ["evaluation failed"]
    bad, viol = [], 0.0
    for k, (lo, hi) in plan.constraints.items():
        y = outputs.get(k)
        if y is None:
            bad.append(k)
            viol += 1.0
            continue
        for b, over in ((lo, None if lo is None else lo - y), (hi, None if hi is None else y - hi)):
            if over is not None and over > 0:
                bad.append(k)
                viol += over / max(abs(b), 1e-12)
    J = 0.0
    for k, (v, tol) in plan.targets.items():
        y = outputs.get(k)
        J += INFEASIBLE if y is None else ((y - v) / tol) ** 2
    for k in plan.maximise + plan.minimise:
        y = outputs.get(k)
        sgn = -1.0 if k in plan.maximise else 1.0
        J += INFEASIBLE if y is None else sgn * y / plan.scale.get(k, 1.0)
    if bad:
        return INFEASIBLE * (1.0 + viol), False, bad
    return float(J), True, []


class Evaluator:
    """f(x) for the searches: the design of x written, its outputs computed or reused from its
    point file, its row returned (picklable: it runs in the workers)."""

    def __init__(self, plan: TailorPlan, out: Path):
        self.plan, self.out, self.key = plan, Path(out), plan.key()

    def row(self, x) -> dict:
        plan = self.plan
        r = {k: float(v) for k, v in zip(plan.parameters, x)}
        try:
            d = make_design(plan, x)
        except DesignError as e:       # a closure that needs a negative mass, a bad value
            r.update({"design_hash": None, "objective": INFEASIBLE * 2, "feasible": False,
                      "error": str(e)})
            return r
        h = d.content_hash()
        path = self.out / "designs" / f"{h[:16]}.toml"
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            write_design(d, path, f"tailor {plan.name}: {json.dumps(r)}")
        pt = self.out / "points" / f"{h[:16]}.json"
        got = read_point(pt, self.key) if pt.exists() else None
        if got is None:
            try:
                outputs, err = evaluate_design(str(path), plan.evaluate), None
            except OrniError as e:
                outputs, err = None, str(e)
            got = {"outputs": outputs, "error": err, "parameters": r}
            write_point(pt, {"sweep_key": self.key, "trim": got, "design": str(path)})
        J, ok, bad = score(plan, got["outputs"])
        r.update({"design_hash": h, **(got["outputs"] or {}), "objective": J, "feasible": ok,
                  "violated": ",".join(bad), "error": got["error"] or ""})
        return r



class _BudgetSpent(Exception):
    """The plan's evaluation budget is spent: the search stops with what it has."""


def _write(out: Path, plan: TailorPlan, rows: list) -> tuple[list[str], list, dict | None]:
    uniq = {}
    for r in rows:                      # one row per design (the polish revisits some)
        uniq.setdefault(r.get("design_hash") or json.dumps(r, default=str), r)
    rows = list(uniq.values())
    best = min((r for r in rows if r["feasible"]), key=lambda r: r["objective"], default=None)
    files = [str(write_rows_csv(out / "results.csv", rows, None))]
    if best is not None:   # the best design as a design file, its residuals and the plan
        d = load_design(out / "designs" / f"{best['design_hash'][:16]}.toml")
        files.append(str(write_design(d, out / "best.toml", f"tailor {plan.name}: the best of "
                                      f"{len(rows)} designs (objective {best['objective']:.6g})")))
        files.append(str(write_json_atomic(out / "tailor.json", {
            "plan": plan.source, "best": best, "design_hash": best["design_hash"],
            "parameters": {k: best[k] for k in plan.parameters},
            "residuals": {k: (best.get(k, float("nan")) - v) / tol
                          for k, (v, tol) in plan.targets.items()},
            "evaluated": len(rows), "versions": versions()})))
    files.append(str(plot_tailor(out / "tailor.png", rows, list(plan.parameters), plan.name)))
    files.append(str(write_json_atomic(out / "results.json", {
        "plan": {k: getattr(plan, k) for k in ("name", "source", "base", "parameters",
                                                "evaluate", "closure", "targets", "maximise",
                                                "minimise", "scale", "constraints", "search")},
        "rows": rows, "best": best, "versions": versions()})))
    return files, rows, best


def run_tailor(plan: TailorPlan, out, workers: int = DEFAULT_WORKERS, executor=None,
               progress: bool = False, engine: str = "processes",
               scheduler: str | None = None) -> dict:
    """Run (or resume) a tailoring plan into ``out``: {"rows", "best", "files", "evaluated"}.
    The designs are evaluated on ``engine`` (the study's engines: ``processes``, a pool of
    ``workers``; ``dask``, a LocalCluster of ``workers`` or the cluster at ``scheduler``;
    ``auto``), or on ``executor``, any ``concurrent.futures.Executor``; one process with
    ``workers`` 1 and the process engine."""
    out = Path(out)
    if scheduler and engine in ("auto", "processes"):
        engine = "dask"
    with RunLock(out, f"tailor {plan.source}"), written(out):
        ev = Evaluator(plan, out)
        own = executor is None and (workers > 1 or engine != "processes" or scheduler)
        eng = make_engine(engine, workers, scheduler) if own else None
        ex = eng.executor if own else executor
        rows: list = []

        def batch(xs):
            if len(xs) > plan.search["budget"] - len(rows):   # a whole batch or none
                raise _BudgetSpent
            res = list(ex.map(ev.row, xs)) if ex is not None else [ev.row(x) for x in xs]
            rows.extend(res)
            _write(out, plan, rows)
            if progress:
                best = min((r["objective"] for r in rows if r["feasible"]), default=None)
                print(f"tailor: {len(rows)} designs evaluated, best objective "
                      f"{'none feasible' if best is None else f'{best:.6g}'}",
                      file=sys.stderr, flush=True)
            return [r["objective"] for r in res]

        try:
            se, lo_hi = plan.search, list(plan.parameters.values())
            if se["method"] == "grid":
                axes = [np.linspace(lo, hi, se["points"]) for lo, hi in lo_hi]
                batch([list(x) for x in itertools.product(*axes)])
            else:
                from scipy.optimize import differential_evolution
                d = len(lo_hi)
                # with a polish the global search has half the budget, the local fit the rest
                b = se["budget"] // 2 if se["polish"] and plan.targets else se["budget"]
                popsize = max(2, min(15, b // (2 * d)))
                n_pop = max(5, popsize * d)          # scipy's smallest population is 5
                maxiter = max(0, b // n_pop - 1)
                differential_evolution(lambda x: 0.0, lo_hi, seed=se["seed"], popsize=popsize,
                                       maxiter=maxiter, polish=False, updating="deferred",
                                       workers=lambda f, xs: batch([list(x) for x in xs]),
                                       init="latinhypercube", tol=0.0)
            if se["polish"] and plan.targets:
                _polish(plan, ev, rows, batch)
        except BrokenProcessPool:
            raise LostWorker() from None
        except _BudgetSpent:
            if progress:
                print(f"tailor: the budget of {plan.search['budget']} designs is spent",
                      file=sys.stderr, flush=True)
        finally:
            if own:
                eng.close()
        files, unique, best = _write(out, plan, rows)     # a row per design, as written
        return {"rows": json.loads(json.dumps(unique, default=str)), "best": best,
                "files": files, "evaluated": len(rows)}


def _polish(plan: TailorPlan, ev: Evaluator, rows: list, batch) -> None:
    """least_squares on the targets' residuals (y - value)/tol from the best feasible design,
    within the bounds, by finite differences evaluated in batches."""
    from scipy.optimize import least_squares
    best = min((r for r in rows if r["feasible"]), key=lambda r: r["objective"], default=None)
    if best is None:
        return
    x0 = np.array([best[k] for k in plan.parameters])
    lo, hi = (np.array(v) for v in zip(*plan.parameters.values()))

    def res(x):
        batch([list(x)])
        r = rows[-1]
        return np.array([(r.get(k, np.nan) - v) / tol for k, (v, tol) in plan.targets.items()])

    least_squares(res, x0, bounds=(lo, hi), diff_step=0.02, max_nfev=plan.search["budget"])
