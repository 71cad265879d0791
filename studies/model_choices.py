"""The measurements behind the model choices (docs/MODEL.md#frequency-range,
"Calibrations" J1, "The vehicle" structural damping, "Point of application").

    python studies/model_choices.py range [--design D]  # tethered tip amplitude at 13-16 Hz (40 s)
    python studies/model_choices.py j1        # tethered moments and launches for x_J1 (40 s)
    python studies/model_choices.py damping   # 8 Hz free flight, tail tip with beta 1e-4 / 4e-4
                                              # (25 s of flight each, about 3 min)
    python studies/model_choices.py steady    # steady coupled wing at 20-30 m/s (10 s)
    [--out results/studies/model_choices]

Each writes <name>.csv (parameters and versions in its first line) and prints the rows.
"""
import argparse
from pathlib import Path

import numpy as np

from orni_exudyn.multibody.flight import FlightConfig, FlightModel
from orni_exudyn.io.results import write_rows_csv


def _range(design="main_wing"):
    """Tethered at 5 m/s, 15 deg, delta_e 30 deg: tip P1 peak-to-peak over the last 0.5 s, or
    the divergence (elastic displacement beyond half the span); ``--design`` picks the main
    wing."""
    rows = []
    for f in (13.0, 14.0, 14.5, 15.0, 15.5, 16.0):
        r = FlightModel(FlightConfig(frequency_hz=f, duration=1.5, dof="tethered",
                                     tether_speed=5.0, tether_pitch_deg=15.0, main_design=design,
                                     vehicle={"tail_angle_deg": 30.0})).run()
        w = r.t > 1.0
        rows.append({"frequency_hz": f, "stopped": r.status["reason"] or "",
                     "p2p_tip_P1_last_0.5s_m": float(np.ptp(r["tip_P1_left_dz_m"][w]))
                     if w.any() else float("nan")})
    return rows, f"tethered 5 m/s, 15 deg, delta_e 30 deg, main wing {design}"


def _j1():
    """Tethered moments (12 Hz, 15 deg, 6 m/s, delta_e 0, gravity off) and the first 2 s of
    free flight at 8 Hz from the default launch for several x_J1."""
    rows = []
    for x, de in ((0.02, 24.0), (0.05, 24.0), (0.065, 24.0), (0.08, 32.0)):
        J1 = (x, 0.0, 0.015)
        r = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.25 + 8 / 12, dof="tethered",
                                     tether_speed=6.0, tether_pitch_deg=15.0,
                                     vehicle={"gravity": 0.0, "J1": J1})).run()
        fl = FlightModel(FlightConfig(frequency_hz=8.0, duration=2.0,
                                      vehicle={"J1": J1, "tail_angle_deg": de},
                                      launch={"initial_altitude": 500.0})).run()
        rows.append({"x_J1_m": x, "tethered_moment_cg_Nm": r.stats("aero_moment_cg_Nm", 6)["mean"],
                     "free_flight_8Hz_delta_e_deg": de,
                     "free_flight_stopped": fl.status["reason"] or "",
                     "free_flight_max_pitch_deg": float(np.max(fl["pitch_deg"])),
                     "free_flight_min_speed_mps": float(np.min(fl["vx_mps"]))})
    return rows, "tethered 12 Hz, 15 deg, 6 m/s, delta_e 0; free flight 8 Hz from the default launch"


def _damping():
    """8 Hz free flight at delta_e 15.7 deg from 5.9 m/s and 21 deg: tail-tip peak-to-peak per
    second, for beta = 1e-4 s and the default 4e-4 s."""
    rows = []
    for beta in (1e-4, 4e-4):
        r = FlightModel(FlightConfig(
            frequency_hz=8.0, duration=25.0,
            vehicle={"tail_angle_deg": 15.7, "structural_damping": beta},
            launch={"initial_altitude": 500.0, "launch_force": 0.0, "launch_speed": 5.9,
                    "initial_pitch_deg": 21.0})).run()
        for T in np.arange(1.0, r.t[-1] + 1e-9, 1.0):
            w = (r.t > T - 1.0) & (r.t <= T)
            rows.append({"beta_s": beta, "window_end_s": float(T),
                         "p2p_tail_tip_m": float(np.ptp(r["tail_tip_dz_m"][w])),
                         "stopped": r.status["reason"] or ""})
    return rows, "8 Hz, delta_e 15.7 deg, from 5.9 m/s and 21 deg"


def _steady():
    """Steady (no flapping) tethered wing at 3 deg, 0.3 s, with both dampings."""
    rows = []
    for beta in (1e-4, 4e-4):
        for U in (20.0, 25.0, 30.0):
            r = FlightModel(FlightConfig(frequency_hz=0.0, duration=0.3, dof="tethered",
                                         tether_speed=U, tether_pitch_deg=3.0,
                                         vehicle={"gravity": 0.0,
                                                  "structural_damping": beta})).run()
            rows.append({"beta_s": beta, "speed_mps": U, "stopped": r.status["reason"] or ""})
    return rows, "steady tethered wing at 3 deg"


CASES = {"range": _range, "j1": _j1, "damping": _damping, "steady": _steady}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=sorted(CASES))
    ap.add_argument("--out", default="results/studies/model_choices")
    ap.add_argument("--design", default=None, help="main wing (range only; default main_wing)")
    a = ap.parse_args()
    rows, what = CASES[a.case](a.design) if a.design else CASES[a.case]()
    for r in rows:
        print(r, flush=True)
    print(f"wrote {write_rows_csv(Path(a.out) / f'{a.case}.csv', rows, what)}")


if __name__ == "__main__":
    main()
