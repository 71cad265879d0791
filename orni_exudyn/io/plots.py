"""Figures: wing mesh and mode shapes (matplotlib, Agg backend, PNG files)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from orni_exudyn.errors import InputError


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_stiffeners(ax, mesh, design, lw=2.0, legend=True):
    colors = {}
    cmap = _plt().get_cmap("tab10")
    for b, (n0, n1) in enumerate(mesh.beams):
        si = int(mesh.beam_stiffener[b])
        name = design.stiffeners[si]["name"]
        col = colors.setdefault(name, cmap(len(colors) % 10))
        x = mesh.nodes[[n0, n1]]
        ax.plot(x[:, 1], x[:, 0], "-", color=col, lw=lw,
                label=name if legend and b == np.where(mesh.beam_stiffener == si)[0][0] else None)


def _draw_elastic_axis(ax, ea) -> None:
    """Computed elastic axis per strip (both definitions) and the EA-stiffener crossings."""
    if not ea:
        return
    y, xle, c = ea["y_w"], ea["x_le_w"], ea["row_chord"]
    for key, style, col, lab in (
            ("x_over_c", "o-", "black", "elastic axis: zero aero twist (per strip)"),
            ("tip_torque_x_over_c", "^--", "tab:cyan", "elastic axis: tip-torque zero line"),
            ("stiffener_x_over_c", "x", "0.3", "EA stiffeners at the strip rows")):
        ax.plot(y, xle - ea[key] * c, style, color=col, ms=4, lw=1.0, label=lab)


def plot_mesh(model, path: Path, label: str | None = None) -> Path:
    """Planform view (y_W to the right, x_W up) of skin triangles, stiffeners and interfaces."""
    plt = _plt()
    mesh, design = model.mesh, model.design
    X = mesh.nodes
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.triplot(X[:, 1], X[:, 0], mesh.triangles, color="0.75", lw=0.4)
    _draw_stiffeners(ax, mesh, design)
    for it in design.interfaces:
        ns = mesh.node_sets[it["name"]]
        ax.plot(X[ns, 1], X[ns, 0], "ks", ms=6, mfc="none")
        ax.annotate(it["name"], (X[ns[0], 1], X[ns[0], 0]), textcoords="offset points",
                    xytext=(6, 6))
    _draw_elastic_axis(ax, getattr(model, "elastic_axis", None))
    ax.set_aspect("equal")
    ax.set_xlabel("y_W [m] (spanwise)")
    ax.set_ylabel("x_W [m] (forward)")
    ax.set_title(f"{label or design.name}: {mesh.n_nodes} nodes, {len(mesh.triangles)} shells, "
                 f"{len(mesh.beams)} beams")
    ax.legend(loc="best", fontsize=8, ncol=2)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_modes(reduced, path: Path, n: int = 6, label: str | None = None) -> Path:
    """Out-of-plane displacement (colour) of the first n fixed-interface modes, each scaled to
    unit maximum translation, with the stiffeners drawn on top."""
    plt = _plt()
    mesh, design = reduced.mesh, reduced.design
    X = mesh.nodes
    n = min(n, reduced.n_modes)
    sym = bool(design.planform.get("symmetric"))
    cols = min(3 if sym else 2, n)    # a half wing is long: two larger panels per row
    rows = int(np.ceil(n / cols))
    ar = float(np.ptp(X[:, 0]) / max(np.ptp(X[:, 1]), 1e-12))   # panel height / width
    w = 6.0
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols + 1.2, (0.85 * w * ar + 0.8) * rows
                                                  + 0.6), squeeze=False, layout="constrained")
    f = reduced.frequencies_hz
    kinds = [d["kind"] for d in reduced.classify_modes()]
    for j in range(rows * cols):
        ax = axes.flat[j]
        if j >= n:
            ax.axis("off")
            continue
        u = reduced.phi[:, j].reshape(-1, 6)[:, :3]
        s = np.abs(u).max()
        uz = u[:, 2] / s
        tc = ax.tripcolor(X[:, 1], X[:, 0], mesh.triangles, uz, shading="gouraud",
                          cmap="coolwarm", vmin=-1, vmax=1)
        _draw_stiffeners(ax, mesh, design, lw=1.0, legend=False)
        ax.set_aspect("equal")
        ax.set_title(f"mode {j + 1}: {f[j]:.2f} Hz, {kinds[j]}", fontsize=12)
        if j // cols == rows - 1 or j + cols >= n:      # the bottom panel of each column
            ax.set_xlabel("y_W [m] (spanwise)")
        if j % cols == 0:
            ax.set_ylabel("x_W [m] (forward)")
    fig.colorbar(tc, ax=axes.ravel().tolist(), shrink=0.7, label="u_z / max|u|")
    fig.suptitle(f"{label or design.name}: fixed-interface normal modes (planform view, x_W up)")
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


#: cycles a tethered run's figure draws (its last ones, the cycle means dashed)
TETHERED_FIGURE_CYCLES = 4


def plot_flight(result, path: Path) -> Path:
    """Fig. 7-style time histories: imposed wing motion, tail-tip response, pitch, forward
    speed, vertical speed, altitude; a tethered run (attitude and speed held) instead its last
    cycles: the air loads (lift, x-force, pitching moment about the CG, each with its cycle
    mean), the drive power and the wing-tip deflection."""
    plt = _plt()
    t = result.t
    tethered = result.config.get("dof") == "tethered"
    w, windowed = slice(None), False
    if tethered:
        panels = [("kappa_cmd_deg", "imposed κ [deg]"), ("aero_lift_N", "air-load lift [N]"),
                  ("aero_thrust_N", "air-load x-force [N]"),
                  ("aero_moment_cg_Nm", "pitching moment at CG [N m]"),
                  ("flapping_power_W", "drive power [W]"),
                  ("tip_P1_left_dz_m", "wing-tip P1 elastic dz [m]")]
        panels = [pn for pn in panels if pn[0] in result.series]
        if result.frequency_hz > 0 and len(result.cycle_starts) > TETHERED_FIGURE_CYCLES:
            w, windowed = result.window_last_cycles(TETHERED_FIGURE_CYCLES), True
    else:
        panels = [("kappa_cmd_deg", "imposed κ [deg]"),
                  ("tail_tip_dz_m", "tail-tip elastic dz [m]"), ("pitch_deg", "pitch θ [deg]"),
                  ("vx_mps", "forward speed [m/s]"), ("vz_mps", "vertical speed [m/s]"),
                  ("z_m", "altitude [m]")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 11), sharex=True)
    for ax, (k, lab) in zip(axes, panels):
        y = result[k][w]
        ax.plot(t[w], y, lw=0.8)
        if tethered and k != "kappa_cmd_deg":
            m = float(np.mean(y))
            ax.axhline(m, ls="--", lw=0.8, color="k", label=f"mean {m:.4g}")
            ax.legend(fontsize=8, loc="upper right")
        ax.set_ylabel(lab, fontsize=9)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]" + (f" (the last {TETHERED_FIGURE_CYCLES} cycles)"
                                      if windowed else ""))
    st = result.status
    de = float(result["tail_angle_cmd_deg"][-1])     # the commanded delta_e at the end
    held = (f", held at {result.config.get('tether_speed', 0):g} m/s and "
            f"{result.config.get('tether_pitch_deg', 0):g}°"
            if result.config.get("dof") == "tethered" else "")
    fig.suptitle(f"f = {result.frequency_hz:g} Hz, δe = {de:.2f}°, dof = {result.config['dof']}"
                 + held + ("" if st["ok"] else f"  (stopped: {st['reason']})"), fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_fsi_histories(res, series, path: Path) -> Path:
    """Fig. 6: wingtip P1 bending and the twist of the most-twisting strip, FSI on vs off,
    with the imposed flapping motion as reference."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    on, off = series["on"], series["off"]
    t0 = on["t"][-1] - 3.0 / res["frequency_hz"]
    for ax, key, lab in ((axes[0], "bend", "P1 bending dz [mm]"),):
        for s, st, name in ((on, "-", "FSI on"), (off, "--", "FSI off")):
            w = s["t"] >= t0
            ax.plot(s["t"][w], 1e3 * s[key][w], st, label=name)
        ax.set_ylabel(lab)
    for s, st, name in ((on, "-", "FSI on"), (off, "--", "FSI off")):
        w = s["t_tw"] >= t0
        axes[1].plot(s["t_tw"][w], s["twist"][w], st, label=name)
    axes[1].set_ylabel(f"twist of strip {res['max_twist_strip']} [deg]")
    for ax in axes:
        w = on["t"] >= t0
        ax2 = ax.twinx()
        ax2.plot(on["t"][w], on["kappa"][w], ":", color="0.5", label="imposed κ")
        ax2.set_ylabel("κ [deg]", color="0.5")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    axes[1].set_xlabel("time [s]")
    fig.suptitle(
        f"f = {res['frequency_hz']:g} Hz, pitch {res['pitch_deg']:g} deg, U = {res['speed_mps']:g} m/s: "
        f"bending phase on {res['bending_phase_deg_fsi_on']:.0f}°, off {res['bending_phase_deg_fsi_off']:.0f}°;"
        f" twist phase on {res['twist_phase_deg_fsi_on']:.0f}°, off {res['twist_phase_deg_fsi_off']:.0f}°",
        fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_fsi_deformed(res, snapshots: dict, path: Path) -> Path:
    """Fig. 5: the deformed left wing at mid-downstroke (kappa = kappa_mean, decreasing), FSI on
    and off, with the nodal air forces of the FSI-on run. ``snapshots`` (``tunnel.
    fsi_snapshots``): per run "on"/"off" the deformed and undeformed nodes (G), the triangles,
    the time, kappa and, for FSI on, the loaded nodes and their forces. Both panels share the
    axis limits (equal scales in x, y, z), so the deflections compare directly; the arrows'
    scale is stated in the title."""
    plt = _plt()

    allX = np.vstack([np.vstack([v["X"], v["X0"]]) for v in snapshots.values()])
    c = 0.5 * (allX.max(0) + allX.min(0))
    h = 0.5 * float((allX.max(0) - allX.min(0)).max()) * 1.05
    fig = plt.figure(figsize=(12, 6))
    for i, key in enumerate(("on", "off")):
        sn = snapshots[key]
        X, X0, tri = sn["X"], sn["X0"], sn["triangles"]
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        ax.plot_trisurf(X[:, 0], X[:, 1], X[:, 2], triangles=tri, color="tab:blue",
                        alpha=0.6, linewidth=0)
        ax.plot_trisurf(X0[:, 0], X0[:, 1], X0[:, 2], triangles=tri, color="0.8",
                        alpha=0.25, linewidth=0)
        extra = ""
        if sn.get("forces") is not None:
            F = sn["forces"]
            Xn = X[sn["force_nodes"]]
            fmax = max(float(np.abs(F).max()), 1e-12)
            sc = 0.05 / fmax
            ax.quiver(Xn[:, 0], Xn[:, 1], Xn[:, 2], sc * F[:, 0], sc * F[:, 1], sc * F[:, 2],
                      color="tab:red", linewidth=0.6)
            extra = f"\narrows: 0.05 m = {fmax * 1e3:.1f} mN (largest nodal force)"
        ax.set_title(f"FSI {key}: t = {sn['t']:.3f} s, κ = {sn['kappa_deg']:.1f}° "
                     f"(downstroke){extra}", fontsize=9)
        ax.set_xlim(c[0] - h, c[0] + h)
        ax.set_ylim(c[1] - h, c[1] + h)
        ax.set_zlim(c[2] - h, c[2] + h)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x [m]", fontsize=8); ax.set_ylabel("y [m]", fontsize=8)
        ax.set_zlabel("z [m]", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle("Deformed left wing (blue), undeformed at the same κ (grey), nodal air forces "
                 "(red); both panels at the same scale")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


# ---------------------------------------------------------------------------- trim sweep
def _save(fig, path) -> str:
    path = Path(path)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return str(path)


def plot_phase_portraits(windows: dict, path, x="pitch_deg", y="pitch_rate_deg_s",
                         xlabel="pitch θ [deg]", ylabel="pitch rate θ̇ [deg/s]",
                         title="") -> str:
    """Fig. 9 / Fig. 10 style: one closed orbit per frequency over its last window, stacked
    along a frequency axis (3D), plus the same orbits overlaid in 2D."""
    plt = _plt()
    fig = plt.figure(figsize=(14, 6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    cmap = plt.get_cmap("viridis")
    fs = sorted(windows)
    for i, f in enumerate(fs):
        w = windows[f]
        c = cmap(i / max(len(fs) - 1, 1))
        ax3.plot(w[x], w[y], np.full(len(w[x]), f), color=c, lw=0.7)
        ax2.plot(w[x], w[y], color=c, lw=0.7, label=f"{f:g} Hz")
    ax3.set_xlabel(xlabel, fontsize=8)
    ax3.set_ylabel(ylabel, fontsize=8)
    ax3.set_zlabel("flapping frequency [Hz]", fontsize=8)
    ax2.set_xlabel(xlabel)
    ax2.set_ylabel(ylabel)
    ax2.grid(alpha=0.3)
    if len(fs) <= 24:   # beside the plot, readable
        ax2.legend(fontsize=9, ncol=1 if len(fs) <= 12 else 2, loc="center left",
                   bbox_to_anchor=(1.01, 0.5), title="frequency", title_fontsize=9)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_fig9(out_dir, points, windows: dict) -> str | None:
    """Fig. 9: pitch phase portraits (theta vs theta-dot) of the converged trims; ``windows``:
    frequency -> last-window series (``sweep.load_windows``)."""
    d = Path(out_dir)
    wins = windows
    if not wins:
        return None
    return plot_phase_portraits(wins, d / "fig9_pitch_phase_portraits.png",
                                title="Fig. 9: pitch phase portraits of the trims (last 10 cycles)")


def plot_fig10(out_dir, points, windows: dict) -> str | None:
    """Fig. 10: tail-tip aeroelastic response portraits (dz vs its rate)."""
    d = Path(out_dir)
    wins = windows
    if not wins:
        return None
    return plot_phase_portraits(
        wins, d / "fig10_tail_tip_portraits.png", x="tail_tip_dz_m", y="tail_tip_vz_mps",
        xlabel="tail-tip elastic dz [m]", ylabel="tail-tip elastic velocity [m/s]",
        title="Fig. 10: aeroelastic response of the tail-wing tip (last 10 cycles)")


def mark_unconverged(ax, points, key):
    """Not converged but flown to the end (hollow grey, its last window) and failed points
    without a value (red x on the axis: no trim in range, diverged, no orbit)."""
    bad = [p for p in points if not p.get("converged") and p.get(key) is not None
           and np.isfinite(p[key])]
    if bad:
        ax.plot([p["frequency_hz"] for p in bad], [p[key] for p in bad], "o", mfc="none",
                ms=8, color="0.5", label="not converged (last window)")
    failed = [p["frequency_hz"] for p in points if not p.get("converged")
              and (p.get(key) is None or not np.isfinite(p[key]))]
    if failed:
        import matplotlib.transforms as mt

        tr = mt.blended_transform_factory(ax.transData, ax.transAxes)
        ax.plot(failed, [0.02] * len(failed), "x", color="C3", ms=9, mew=2, transform=tr,
                clip_on=False, label="failed (no value)")


def plot_fig11(out_dir, points, windows: dict | None = None) -> str | None:
    """Fig. 11: peak-to-peak pitch and aeroelastic tail angle vs frequency (hollow grey:
    points whose trim search did not converge, their last window)."""
    ok = [p for p in points if p.get("converged")]
    if not points:
        return None
    plt = _plt()
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for a, (k, lab, st) in zip(ax, (("p2p_pitch_deg", "p2p pitch θ [deg]", "o-"),
                                    ("p2p_tail_angle_deg", "p2p aeroelastic tail angle [deg]",
                                     "s-"))):
        a.plot([p["frequency_hz"] for p in ok], [p[k] for p in ok], st, label="trim")
        mark_unconverged(a, points, k)
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=10)
    ax[1].set_xlabel("flapping frequency [Hz]")
    fig.suptitle("Fig. 11: peak-to-peak values vs flapping frequency", fontsize=10)
    return _save(fig, Path(out_dir) / "fig11_peak_to_peak.png")


def plot_fig12(out_dir, points, windows: dict | None = None) -> str | None:
    """Fig. 12: mean trimmed states vs frequency (hollow grey: not converged)."""
    ok = [p for p in points if p.get("converged")]
    if not points:
        return None
    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for a, (k, lab) in zip(ax.flat, (("tail_angle_deg", "trim tail angle δe [deg]"),
                                     ("mean_speed_mps", "mean forward speed [m/s]"),
                                     ("mean_pitch_deg", "mean pitch θ [deg]"),
                                     ("p2p_pitch_deg", "p2p pitch θ [deg]"))):
        a.plot([p["frequency_hz"] for p in ok], [p[k] for p in ok], "o-", label="trim")
        mark_unconverged(a, points, k)
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    ax[0, 0].legend(fontsize=10)
    for a in ax[1]:
        a.set_xlabel("flapping frequency [Hz]")
    fig.suptitle("Fig. 12: mean trimmed states vs flapping frequency (last 10 cycles)",
                 fontsize=10)
    return _save(fig, Path(out_dir) / "fig12_means.png")


def plot_sweep_figures(out_dir, points: list[dict], windows: dict) -> list[str]:
    """Figs. 9-12 of a sweep into ``out_dir``: the portraits of the converged points'
    ``windows`` (frequency -> series), the values of every point."""
    out = [fn(out_dir, points, windows) for fn in (plot_fig9, plot_fig10, plot_fig11,
                                                   plot_fig12)]
    return [p for p in out if p]


def plot_fig7(res, trim_summary: dict, path, zoom_cycles: int = 2) -> str:
    """Fig. 7: the trimmed flight's states over the whole flight written (left; for a shooting
    trim the 10 cycles flown on the orbit) and its last ``zoom_cycles`` cycles (right): imposed
    κ, the tail's aeroelastic angle (δe plus its elastic incidence; δe commanded dashed),
    tail-tip elastic deflection (mm), pitch, forward and vertical speed,
    altitude relative to the start of the flight; the trim values in the title."""
    plt = _plt()
    s = trim_summary
    z = res.window_last_cycles(zoom_cycles)
    alt = res["z_m"] - res["z_m"][0]
    panels = [(res["kappa_cmd_deg"], "imposed κ [°]"),
              (res["tail_elastic_angle_deg"], "tail angle: δe + elastic [°]"),
              (1e3 * res["tail_tip_dz_m"], "tail-tip dz [mm]"),
              (res["pitch_deg"], "pitch θ [°]"), (res["vx_mps"], "forward speed [m/s]"),
              (res["vz_mps"], "vertical speed [m/s]"), (alt, "altitude − start [m]")]
    fig, axes = plt.subplots(len(panels), 2, figsize=(12, 12.5), sharex="col",
                             gridspec_kw={"width_ratios": [2.2, 1]})
    for row, (y, lab) in enumerate(panels):
        axes[row, 0].plot(res.t, y, lw=0.6)
        axes[row, 1].plot(res.t[z], y[z], lw=1.0)
        axes[row, 0].set_ylabel(lab, fontsize=9)
        if row == 1:   # the commanded δe under the tail's aeroelastic angle (the paper's)
            cmd = res["tail_angle_cmd_deg"]
            axes[row, 0].plot(res.t, cmd, "k--", lw=0.8, label="δe commanded")
            axes[row, 1].plot(res.t[z], cmd[z], "k--", lw=0.8)
            axes[row, 0].legend(fontsize=7, loc="upper right")
        flat = row == 1 and float(np.ptp(y)) < 0.05   # a held angle (deg)
        for a in axes[row]:
            a.grid(alpha=0.3)
            a.tick_params(labelsize=8)
            a.ticklabel_format(axis="y", useOffset=False)
            if flat:   # a held value (δe on an orbit): a readable ±1 unit range, not 1e-9 noise
                m = float(np.mean(y))
                a.set_ylim(m - 1.0, m + 1.0)
    for a in axes[-1]:
        a.set_xlabel("time [s]")
    method = s.get("method", "time")
    if method == "time":   # the search's δe steps, the freeze and the convergence
        log = s.get("search") or []
        freezes = [e["t_s"] for e in log if e.get("note") == "freeze"]
        steps = [e["t_s"] for e in log if e.get("note") != "freeze"]
        for row, a in enumerate(axes[:, 0]):
            for k, ts in enumerate(steps):
                a.axvline(ts, color="0.6", lw=0.6, ls=":",
                          label="δe step of the search" if row == 0 and k == 0 else None)
            if freezes:
                a.axvline(freezes[-1], color="C2", lw=1.0, ls="--",
                          label=f"δe frozen (t = {freezes[-1]:.2f} s)" if row == 0 else None)
            if s.get("converged") and len(res.t):
                a.axvline(res.t[-1], color="C3", lw=1.2,
                          label=f"trim converged (t = {res.t[-1]:.2f} s)" if row == 0 else None)
        if log or s.get("converged"):
            axes[0, 0].legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3,
                              frameon=False)
    left = ("the flight on the orbit (periodic-orbit trim)" if method == "shooting" else
            "from the hand launch (δe moved by the trim search)")
    # above the legend row of the search's markers (drawn at the axes' top edge)
    axes[0, 0].set_title(left, fontsize=9, loc="right", pad=16 if method != "shooting" else 6)
    axes[0, 1].set_title(f"last {zoom_cycles} cycles", fontsize=9)
    if s.get("converged"):
        title = (f"Fig. 7: trimmed flight at {s['frequency_hz']:g} Hz ({method}): δe = "
                 f"{s['tail_angle_deg']:.2f}°, U = {s['mean_speed_mps']:.2f} m/s, θ = "
                 f"{s['mean_pitch_deg']:.2f}° (p2p {s['p2p_pitch_deg']:.2f}°), climb "
                 f"{s['mean_climb_rate_mps']:+.4f} m/s")
        if s.get("stability_verdict"):
            mu = max(m["modulus"] for m in s.get("floquet_modes", [{"modulus": float("nan")}]))
            title += f"; {s['stability_verdict']} (largest |μ| {mu:.3f} per period)"
    else:
        title = (f"Fig. 7: NO trim at {s['frequency_hz']:g} Hz ({method}): "
                 f"{str(s.get('reason'))[:300]}")
    import textwrap

    fig.suptitle("\n".join(textwrap.wrap(title, 150)), fontsize=10)
    return _save(fig, path)


def plot_fig8(t, pitch, pitch_rate, distance, pulses, recovery: dict, ref, path,
              tol: float) -> str:
    """Fig. 8: pitch phase plane with the disturbed trajectory over the undisturbed limit
    cycle, and the distance to the limit cycle vs time with the pulses marked."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(13, 5.5))
    ax[0].plot(pitch, pitch_rate, lw=0.3, color="0.6", label="disturbed flight")
    ax[0].plot(ref[0], ref[1], lw=2.0, color="C3", label="undisturbed limit cycle")
    ax[0].set_xlabel("pitch θ [deg]")
    ax[0].set_ylabel("pitch rate θ̇ [deg/s]")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    ax[1].semilogy(t, np.maximum(distance, 1e-4), lw=0.6)
    ax[1].axhline(tol, color="k", ls="--", lw=0.8, label=f"tolerance {tol:g}")
    for i, p in enumerate(pulses):
        ax[1].axvspan(p.t0, p.t1, color=f"C{i + 1}", alpha=0.4,
                      label=f"{p.name}: back in {recovery[p.name]:.2f} s")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("distance to the limit cycle (θ, θ̇ scaled by p2p)")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3, which="both")
    fig.suptitle("Fig. 8: return of the pitch orbit to the limit cycle after disturbances",
                 fontsize=10)
    return _save(fig, path)


ANIMATION_FORMATS = (".gif", ".mp4")


def check_animation_path(path) -> Path:
    """The animation file's format (by extension) and its writer, checked BEFORE a flight is
    computed (raises InputError naming --animate)."""
    p = Path(path)
    if p.suffix.lower() not in ANIMATION_FORMATS:
        raise InputError(f"unknown animation format {p.suffix or '(none)'!r} of {p.name!r} "
                         f"(choose {', '.join(ANIMATION_FORMATS)})", "--animate")
    _plt()
    from matplotlib import animation

    if p.suffix.lower() == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise InputError("an .mp4 needs ffmpeg, which is not installed (write a .gif)",
                         "--animate")
    if p.parent and not p.parent.exists():
        raise InputError(f"the folder {str(p.parent)!r} does not exist", "--animate")
    return p


def write_fsi_figures(res, snapshots, series, out_dir) -> list[str]:
    """Figs. 5 and 6 of ``tunnel.fsi_compare`` into ``out_dir``."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    return [str(plot_fsi_histories(res, series, d / "fig6_fsi_time_histories.png")),
            str(plot_fsi_deformed(res, snapshots, d / "fig5_fsi_deformed_wing.png"))]


def animate_flight(result, wings: dict, path, frames: int = 40, cycles: float = 2.0,
                   fps: int = 12) -> tuple[Path, int]:
    """Animation of the last ``cycles`` flapping cycles (or the whole flight if shorter): the
    deformed main wings and tail (r = p + A (x + Psi q) of every mesh node) and the fuselage
    axis, in axes that move with the CG (equal scales, metres relative to the CG), at
    ``frames`` evenly spaced samples. ``wings``: the reduced wings flown, keys left / right /
    tail (``FlightModel.wings[k].rw``, or ``results.run_wings`` for a saved run); the result
    needs its body frames (``extra["frames"]``). Returns (file, number of frames)."""
    plt = _plt()
    from matplotlib import animation

    p = check_animation_path(path)
    t = result.t
    fr = result.extra.get("frames")
    if not fr:
        raise InputError("the run has no body frames (frames.npz; written by `fly --out` "
                         "since this version)", "RUN_DIR")
    f = result.frequency_hz
    t0 = t[-1] - cycles / f if f > 0 else t[0]
    i0 = int(np.searchsorted(t, max(t0, t[0])))
    idx = np.unique(np.linspace(i0, len(t) - 1, max(int(frames), 2)).round().astype(int))
    bodies = []
    for key, color in (("left", "tab:blue"), ("right", "tab:blue"), ("tail", "tab:green")):
        rw = wings[key]
        psi = rw.phi.reshape(rw.n_nodes, 6, -1)[:, :3, :]
        q = np.column_stack([result[f"q_{key}_{j + 1}"] for j in range(rw.n_modes)])
        bodies.append((key, color, rw.mesh.nodes, psi, q, rw.mesh.triangles))
    L = float(result.config["vehicle"]["fuselage_length"])
    # the body drawn from its nose to the tail joint (the boom), or its box's end if further aft
    x_aft = min(-0.5 * L, float(result.config["vehicle"]["J3"][0]))
    cg, A_f = fr["fuselage"]["pos"], fr["fuselage"]["A"]
    fig = plt.figure(figsize=(6.4, 5.6))
    ax = fig.add_subplot(projection="3d")
    span = float(np.abs(wings["left"].mesh.nodes[:, 1]).max()) + 0.05

    def draw(k):
        i = idx[k]
        ax.cla()
        for key, color, X, psi, q, tri in bodies:
            pw, A = fr[key]["pos"][i], fr[key]["A"][i]
            Xg = pw + (X + psi @ q[i]) @ A.T - cg[i]
            ax.plot_trisurf(Xg[:, 0], Xg[:, 1], Xg[:, 2], triangles=tri, color=color,
                            alpha=0.75, linewidth=0)
        nose, tail_ = A_f[i] @ [0.5 * L, 0, 0], A_f[i] @ [x_aft, 0, 0]
        ax.plot([tail_[0], nose[0]], [tail_[1], nose[1]], [tail_[2], nose[2]], "k-", lw=4)
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_zlim(-span, span)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x_G - x_CG [m]")
        ax.set_ylabel("y_G [m]")
        ax.set_zlabel("z_G - z_CG [m]")
        ax.set_title(f"t = {t[i]:.3f} s, κ = {result['kappa_cmd_deg'][i]:+.1f}°, "
                     f"pitch {result['pitch_deg'][i]:+.1f}°, U = {result['vx_mps'][i]:.2f} m/s",
                     fontsize=9)
        return []

    anim = animation.FuncAnimation(fig, draw, frames=len(idx), blit=False)
    writer = (animation.PillowWriter(fps=fps) if p.suffix.lower() == ".gif"
              else animation.FFMpegWriter(fps=fps))
    anim.save(str(p), writer=writer)
    plt.close(fig)
    return p, len(idx)


# ---------------------------------------------------------------------------- studies
#: a study's outputs drawn against frequency: row key -> axis label
STUDY_OUTPUTS = {"tail_angle_deg": "trim tail angle δe [deg]",
                 "mean_speed_mps": "mean forward speed [m/s]",
                 "mean_pitch_deg": "mean pitch θ [deg]", "p2p_pitch_deg": "p2p pitch θ [deg]",
                 "mean_flapping_power_W": "mean flapping power [W]",
                 "max_floquet_modulus": "largest Floquet |μ|"}


def _value_text(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v).replace(" ", "")


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)


