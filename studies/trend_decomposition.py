"""The frequency trend of the trimmed flight decomposed by source: tethered Jacobians at one
periodic orbit.

    python studies/trend_decomposition.py [--vehicle FILE] [--frequency 12] [--orbit TRIM.json]
        [--steps dU=0.25,dtheta=0.5,ddelta=0.5,df=0.5] [--neighbours A.json,B.json]
        [--workers 1] [--out DIR]

At a periodic orbit (trimmed level flight) at frequency f, mean speed U, mean pitch theta and
tail angle delta_e the cycle means of X (x_G force), Z (z_G force minus the weight m g) and M
(pitching moment about the CG, nose up) vanish. Tethered runs (fuselage held at theta in a
uniform inflow U, tail at delta_e, gravity off, 14 cycles, means over the last 10) give by
central differences the Jacobian J = d(X, Z, M)/d(U, theta, delta_e) and the column
d(X, Z, M)/df: 8 runs and one at the orbit itself. The trend along the trims is then
dS/df = -J^-1 dF/df, S = (U, theta, delta_e); the force-only one holds delta_e and drops M.

Every X and Z derivative is split by source: the two main wings (aero_wing_thrust_N,
aero_wing_lift_N), the fuselage drag (-aero_fuselage_drag_N along x_G; the tethered inflow is
horizontal, so it has no z_G part) and the tail as the rest (total - wings - fuselage). M is
the total only. The sign of each trend is traced through the exact block elimination of the
linear system (``decompose``):

    dU/df = -N / D,
    N = X_f + X_theta theta_f|U + X_delta delta_f|U   x-force one more Hz leaves at fixed U
                                                     once Z and M are rebalanced (theta, delta)
    D = X_U + X_theta theta_U + X_delta delta_U      slope of X along Z = 0, M = 0
                                                     (> 0: back side of the drag curve)
    dtheta/df = theta_f|U + theta_U dU/df,  ddelta/df = delta_f|U + delta_U dU/df,

with theta_f|U = -Zt_f / Zt_theta and Zt_k = Z_k - Z_delta M_k / M_delta (the tail retrimmed
for M); N, D and Zt_f are sums over the sources, so each term names its source.

The tethered means at an orbit's (U, theta, delta_e) do not vanish: the free orbit's body
heaves and pitches with the flapping, the held body does not. R = -(X, Z, M)_tethered at the
orbit is that free-flight residual. With ``--neighbours`` (unless ``--no-neighbour-runs``) one
more tethered run at each neighbour's orbit gives R along the trims, and the closure
-J^-1 (dF/df + dR/df) attributes the trims' slope to the sources and to R's trend (dR/df is
R's total derivative along the trims, so the closure equals their slope where J holds over
the spacing). The forward and backward differences of the same runs bound the resolution of
the central ones.

``--orbit``: a trim JSON (``orni-exudyn trim --json``: mean_speed_mps, mean_pitch_deg,
tail_angle_deg) or a sweep point (points/f_*.json, the same under "trim"); without it the
shooting trim runs at --frequency. ``--neighbours``: trims at other frequencies; dS/df is
compared with their finite differences from the orbit (and with the derivative of the parabola
through three points when one neighbour lies on each side). Writes trend_decomposition.json
(parameters, every run's means, the derivatives, the decomposition, the vehicle record,
versions) to --out (default results/studies) and prints Markdown tables.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from orni_exudyn.parametric.trend import (  # noqa: F401 - the study's helpers live there
    CYCLES, DEFAULT_STEPS, RESIDUAL, SERIES, SOURCES, STEP_KEYS, VAR_UNITS, VARS, WINDOW,
    central_derivatives, decompose, dominant, jobs_at, neighbour_slopes,
    one_sided_derivatives, parse_steps, split_forces, tethered_means, trim_state)


# ------------------------------------------------------------------ tables
def _f(x, p=4):
    return f"{x:+.{p}f}"


def tables(res: dict) -> str:
    D = {k: np.asarray(v) for k, v in res["derivatives"].items()}
    base = res["base_forces"]
    o = res["orbit"]
    lines = [f"Orbit: f = {o['frequency_hz']:g} Hz, U = {o['U']:.3f} m/s, theta = "
             f"{o['theta']:.3f} deg, delta_e = {o['delta']:.3f} deg; m = "
             f"{res['total_mass_kg'] * 1e3:.2f} g, weight {res['weight_N']:.4f} N", "",
             "| d/d | dX [N] | dZ [N] | dM [N m] | dX wings | dX tail | dX fus | dZ wings | "
             "dZ tail |", "|---|---|---|---|---|---|---|---|---|",
             "| tethered at the orbit (values) | " + " | ".join(
                 [_f(base["total"][0]), _f(base["total"][1]), _f(base["total"][2], 5)]
                 + [_f(base[s][0]) for s in SOURCES] + [_f(base[s][1]) for s in SOURCES[:2]])
             + " |"]
    for row in ("f", "U", "theta", "delta"):
        j = VARS.index(row)
        name = {"f": "f [per Hz]", "U": "U [per m/s]", "theta": "theta [per deg]",
                "delta": "delta_e [per deg]"}[row]
        lines.append(f"| {name} | " + " | ".join(
            [_f(D["total"][0, j]), _f(D["total"][1, j]), _f(D["total"][2, j], 5)]
            + [_f(D[s][0, j]) for s in SOURCES] + [_f(D[s][1, j]) for s in SOURCES[:2]])
            + " |")
    lines.append("(dZ fuselage = 0: horizontal inflow.)")
    dec = res["decomposition"]
    dr = res.get("decomposition_with_residual")
    rt = res.get("residual_trend")
    if rt:
        lines += ["", "Free-flight residual R = -(tethered X, Z, M) at each orbit (what the "
                  "flying body's own motion adds to the held body's means):", "",
                  "| f [Hz] | R_X [N] | R_Z [N] | R_M [N m] |", "|---|---|---|---|"]
        for f, R in sorted(rt["R_at_orbits"].items(), key=lambda kv: float(kv[0])):
            lines.append(f"| {f} | {_f(R[0])} | {_f(R[1])} | {_f(R[2], 5)} |")
        lines.append(f"dR/df ({rt['used']}): " + ", ".join(
            f"{n} {_f(v, 5)}" for n, v in zip(("X", "Z", "M"), rt["dR_df"])) + " per Hz")
    use = dr or dec
    c = use["dS_df_contributions"]
    nb = res.get("neighbours_check") or {}
    hdr = ["tethered: -J^-1 dF/df", "forward / backward differences",
           "force-only (delta_e held)"]
    if dr:
        hdr.append("closure with dR/df")
    src = list(SOURCES) + ["moment"] + ([RESIDUAL] if dr else [])
    hdr += [f"of which {k}" for k in src]
    extra = []
    for e in nb.get("one_sided", []):
        extra.append((f"trims to {e['to_hz']:g} Hz", e["dS_df"]))
    if "parabola" in nb:
        extra.append(("trims, parabola", nb["parabola"]["dS_df"]))
    lines += ["", "| dS/df | " + " | ".join(hdr + [h for h, _ in extra]) + " |",
              "|---" * (1 + len(hdr) + len(extra)) + "|"]
    for i, (name, unit) in enumerate((("U", "m/s/Hz"), ("theta", "deg/Hz"),
                                       ("delta_e", "deg/Hz"))):
        fo = _f(dec["dS_df_force_only"][i], 3) if i < 2 else "(held)"
        os_ = dec.get("dS_df_one_sided")
        fb = (f"{_f(os_['forward'][i], 3)} / {_f(os_['backward'][i], 3)}" if os_ else "")
        cells = [_f(dec["dS_df"][i], 3), fb, fo] + ([_f(dr["dS_df"][i], 3)] if dr else []) \
            + [_f(c[k][i], 3) for k in src] + [_f(v[i], 3) for _, v in extra]
        lines.append(f"| {name} [{unit}] | " + " | ".join(cells) + " |")
    lines.append("('of which': the split of the " + ("closure" if dr else "tethered")
                 + " column by the source of dF/df; they sum to it."
                 + (" Closure: -J^-1 (dF/df + dR/df) with dR/df the total derivative of the "
                    "residual along the trims; equal to the trims' slope if J held over "
                    "their spacing." if dr else "") + ")")
    sl = dec["slope_X_along_Z0_delta_held"]
    el = dec["elimination"]
    lines += ["", f"Slope of X along Z = 0, delta_e held: {_f(sl['value'])} N per m/s "
              f"(dtheta/dU = {_f(sl['dtheta_dU'], 3)} deg per m/s; "
              + ", ".join(f"{s} {_f(v)}" for s, v in sl["terms"].items()) + "): "
              + ("back" if sl["value"] > 0 else "front") + " side of the drag curve. "
              f"With the tail retrimmed (M = 0): D = {_f(el['D'])} N per m/s.", ""]
    lines += ["Why (tethered derivatives only):"] + [f"- {s}" for s in res["explanation"]]
    if dr:
        lines += ["", "Why (with the free-flight residual's trend):"] + [
            f"- {s}" for s in res["explanation_with_residual"]]
    return "\n".join(lines)


def explain(dec: dict) -> list[str]:
    el = dec["elimination"]
    out = []
    kN, vN, aloneN = dominant(el["N_terms"])
    kD, vD, aloneD = dominant(el["D_terms"])
    terms = ", ".join(f"{k} {_f(v)}" for k, v in el["N_terms"].items() if abs(v) > 1e-6)
    dterms = ", ".join(f"{k} {_f(v)}" for k, v in el["D_terms"].items() if abs(v) > 1e-6)
    out.append(
        f"dU/df = -N/D = {_f(el['dU_df'], 3)} m/s per Hz "
        f"({'<' if el['dU_df'] < 0 else '>'} 0). N = {_f(el['N'])} N per Hz, the x-force "
        f"one more Hz leaves at fixed U once lift and moment are rebalanced "
        f"(theta {_f(el['theta_f_at_U'], 3)} deg/Hz, delta_e {_f(el['delta_f_at_U'], 3)} "
        f"deg/Hz): {terms}; its sign is set by '{kN}' ({_f(vN)}"
        + (", larger than all opposite terms together" if aloneN else
           ", with the other same-sign terms") + "). "
        f"D = {_f(el['D'])} N per m/s ({'back' if el['D'] > 0 else 'front'} side of the "
        f"trimmed drag curve): {dterms}; set by '{kD}' ({_f(vD)}"
        + (", larger than all opposite terms together)." if aloneD else ").")
        + (" N is below its resolution: the sign of dU/df is not determined by these "
           "derivatives." if abs(el["N"]) < 0.2 * max(abs(v) for v in el["N_terms"].values())
           else ""))
    kZ, vZ, _ = dominant(el["Zt_f_terms"])
    th = el["theta_terms"]
    kT, vT, _ = dominant(th)
    out.append(
        f"dtheta/df = {_f(sum(th.values()), 3)} deg per Hz = "
        + " + ".join(f"{_f(v, 3)} ({k})" for k, v in th.items())
        + f"; sign set by '{kT}'. At fixed U the extra lift per Hz (Z with the tail "
        f"retrimmed) is {_f(el['Zt_f'])} N/Hz ("
        + ", ".join(f"{k} {_f(v)}" for k, v in el["Zt_f_terms"].items())
        + f"; mostly {kZ}) against dZ/dtheta (retrimmed) {_f(el['Zt_theta'])} N/deg; "
        f"via the speed: dtheta/dU = {_f(el['theta_U'], 3)} deg per m/s.")
    de = el["delta_terms"]
    kE, _, _ = dominant(de)
    dfu = el["delta_f_at_U_terms"]
    out.append(
        f"ddelta_e/df = {_f(sum(de.values()), 3)} deg per Hz = "
        + " + ".join(f"{_f(v, 3)} ({k})" for k, v in de.items())
        + f"; sign set by '{kE}'. At fixed U: -M_f/M_delta {_f(dfu['M_f'], 3)} and "
        f"-M_theta theta_f/M_delta {_f(dfu['M_theta theta_f|U'], 3)} deg/Hz; "
        f"ddelta_e/dU = {_f(el['delta_U'], 3)} deg per m/s.")
    return out


def _load(p):
    try:
        return json.loads(Path(p).read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"trend_decomposition: cannot read {p}: {e}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", default=None, help="vehicle TOML (default: the orbit's, else "
                    "fem_models/default.vehicle.toml)")
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--orbit", default=None, help="trim JSON or sweep point at the frequency")
    ap.add_argument("--steps", default=DEFAULT_STEPS)
    ap.add_argument("--neighbours", default="", help="trim JSONs at other frequencies, "
                    "comma-separated")
    ap.add_argument("--no-neighbour-runs", dest="neighbour_runs", action="store_false",
                    help="skip the tethered run at each neighbour's orbit (the trend of the "
                    "free-flight residual)")
    ap.add_argument("--workers", type=int, default=1, help="processes for the runs")
    ap.add_argument("--out", default="results/studies")
    a = ap.parse_args(argv)
    try:
        steps = parse_steps(a.steps)
    except ValueError as e:
        sys.exit(f"trend_decomposition: --steps: {e}")
    from orni_exudyn.vehicle.vehicle_file import load_vehicle
    from orni_exudyn.versions import versions

    orbit_doc = _load(a.orbit) if a.orbit else None
    vf = a.vehicle
    if vf is None and orbit_doc is not None:
        vf = (orbit_doc.get("vehicle") or {}).get("source") or \
            (orbit_doc.get("parameters") or {}).get("vehicle_file") or None
    vf = str(Path(vf).resolve()) if vf else ""
    veh = load_vehicle(vf or None)
    warnings = []
    if orbit_doc is not None:
        try:
            o = trim_state(orbit_doc)
        except ValueError as e:
            sys.exit(f"trend_decomposition: --orbit {a.orbit}: {e}")
        oh = (orbit_doc.get("vehicle") or {}).get("content_hash")
        if oh and oh != veh.content_hash():
            warnings.append(f"the orbit was trimmed on another vehicle ({oh[:12]}, flown "
                            f"{veh.content_hash()[:12]})")
        if abs(o["frequency_hz"] - a.frequency) > 1e-9:
            warnings.append(f"--frequency {a.frequency:g} ignored: the orbit is at "
                            f"{o['frequency_hz']:g} Hz")
        orbit_src = {"file": str(Path(a.orbit).resolve())}
    else:
        from orni_exudyn.trimming.shooting import shooting_trim

        print(f"shooting trim at {a.frequency:g} Hz ...", file=sys.stderr, flush=True)
        tr, _r, _orb = shooting_trim(a.frequency, workers=max(1, a.workers),
                                     config_overrides={"vehicle_file": vf} if vf else None)
        o = trim_state(tr)
        orbit_src = {"shooting_trim": {k: tr.get(k) for k in
                                       ("converged", "reason", "residual_norm",
                                        "stability_verdict", "wall_time_s")}}
    if not o["converged"]:
        warnings.append("the orbit is not converged")
    for w in warnings:
        print(f"trend_decomposition: warning: {w}", file=sys.stderr)
    neighbours = []
    for p in filter(None, (s.strip() for s in a.neighbours.split(","))):
        try:
            n = trim_state(_load(p))
        except ValueError as e:
            sys.exit(f"trend_decomposition: --neighbours {p}: {e}")
        if abs(n["frequency_hz"] - o["frequency_hz"]) < 1e-9:
            sys.exit(f"trend_decomposition: --neighbours {p} is at the orbit's frequency")
        neighbours.append((n["frequency_hz"], [n["U"], n["theta"], n["delta"]], p, n))

    jobs = jobs_at(o, steps, vf)
    if a.neighbour_runs:   # one tethered run at each neighbour's orbit: the residual's trend
        for f, S, p, _n in neighbours:
            jobs.append({"f": f, "U": S[0], "theta": S[1], "delta": S[2], "vehicle_file": vf,
                         "tag": f"orbit@{f:g}"})
    if a.workers > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(a.workers, mp_context=mp.get_context("spawn")) as ex:
            runs = list(ex.map(tethered_means, jobs))
    else:
        runs = []
        for j in jobs:
            runs.append(tethered_means(j))
            print(f"  {j['tag']:8s} {runs[-1]['wall_time_s']:5.1f} s", file=sys.stderr,
                  flush=True)
    mass = runs[0]["total_mass_kg"]
    weight = mass * float(veh.settings["gravity"])
    split = {r["job"]["tag"]: split_forces(r["means"], weight) for r in runs}
    plus = {v: split[f"{v}+"] for v in VARS}
    minus = {v: split[f"{v}-"] for v in VARS}
    D = central_derivatives(plus, minus, steps)
    dec = decompose(D)
    dec["dS_df_one_sided"] = {
        k: decompose(one_sided_derivatives(split["base"], runs_k, steps, sg))["dS_df"]
        for k, runs_k, sg in (("forward", plus, 1), ("backward", minus, -1))}
    r_f, resid = None, None
    if a.neighbour_runs and neighbours:
        R0 = -np.asarray(split["base"]["total"])
        Rn = [(f, -np.asarray(split[f"orbit@{f:g}"]["total"])) for f, _, _, _ in neighbours]
        resid = neighbour_slopes(o["frequency_hz"], R0, Rn)
        resid["R_at_orbits"] = {**{f"{f:g}": R.tolist() for f, R in Rn},
                                f"{o['frequency_hz']:g}": R0.tolist()}
        pick = resid.get("parabola") or min(
            resid["one_sided"], key=lambda e: abs(e["to_hz"] - o["frequency_hz"]))
        r_f = resid["dR_df"] = pick["dS_df"]
        resid["used"] = "parabola" if "parabola" in resid else f"one-sided to {pick['to_hz']:g}"
        resid["tethered_at_orbits"] = {k: split[k] for k in split
                                       if k == "base" or k.startswith("orbit@")}
    dec_r = decompose(D, r_f) if r_f is not None else None
    res = {"study": "trend_decomposition", "orbit": o, "orbit_source": orbit_src,
           "steps": steps, "cycles": CYCLES, "window_cycles": WINDOW,
           "vehicle_file": vf or "(default)", "vehicle": runs[0]["vehicle"],
           "total_mass_kg": mass, "weight_N": weight, "base_forces": split["base"],
           "derivatives": {k: v.tolist() for k, v in D.items()},
           "derivative_layout": {"rows": "X, Z, M (sources: X, Z)",
                                 "columns": [f"d/d{v} [per {VAR_UNITS[v]}]" for v in VARS]},
           "decomposition": dec, "explanation": explain(dec),
           "residual_trend": resid, "decomposition_with_residual": dec_r,
           "explanation_with_residual": explain(dec_r) if dec_r else None,
           "runs": runs, "warnings": warnings, "versions": versions()}
    if neighbours:
        res["neighbours"] = [{"file": str(Path(p).resolve()), **n} for _, _, p, n in neighbours]
        res["neighbours_check"] = neighbour_slopes(
            o["frequency_hz"], [o["U"], o["theta"], o["delta"]],
            [(f, S) for f, S, _, _ in neighbours])
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "trend_decomposition.json").write_text(json.dumps(res, indent=1))
    print(tables(res))
    print(f"\nwrote {out / 'trend_decomposition.json'}")


if __name__ == "__main__":
    main()
