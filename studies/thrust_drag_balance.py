"""Tethered thrust-drag-lift balance at the paper's 12 Hz trim attitude (groundwork for trim).

    python studies/thrust_drag_balance.py [--frequency 12] [--pitch 3.21] [--speeds 6,10]
                                          [--eta-s 0.98,0.5,0] [--out DIR]

For each leading-edge suction efficiency eta_s and inflow speed, a tethered run (fuselage held,
gravity off) gives the cycle means of the air forces: lift (z_G), net x-force (thrust minus the
drag of wings and tail) and the moment about the CG. Level flight needs lift = weight (0.78 N)
and a zero net x-force at the same speed. Writes thrust_drag_balance.csv.
"""
import argparse
from pathlib import Path

from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.io.results import write_rows_csv


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--pitch", type=float, default=3.21)
    ap.add_argument("--speeds", default="6,10")
    ap.add_argument("--eta-s", default="0.98,0.5,0")
    ap.add_argument("--out", default="results/studies")
    a = ap.parse_args()
    rows = []
    for eta in [float(x) for x in a.eta_s.split(",")]:
        for U in [float(x) for x in a.speeds.split(",")]:
            cfg = FlightConfig(frequency_hz=a.frequency, duration=0.25 + 8 / a.frequency,
                               dof="tethered", tether_pitch_deg=a.pitch, tether_speed=U,
                               vehicle={"gravity": 0.0}, aero_params={"eta_s": eta})
            r = FlightModel(cfg).run()
            row = {"eta_s": eta, "speed_mps": U,
                   "mean_lift_N": r.stats("aero_lift_N", 6)["mean"],
                   "mean_x_force_N": r.stats("aero_thrust_N", 6)["mean"],
                   "mean_moment_cg_Nm": r.stats("aero_moment_cg_Nm", 6)["mean"],
                   "mean_drive_power_W": r.stats("flapping_power_W", 6)["mean"],
                   "ok": r.status["ok"]}
            rows.append(row)
            print("eta_s {eta_s:4.2f}  U {speed_mps:5.1f} m/s: lift {mean_lift_N:6.3f} N, "
                  "x-force {mean_x_force_N:6.3f} N, moment {mean_moment_cg_Nm:7.4f} N m, "
                  "power {mean_drive_power_W:5.1f} W".format(**row), flush=True)
    p = write_rows_csv(Path(a.out) / "thrust_drag_balance.csv", rows, f"f = {a.frequency} Hz, pitch {a.pitch} deg")
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
