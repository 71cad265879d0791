"""Paper Fig. 8: the pitch limit cycle of the trimmed 12 Hz flight returns after force and
moment disturbances.

    python studies/fig8_disturbance_recovery.py [--frequency 12] [--settle S] [--gap S]
        [--tol 0.1] [--sweep-dir results/studies/sweep_shooting] [--out results/studies/fig8]

Takes the shooting orbit of --frequency from the sweep folder (or trims it there first), flies
it from the orbit's flap-phase-0 forward speed and pitch with delta_e fixed, lets it settle
on the limit cycle, then applies three pulses --gap seconds apart (global frame, at the CG).
The default --settle and --gap are 1.5 times the time in which the orbit's slowest Floquet
multiplier decays a perturbation to 5 % (``decay_time_5pct_s``; at least 5 s): the
multipliers' prediction of the recovery, printed beside each measured recovery time.

- "up force":      0.8 N up (about the weight) for 0.1 s,
- "forward force": 0.8 N forward for 0.1 s,
- "nose-up torque": 0.02 N m for 0.05 s.

The distance to the undisturbed limit cycle is measured phase-locked to the flapping (the
reference is the last cycle before each pulse; pitch and pitch rate scaled by its peak-to-peak
values), and the recovery time is the time after the pulse at which the distance last exceeded
--tol. Writes fig8_disturbance_recovery.png / .csv / .json and prints the recovery times.
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np

from orni_exudyn.dynamics.analysis import orbit_distance, recovery_time, reference_cycle
from orni_exudyn.multibody.disturbance import Pulse, PulseTrain
from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.io.plots import plot_fig8
from orni_exudyn.io.results import write_rows_csv
import orni_exudyn as o


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--settle", type=float, default=None)
    ap.add_argument("--gap", type=float, default=None)
    ap.add_argument("--tol", type=float, default=0.1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sweep-dir", default="results/studies/sweep_shooting")
    ap.add_argument("--out", default="results/studies/fig8")
    a = ap.parse_args()
    (tr,) = o.sweep([a.frequency], workers=a.workers, out=a.sweep_dir, progress=True)
    if not tr["converged"]:
        raise SystemExit(f"no trim at {a.frequency} Hz: {tr['reason']}")
    if tr.get("stability_verdict") != "stable":
        print(f"note: the {a.frequency:g} Hz orbit is {tr.get('stability_verdict')}: "
              "a disturbance need not recover")
    decay = tr.get("decay_time_5pct_s")
    auto = max(5.0, math.ceil(1.5 * decay)) if decay and math.isfinite(decay) else 8.0
    a.settle = auto if a.settle is None else a.settle
    a.gap = auto if a.gap is None else a.gap
    t1 = a.settle
    o0 = tr["orbit_phase0"]
    pulses = [Pulse(t1, 0.1, force__G=(0.0, 0.0, 0.8), name="up force"),
              Pulse(t1 + a.gap, 0.1, force__G=(0.8, 0.0, 0.0), name="forward force"),
              Pulse(t1 + 2 * a.gap, 0.05, torque__G=(0.0, -0.02, 0.0), name="nose-up torque")]
    cfg = FlightConfig(frequency_hz=a.frequency, duration=t1 + 3 * a.gap,
                       vehicle={"tail_angle_deg": tr["tail_angle_deg"]},
                       launch={"launch_force": 0.0, "launch_speed": o0["vx_mps"],
                               "initial_pitch_deg": o0["pitch_deg"],
                               "initial_altitude": 500.0}, progress=True)
    m = FlightModel(cfg)
    m.load_hooks.append(PulseTrain(pulses))
    r = m.run()
    if not r.status["ok"]:
        print(f"flight stopped: {r.status['reason']} (keeping what was computed)")
    t = r.t
    phase = np.array([m.flap.phase(x) for x in t])
    th, thd = r["pitch_deg"], r["pitch_rate_deg_s"]
    dist = np.full_like(t, np.nan)
    rec = {}
    rows = []
    for i, p in enumerate(pulses):
        end = pulses[i + 1].t0 if i + 1 < len(pulses) else t[-1] + 1e-9
        seg = (t >= p.t0 - 0.5) & (t < end)
        d = orbit_distance(t[seg], {"pitch": th[seg], "rate": thd[seg]}, phase[seg], p.t0)
        dist[seg] = d
        rec[p.name] = recovery_time(t[seg], d, p.t1, a.tol)
        rows.append({"pulse": p.name, "t0_s": p.t0, "duration_s": p.duration,
                     "force_G_N": list(p.force__G), "torque_G_Nm": list(p.torque__G),
                     "max_distance": float(np.nanmax(d[t[seg] >= p.t0])),
                     "recovery_time_s": rec[p.name], "gap_s": a.gap,
                     "recovered": bool(rec[p.name] < a.gap),
                     "floquet_decay_time_5pct_s": decay})
        print(f"  {p.name:15s}: max distance {rows[-1]['max_distance']:.2f}, back within "
              f"{a.tol:g} after {rec[p.name]:.2f} s (gap {a.gap:g} s; slowest multiplier: "
              f"5 % after {decay if decay is not None else float('nan'):.2f} s)")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ph_r, th_r = reference_cycle(t, th, phase, pulses[0].t0)
    _, thd_r = reference_cycle(t, thd, phase, pulses[0].t0)
    fig = plot_fig8(t, th, thd, dist, pulses, rec, (th_r, thd_r),
                    out / "fig8_disturbance_recovery.png", a.tol)
    csv = write_rows_csv(out / "fig8_disturbance_recovery.csv",
                         [{"time_s": x, "pitch_deg": y, "pitch_rate_deg_s": z, "distance": w}
                          for x, y, z, w in zip(t, th, thd, dist)],
                         f"trim {json.dumps({k: tr[k] for k in ('frequency_hz', 'tail_angle_deg')})}")
    pj = out / "fig8_disturbance_recovery.json"
    pj.write_text(json.dumps({"trim": {k: v for k, v in tr.items() if k != "search"},
                              "pulses": rows, "tolerance": a.tol, "settle_s": a.settle,
                              "gap_s": a.gap, "status": r.status},
                             indent=1, default=str))
    for f in (fig, csv, pj):
        print(f"wrote {f}")


if __name__ == "__main__":
    main()
