"""Which modelling choice sets the flight regime (issue "Main wing to the paper's structural
intent"): measurements behind docs/MODEL.md#main-wing-designs-the-readings-of-table-1 and docs/PAPER_COMPARISON.md.

    python studies/wing_regime.py tethered  [--designs A,B,C] [--speeds 6,10] [--pitch 3.21]
                                            [--tail-angle 0]                     # ~1 min
    python studies/wing_regime.py defects   [--design main_wing]                 # ~40 s
    python studies/wing_regime.py fsi       [--designs ...] [--speed U]          # ~1 min
    python studies/wing_regime.py ds        [--design main_wing] [--cases ...]   # 2-5 min/case
    python studies/wing_regime.py ds_tethered [--design main_wing] [--speeds 11.3]  # ~1 min
    python studies/wing_regime.py free --aero '{"eta_s": 0}' [--tail-angles 3,4,4.5]  # 2.5 min each

- tethered: 12 Hz at the paper's 3.21 deg, gravity off: cycle means of lift, net x-force,
  moment about the CG and drive power for every design, dynamic-stall stand-in on and off.
- defects: the same at 10 m/s with each of three rejected strip-kinematics
  defects put back one at a time (Eq. 5 as the x-z atan2, the camber sign, Eq. 8 applied
  twice), to show what each one did. The old formulas are patched in for this study only.
- fsi: FSI on/off at 12 Hz, 3.21 deg for every design, strip couple on and off: phases,
  twist amplitudes (paper: the same on and off), tip amplitude.
- ds: the 12 Hz trim of one design for each case of the dynamic-stall stand-in
  (ds_ratio, ds_factor, eta_s, the suction in the dynamic-stall range) and the fuselage
  drag area; each case a full trim search.
- ds_tethered: the same cases tethered at 3.21 deg (fast): lift, net x-force and the drag
  area C_D S that would cancel the x-force at that speed.
- free: free flights at fixed tail angles from an 11.5 m/s, 5 deg launch (no launch force),
  2-s means of pitch, speed, climb rate and drive power: does the flight settle?

Every run writes its rows (parameters, versions) to results/studies/wing_regime_<what>.csv
(ds: wing_regime_ds_<design>_<hash of the case list>.csv, so that parallel runs do not collide).
"""
import argparse
import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np

DESIGNS = {"A": "main_wing_flat_strips", "B": "main_wing", "C": "main_wing_edge_carbon"}
DS_CASES = [{}, {"aero_params": {"dynamic_stall": False}},
            {"aero_params": {"ds_ratio": 1.0}}, {"aero_params": {"ds_ratio": 3.0}},
            {"aero_params": {"ds_factor": 1.5}}, {"aero_params": {"eta_s": 0.5}},
            {"aero_params": {"eta_s": 0.0}}, {"aero_params": {"ds_suction": False}},
            {"vehicle": {"fuselage_drag_area_m2": 0.0015}}]


def _design(x):
    return DESIGNS.get(x, x)


def tethered_row(design, U, f=12.0, pitch=3.21, aero=None, cycles=6, vehicle=None):
    """Cycle means of one tethered run (gravity off)."""
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel

    cfg = FlightConfig(frequency_hz=f, duration=0.25 + (cycles + 2) / f, dof="tethered",
                       tether_pitch_deg=pitch, tether_speed=U,
                       vehicle={"gravity": 0.0, **(vehicle or {})},
                       main_design=design, aero_params=dict(aero or {}))
    r = FlightModel(cfg).run()
    g = lambda k: r.stats(k, cycles)  # noqa: E731
    return {"design": design, "speed_mps": U, "frequency_hz": f, "pitch_deg": pitch,
            "aero": json.dumps(aero or {}), "ok": r.status["ok"],
            "mean_lift_N": g("aero_lift_N")["mean"], "mean_x_force_N": g("aero_thrust_N")["mean"],
            "mean_moment_cg_Nm": g("aero_moment_cg_Nm")["mean"],
            "mean_drive_power_W": g("flapping_power_W")["mean"],
            "p2p_tip_P1_m": g("tip_P1_left_dz_m")["p2p"],
            "mean_separated_strips": g("aero_separated_strips")["mean"],
            "tail_angle_deg": (vehicle or {}).get("tail_angle_deg", 0.0)}


