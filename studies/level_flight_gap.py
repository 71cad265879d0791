"""Why a frequency has no level flight: the climb rate of free flights held at fixed delta_e,
and its cause found by switching one flexibility (or the strip camber) off at a time.

    python studies/level_flight_gap.py [--frequency 14] [--tail-angles 6,7,8,9]
        [--duration 30] [--scan 13.5,14,14.75] [--scan-tail-angle 7.6] [--scan-duration 12]
        [--launch-speed 13] [--skin-air-damping-speed U] [--workers 2] [--out DIR]

Part 1 (the gap): free flights at ``--frequency`` with delta_e held at each of ``--tail-angles``,
from ``--launch-speed`` (13 m/s), 3 deg pitch and no launch force, ``--duration`` s each (100 m up, so that no flight
reaches the floor); the means of the last 5 s window and their change from the window before
(the flights have settled when that change is within ``SETTLED_MPS``; the verdict is given only
then). Level flight
exists at this frequency only if the largest mean climb rate over delta_e reaches zero: the
shooting trim's Newton stalls where it does not (a fold of the level-flight branch in f).

Part 2 (the cause): at ``--scan-tail-angle``, 12 s flights over the ``--scan`` frequencies for
the default model, the main wings frozen (``rigid_wings = main``), the tail frozen
(``rigid_wings = tail``) and the strip camber off (``strip_camber = false``): a dip of the climb
rate at the middle frequency that stays with one case and goes with another names the part that
makes it; the peak-to-peak of the main wing's first modal coordinate shows a resonance.

``--skin-air-damping-speed`` (m/s): the vehicle's ``structure.skin_air_damping_speed`` for every
flight (0: the skin panels without their air damping, as the 14 Hz gap was measured; default:
the vehicle's).

Writes level_flight_gap.csv and .json (rows, parameters, versions) to --out (default
results/studies); rows come in as the flights end (level_flight_gap.partial.jsonl, removed when
the study completes: an interrupted run keeps what it computed and saves no result).
"""
import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

CASES = {"default": {}, "main wings rigid": {"rigid": True, "rigid_wings": "main"},
         "tail rigid": {"rigid": True, "rigid_wings": "tail"},
         "strip camber off": {"strip_camber": False}}
LAUNCH = {"launch_speed": 13.0, "launch_force": 0.0, "initial_pitch_deg": 3.0,
          "initial_altitude": 100.0}
WINDOW_S = 5.0
#: a flight has settled when its last window's climb rate is within this of the one before
SETTLED_MPS = 0.005


