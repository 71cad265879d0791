"""Newton settings of the flight: which composition of Exudyn's tolerances and Jacobian policy
converges the step at the least cost (issue 21, "equals the 6-DOF flight").

    python studies/newton_settings.py [--rounds 3] [--candidates "A;B;..."] [--tethered] [--json]
        [--frequency 12 --tail-angle 10 --launch-speed 6]

The flight is the issue's: ``fly --frequency 12 --tail-angle 10 --duration 1 --launch-speed 6``
(0.5 ms), flown with the symmetric half vehicle (longitudinal) and with 6 DOF. For every
candidate (``CANDIDATES``: the Exudyn settings put over ``flight.simulation_settings``) it
reports:

- Newton iterations and Jacobian evaluations per 1 s flight (deterministic: the cost proxy);
- the fastest wall time of ``--rounds`` flights, the candidates alternating (this 2-core machine
  is shared, so only ratios within one run mean anything);
- the issue's criterion: longitudinal against 6-DOF, mean speed and mean pitch (relative) and
  ``p2p_tip_P1_m`` (relative);
- the distance of the longitudinal flight from its converged solution (``REFERENCE``: relative
  tolerance 1e-11, at which the longitudinal and 6-DOF flights agree to 5e-11 in mean speed,
  4e-10 in mean pitch and 2.2e-7 in the tip amplitude, a round-off floor);
- with ``--tethered``: the cycle means of ``tethered --frequency 12 --speed 11.7 --pitch 2.9``
  against the first candidate's.

Exudyn's criterion (``CSolverBase::Newton``): converged when residual / initial residual <=
relativeTolerance, or residual <= absoluteTolerance. The residual is the L2 norm of the
unscaled system residual; the initial one is that of the predictor, whose accelerations are 0,
so it is the full inertial and constraint force of the step (1 to 50 over a flap cycle of the
default vehicle): a relative tolerance is an absolute one that changes 50-fold along the cycle.
Prints a Markdown table, or one JSON with ``--json``.
"""
import argparse
import json
import time

from orni_exudyn.multibody import flight as F

N = "timeIntegration.newton."


def _abs(a, **newton):
    """The absolute criterion alone (the relative test off): residual <= a."""
    d = {N + "relativeTolerance": 1e-14, N + "absoluteTolerance": a}
    d.update({N + k: v for k, v in newton.items()})
    return d


#: name -> (FlightConfig.newton_tolerance, Exudyn settings over simulation_settings)
CANDIDATES = {
    "rel 1e-5 (default)": (1e-5, {}),
    "rel 1e-7": (1e-7, {}),
    "rel 1e-8": (1e-8, {}),
    "rel 1e-8, contractivity 0.1": (1e-8, {N + "modifiedNewtonContractivity": 0.1}),
    "rel 1e-8, Jacobian every step": (1e-8, {N + "modifiedNewtonJacUpdatePerStep": True}),
    "abs 2e-6": (1e-5, _abs(2e-6)),
    "abs 1e-6": (1e-5, _abs(1e-6)),
    "abs 1e-6, contractivity 0.2": (1e-5, _abs(1e-6, modifiedNewtonContractivity=0.2)),
    "abs 1e-6, Jacobian after 5": (1e-5, _abs(1e-6, maxModifiedNewtonIterations=5)),
    "abs 5e-7, Jacobian after 5": (1e-5, _abs(5e-7, maxModifiedNewtonIterations=5)),
    "abs 1e-7": (1e-5, _abs(1e-7)),
}
REFERENCE = (1e-11, {})
KEYS = ("mean_speed_mps", "mean_pitch_deg", "p2p_tip_P1_m")


def _with(tweaks):
    """flight.simulation_settings with these Exudyn settings put over it."""
    base = F.simulation_settings

    def ss_fn(cfg):
        ss = base(cfg)
        for path, val in tweaks.items():
            obj = ss
            *head, last = path.split(".")
            for p in head:
                obj = getattr(obj, p)
            setattr(obj, last, val)
        return ss
    return base, ss_fn


#: the flight: the issue's (fly --frequency 12 --tail-angle 10 --launch-speed 6), 1 s
FLIGHT = {"frequency_hz": 12.0, "tail_angle_deg": 10.0, "launch_speed": 6.0}


def fly(dof, tol, tweaks, duration=1.0):
    base, ss_fn = _with(tweaks)
    F.simulation_settings = ss_fn
    try:
        cfg = F.FlightConfig(frequency_hz=FLIGHT["frequency_hz"], duration=duration, dof=dof,
                             vehicle={"tail_angle_deg": FLIGHT["tail_angle_deg"]},
                             launch={"launch_speed": FLIGHT["launch_speed"]},
                             newton_tolerance=tol)
        cfg.validated()
        m = F.FlightModel(cfg)
        t0, c0 = time.perf_counter(), time.thread_time()
        r = m.run()
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    finally:
        F.simulation_settings = base
    s = r.summary()
    it = m.mbs.sys["dynamicSolver"].it
    out = {k: s[k] for k in KEYS}
    out.update(wall_s=wall, thread_cpu_s=cpu, newton_iterations=it.newtonStepsCount,
               jacobians=it.newtonJacobiCount, ok=s["status"]["ok"])
    return out


