"""Trimmability of the default vehicle at one flapping frequency (groundwork for the trim issue).

    python studies/trim_exploration.py [--frequency 12] [--tail-angles 30,40,45] [--duration 8]
                                       [--out DIR]

Free longitudinal flight with air loads from the default hand launch, one run per tail angle;
prints and writes (trim_exploration.csv) the means of pitch, forward speed and climb rate over
consecutive 1-s windows, so one can see whether the phugoid-like oscillation decays and where
the mean climb rate crosses zero. Each run takes about 3.5 s of wall time per simulated second.
"""
import argparse
from pathlib import Path

import numpy as np

from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.io.results import write_rows_csv


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--tail-angles", default="30,40,45")
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--out", default="results/studies")
    a = ap.parse_args()
    rows = []
    for de in [float(x) for x in a.tail_angles.split(",")]:
        cfg = FlightConfig(frequency_hz=a.frequency, duration=a.duration,
                           vehicle={"tail_angle_deg": de}, launch={"initial_altitude": 100.0})
        r = FlightModel(cfg).run()
        print(f"tail angle {de:g} deg: {r.status['reason'] or 'ok'}")
        for T in np.arange(1.0, r.t[-1] + 1e-9, 1.0):
            w = (r.t > T - 1.0) & (r.t <= T)
            row = {"tail_angle_deg": de, "window_end_s": T,
                   "mean_pitch_deg": float(r["pitch_deg"][w].mean()),
                   "p2p_pitch_deg": float(np.ptp(r["pitch_deg"][w])),
                   "mean_speed_mps": float(r["vx_mps"][w].mean()),
                   "mean_climb_rate_mps": float(r["vz_mps"][w].mean())}
            rows.append(row)
            print("  t <= {window_end_s:4.1f} s: pitch {mean_pitch_deg:6.1f} deg (p2p "
                  "{p2p_pitch_deg:5.1f}), speed {mean_speed_mps:5.2f} m/s, climb "
                  "{mean_climb_rate_mps:6.2f} m/s".format(**row))
    p = write_rows_csv(Path(a.out) / "trim_exploration.csv", rows, f"f = {a.frequency} Hz")
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
