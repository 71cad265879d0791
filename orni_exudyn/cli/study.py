"""The many-run commands: study (trims over a grid of settings) and tailor (a wing design's
structure fitted or optimised)."""
from __future__ import annotations

import json

from orni_exudyn.cli.common import positive_int
from orni_exudyn.processes import DEFAULT_WORKERS


def add_engine_options(sp, default: str) -> None:
    """--engine and --scheduler of the commands that run many trims or designs."""
    sp.add_argument("--engine", choices=("auto", "processes", "dask"), default=default,
                    help="processes: a local process pool; dask: a LocalCluster, or the "
                    "cluster of --scheduler (extra [cluster]); auto: dask when installed")
    sp.add_argument("--scheduler", metavar="ADDRESS", default=None,
                    help="an existing Dask scheduler (tcp://HOST:PORT; extra [cluster])")


def add(sub) -> dict:
    """The commands' parsers; returns {command: (handler, {API argument: CLI option})}."""
    st = sub.add_parser("study", help="trims over frequencies x a grid of vehicle settings "
                        "(a plan file; docs/USER_GUIDE.md#studies)")
    st.add_argument("plan", metavar="PLAN", help="plan file (.toml: [study] frequencies, [grid] "
                    "settings; see orni_exudyn/parametric/study.py)")
    st.add_argument("--out", metavar="DIR", required=True, help="points (a rerun resumes), "
                    "results.csv, results.json and figures")
    st.add_argument("--workers", type=positive_int, default=DEFAULT_WORKERS, help="processes of the local "
                    "pool or cluster; also the chains per grid point (the same workers give "
                    "the same rows on every engine)")
    add_engine_options(st, "auto")
    st.add_argument("--json", action="store_true", help="print the rows as JSON")
    t = sub.add_parser("tailor", help="fit or optimise a wing design's structure against "
                       "flight targets (a plan file; docs/USER_GUIDE.md#tailoring-a-wing-tailor)")
    t.add_argument("plan", metavar="PLAN", help="plan file (.toml: [tailor] base, [parameters] "
                   "bounds, [evaluate], [objective], [constraints], [search]; see "
                   "orni_exudyn/parametric/tailor.py)")
    t.add_argument("--out", metavar="DIR", required=True, help="designs, points (a rerun "
                   "resumes), results.csv and results.json")
    t.add_argument("--workers", type=positive_int, default=DEFAULT_WORKERS,
                   help="processes evaluating designs side by side")
    add_engine_options(t, "processes")
    t.add_argument("--json", action="store_true", help="print the rows and the best design")
    return {"study": (study, {"plan": "PLAN", "out": "--out", "workers": "--workers",
                              "engine": "--engine", "scheduler": "--scheduler"}),
            "tailor": (tailor, {"plan": "PLAN", "out": "--out", "workers": "--workers",
                                "engine": "--engine", "scheduler": "--scheduler"})}


def study(args) -> int:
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


def tailor(args) -> int:
    from orni_exudyn import api
    from orni_exudyn.parametric.tailor import load_plan, run_tailor

    plan = load_plan(args.plan)
    out = api.out_dir(args.out)
    r = run_tailor(plan, out, workers=args.workers, engine=args.engine,
                   scheduler=args.scheduler, progress=not args.json)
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