def plot_study(out_dir, rows: list[dict], grid_keys: list[str]) -> list[str]:
    """A study's figures (rows of ``study.study_row``): every output of ``STUDY_OUTPUTS``
    against frequency, one line per grid point, the points without a trim hollow
    (study_outputs.png); for a 2-D grid, one map per frequency of every output over the two
    keys (study_map_<f>Hz.png, blank: no trim)."""
    if not rows:
        return []
    plt = _plt()
    d = Path(out_dir)
    label = lambda r: ", ".join(f"{k}={_value_text(r[k])}" for k in grid_keys) or "vehicle"  # noqa: E731
    groups: dict = {}
    for r in rows:
        groups.setdefault(label(r), []).append(r)
    fig, axs = plt.subplots(2, 3, figsize=(14, 7), sharex=True)
    for i, (name, rs) in enumerate(groups.items()):
        c = f"C{i % 10}"
        for ax, (k, lab) in zip(axs.flat, STUDY_OUTPUTS.items()):
            ok = [r for r in rs if r["converged"] and _finite(r.get(k))]
            ax.plot([r["frequency_hz"] for r in ok], [r[k] for r in ok], "o-", color=c,
                    label=name)
            bad = [r for r in rs if not r["converged"] and _finite(r.get(k))]
            ax.plot([r["frequency_hz"] for r in bad], [r[k] for r in bad], "o", mfc="none",
                    color=c)
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3)
    for ax in axs[1]:
        ax.set_xlabel("flapping frequency [Hz]")
    axs[0, 0].legend(fontsize=8, title="grid point (hollow: no trim)", title_fontsize=8)
    fig.suptitle("study: trimmed outputs against frequency", fontsize=10)
    files = [_save(fig, d / "study_outputs.png")]
    if len(grid_keys) == 2:
        files += _plot_study_maps(d, rows, grid_keys)
    return files


