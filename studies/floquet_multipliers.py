"""Floquet multipliers of the trimmed orbits over the sweep, and the shooting trim against
time marching.

    python studies/floquet_multipliers.py sweep [--frequencies 6.5:16:0.5] [--workers 2]
                                                [--sweep-dir DIR] [--saved]
    python studies/floquet_multipliers.py crosscheck [--frequency 12] [--eta-s 0] [--duration 8]
    python studies/floquet_multipliers.py monodromy [--frequencies 8,12,16] [--decay-at 12]
                                                    [--decay-periods 60] [--out FILE]

``sweep`` runs/resumes the shooting sweep (results/studies/sweep, shared with Figs. 9-12) and
draws the multipliers against the unit circle and |mu| against f (floquet_multipliers.png).
``crosscheck`` finds the orbit by shooting, then flies the same vehicle from the hand launch
with delta_e held at the shooting value and compares the last 10-cycle means with the orbit's:
for a stable orbit they must agree (U +- 0.05 m/s, theta +- 0.5 deg), and the
transient's decay is compared with the slowest multiplier.
``monodromy`` compares the two ways of the trim to the multipliers (trim option
``floquet_method``): at each frequency one trim with the 16-period fit, whose central-difference
flights also give, from their first period alone, exactly the one-period monodromy of the
default 'monodromy' method (the same flights, restarted every period); a Markdown table of
|mu| by both and their difference. At ``--decay-at`` the orbit is then perturbed in speed by
+-0.1 m/s and flown ``--decay-periods`` periods without restarts (a free flight, delta_e
held); the central difference of the slow states decays by the largest multiplier per period
once the others have died out: its log-slope over the second half is compared with both.
"""
import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))


def _sweep(a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from _common import run_sweep

    a.method = "shooting"
    if a.saved:   # the sweep.json of an earlier sweep, as it is (no resume check, no run)
        d = Path(a.sweep_dir)
        pts, files = json.loads((d / "sweep.json").read_text()), []
    else:
        pts, files, d = run_sweep(a)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.6))
    th = np.linspace(0, 2 * np.pi, 400)
    ax1.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
    cm = plt.get_cmap("viridis")
    fs = [p["frequency_hz"] for p in pts]
    for p in pts:
        c = cm((p["frequency_hz"] - min(fs)) / max(max(fs) - min(fs), 1e-9))
        for m in p.get("floquet_modes", []):
            ax1.plot(*m["multiplier"], "o" if p.get("stable") else "x", color=c, ms=5)
            ax2.plot(p["frequency_hz"], m["modulus"], "o" if p.get("stable") else "x",
                     color="C0" if "phugoid" in m["label"] else "C1", ms=5)
    ax1.set_aspect("equal")
    ax1.set_xlabel("Re mu")
    ax1.set_ylabel("Im mu")
    ax1.set_title("Floquet multipliers (colour: frequency; x: unstable orbit)")
    ax2.axhline(1.0, color="k", lw=0.8)
    ax2.set_xlabel("flapping frequency (Hz)")
    ax2.set_ylabel("|mu| per flapping period")
    ax2.set_title("blue: phugoid-like, orange: short-period-like / subsidence")
    for f in fs:
        if not [p for p in pts if p["frequency_hz"] == f and p["converged"]]:
            ax2.axvline(f, color="r", lw=0.6, ls=":")
    fig.tight_layout()
    out = d / "floquet_multipliers.png"
    fig.savefig(out, dpi=120)
    for f in files + [str(out)]:
        print(f"wrote {f}")
    print(markdown_table(pts))


