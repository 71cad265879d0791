"""Time-step convergence studies.

    python studies/timestep_convergence.py [--frequency 12] [--duration 1.5] [--out DIR]
    python studies/timestep_convergence.py --aero
    python studies/timestep_convergence.py --coupled [--workers 2]
    python studies/timestep_convergence.py --rho     (the 1 ms step against the spectral radius)

``--coupled``: the coupled vehicle (air loads on) at 6.5, 12 and 16 Hz, tethered at the
shooting orbit's mean pitch and speed with its delta_e, and in free flight from the hand
launch with that delta_e (2 s), for the steps, loose-coupling schemes (``FlightConfig.coupling_order``) and Newton tolerances
of ``VARIANTS`` against a 0.25 ms reference of scheme 2 at tolerance 1e-8: the change of the
cycle means (lift, x-force, drive power; pitch, speed) and of the tip P1 amplitude over the
last 10 cycles, in % (forces in % of the weight, pitch in % of max(|pitch|, 1 deg)). Writes
timestep_convergence_coupled.csv.

Two cases per step size:
- tethered: fuselage held at 3.21 deg pitch (wind-tunnel mount), vacuum, gravity on;
  tip-P1 elastic deflection peak-to-peak, left hinge torque peak-to-peak, mean flapping power;
- free: longitudinal free flight in vacuum; cycle means of pitch and forward speed.
Statistics over the last 10 flapping cycles. Writes timestep_convergence.csv and prints the
relative change of each quantity when the step is halved.
"""
import argparse
import json
from pathlib import Path

from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.io.results import write_rows_csv

DTS = [5e-3, 2e-3, 1e-3, 5e-4, 2.5e-4]


def run_aero(dt, f, T):
    """Tethered at 3.21 deg and 4 m/s with the air loads (FSI on): the one-step load lag is
    O(dt), so these quantities show how fast the loosely coupled solution converges."""
    r = FlightModel(FlightConfig(frequency_hz=f, duration=T, dt=dt, dof="tethered",
                                 tether_pitch_deg=3.21, tether_speed=4.0)).run()
    return {"dt_s": dt, "mean_lift_N": r.stats("aero_lift_N")["mean"],
            "mean_thrust_N": r.stats("aero_thrust_N")["mean"],
            "mean_power_W": r.stats("flapping_power_W")["mean"],
            "tip_p2p_m": r.stats("tip_P1_left_dz_m")["p2p"],
            "wall_s": r.wall_time_s, "ok": r.status["ok"]}


def run(dt, f, T):
    rt = FlightModel(FlightConfig(frequency_hz=f, duration=T, dt=dt, aero=False, dof="tethered",
                                  tether_pitch_deg=3.21)).run()
    rf = FlightModel(FlightConfig(frequency_hz=f, duration=T, dt=dt, aero=False,
                                  launch={"launch_force": 0.0}, floor_altitude=-100.0)).run()
    return {
        "dt_s": dt,
        "tip_p2p_m": rt.stats("tip_P1_left_dz_m")["p2p"],
        "hinge_torque_p2p_Nm": rt.stats("hinge_torque_left_Nm")["p2p"],
        "mean_power_W": rt.stats("flapping_power_W")["mean"],
        "free_mean_pitch_deg": rf.stats("pitch_deg")["mean"],
        "free_mean_speed_mps": rf.stats("vx_mps")["mean"],
        "free_tip_p2p_m": rf.stats("tip_P1_left_dz_m")["p2p"],
        "wall_s": rt.wall_time_s + rf.wall_time_s,
        "ok": rt.status["ok"] and rf.status["ok"],
    }


#: (f, mean pitch deg, mean speed m/s, delta_e deg) of the default vehicle's shooting orbits
ORBITS = ((6.5, 10.83, 6.17, 8.62), (12.0, 13.60, 5.36, 16.48), (16.0, 15.50, 4.62, 20.61))
WEIGHT_N = 0.784