def _plot_study_maps(d: Path, rows: list[dict], keys: list[str]) -> list[str]:
    """One map per frequency: every output over the two grid keys."""
    plt = _plt()
    ax_vals = [list(dict.fromkeys(_value_text(r[k]) for r in rows)) for k in keys]
    files = []
    for f in sorted({r["frequency_hz"] for r in rows}):
        fig, axs = plt.subplots(2, 3, figsize=(14, 8))
        for ax, (k, lab) in zip(axs.flat, STUDY_OUTPUTS.items()):
            z = np.full((len(ax_vals[0]), len(ax_vals[1])), np.nan)
            for r in rows:
                if r["frequency_hz"] == f and r["converged"] and _finite(r.get(k)):
                    z[ax_vals[0].index(_value_text(r[keys[0]])),
                      ax_vals[1].index(_value_text(r[keys[1]]))] = r[k]
            im = ax.imshow(np.ma.masked_invalid(z), origin="lower", aspect="auto",
                           cmap="viridis")
            for (i, j), v in np.ndenumerate(z):
                if np.isfinite(v):
                    ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=7, color="w")
            ax.set_xticks(range(len(ax_vals[1])), ax_vals[1], fontsize=7, rotation=30)
            ax.set_yticks(range(len(ax_vals[0])), ax_vals[0], fontsize=7)
            ax.set_xlabel(keys[1], fontsize=8)
            ax.set_ylabel(keys[0], fontsize=8)
            ax.set_title(lab, fontsize=9)
            fig.colorbar(im, ax=ax)
        fig.suptitle(f"study map at {f:g} Hz (blank: no trim)", fontsize=10)
        files.append(_save(fig, d / f"study_map_{f:g}Hz.png"))
    return files