def _patch(defect):
    """Put one first-release defect back (this study only): the numpy coupling kernel with
    ``coupling_kernel.DEFECTS`` (the compiled kernel has no defects, so it is switched off)."""
    import orni_exudyn.aero as aero
    import orni_exudyn.aero.coupling_kernel as ck

    if defect == "none":
        return
    if defect not in ("eq5_xz", "camber_sign", "eq8_twice"):
        raise SystemExit(f"unknown defect {defect!r}")
    ck.DEFECTS.add(defect)
    aero.coupling_kernel_function = lambda name: (ck.coupling_step, "numpy")


def _write(rows, what, header):
    from orni_exudyn.io.results import write_rows_csv

    p = write_rows_csv(Path("results/studies") / f"wing_regime_{what}.csv", rows, header)
    print(f"wrote {p}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("tethered", "defects", "fsi", "ds", "ds_tethered", "free",
                                     "_defect_one"))
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--pitch", type=float, default=3.21, help="tethered: body pitch (deg)")
    ap.add_argument("--tail-angle", type=float, default=0.0, help="tethered: delta_e (deg)")
    ap.add_argument("--tail-angles", default="3,4,4.5")
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--aero", default=None, help='MSTParams overrides as JSON, e.g. {"eta_s": 0}')
    ap.add_argument("--designs", default="A,B,C")
    ap.add_argument("--design", default="main_wing")
    ap.add_argument("--speeds", default="6,10")
    ap.add_argument("--speed", type=float, default=None)
    ap.add_argument("--defect", default="none")
    ap.add_argument("--cases", default=None, help="JSON list of {aero_params, vehicle} dicts")
    a = ap.parse_args()
    rows = []
    if a.what == "tethered":
        for d in a.designs.split(","):
            for ds in (True, False):
                for U in [float(x) for x in a.speeds.split(",")]:
                    row = tethered_row(_design(d), U, pitch=a.pitch, aero={"dynamic_stall": ds},
                                       vehicle={"tail_angle_deg": a.tail_angle})
                    rows.append(row)
                    print(json.dumps(row), flush=True)
        _write(rows, "tethered", f"12 Hz, {a.pitch} deg, delta_e {a.tail_angle} deg, tethered, "
               "gravity off")
    elif a.what == "_defect_one":   # one process per defect: the patches do not mix
        _patch(a.defect)
        row = tethered_row(_design(a.design), a.speed or 10.0)
        row["defect_restored"] = a.defect
        print("ROW " + json.dumps(row), flush=True)
    elif a.what == "defects":
        import subprocess

        for defect in ("none", "eq5_xz", "camber_sign", "eq8_twice"):
            out = subprocess.run([sys.executable, __file__, "_defect_one", "--defect", defect,
                                  "--design", a.design, "--speed", str(a.speed or 10.0)],
                                 capture_output=True, text=True).stdout
            row = json.loads([ln for ln in out.splitlines() if ln.startswith("ROW ")][0][4:])
            rows.append(row)
            print(json.dumps(row), flush=True)
        _write(rows, f"defects_{_design(a.design)}",
               "12 Hz, 3.21 deg, tethered, gravity off; one defect restored")
    elif a.what == "fsi":
        import orni_exudyn as o
        from orni_exudyn.multibody.tunnel import fsi_compare
        from orni_exudyn.vehicle.config import FSI_ORBIT_FREQUENCY

        speed = a.speed or o.trim(FSI_ORBIT_FREQUENCY)["mean_speed_mps"]

        for d in a.designs.split(","):
            for moment in (True, False):
                res, _, _ = fsi_compare(12.0, 3.21, speed, main_design=_design(d),
                                        strip_couple=moment)
                row = {k: v for k, v in res.items() if not isinstance(v, (dict, list))}
                for key in ("on", "off"):
                    row[f"twist_amplitude_deg_strip19_fsi_{key}"] = \
                        res[f"twist_amplitude_deg_per_strip_fsi_{key}"][18]
                row["strip_couple"] = moment
                rows.append(row)
                print(json.dumps(row), flush=True)
        _write(rows, "fsi", "FSI on/off at 12 Hz, 3.21 deg")
    elif a.what == "ds_tethered":
        cases = json.loads(a.cases) if a.cases else DS_CASES
        for c in cases:
            for U in [float(x) for x in a.speeds.split(",")]:
                row = tethered_row(_design(a.design), U, aero=c.get("aero_params", {}),
                                   vehicle=c.get("vehicle"))
                row["case"] = json.dumps(c)
                q = 0.5 * 1.225 * U * U
                row["drag_area_for_zero_x_force_m2"] = row["mean_x_force_N"] / q
                rows.append(row)
                print(json.dumps(row), flush=True)
        _write(rows, f"ds_tethered_{_design(a.design)}",
               "12 Hz, 3.21 deg, tethered, gravity off; one stand-in parameter changed")
    elif a.what == "free":
        from orni_exudyn.multibody.flight import FlightConfig, FlightModel

        aero = json.loads(a.aero) if a.aero else {}
        for de in [float(x) for x in a.tail_angles.split(",")]:
            cfg = FlightConfig(frequency_hz=a.frequency, duration=a.duration,
                               vehicle={"tail_angle_deg": de}, aero_params=aero,
                               launch={"initial_altitude": 300.0, "launch_speed": 11.5,
                                       "initial_pitch_deg": 5.0, "launch_force": 0.0})
            r = FlightModel(cfg).run()
            for k in range(0, int(a.duration), 2):
                w = (r.t >= k) & (r.t < k + 2)
                row = {"frequency_hz": a.frequency, "tail_angle_deg": de, "aero": json.dumps(aero),
                       "t0_s": k, "mean_pitch_deg": float(r["pitch_deg"][w].mean()),
                       "mean_speed_mps": float(r["vx_mps"][w].mean()),
                       "mean_climb_rate_mps": float(r["vz_mps"][w].mean()),
                       "mean_flapping_power_W": float(r["flapping_power_W"][w].mean()),
                       "status": r.status["reason"] or "ok"}
                rows.append(row)
                print(json.dumps(row), flush=True)
        _write(rows, f"free_{a.frequency:g}Hz", "free flight at fixed delta_e, 2-s means")
    elif a.what == "ds":
        from orni_exudyn.trimming.time_marching import trim

        cases = json.loads(a.cases) if a.cases else DS_CASES
        for c in cases:
            s, _ = trim(12.0, vehicle=c.get("vehicle"),
                        config_overrides={"main_design": _design(a.design),
                                          "aero_params": c.get("aero_params", {})})
            row = {"case": json.dumps(c), "converged": s["converged"],
                   "tail_angle_deg": s["tail_angle_deg"], "mean_speed_mps": s["mean_speed_mps"],
                   "mean_pitch_deg": s["mean_pitch_deg"], "p2p_pitch_deg": s["p2p_pitch_deg"],
                   "mean_climb_rate_mps": s["mean_climb_rate_mps"],
                   "mean_flapping_power_W": s["mean_flapping_power_W"], "reason": s["reason"]}
            rows.append(row)
            print(json.dumps(row), flush=True)
            tag = hashlib.sha256(json.dumps(cases).encode()).hexdigest()[:8]
            _write(rows, f"ds_{_design(a.design)}_{tag}",
                   "12 Hz trims, one stand-in parameter changed")


if __name__ == "__main__":
    main()
