"""The blended regime switch of the strips (MSTParams.regime_blend, ds_ratio_blend): the noise
floor of the one-period flight map and the cycle means, against the hard switch.

    python studies/regime_blend.py [--widths 0:0,default,0.017453:0.1] [--component 0]
                                   [--workers 2] [--wide] [--out FILE]

1. The 12 Hz orbit by shooting with the hard switch (both widths 0): its state at flap phase 0.
2. Per width pair "regime_blend:ds_ratio_blend" (rad : -; "default": the declared defaults,
   0.5 deg and 0.05): the one-period map
   (``multibody/orbit.PeriodMap``) from that state with the slow state ``--component``
   (0 vx, 1 vz, 2 q, 3 theta) perturbed by eps = +-1e-6 ... 1e-3 (a log grid) and on a uniform
   grid over +-1e-3 (53 one-period flights); the noise floor is the largest deviation of each
   slow state after the period (and of the climb rate) from a cubic in eps fitted to all of
   them. ``--wide``: also over the finite-difference scale of the shooting, eps in +-0.05 m/s
   (41 flights), the deviation from a quartic and the central-difference slopes at
   h = 0.05, 0.01, 0.0025.
3. The cycle means of the tethered run ``orni-exudyn tethered --frequency 12 --speed 11.7
   --pitch 2.9`` (thrust, lift, moment about the CG, power) and their change against the hard
   switch in %.

Prints one JSON object (and writes it to ``--out``). Measured on 2026-12-19 (vx perturbed,
the half vehicle; Exudyn's Newton tolerance 1e-8 in the period map): the hard switch's noise
floor 1.5e-4 m/s in vx, 2.3e-3 m/s in vz, 1.6e-3 rad/s in q; blended over 0.5 deg and 0.05:
1.1e-8 m/s, 2.0e-8 m/s, 1.9e-7 rad/s (isolated steps of single flights, Newton's: 3e-9 m/s,
4.5e-8 rad/s at a Newton tolerance of 1e-10; the two-wing model, half_vehicle=false: 8e-11 m/s,
8e-10 m/s, 1.8e-9 rad/s); the tethered means within 0.13 % (thrust -0.13 %, lift +0.04 %,
moment -0.04 %); over +-0.05 m/s the quartic's residual 4e-4 / 4.4e-3 m/s, 8e-3 rad/s (hard)
against 2.3e-6 / 1.2e-5 m/s, 2.6e-5 rad/s (blended).
"""
import argparse
import json
import sys
import time

import numpy as np

EPS_LOG = [s * e for e in (1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3)
           for s in (1.0, -1.0)]
NAMES = ("vx", "vz", "q", "theta", "climb")
TETHER = (12.0, 11.7, 2.9)          # Hz, m/s, deg: the 12 Hz orbit's speed and pitch


def _widths(text: str) -> list:
    from orni_exudyn.aero.mst import MSTParams

    out = []
    for item in text.split(","):
        if item == "default":
            p = MSTParams()
            b, r = p.regime_blend, p.ds_ratio_blend
        else:
            b, r = (float(v) for v in item.split(":"))
        out.append({"regime_blend": b, "ds_ratio_blend": r})
    return out


def hard_orbit(workers: int):
    """The 12 Hz shooting orbit with the hard switch: (summary, OrbitState)."""
    from orni_exudyn.trimming.shooting import shooting_trim

    s, _, orbit = shooting_trim(12.0, workers=workers, config_overrides={
        "aero_params": {"regime_blend": 0.0, "ds_ratio_blend": 0.0}})
    if orbit is None:
        sys.exit(f"no 12 Hz orbit with the hard switch: {s.get('reason')}")
    return s, orbit


def _map_values(pm, orbit, comp: int, epss) -> np.ndarray:
    """The slow states after one period and the climb rate, per perturbation eps."""
    Y = []
    for e in epss:
        y = orbit.y.copy()
        y[comp] += e
        out = pm.run(orbit, y=y)
        if not out["ok"]:
            sys.exit(f"a one-period flight failed: {out['reason']}")
        Y.append(np.concatenate([out["y_periods"][-1], [out["climb_mps"]]]))
    return np.array(Y)


def _fit_residual(epss, Y, degree: int, scale: float) -> dict:
    V = np.vander(np.asarray(epss) / scale, degree + 1)
    coef, *_ = np.linalg.lstsq(V, Y, rcond=None)
    return dict(zip(NAMES, map(float, np.abs(Y - V @ coef).max(0))))


def period_map_noise(orbit, widths: dict, comp: int, wide: bool) -> dict:
    from orni_exudyn.multibody.orbit import PeriodMap

    pm = PeriodMap(12.0, config_overrides={"aero_params": widths},
                   tail_angle_deg=orbit.tail_angle_deg)
    uni = [e for e in np.linspace(-1e-3, 1e-3, 41)
           if all(abs(abs(e) - abs(g)) > 1e-12 for g in [0.0] + EPS_LOG)]
    epss = np.array([0.0] + EPS_LOG + uni)
    t0 = time.perf_counter()
    out = {"noise_floor": _fit_residual(epss, _map_values(pm, orbit, comp, epss), 3, 1e-3)}
    if wide:
        ew = np.linspace(-0.05, 0.05, 41)
        Yw = _map_values(pm, orbit, comp, ew)
        out["fd_scale_quartic_residual"] = _fit_residual(ew, Yw, 4, 0.05)
        out["fd_slopes"] = {f"h{h:g}": dict(zip(NAMES, map(float, (Yw[20 + k] - Yw[20 - k])
                                                           / (2 * h))))
                            for h, k in ((0.05, 20), (0.01, 4), (0.0025, 1))}
    out["wall_s"] = round(time.perf_counter() - t0, 1)
    return out


def tethered_means(widths: dict) -> dict:
    from orni_exudyn.multibody.tunnel import tethered, tethered_summary

    m, r = tethered(*TETHER, aero_params=widths)
    s = tethered_summary(m, r)
    return {k: s[k] for k in ("mean_thrust_N", "mean_lift_N", "mean_pitching_moment_cg_Nm",
                              "mean_aero_power_W")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--widths", default="0:0,default,0.017453:0.1",
                    help="regime_blend:ds_ratio_blend pairs, comma separated (0:0 = hard)")
    ap.add_argument("--component", type=int, default=0, choices=range(4),
                    help="the slow state perturbed: 0 vx, 1 vz, 2 q, 3 theta")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--wide", action="store_true",
                    help="also the map over the shooting's finite-difference scale")
    ap.add_argument("--out", default=None, help="write the JSON here too")
    a = ap.parse_args()
    ws = _widths(a.widths)
    s, orbit = hard_orbit(a.workers)
    res = {"orbit_hard": {k: s[k] for k in ("tail_angle_deg", "mean_speed_mps",
                                            "mean_pitch_deg")},
           "perturbed": NAMES[a.component], "widths": []}
    hard = None
    for w in ws:
        row = {**w, **period_map_noise(orbit, w, a.component, a.wide),
               "tethered": tethered_means(w)}
        if w["regime_blend"] == 0.0 and w["ds_ratio_blend"] == 0.0:
            hard = row["tethered"]
        if hard is not None:
            row["tethered_change_pct"] = {k: 100.0 * (v / hard[k] - 1.0)
                                          for k, v in row["tethered"].items()}
        res["widths"].append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    text = json.dumps(res, indent=1)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