def plot_tailor(path, rows: list, parameters: list, name: str) -> Path:
    """tailor.png: the objective of each evaluation in order (feasible dots, infeasible
    crosses) and its running best; for two parameters also the designs on the parameter plane
    coloured by objective."""
    plt = _plt()
    two = len(parameters) == 2
    fig, axs = plt.subplots(1, 2 if two else 1, figsize=(11 if two else 6, 4), squeeze=False)
    ax = axs[0, 0]
    J = np.array([r["objective"] for r in rows], float)
    ok = np.array([r["feasible"] for r in rows], bool)
    i = np.arange(1, len(rows) + 1)
    ax.plot(i[ok], J[ok], "o", ms=4, label="feasible")
    if (~ok).any():
        ax.plot(i[~ok], np.full((~ok).sum(), np.nan), "x")   # off the scale: listed in the CSV
    best = np.minimum.accumulate(np.where(ok, J, np.inf))
    ax.plot(i, np.where(np.isfinite(best), best, np.nan), "k-", lw=1, label="best so far")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective")
    ax.set_title(f"{name}: {ok.sum()} of {len(rows)} feasible", fontsize=9)
    ax.legend(fontsize=8)
    if two:
        (kx, ky) = parameters
        x = np.array([r[kx] for r in rows])
        y = np.array([r[ky] for r in rows])
        sc = axs[0, 1].scatter(x[ok], y[ok], c=J[ok], cmap="viridis", s=25)
        axs[0, 1].plot(x[~ok], y[~ok], "rx", ms=5, label="infeasible")
        axs[0, 1].set_xlabel(kx)
        axs[0, 1].set_ylabel(ky)
        fig.colorbar(sc, ax=axs[0, 1], label="objective")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
