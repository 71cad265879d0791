"""Pinned reference values (Exudyn TestModels style): each is one number from a short,
deterministic run, dated, with the tolerance its test uses and why.

Regenerate (after a change that is meant to move them; say so in the commit):

    python tests/reference_values.py            # print the values of this code
    python tests/reference_values.py --write    # and rewrite VALUES below

The 12 Hz trim is pinned in tests/test_trim_shooting.py (it is the suite's longest run); its
reference is here too. Values from 2026-12-22: last re-pinned when the loose coupling's scheme 2
began to extrapolate the loads to the step END, where Exudyn's generalized-alpha enforces the
equations (was the midpoint: an O(dt) lag; tests/test_coupling_order.py): the trim moved by
+0.17 deg of delta_e, -0.20 m/s, +0.09 deg of pitch, the tethered tip amplitude by +0.4 %; the
trim again by -0.007 deg, +0.006 m/s, -0.006 deg when a restart's strip-rate history became
the extrapolation of the stored differences (coupling_kernel.prepare_memory); and when the
main wings' skin modes got their quasi-steady air damping (structure.skin_air_damping_speed 12
m/s, docs/MODEL.md): the trim by -0.100 deg of delta_e, -0.018 m/s, -0.018 deg, the tethered lift
by -0.62 %, its tip amplitude by +0.88 %, the vacuum pitch not at all (no air, no damping); and
when that damping became one nodal field projected on the whole basis (the skin's motion
relative to each row's P2-P3 chord line, basis-independent; was the modes classified skin):
the trim by +0.250 deg of delta_e, -0.168 m/s, +0.112 deg (the 142-coordinate reference moved
alike: 8.59 deg, 11.93 m/s, 3.42 deg), the tethered lift by +0.39 %, its tip amplitude by
-1.33 %, the vacuum pitch not at all. Before
that (re-made for the main wing's basis with
static-correction shapes: only the tip amplitude moved beyond its tolerance; the trim for the
distance criterion and the subspace multipliers, within its tolerances), before that 2026-12-19 (all
regenerated for the recalibrated default vehicle: dynamic-stall range bounded, no leading-edge
suction, J1 x 0.035 m; docs/MODEL.md); all re-pinned 2026-12-22 again for the default that
propels (DeLaurier's suction 0.98 fading with the leading-edge angle, the tail seeing its elastic
incidence, J1 x 0.015 m), and once more when the body's pitch inertia became a calibration
(fuselage box 0.155 m instead of 0.22 m: 1.53e-4 kg m^2) and the vehicle's delta_e 9.5 deg (its
new 12 Hz orbit's; was 8.3): the trim to 9.52 deg, 10.86 m/s, 4.00 deg, the tethered lift by
-6.3 % (the tail's larger download at 9.5 deg), the vacuum pitch to +1.30 deg, the tip amplitude
not at all; orni-exudyn 0.1.0, Exudyn 1.13.6, numpy kernel
and numba kernel agree to 1e-10 (tests/test_coupling_kernel.py), so either may run them.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

#: name -> {"value", "unit", "rtol" or "atol", "why", "date"}
VALUES = {
    "tethered_0p1s_mean_lift_N": {
        "value": 0.102884868237, "unit": "N", "rtol": 1e-4, "date": "2026-12-22",
        "why": "12 Hz, 5.4 m/s, 3.21 deg, FSI on, 0.1 s, the vehicle's delta_e (9.5 deg since "
               "2026-12-22): Newton stops at a relative 1e-8, so a platform's round-off moves "
               "the mean by well under 1e-4 of it"},
    "tethered_0p1s_tip_P1_p2p_m": {
        "value": 0.000911050031, "unit": "m", "rtol": 1e-4, "date": "2026-12-22",
        "why": "the same run's tip P1 elastic deflection, peak to peak. Re-pinned 2026-12-22 for "
               "the main wing's basis of 12 modes + 12 strip shapes (was 25 modes: "
               "0.00090642 m; the static-correction shapes add 0.6 % of quasi-static tip "
               "response; docs/PERFORMANCE.md#reduction-basis)"},
    "vacuum_0p4s_final_pitch_deg": {
        "value": 1.295856271414, "unit": "deg", "atol": 1e-3, "date": "2026-12-22",
        "why": "12 Hz free flight in vacuum from the default hand launch, 0.4 s: pitch at the "
               "end; 1e-3 deg is 1e-4 of its few-degree swing. Re-pinned when Newton's "
               "tolerance became 1e-8: at 1e-5 the step was not converged (-0.6829 deg with two "
               "wings, -0.6136 with the half vehicle; -0.71874 at 1e-8 and 1e-10 alike); "
               "+0.7511 with J1 x 0.015 m (the wings' inertia acts 2 cm nearer the CG); +1.2959 "
               "with the body's pitch inertia halved (fuselage box 0.155 m)"},
    "trim_12Hz_tail_angle_deg": {
        "value": 9.516874272651, "unit": "deg", "atol": 0.15, "date": "2026-12-22",
        "why": "shooting trim, cold start (first guess trim.default_initial_tail): the orbit "
               "is found to the shooting tolerances, and where Newton stops inside them "
               "depends on the start; 0.15 deg is carried over from the previous default's "
               "three-start spread (0.09 deg on a near-neutral orbit), not re-measured for "
               "this stable one (|mu| 0.996); at 1/5 of the shooting tolerances two starts of one orbit "
               "agree to 0.002 deg (docs/MODEL.md#time-step)"},
    "trim_12Hz_mean_speed_mps": {
        "value": 10.858123588009, "unit": "m/s", "atol": 0.03, "date": "2026-12-22",
        "why": "as above (previous three-start spread 0.016 m/s). Re-pinned for the blended "
               "regime switch, Broyden's Newton and the one-mode tail (each within the pins: "
               "-0.015 m/s, +0.037 deg of delta_e, +0.041 deg of pitch together)"},
    "trim_12Hz_mean_pitch_deg": {
        "value": 4.000483082591, "unit": "deg", "atol": 0.25, "date": "2026-12-22",
        "why": "as above (previous three-start spread 0.15 deg): the paper's 3.21 deg is the "
               "calibration target of J1 x, so this pin also guards the calibration (4.00 deg "
               "since the body's pitch inertia was calibrated to the Fig. 12 trends)"},
}


def tethered_short():
    from orni_exudyn.multibody.tunnel import tethered, tethered_summary

    s = tethered_summary(*tethered(12.0, 5.4, 3.21, duration=0.1))
    return {"tethered_0p1s_mean_lift_N": s["mean_lift_N"],
            "tethered_0p1s_tip_P1_p2p_m": s["p2p_tip_P1_dz_m"]}


def vacuum_short():
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel

    r = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.4, aero=False)).run()
    return {"vacuum_0p4s_final_pitch_deg": float(r["pitch_deg"][-1])}


def trim_12hz():
    from orni_exudyn.trimming.shooting import shooting_trim

    s, _res, _orbit = shooting_trim(12.0, workers=2)
    return {"trim_12Hz_tail_angle_deg": s["tail_angle_deg"],
            "trim_12Hz_mean_speed_mps": s["mean_speed_mps"],
            "trim_12Hz_mean_pitch_deg": s["mean_pitch_deg"]}


def check(name: str, got: float) -> None:
    """assert got matches the pinned value within its tolerance (message with both)."""
    ref = VALUES[name]
    tol = ref["atol"] if "atol" in ref else ref["rtol"] * abs(ref["value"])
    assert abs(got - ref["value"]) <= tol, (
        f"{name}: {got!r} {ref['unit']} vs the pinned {ref['value']!r} (tolerance {tol:g}: "
        f"{ref['why']}); regenerate with python tests/reference_values.py --write if the "
        "change is meant")


if __name__ == "__main__":
    new = {**tethered_short(), **vacuum_short()}
    if "--trim" in sys.argv:
        new.update(trim_12hz())
    print(json.dumps(new, indent=1))
    if "--write" in sys.argv:
        p = Path(__file__)
        text = p.read_text()
        for k, v in new.items():
            a = text.index(f'"{k}": {{')
            b = text.index('"value": ', a) + len('"value": ')
            c = text.index(",", b)
            text = text[:b] + repr(round(float(v), 12)) + text[c:]
        p.write_text(text)
        print(f"wrote {p}")