def markdown_table(pts) -> str:
    """The sweep table of the docs (one row per frequency)."""
    rows = ["| f [Hz] | orbit | δe [°] | U [m/s] | θ mean / p2p [°] | climb [m/s] | "
            "phugoid-like |μ|, period | other |μ| | stability | tail tip p2p [mm] | "
            "drive power [W] | Newton it. / wall [s] |",
            "|" + "---|" * 12]
    for p in pts:
        if not p.get("converged") and "mean_speed_mps" not in p:
            rows.append(f"| {p['frequency_hz']:g} | no: {p['reason']} |" + " |" * 10)
            continue
        modes = p.get("floquet_modes", [])
        ph = [m for m in modes if "phugoid" in m["label"]]
        ot = [m for m in modes if m not in ph]
        phs = (f"{ph[0]['modulus']:.3f}, {ph[0]['period_s']:.2f} s" if ph else "—")
        seen, uniq = set(), []          # one entry per conjugate pair, every real multiplier
        for m in ot:
            key = (round(m["multiplier"][0], 9), round(abs(m["multiplier"][1]), 9))
            if key not in seen:
                seen.add(key)
                uniq.append(m)
        ots = ", ".join(f"{m['modulus']:.2f}" for m in uniq) or "—"
        res_ = (p.get("floquet_convergence") or {}).get("modulus_resolution")
        if modes and res_ is not None:   # the verdict from the largest modulus, its resolution
            from orni_exudyn.trimming.shooting import stability_verdict

            verdict = stability_verdict(modes[0]["modulus"], res_)
            if verdict.startswith("neutral"):
                verdict = f"neutral (±{res_:.3f})"
            else:
                verdict += f" (±{res_:.3f})"
        else:
            verdict = "—"
        rows.append(
            f"| {p['frequency_hz']:g} | {'yes' if p['converged'] else 'no'} | "
            f"{p['tail_angle_deg']:.2f} | {p['mean_speed_mps']:.2f} | "
            f"{p['mean_pitch_deg']:.2f} / {p['p2p_pitch_deg']:.2f} | "
            f"{p['mean_climb_rate_mps']:+.4f} | {phs} | {ots} | {verdict} | "
            f"{1e3 * p['p2p_tail_tip_m']:.1f} | {p['mean_flapping_power_W']:.1f} | "
            f"{p['newton_iterations']} / {p['wall_time_s']:.0f} |")
    return "\n".join(rows)