def tethered(tol, tweaks):
    from orni_exudyn import api

    base, ss_fn = _with({N + "relativeTolerance": tol, N + "absoluteTolerance": 1e-2 * tol,
                         **tweaks})
    F.simulation_settings = ss_fn
    try:
        s = api.tethered(12.0, 11.7, 2.9)
    finally:
        F.simulation_settings = base
    return {k: v for k, v in s.items() if k.startswith("mean_") and isinstance(v, float)}


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--candidates", default="", help="names separated by ; (default: all)")
    ap.add_argument("--tethered", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--frequency", type=float, default=FLIGHT["frequency_hz"])
    ap.add_argument("--tail-angle", type=float, default=FLIGHT["tail_angle_deg"])
    ap.add_argument("--launch-speed", type=float, default=FLIGHT["launch_speed"])
    a = ap.parse_args()
    FLIGHT.update(frequency_hz=a.frequency, tail_angle_deg=a.tail_angle,
                  launch_speed=a.launch_speed)
    names = [n.strip() for n in a.candidates.split(";") if n.strip()] or list(CANDIDATES)
    fly("longitudinal", 1e-5, {}, duration=0.01)      # load the kernel and the wings untimed
    fly("6dof", 1e-5, {}, duration=0.01)
    ref = {d: fly(d, *REFERENCE) for d in ("longitudinal", "6dof")}
    runs = {n: {"longitudinal": [], "6dof": []} for n in names}
    for i in range(a.rounds):
        for n in names:
            for d in ("longitudinal", "6dof") if i == 0 else ("longitudinal",):
                runs[n][d].append(fly(d, *CANDIDATES[n]))
    rows = []
    for n in names:
        lo, sx = runs[n]["longitudinal"][0], runs[n]["6dof"][0]
        row = {"candidate": n, "newton_tolerance": CANDIDATES[n][0],
               "exudyn": CANDIDATES[n][1],
               "iterations_per_step": lo["newton_iterations"] / 2000.0,
               "jacobians": lo["jacobians"],
               "iterations_6dof": sx["newton_iterations"], "jacobians_6dof": sx["jacobians"],
               "wall_min_s": min(r["wall_s"] for r in runs[n]["longitudinal"]),
               "thread_cpu_min_s": min(r["thread_cpu_s"] for r in runs[n]["longitudinal"]),
               "ok": all(r["ok"] for d in runs[n].values() for r in d)}
        for k in KEYS:
            row[f"{k}_long_vs_6dof"] = rel(lo[k], sx[k])
            row[f"{k}_long_vs_ref"] = rel(lo[k], ref["longitudinal"][k])
            row[f"{k}_6dof_vs_ref"] = rel(sx[k], ref["6dof"][k])
        row["meets_issue"] = (row["mean_speed_mps_long_vs_6dof"] <= 1e-6
                              and row["mean_pitch_deg_long_vs_6dof"] <= 1e-6
                              and row["p2p_tip_P1_m_long_vs_6dof"] <= 1e-5)
        row["within_1e-6_of_ref"] = all(row[f"{k}_{d}_vs_ref"] <= 1e-6 for k in KEYS
                                        for d in ("long", "6dof"))
        rows.append(row)
    w0, c0 = rows[0]["wall_min_s"], rows[0]["thread_cpu_min_s"]
    for row in rows:
        row["wall_over_first"] = row["wall_min_s"] / w0
        row["thread_cpu_over_first"] = row["thread_cpu_min_s"] / c0
    out = {"study": "newton_settings", "rounds": a.rounds, "flight": dict(FLIGHT), "reference": {
        "newton_tolerance": REFERENCE[0], "longitudinal": ref["longitudinal"],
        "6dof": ref["6dof"]}, "rows": rows}
    if a.tethered:
        t0 = tethered(*CANDIDATES[names[0]])
        out["tethered"] = {"first": names[0], "means": t0, "changes": {}}
        for n in names[1:]:
            t = tethered(*CANDIDATES[n])
            out["tethered"]["changes"][n] = max(rel(t[k], t0[k]) for k in t0 if abs(t0[k]) > 1e-3)
    if a.json:
        print(json.dumps(out, indent=1))
        return
    print("| candidate | its/step | Jacobians | wall (min) | × first (wall / thread CPU) | long vs "
          "6dof: speed / pitch / tip | long vs converged: speed / pitch / tip | 6dof vs converged"
          " | issue | ≤1e-6 of conv. |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['candidate']} | {r['iterations_per_step']:.2f} | {r['jacobians']} | "
              f"{r['wall_min_s']:.2f} s | {r['wall_over_first']:.2f} / "
              f"{r['thread_cpu_over_first']:.2f} | "
              + " / ".join(f"{r[k + '_long_vs_6dof']:.1e}" for k in KEYS) + " | "
              + " / ".join(f"{r[k + '_long_vs_ref']:.1e}" for k in KEYS) + " | "
              + " / ".join(f"{r[k + '_6dof_vs_ref']:.1e}" for k in KEYS)
              + f" | {'yes' if r['meets_issue'] else 'no'} | "
              f"{'yes' if r['within_1e-6_of_ref'] else 'no'} |")
    if a.tethered:
        print("\ntethered 12 Hz, 11.7 m/s, 2.9 deg: largest change of a cycle mean against "
              f"{names[0]!r}:")
        for n, c in out["tethered"]["changes"].items():
            print(f"- {n}: {c:.2e}")


if __name__ == "__main__":
    main()