def _flight(job: dict) -> dict:
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel
    from orni_exudyn.trimming.time_marching import cycle_table

    f, de, dur = job["frequency_hz"], job["tail_angle_deg"], job["duration_s"]
    veh = {"tail_angle_deg": de}
    if job.get("skin_air_damping_speed") is not None:
        veh["skin_air_damping_speed"] = job["skin_air_damping_speed"]
    cfg = FlightConfig(frequency_hz=f, duration=dur, vehicle=veh,
                       launch=dict(LAUNCH, launch_speed=job["launch_speed_mps"]),
                       **CASES[job["case"]])
    cfg.validated()
    r = FlightModel(cfg).run()
    c = cycle_table(r.t, r["x_m"], r["z_m"], r["pitch_deg"], r.cycle_starts)
    n = max(1, int(round(WINDOW_S * f)))
    last, prev = slice(len(c["speed"]) - n, None), slice(len(c["speed"]) - 2 * n, -n)
    w = r.window_last_cycles(n)
    row = dict(job, ok=bool(r.status["ok"]), reason=r.status.get("reason", ""),
               mean_speed_mps=float(np.mean(c["speed"][last])),
               mean_climb_mps=float(np.mean(c["climb"][last])),
               mean_pitch_deg=float(np.mean(c["pitch"][last])),
               climb_change_mps=float(np.mean(c["climb"][last]) - np.mean(c["climb"][prev])),
               speed_change_mps=float(np.mean(c["speed"][last]) - np.mean(c["speed"][prev])),
               q_main_1_p2p=float(np.ptp(r["q_left_1"][w])),
               tail_tip_p2p_m=float(np.ptp(r["tail_tip_dz_m"][w])),
               mean_wing_lift_N=float(np.mean(r["aero_wing_lift_N"][w])),
               mean_wing_thrust_N=float(np.mean(r["aero_wing_thrust_N"][w])))
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frequency", type=float, default=14.0)
    ap.add_argument("--tail-angles", default="6,7,8,9")
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--scan", default="13.5,14,14.75")
    ap.add_argument("--scan-tail-angle", type=float, default=7.6)
    ap.add_argument("--scan-duration", type=float, default=12.0)
    ap.add_argument("--launch-speed", type=float, default=LAUNCH["launch_speed"])
    ap.add_argument("--skin-air-damping-speed", type=float, default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/studies")
    a = ap.parse_args(argv)
    try:
        angles = [float(x) for x in a.tail_angles.split(",") if x.strip()]
        scan = [float(x) for x in a.scan.split(",") if x.strip()]
    except ValueError as e:
        sys.exit(f"level_flight_gap: bad --tail-angles/--scan: {e}")
    if min(a.duration, a.scan_duration) < 2 * WINDOW_S + 1:
        sys.exit(f"level_flight_gap: --duration and --scan-duration must be >= {2 * WINDOW_S + 1:g} s"
                 " (two windows after the start)")
    jobs = [{"part": "gap", "case": "default", "frequency_hz": a.frequency, "tail_angle_deg": de,
             "duration_s": a.duration, "launch_speed_mps": a.launch_speed,
             "skin_air_damping_speed": a.skin_air_damping_speed} for de in angles]
    jobs += [{"part": "cause", "case": case, "frequency_hz": f,
              "tail_angle_deg": a.scan_tail_angle, "duration_s": a.scan_duration,
              "launch_speed_mps": a.launch_speed, "skin_air_damping_speed": a.skin_air_damping_speed}
             for case in CASES for f in scan]
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    partial = out / "level_flight_gap.partial.jsonl"
    partial.write_text("")
    rows = []
    with ProcessPoolExecutor(max_workers=max(1, a.workers)) as ex:
        for row in ex.map(_flight, jobs):
            rows.append(row)
            with partial.open("a") as fh:
                fh.write(json.dumps(row) + "\n")
            print(f"{row['part']:5s} {row['case']:17s} {row['frequency_hz']:6.2f} Hz  delta_e "
                  f"{row['tail_angle_deg']:5.2f}: U {row['mean_speed_mps']:6.3f} m/s, climb "
                  f"{row['mean_climb_mps']:+.4f} m/s (change {row['climb_change_mps']:+.4f}), "
                  f"pitch {row['mean_pitch_deg']:5.2f} deg, q1 p2p {row['q_main_1_p2p']:.2e}"
                  + ("" if row["ok"] else f"  STOPPED: {row['reason']}"), flush=True)
    gap = [r for r in rows if r["part"] == "gap" and r["ok"]]
    best = max(gap, key=lambda r: r["mean_climb_mps"]) if gap else None
    if best:
        settled = all(abs(r["climb_change_mps"]) <= SETTLED_MPS for r in gap)
        verdict = ("not settled (a window's climb rate moved more than "
                   f"{SETTLED_MPS:g} m/s): no verdict" if not settled else
                   "level flight reached" if best["mean_climb_mps"] >= 0 else
                   "none of these delta_e reaches level flight")
        print(f"largest climb rate at {a.frequency:g} Hz over delta_e: "
              f"{best['mean_climb_mps']:+.4f} m/s at {best['tail_angle_deg']:g} deg ({verdict})")
    from orni_exudyn.io.results import write_rows_csv
    from orni_exudyn.versions import versions

    write_rows_csv(out / "level_flight_gap.csv", rows,
                   f"free flights at fixed delta_e: the level-flight gap at {a.frequency:g} Hz")
    (out / "level_flight_gap.json").write_text(json.dumps(
        {"parameters": vars(a), "launch": LAUNCH, "cases": CASES, "window_s": WINDOW_S,
         "largest_climb": best, "rows": rows, "versions": versions()}, indent=1))
    partial.unlink()
    print(f"wrote {out / 'level_flight_gap.csv'}\nwrote {out / 'level_flight_gap.json'}")


if __name__ == "__main__":
    main()
