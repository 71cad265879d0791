"""Time-step convergence study at 12 Hz (structure only until the aerodynamics land).

    python studies/timestep_convergence.py [--frequency 12] [--duration 1.5] [--out DIR]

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

from orni_exudyn.flight import FlightConfig, FlightModel
from orni_exudyn.results import write_rows_csv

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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--duration", type=float, default=1.5)
    ap.add_argument("--out", default="results/studies")
    ap.add_argument("--aero", action="store_true", help="tethered with air loads (FSI on)")
    a = ap.parse_args()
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
