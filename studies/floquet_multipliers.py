"""Floquet multipliers of the trimmed orbits over the sweep, and the shooting trim against
time marching (issue #11).

    python studies/floquet_multipliers.py sweep [--frequencies 6.5:16:0.5] [--workers 2]
                                                [--sweep-dir DIR] [--saved]
    python studies/floquet_multipliers.py crosscheck [--frequency 12] [--eta-s 0] [--duration 8]

``sweep`` runs/resumes the shooting sweep (results/studies/sweep, shared with Figs. 9-12) and
draws the multipliers against the unit circle and |mu| against f (floquet_multipliers.png).
``crosscheck`` finds the orbit by shooting, then flies the same vehicle from the hand launch
with delta_e held at the shooting value and compares the last 10-cycle means with the orbit's:
for a stable orbit they must agree (issue #11: U +- 0.05 m/s, theta +- 0.5 deg), and the
transient's decay is compared with the slowest multiplier.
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
    """The README's sweep table (one row per frequency)."""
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
        half = (p.get("floquet_convergence") or {}).get("half_window_moduli")
        if modes and half:   # the verdict from the largest modulus and its resolution
            from orni_exudyn.trimming.shooting import stability_verdict

            res_ = abs(modes[0]["modulus"] - half[0])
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
    a = ap.parse_args()
    _sweep(a) if a.cmd == "sweep" else _crosscheck(a)


if __name__ == "__main__":
    main()
