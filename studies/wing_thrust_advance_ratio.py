"""The main wings' own mean thrust against the advance ratio, tethered at a fixed pitch, for
readings of MST improved's dynamic-stall range and leading-edge suction efficiencies: the
evidence behind the choice of the reading (docs/MODEL.md, "Dynamic-stall range").

    python studies/wing_thrust_advance_ratio.py [--frequencies 8,12,16] [--speeds 4,6,8,10,12,14]
        [--pitch 0] [--cases '[{"ds_limit": "separate"}, {"ds_limit": "clip"}]'] [--out DIR]

Each run holds the fuselage (gravity off) in a uniform inflow U and flaps 14 cycles; the means
are over the last 10. The wing thrust is the x_G force of the two main wings alone (tail and
fuselage excluded). The advance ratio J = U / (2 Phi f b) with the flapping amplitude Phi
(peak to peak 2 x 35 deg) and the semispan b. Measured membrane flapping wings (Hu, Kumar, Abate &
Albertani, Aerosp. Sci. Technol. 14 (2010) 575-586) lose thrust as J grows; the study shows
which reading does. Writes wing_thrust_advance_ratio.csv and .json (rows, parameters,
versions) to --out (default results/studies).
"""
import argparse
import json
import math
import sys
from pathlib import Path

from orni_exudyn.io.results import write_rows_csv
from orni_exudyn.multibody.tunnel import tethered, tethered_summary
from orni_exudyn.versions import versions

SEMISPAN_M = 0.27


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frequencies", default="8,12,16")
    ap.add_argument("--speeds", default="4,6,8,10,12,14")
    ap.add_argument("--pitch", type=float, default=0.0)
    ap.add_argument("--cases", default='[{"ds_limit": "separate"}, {"ds_limit": "clip"}]',
                    help="JSON list of [mst] overrides, one case each")
    ap.add_argument("--out", default="results/studies")
    a = ap.parse_args(argv)
    try:
        cases = json.loads(a.cases)
        freqs = [float(x) for x in a.frequencies.split(",")]
        speeds = [float(x) for x in a.speeds.split(",")]
    except ValueError as e:
        sys.exit(f"wing_thrust_advance_ratio: bad --cases/--frequencies/--speeds: {e}")
    rows = []
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for case in cases:
        for f in freqs:
            for U in speeds:
                m, r = tethered(f, U, a.pitch, aero_params=dict(case))
                s = tethered_summary(m, r)
                amp = math.radians(s["amplitude_deg"])
                row = {"case": json.dumps(case, sort_keys=True), "frequency_hz": f,
                       "speed_mps": U, "advance_ratio": U / (2 * (2 * amp) * f * SEMISPAN_M),
                       "mean_wing_thrust_N": s["mean_wing_thrust_N"],
                       "mean_wing_lift_N": s["mean_wing_lift_N"],
                       "mean_net_x_force_N": s["mean_thrust_N"],
                       "mean_separated_strips": s["mean_separated_strips"],
                       "mean_flapping_power_W": s["mean_flapping_power_W"],
                       "ok": s["status"]["ok"]}
                rows.append(row)
                print(f"{row['case']:40s} {f:5.1f} Hz U {U:5.1f} J {row['advance_ratio']:.2f}: "
                      f"wing thrust {row['mean_wing_thrust_N']:+.4f} N, lift "
                      f"{row['mean_wing_lift_N']:+.4f} N, separated "
                      f"{row['mean_separated_strips']:.1f}, power "
                      f"{row['mean_flapping_power_W']:.2f} W", flush=True)
    write_rows_csv(out / "wing_thrust_advance_ratio.csv", rows,
                   f"wing thrust against advance ratio, tethered at pitch {a.pitch} deg")
    (out / "wing_thrust_advance_ratio.json").write_text(json.dumps(
        {"pitch_deg": a.pitch, "cases": cases, "rows": rows, "versions": versions()}, indent=1))


if __name__ == "__main__":
    main()
