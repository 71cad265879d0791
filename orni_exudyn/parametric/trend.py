r"""The frequency trend of trimmed flight from tethered differences at one orbit, and the
trend criterion as a screen (:func:`screen`).

At a periodic orbit (frequency f, mean speed U, mean pitch theta, tail angle delta_e) tethered
runs (fuselage held at theta in a uniform inflow U, tail at delta_e, gravity off, 14 cycles,
means over the last 10) give by central differences J = d(X, Z, M)/d(U, theta, delta_e) and
d(X, Z, M)/df; the trend along the trims is dS/df = -J^-1 dF/df, S = (U, theta, delta_e),
traced by the exact block elimination (``decompose``)::

    dU/df = -N / D,
    N = X_f + X_theta theta_f|U + X_delta delta_f|U   (x-force one more Hz leaves at fixed U)
    D = X_U + X_theta theta_U + X_delta delta_U      (slope of X along Z = 0, M = 0;
                                                      > 0: the back side of the drag curve)

N, D and Zt_f are sums over the sources (main wings, tail, fuselage), so each term names its
source. The free orbit's body heaves and pitches with the flapping, the held body does not:
R = -(X, Z, M)_tethered at an orbit is that free-flight residual, and its trend dR/df along the
trims (tethered runs at neighbouring orbits) is one more source. The paper's trends (speed up,
pitch and delta_e down with f) need dU/df > 0 from the tethered terms alone: N > 0 and D < 0.

Pure part (no Exudyn): the helpers below; runs: :func:`tethered_means`; the screen:
:func:`screen`. ``studies/trend_decomposition.py`` prints the tables.
"""
from __future__ import annotations

import math

import numpy as np

from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.processes import DEFAULT_WORKERS
from orni_exudyn.trimming.shooting import shooting_trim
from orni_exudyn.vehicle.vehicle_file import load_vehicle

SOURCES = ("wings", "tail", "fuselage")
VARS = ("U", "theta", "delta", "f")             # columns of the derivative matrices
VAR_UNITS = {"U": "m/s", "theta": "deg", "delta": "deg", "f": "Hz"}
STEP_KEYS = {"dU": "U", "dtheta": "theta", "ddelta": "delta", "df": "f"}
DEFAULT_STEPS = "dU=0.25,dtheta=0.5,ddelta=0.5,df=0.5"
SERIES = ("aero_thrust_N", "aero_lift_N", "aero_moment_cg_Nm", "aero_wing_thrust_N",
          "aero_wing_lift_N", "aero_fuselage_drag_N", "aero_tail_lift_N", "aero_tail_drag_N",
          "flapping_power_W", "aero_separated_strips")
CYCLES = 14          # flown per tethered run
WINDOW = 10          # the last ones averaged


# ------------------------------------------------------------------ pure helpers (tested)
def parse_steps(text: str) -> dict:
    """'dU=0.25,dtheta=0.5,...' -> {"U": 0.25, "theta": 0.5, ...}; missing keys take the
    defaults; every step must be positive."""
    out = {STEP_KEYS[k]: float(v) for k, v in
           (p.split("=") for p in DEFAULT_STEPS.split(","))}
    for part in filter(None, (p.strip() for p in text.split(","))):
        k, sep, v = part.partition("=")
        if not sep or k.strip() not in STEP_KEYS:
            raise ValueError(f"bad step {part!r} (keys: {', '.join(STEP_KEYS)})")
        x = float(v)
        if not (math.isfinite(x) and x > 0):
            raise ValueError(f"step {k.strip()} must be positive, got {v!r}")
        out[STEP_KEYS[k.strip()]] = x
    return out


def split_forces(means: dict, weight_N: float) -> dict:
    """Cycle means of one run -> {"total": [X, Z, M], source: [X, Z]}; Z = lift - weight on
    the total only (the weight has no derivative). Tail = total - wings - fuselage."""
    X, L, M = means["aero_thrust_N"], means["aero_lift_N"], means["aero_moment_cg_Nm"]
    Xw, Zw = means["aero_wing_thrust_N"], means["aero_wing_lift_N"]
    Xf, Zf = -means["aero_fuselage_drag_N"], 0.0
    return {"total": [X, L - weight_N, M], "wings": [Xw, Zw], "fuselage": [Xf, Zf],
            "tail": [X - Xw - Xf, L - Zw - Zf]}


