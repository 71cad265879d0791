"""Paper Figs. 5-6: FSI on/off at 12 Hz, fuselage held at 3.21 deg (about 10 s).

    python studies/fig5_fig6_fsi.py [--frequency 12] [--pitch 3.21] [--speed U] [--out DIR]

Writes fig5_fsi_deformed_wing.png, fig6_fsi_time_histories.png, fig6_fsi_time_histories.csv
(P1 bending and the twist of the most-twisting strip, FSI on and off, with the imposed kappa)
and fsi_compare.json (phases beside the paper's), and prints where.
"""
import argparse
import csv
import json
from pathlib import Path

import numpy as np

from orni_exudyn.io.plots import write_fsi_figures
import orni_exudyn as o
from orni_exudyn.multibody.tunnel import fsi_compare, fsi_snapshots
from orni_exudyn.vehicle.config import FSI_ORBIT_FREQUENCY


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--pitch", type=float, default=3.21)
    ap.add_argument("--speed", type=float, default=None,
                    help="inflow (m/s; default: the vehicle's own 12 Hz orbit speed)")
    ap.add_argument("--out", default="results/studies/fig5_fig6")
    a = ap.parse_args()
    if a.speed is None:
        a.speed = o.trim(FSI_ORBIT_FREQUENCY, progress=True)["mean_speed_mps"]
    res, runs, series = fsi_compare(a.frequency, a.pitch, a.speed)
    out = Path(a.out)
    files = write_fsi_figures(res, fsi_snapshots(runs), series, out)
    on, off = series["on"], series["off"]
    tw_on = np.interp(on["t"], on["t_tw"], on["twist"])
    tw_off = np.interp(off["t"], off["t_tw"], off["twist"])
    p = out / "fig6_fsi_time_histories.csv"
    with open(p, "w", newline="") as fh:
        fh.write(f"# parameters {json.dumps({k: res[k] for k in ('frequency_hz', 'pitch_deg', 'speed_mps', 'max_twist_strip')})}; versions {json.dumps(res['versions'])}\n")
        w = csv.writer(fh)
        w.writerow(["time [s]", "kappa [deg]", "P1 bending FSI on [m]", "P1 bending FSI off [m]",
                    f"twist strip {res['max_twist_strip']} FSI on [deg]",
                    f"twist strip {res['max_twist_strip']} FSI off [deg]"])
        for row in zip(on["t"], on["kappa"], on["bend"], off["bend"], tw_on, tw_off):
            w.writerow([f"{x:.7g}" for x in row])
    pj = out / "fsi_compare.json"
    pj.write_text(json.dumps(res, indent=1))
    for f in files + [str(p), str(pj)]:
        print(f"wrote {f}")
    for k in ("bending_phase_deg_fsi_on", "bending_phase_deg_fsi_off", "twist_phase_deg_fsi_on",
              "twist_phase_deg_fsi_off", "max_twist_strip"):
        print(f"  {k:28s} {res[k]:8.1f}   paper {res['paper'][k]:8.1f}")


if __name__ == "__main__":
    main()