def _crosscheck(a):
    import numpy as np
    from orni_exudyn.multibody.flight import FlightConfig, FlightModel
    from orni_exudyn.trimming.shooting import shooting_trim

    over = {"aero_params": {"eta_s": a.eta_s}} if a.eta_s is not None else {}
    s, _, _ = shooting_trim(a.frequency, workers=a.workers, progress=True,
                            config_overrides=over)
    out = {"shooting": {k: s.get(k) for k in (
        "converged", "tail_angle_deg", "mean_speed_mps", "mean_pitch_deg",
        "mean_climb_rate_mps", "stable", "floquet_modes", "decay_time_5pct_s",
        "newton_iterations", "flights", "wall_time_s")}}
    if s["converged"]:
        cfg = FlightConfig(frequency_hz=a.frequency, duration=a.duration,
                           vehicle={"tail_angle_deg": s["tail_angle_deg"]},
                           launch={"initial_altitude": 500.0}, **over)
        r = FlightModel(cfg).run()
        n = 10
        w = r.window_last_cycles(n)
        tw, z = r.t[w], r["z_m"][w]
        tm = {"mean_speed_mps": r.stats("vx_mps", n)["mean"],
              "mean_pitch_deg": r.stats("pitch_deg", n)["mean"],
              "mean_climb_rate_mps": float((z[-1] - z[0]) / (tw[-1] - tw[0])),
              "duration_s": a.duration, "status": r.status}
        # decay of the cycle-mean speed transient (envelope of |speed - final|)
        from orni_exudyn.trimming.time_marching import cycle_table
        cyc = cycle_table(r.t, r["x_m"], r["z_m"], r["pitch_deg"], r.cycle_starts)
        dev = np.abs(cyc["speed"] - tm["mean_speed_mps"])
        t0 = cyc["t0"]
        ok = dev > 0.05 * dev[: max(len(dev) // 4, 1)].max()
        tm["last_cycle_above_5pct_of_early_speed_deviation_s"] = (
            float(t0[ok][-1] - t0[ok][0]) if ok.any() else 0.0)
        out["time_marching_fixed_tail"] = tm
        out["difference"] = {"speed_mps": tm["mean_speed_mps"] - s["mean_speed_mps"],
                             "pitch_deg": tm["mean_pitch_deg"] - s["mean_pitch_deg"]}
    print(json.dumps(out, indent=1, default=str))


def _monodromy(a):
    import numpy as np
    import orni_exudyn.trimming.shooting as sh

    freqs = [float(x) for x in a.frequencies.split(",")]
    rows, out = [], {"points": []}
    for f in freqs:
        s, _, orbit = sh.shooting_trim(f, workers=a.workers, progress=True,
                                       options={"floquet_method": "fit"})
        if not s["converged"] or not s.get("floquet_modes"):
            rows.append(f"| {f:g} | no orbit or multipliers: {s['reason']} | | | |")
            continue
        fit = [m["modulus"] for m in s["floquet_modes"]]
        fc = s["floquet_convergence"]
        mono = sorted((abs(complex(*m)) for m in fc["first_period_multipliers"]), reverse=True)
        half = fc["half_window_moduli"]
        out["points"].append({"frequency_hz": f, "fit": fit, "monodromy": mono,
                              "fit_half_window": half, "tail_angle_deg": s["tail_angle_deg"],
                              "mean_speed_mps": s["mean_speed_mps"],
                              "mean_pitch_deg": s["mean_pitch_deg"]})
        rows.append(f"| {f:g} | " + " / ".join(f"{x:.3f}" for x in fit) + " | "
                    + " / ".join(f"{x:.3f}" for x in half) + " | "
                    + " / ".join(f"{x:.3f}" for x in mono) + " | "
                    + " / ".join(f"{y - x:+.3f}" for x, y in zip(fit, mono)) + " |")
        if a.decay_at is not None and abs(f - a.decay_at) < 1e-9:
            out["decay"] = _decay(sh, f, s, orbit, a, np)
    print("| f [Hz] | abs(mu), 16-period fit | fit on the first half of its window | "
          "abs(mu), one-period monodromy | monodromy - fit |\n|---|---|---|---|---|")
    print("\n".join(rows))
    if "decay" in out:
        d = out["decay"]
        print(f"\nfree flight at {a.decay_at:g} Hz, speed +-{d['dv_mps']} m/s, {d['periods']}"
              f" periods: largest |mu| from the decay {d['mu_decay']:.4f} (periods "
              f"{d['window'][0]}-{d['window'][1]}); fit {d['mu_fit']:.4f}, monodromy "
              f"{d['mu_monodromy']:.4f}")
    if a.out:
        Path(a.out).write_text(json.dumps(out, indent=1))


def _decay(sh, f, s, orbit, a, np) -> dict:
    """Central difference of two free flights from the orbit with vx +-dv; the log-slope of
    its norm (scaled by the finite-difference steps) over the second half of the flight."""
    from orni_exudyn.trimming.time_marching import check_trim_inputs

    vehicle = check_trim_inputs(f, None)
    launch = dict(sh.SHOOTING_LAUNCH_DEFAULTS)
    spec = (float(f), sh._freeze(vehicle), sh._freeze(launch), sh._freeze({}))
    u = np.concatenate([orbit.y, [math.radians(orbit.tail_angle_deg)]])
    dv, K = 0.1, int(a.decay_periods)
    ev = sh.Evaluator(a.workers)
    try:
        outs = ev.map(spec, [(orbit, u + sg * dv * np.eye(5)[0], K, True) for sg in (1, -1)])
    finally:
        ev.close()
    if not all(o["ok"] for o in outs):
        return {"error": [o["reason"] for o in outs]}
    X = 0.5 * (outs[0]["y_periods"] - outs[1]["y_periods"])       # (K+1, 4)
    scale = np.array([0.05, 0.05, math.radians(5.0), math.radians(0.2)])
    n = np.linalg.norm(X / scale, axis=1)
    k = np.arange(K + 1)
    w = k >= K // 2
    slope = np.polyfit(k[w], np.log(n[w]), 1)[0]
    fc = s["floquet_convergence"]
    return {"dv_mps": dv, "periods": K, "window": [int(k[w][0]), K],
            "mu_decay": float(math.exp(slope)), "mu_fit": s["floquet_modes"][0]["modulus"],
            "mu_monodromy": max(abs(complex(*m)) for m in fc["first_period_multipliers"]),
            "norm_per_period": n.tolist()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sw = sub.add_parser("sweep")
    sw.add_argument("--frequencies", default="6.5:16:0.5")
    sw.add_argument("--workers", type=int, default=2)
    sw.add_argument("--sweep-dir", default="results/studies/sweep")
    sw.add_argument("--saved", action="store_true",
                    help="draw and tabulate SWEEP_DIR/sweep.json as saved (no run, no resume)")
    cc = sub.add_parser("crosscheck")
    cc.add_argument("--frequency", type=float, default=12.0)
    cc.add_argument("--eta-s", type=float, default=None,
                    help="leading-edge suction efficiency (default: the vehicle's 0.98)")
    cc.add_argument("--duration", type=float, default=8.0)
    cc.add_argument("--workers", type=int, default=2)
    mo = sub.add_parser("monodromy")
    mo.add_argument("--frequencies", default="8,12,16", help="f1,f2,... (Hz)")
    mo.add_argument("--decay-at", type=float, default=12.0,
                    help="frequency of the free-flight decay check (one of --frequencies)")
    mo.add_argument("--decay-periods", type=int, default=60)
    mo.add_argument("--workers", type=int, default=2)
    mo.add_argument("--out", default=None, help="write the numbers as JSON here")
    a = ap.parse_args()
    {"sweep": _sweep, "crosscheck": _crosscheck, "monodromy": _monodromy}[a.cmd](a)


if __name__ == "__main__":
    main()