def central_derivatives(plus: dict, minus: dict, steps: dict) -> dict:
    """plus/minus: var -> split_forces() of the runs at +-step; -> {"total": 3x4, source:
    2x4} arrays, columns in VARS order (per m/s, deg, deg, Hz)."""
    out = {}
    for key in ("total",) + SOURCES:
        cols = [(np.asarray(plus[v][key], float) - np.asarray(minus[v][key], float))
                / (2.0 * steps[v]) for v in VARS]
        out[key] = np.column_stack(cols)
    return out


def one_sided_derivatives(base: dict, other: dict, steps: dict, sign: int) -> dict:
    """Forward (sign +1, ``other`` = the + runs) or backward (-1, the - runs) differences, in
    the layout of :func:`central_derivatives`: their spread is the resolution of the central
    ones (noise of the cycle means, curvature)."""
    out = {}
    for key in ("total",) + SOURCES:
        b = np.asarray(base[key], float)
        out[key] = np.column_stack([sign * (np.asarray(other[v][key], float) - b) / steps[v]
                                    for v in VARS])
    return out


def terms_sum(terms: dict) -> float:
    return float(sum(terms.values()))


RESIDUAL = "free-flight residual"


def decompose(D: dict, r_f=None) -> dict:
    """The trend dS/df from the derivative matrices ``D`` (central_derivatives) and its exact
    decomposition by source (module docstring). Every ``*_terms`` dict sums to its value.
    ``r_f``: d(X, Z, M)/df of the free-flight residual (what the free orbit adds to the
    tethered means, R = -F_tethered at the orbits), added to dF/df as one more source."""
    T = np.asarray(D["total"], float).copy()
    r = np.zeros(3) if r_f is None else np.asarray(r_f, float)
    T[:, 3] += r
    J, Ff = T[:, :3], T[:, 3]
    out = {"dS_df": (-np.linalg.solve(J, Ff)).tolist(),
           "dS_df_force_only": (-np.linalg.solve(J[:2, :2], Ff[:2])).tolist()}
    # contributions of each source's dF/df column (and of M's) to the full prediction
    Jinv = np.linalg.inv(J)
    contrib = {s: (-Jinv @ np.array([D[s][0, 3], D[s][1, 3], 0.0])).tolist() for s in SOURCES}
    contrib["moment"] = (-Jinv @ np.array([0.0, 0.0, Ff[2] - r[2]])).tolist()
    if r_f is not None:
        contrib[RESIDUAL] = (-Jinv @ r).tolist()
    out["dS_df_contributions"] = contrib
    # force-only slope of X along Z = 0 (delta_e held)
    XU, Xth, Xde, Xf = T[0]
    ZU, Zth, Zde, Zf = T[1]
    MU, Mth, Mde, Mf = T[2]
    th_U0 = -ZU / Zth
    out["slope_X_along_Z0_delta_held"] = {
        "value": float(XU + Xth * th_U0), "dtheta_dU": float(th_U0),
        "terms": {s: float(D[s][0, 0] + D[s][0, 1] * th_U0) for s in SOURCES}}
    # block elimination: delta from M = 0, theta from Z = 0, U from X = 0
    zt = lambda k: T[1, k] - Zde * T[2, k] / Mde   # noqa: E731  (Z with the tail retrimmed)
    Zt_U, Zt_th, Zt_f = zt(0), zt(1), zt(3)
    th_f = -Zt_f / Zt_th                 # dtheta/df at fixed U (Z = M = 0)
    de_f = -(Mf + Mth * th_f) / Mde      # ddelta/df at fixed U
    th_U = -Zt_U / Zt_th                 # dtheta/dU at fixed f
    de_U = -(MU + Mth * th_U) / Mde      # ddelta/dU at fixed f
    N_terms, D_terms = {}, {}
    for s in SOURCES:
        x = D[s][0]
        N_terms[f"{s} direct (d/df)"] = float(x[3])
        N_terms[f"{s} via theta"] = float(x[1] * th_f)
        N_terms[f"{s} via delta_e"] = float(x[2] * de_f)
        D_terms[f"{s} d/dU"] = float(x[0])
        D_terms[f"{s} via theta"] = float(x[1] * th_U)
        D_terms[f"{s} via delta_e"] = float(x[2] * de_U)
    if r_f is not None:
        N_terms[f"{RESIDUAL} (d/df)"] = float(r[0])
    N, Dv = terms_sum(N_terms), terms_sum(D_terms)
    dU = -N / Dv
    Zf_terms = {s: float(D[s][1, 3] - D[s][1, 2] * Mf / Mde) for s in SOURCES}
    if r_f is not None:
        Zf_terms[RESIDUAL] = float(r[1])
    out["elimination"] = {
        "N": N, "N_terms": N_terms, "D": Dv, "D_terms": D_terms, "dU_df": dU,
        "theta_f_at_U": th_f, "theta_U": th_U, "delta_f_at_U": de_f, "delta_U": de_U,
        "Zt_theta": Zt_th, "Zt_U": Zt_U, "Zt_f": Zt_f, "Zt_f_terms": Zf_terms,
        "theta_terms": {"at fixed U (lift of one more Hz shed by pitch)": th_f,
                        "via the speed change": th_U * dU},
        "delta_terms": {"at fixed U (moment of one more Hz and of the re-pitch)": de_f,
                        "via the speed change": de_U * dU},
        "delta_f_at_U_terms": {"M_f": -Mf / Mde, "M_theta theta_f|U": -Mth * th_f / Mde}}
    return out


