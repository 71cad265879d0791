"""Paper Sec. III.A: the trim is unique for a given frequency, whatever the hand launch.

    python studies/trim_uniqueness.py [--frequency 12] [--out results/studies/uniqueness]

Trims the same frequency from several hand-launch force vectors (magnitude, direction,
duration, initial speed and pitch, first guess of delta_e) and tabulates the trims found
(trim_uniqueness.csv). The first guesses lie about 2 deg either side of the 12 Hz orbit's
8.4 deg: the in-flight search flies on from its guess, and each of its steps waits 15 s and
averages 11 s for the slow speed mode (|mu| 0.993 per period at 12 Hz, 5 % in 33 s), so a
search takes 209-410 s of flight from a fast level launch and the default one (2026-12-22):
up to 14 min per launch, with the search's declared limit of 600 s (``--max-time``).
"""
import argparse
from pathlib import Path

from orni_exudyn.io.results import write_rows_csv
import orni_exudyn as o

LAUNCHES = [
    ("default", {}, None),
    ("strong, steep", {"launch_force": 1.2, "launch_angle_deg": 35.0, "launch_time": 0.15,
                       "launch_speed": 3.0, "initial_pitch_deg": 10.0}, 10.5),
    ("weak, level, fast", {"launch_force": 0.2, "launch_angle_deg": 0.0, "launch_time": 0.3,
                           "launch_speed": 6.0, "initial_pitch_deg": -5.0}, 6.0),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--out", default="results/studies/uniqueness")
    ap.add_argument("--max-time", type=float, default=None,
                    help="simulated-time limit of each search (s; default: the search's "
                         "declared max_time_s): the slow speed mode makes each step wait")
    a = ap.parse_args()
    rows = []
    for name, launch, d0 in LAUNCHES:
        s = o.trim(a.frequency, method="time", launch=launch, initial_tail_deg=d0,
                   max_time_s=a.max_time)
        row = {"launch": name, **{f"launch_{k}": v for k, v in s["launch"].items()},
               "first_guess_tail_deg": d0}
        row.update({k: s[k] for k in ("converged", "tail_angle_deg", "mean_speed_mps",
                                      "mean_pitch_deg", "p2p_pitch_deg", "mean_climb_rate_mps",
                                      "simulated_time_s", "wall_time_s")})
        rows.append(row)
        print(f"{name:18s}: {'converged' if s['converged'] else 'NOT converged'}, delta_e "
              f"{s['tail_angle_deg']:.2f} deg, U {s['mean_speed_mps']:.3f} m/s, pitch "
              f"{s['mean_pitch_deg']:.2f} deg, climb {s['mean_climb_rate_mps']:+.4f} m/s, "
              f"{s['simulated_time_s']:.0f} s flown", flush=True)
    ok = [r for r in rows if r["converged"]]
    if len(ok) > 1:
        for k in ("tail_angle_deg", "mean_speed_mps", "mean_pitch_deg"):
            v = [r[k] for r in ok]
            print(f"  spread of {k}: {max(v) - min(v):.3f}")
    p = write_rows_csv(Path(a.out) / "trim_uniqueness.csv", rows, f"trims at {a.frequency} Hz")
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
