"""Paper Fig. 7: time histories of the trimmed 12 Hz flight, from the hand launch to the limit
cycle (imposed wing motion, tail-tip response, pitch, forward and vertical speed, altitude).

    python studies/fig7_trimmed_flight.py [--frequency 12] [--out results/studies/fig7]

Runs the trim search from the default hand launch (about 1.5 min) and writes the whole flight
(timeseries.csv, run.json, trim.json) and fig7_trimmed_flight.png: on the left the flight from
the launch, on the right the last 10 flapping cycles (the limit cycle the trim criteria judge).
"""
import argparse
from pathlib import Path

import orni_exudyn as o
from orni_exudyn.io.plots import plot_fig7


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--out", default="results/studies/fig7")
    a = ap.parse_args()
    s, res = o.trim(a.frequency, method="time", out=a.out, progress=True, record=True)
    files = s.get("files", [])
    files.append(plot_fig7(res, s, Path(a.out) / "fig7_trimmed_flight.png"))
    for f in files:
        print(f"wrote {f}")
    print(f"{'converged' if s['converged'] else 'NOT converged: ' + s['reason']}: delta_e "
          f"{s['tail_angle_deg']:.2f} deg, speed {s['mean_speed_mps']:.2f} m/s, pitch "
          f"{s['mean_pitch_deg']:.2f} deg (p2p {s['p2p_pitch_deg']:.2f}), climb "
          f"{s['mean_climb_rate_mps']:+.4f} m/s")


if __name__ == "__main__":
    main()