def dominant(terms: dict) -> tuple[str, float, bool]:
    """The largest term of the sum's sign, its value, and whether it alone outweighs every
    term of the other sign together."""
    total = terms_sum(terms)
    same = {k: v for k, v in terms.items() if v * total > 0} or terms
    k = max(same, key=lambda n: abs(same[n]))
    other = sum(v for v in terms.values() if v * total < 0)
    return k, float(terms[k]), abs(terms[k]) > abs(other)


def neighbour_slopes(f0: float, S0, neighbours: list) -> dict:
    """Finite differences of the trims: one-sided to each neighbour (f, S) and, with one
    neighbour on each side, the derivative at f0 of the parabola through the three."""
    S0 = np.asarray(S0, float)
    out = {"one_sided": [{"to_hz": f, "dS_df": ((np.asarray(S, float) - S0) / (f - f0)).tolist()}
                         for f, S in neighbours]}
    lo = [(f, S) for f, S in neighbours if f < f0]
    hi = [(f, S) for f, S in neighbours if f > f0]
    if lo and hi:
        (fa, Sa), (fb, Sb) = max(lo, key=lambda p: p[0]), min(hi, key=lambda p: p[0])
        Sa, Sb = np.asarray(Sa, float), np.asarray(Sb, float)
        ha, hb = f0 - fa, fb - f0
        d = (ha * ha * (Sb - S0) + hb * hb * (S0 - Sa)) / (ha * hb * (ha + hb))
        out["parabola"] = {"from_hz": [fa, fb], "dS_df": d.tolist()}
        out["central"] = {"from_hz": [fa, fb], "dS_df": ((Sb - Sa) / (fb - fa)).tolist()}
    return out


def trim_state(d: dict) -> dict:
    """A trim JSON or a sweep point -> {frequency_hz, U, theta, delta, converged}."""
    t = d.get("trim", d)
    try:
        return {"frequency_hz": float(t["frequency_hz"]), "U": float(t["mean_speed_mps"]),
                "theta": float(t["mean_pitch_deg"]), "delta": float(t["tail_angle_deg"]),
                "converged": bool(t.get("converged", True))}
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"not a trim JSON (missing {e})") from None


# ------------------------------------------------------------------ runs (Exudyn)
def tethered_means(job: dict) -> dict:
    """One tethered run (fuselage held, gravity off, tail at delta_e): the cycle means."""
    f = job["f"]
    over = dict(job.get("over") or {})
    if job.get("vehicle_file"):
        over["vehicle_file"] = job["vehicle_file"]
    cfg = FlightConfig(frequency_hz=f, duration=0.25 + CYCLES / f, dof="tethered",
                       tether_pitch_deg=job["theta"], tether_speed=job["U"],
                       vehicle={"gravity": 0.0, "tail_angle_deg": job["delta"]}, **over)
    r = FlightModel(cfg).run()
    if not r.status["ok"]:
        raise RuntimeError(f"tethered run {job} stopped: {r.status['reason']}")
    out = {k: r.stats(k, WINDOW)["mean"] for k in SERIES if k in r.series}
    out["p2p_aero_moment_cg_Nm"] = r.stats("aero_moment_cg_Nm", WINDOW)["p2p"]
    return {"job": job, "means": out, "wall_time_s": r.wall_time_s,
            "total_mass_kg": r.extra["total_mass_kg"], "vehicle": r.extra.get("vehicle")}