def run_coupled(args):
    f, pitch, U, de, mode, dt, order, tol, *rest = args
    rho = rest[0] if rest else 0.8          # generalized-alpha spectral radius (--rho)
    common = dict(frequency_hz=f, dt=dt, coupling_order=order, newton_tolerance=tol,
                  spectral_radius=rho,
                  vehicle={"tail_angle_deg": de})
    if mode == "tethered":
        cfg = FlightConfig(duration=1.5, dof="tethered", tether_pitch_deg=pitch,
                           tether_speed=U, **common)
    else:
        cfg = FlightConfig(duration=2.0, launch={"launch_speed": U, "initial_pitch_deg": pitch,
                                                 "launch_force": 0.0,
                                                 "initial_altitude": 100.0}, **common)
    r = FlightModel(cfg).run()
    out = {"frequency_hz": f, "mode": mode, "dt_s": dt, "coupling_order": order,
           "newton_tolerance": tol, "rigid_nodes": cfg.rigid_nodes,
           "coupling_kernel": cfg.coupling_kernel,
           "ok": r.status["ok"], "wall_s": r.wall_time_s}
    if not r.status["ok"]:
        out["reason"] = r.status["reason"]
        return out
    out["tip_p2p_m"] = r.stats("tip_P1_left_dz_m")["p2p"]
    out["mean_power_W"] = r.stats("flapping_power_W")["mean"]
    if mode == "tethered":
        out["mean_lift_N"] = r.stats("aero_lift_N")["mean"]
        out["mean_xforce_N"] = r.stats("aero_thrust_N")["mean"]
    else:
        out["mean_pitch_deg"] = r.stats("pitch_deg")["mean"]
        out["mean_speed_mps"] = r.stats("vx_mps")["mean"]
    return out


def _change(row, ref) -> dict:
    ch = {}
    for k, v in row.items():
        if k not in ref or not k.startswith(("mean_", "tip_")):
            continue
        if k.endswith("_N"):
            scale = WEIGHT_N
        elif k == "mean_pitch_deg":
            scale = max(abs(ref[k]), 1.0)
        else:
            scale = abs(ref[k])
        ch[k] = 100.0 * abs(v - ref[k]) / scale
    return ch


#: (dt, coupling scheme, Newton relative tolerance); the first is the reference
VARIANTS = [(2.5e-4, 2, 1e-8), (2.5e-4, 1, 1e-8), (5e-4, 2, 1e-8), (5e-4, 2, 1e-6),
            (5e-4, 2, 1e-5), (5e-4, 1, 1e-8), (1e-3, 2, 1e-8), (1e-3, 2, 1e-5)]


def coupled(a):
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp

    jobs = [(f, p, U, de, mode, *v) for (f, p, U, de) in ORBITS
            for mode in ("tethered", "free") for v in VARIANTS]
    with ProcessPoolExecutor(a.workers, mp_context=mp.get_context("spawn")) as ex:
        rows = list(ex.map(run_coupled, jobs))
    key = lambda r: (r["dt_s"], r["coupling_order"], r["newton_tolerance"])  # noqa: E731
    refs = {(r["frequency_hz"], r["mode"]): r for r in rows if key(r) == VARIANTS[0]}
    for r in rows:
        ref = refs[(r["frequency_hz"], r["mode"])]
        if r["ok"] and ref["ok"] and r is not ref:
            ch = _change(r, ref)
            r["max_change_pct"] = max(ch.values())
            r.update({f"change_{k}_pct": v for k, v in ch.items()})
        print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v)
                          for k, v in r.items()}), flush=True)
    print("\nlargest change vs the reference (dt 0.25 ms, scheme 2, tolerance 1e-8), %"
          " (6.5 / 12 / 16 Hz), and wall s per simulated s:")
    for v in VARIANTS[1:]:
        for mode in ("tethered", "free"):
            sel = [r for r in rows if key(r) == v and r["mode"] == mode]
            txt = " / ".join("fail" if r.get("max_change_pct") is None else
                             f"{r['max_change_pct']:.2f}" for r in sel)
            wall = sum(r["wall_s"] for r in sel) / (len(sel) * (1.5 if mode == "tethered"
                                                                 else 2.0))
            print(f"  dt {v[0] * 1e3:4.2f} ms, scheme {v[1]}, tol {v[2]:g}, {mode:8s}: {txt}"
                  f"   ({wall:.2f} s/s)")
    p = write_rows_csv(Path(a.out) / "timestep_convergence_coupled.csv", rows,
                       "orni-exudyn coupled time-step study")
    print(f"wrote {p}")