def jobs_at(o: dict, steps: dict, vf: str = "", over: dict | None = None) -> list:
    """The 9 tethered jobs of the central differences at the orbit ``o`` (trim_state)."""
    base = {"f": o["frequency_hz"], "U": o["U"], "theta": o["theta"], "delta": o["delta"],
            "vehicle_file": vf, "over": dict(over or {})}
    jobs = [dict(base, tag="base")]
    for v in VARS:
        key = "f" if v == "f" else v
        for sgn, tag in ((1, "+"), (-1, "-")):
            jobs.append(dict(base, **{key: base[key] + sgn * steps[v]}, tag=f"{v}{tag}"))
    return jobs

def run_jobs(jobs: list, workers: int = 1, progress: bool = False) -> list:
    """:func:`tethered_means` of every job, on ``workers`` spawned processes."""
    if workers > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as ex:
            return list(ex.map(tethered_means, jobs))
    out = []
    for j in jobs:
        out.append(tethered_means(j))
        if progress:
            import sys

            print(f"  screen: tethered {j['tag']:8s} {out[-1]['wall_time_s']:5.1f} s",
                  file=sys.stderr, flush=True)
    return out


def screen_from_runs(o: dict, runs: list, steps: dict, weight_N: float,
                     neighbours: list | None = None) -> dict:
    """The screen's numbers from the runs of :func:`jobs_at` (and one tethered run at each
    neighbour orbit, tagged ``orbit@F``): N, D, dU/df from the tethered terms, the residual's
    trend dR/df (with neighbours) and dS/df with it. Pure."""
    split = {r["job"]["tag"]: split_forces(r["means"], weight_N) for r in runs}
    D = central_derivatives({v: split[f"{v}+"] for v in VARS},
                            {v: split[f"{v}-"] for v in VARS}, steps)
    el = decompose(D)["elimination"]
    out = {"orbit": o, "N": el["N"], "D": el["D"], "dU_df": el["dU_df"],
           "N_terms": el["N_terms"], "D_terms": el["D_terms"],
           "passes": bool(el["N"] > 0 and el["D"] < 0),
           "criterion": "N > 0 and D < 0 (the paper's trends from the tethered terms alone)",
           "derivatives": {k: v.tolist() for k, v in D.items()}}
    if neighbours:
        R0 = -np.asarray(split["base"]["total"])
        Rn = [(f, -np.asarray(split[f"orbit@{f:g}"]["total"])) for f, _ in neighbours]
        res = neighbour_slopes(o["frequency_hz"], R0, Rn)
        pick = res.get("central") or res["one_sided"][0]
        out["dR_df"] = pick["dS_df"]
        out["dS_df_with_residual"] = decompose(D, out["dR_df"])["dS_df"]
        out["R"] = {f"{f:g}": R.tolist() for f, R in Rn + [(o["frequency_hz"], R0)]}
    return out


def screen(frequency_hz: float = 12.0, orbit: dict | None = None, steps: dict | None = None,
           neighbour_hz: float | None = 1.0, workers: int = DEFAULT_WORKERS, over: dict | None = None,
           progress: bool = False) -> dict:
    """The trend criterion at the orbit of ``frequency_hz``: the shooting trim there (unless
    ``orbit``, a trim dict, is given), 9 tethered runs for N and D, and with
    ``neighbour_hz`` the trims at f -+ neighbour_hz and a tethered run at each for dR/df.
    ``over``: FlightConfig overrides (designs, vehicle file and settings) for every run."""
    over = dict(over or {})
    steps = {**parse_steps(""), **(steps or {})}

    def trimmed(f):
        t, _, _ = shooting_trim(f, workers=workers, progress=progress,
                                config_overrides=over or None)
        return trim_state(t)

    o = trim_state(orbit) if orbit is not None else trimmed(frequency_hz)
    if not o["converged"]:
        return {"orbit": o, "passes": False, "reason": "no orbit at the frequency"}
    nb = []
    if neighbour_hz:
        for f in (o["frequency_hz"] - neighbour_hz, o["frequency_hz"] + neighbour_hz):
            n = trimmed(f)
            if n["converged"]:
                nb.append((f, n))
    jobs = jobs_at(o, steps, over=over)
    jobs += [{"f": f, "U": n["U"], "theta": n["theta"], "delta": n["delta"], "vehicle_file": "",
              "over": over, "tag": f"orbit@{f:g}"} for f, n in nb]
    runs = run_jobs(jobs, workers, progress)
    veh = load_vehicle(over.get("vehicle_file") or None, over.get("vehicle_settings") or None)
    weight = runs[0]["total_mass_kg"] * float(veh.settings["gravity"])
    out = screen_from_runs(o, runs, steps, weight, nb)
    out["neighbours"] = [n for _, n in nb]
    out["steps"] = steps
    return out