def rho_study(a):
    """--rho: is the 1 ms miss the structure's integration? 6.5 Hz (the worst case) tethered
    and free at 1 ms, tolerance 1e-5, spectral radius 0.8 / 0.9 / 0.95 / 1.0, against the
    0.25 ms, 1e-8, 0.8 reference."""
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp

    f, p, U, de = ORBITS[0]
    V = [(2.5e-4, 2, 1e-8, 0.8)] + [(1e-3, 2, 1e-5, r) for r in (0.8, 0.9, 0.95, 1.0)]
    jobs = [(f, p, U, de, mode, *v) for mode in ("tethered", "free") for v in V]
    with ProcessPoolExecutor(a.workers, mp_context=mp.get_context("spawn")) as ex:
        rows = list(ex.map(run_coupled, jobs))
    for (mode, *v), r in zip([(j[4], *j[5:]) for j in jobs], rows):
        ref = rows[0] if mode == "tethered" else rows[len(V)]
        r["spectral_radius"] = v[-1]
        ch = _change(r, ref) if r["ok"] and r is not ref else {}
        print(f"{mode:8s} dt {v[0] * 1e3:4.2f} ms rho {v[-1]:4.2f}: "
              + ("diverged: " + str(r.get("reason")) if not r["ok"] else
                 ", ".join(f"{k} {x:.2f} %" for k, x in ch.items()) or "reference"))
    print(f"wrote {write_rows_csv(Path(a.out) / 'timestep_spectral_radius.csv', rows, 'orni-exudyn 1 ms step vs spectral radius')}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--duration", type=float, default=1.5)
    ap.add_argument("--out", default="results/studies")
    ap.add_argument("--aero", action="store_true", help="tethered with air loads (FSI on)")
    ap.add_argument("--coupled", action="store_true",
                    help="6.5/12/16 Hz tethered and free, schemes 1 and 2")
    ap.add_argument("--rho", action="store_true",
                    help="6.5 Hz at 1 ms against the spectral radius (0.8-1.0)")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    if a.rho:
        return rho_study(a)
    if a.coupled:
        return coupled(a)
    rows = []
    for dt in DTS:
        rows.append((run_aero if a.aero else run)(dt, a.frequency, a.duration))
        print(json.dumps(rows[-1]), flush=True)
    keys = [k for k in rows[0] if k not in ("dt_s", "wall_s", "ok")]
    print("\nrelative change when the step is halved (vs the next finer step):")
    for i in range(len(rows) - 1):
        ch = {k: abs(rows[i][k] - rows[i + 1][k]) / max(abs(rows[i + 1][k]), 1e-12) for k in keys}
        rows[i]["max_rel_change_vs_next"] = max(ch.values())
        print(f"  dt {rows[i]['dt_s'] * 1e3:5.2f} ms: " +
              ", ".join(f"{k} {100 * v:.2f} %" for k, v in ch.items()))
    p = write_rows_csv(Path(a.out) / ("timestep_convergence_aero.csv" if a.aero else "timestep_convergence.csv"), rows, f"orni-exudyn time-step study f = {a.frequency} Hz, duration {a.duration} s")
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
