"""Figures: wing mesh and mode shapes (matplotlib, Agg backend, PNG files)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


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


def plot_mesh(model, path: Path) -> Path:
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
    ax.set_aspect("equal")
    ax.set_xlabel("y_W [m] (spanwise)")
    ax.set_ylabel("x_W [m] (forward)")
    ax.set_title(f"{design.name}: {mesh.n_nodes} nodes, {len(mesh.triangles)} shells, "
                 f"{len(mesh.beams)} beams")
    ax.legend(loc="best", fontsize=8, ncol=2)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_modes(reduced, path: Path, n: int = 6) -> Path:
    """Out-of-plane displacement (colour) of the first n fixed-interface modes, each scaled to
    unit maximum translation, with the stiffeners drawn on top."""
    plt = _plt()
    mesh, design = reduced.mesh, reduced.design
    X = mesh.nodes
    n = min(n, reduced.n_modes)
    cols = 3
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    f = reduced.frequencies_hz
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
        ax.set_title(f"mode {j + 1}: {f[j]:.2f} Hz", fontsize=10)
        ax.set_xticks([]); ax.set_yticks([])
    fig.colorbar(tc, ax=axes.ravel().tolist(), shrink=0.7, label="u_z / max|u|")
    fig.suptitle(f"{design.name}: fixed-interface normal modes (planform view, x_W up)")
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_flight(result, path: Path) -> Path:
    """Fig. 7-style time histories: imposed wing motion, tail-tip response, pitch, forward
    speed, vertical speed, altitude."""
    plt = _plt()
    t = result.t
    panels = [("kappa_cmd_deg", "imposed κ [deg]"), ("tail_tip_dz_m", "tail-tip elastic dz [m]"),
              ("pitch_deg", "pitch θ [deg]"), ("vx_mps", "forward speed [m/s]"),
              ("vz_mps", "vertical speed [m/s]"), ("z_m", "altitude [m]")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 11), sharex=True)
    for ax, (k, lab) in zip(axes, panels):
        ax.plot(t, result[k], lw=0.8)
        ax.set_ylabel(lab, fontsize=9)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    st = result.status
    fig.suptitle(f"f = {result.frequency_hz:g} Hz, dof = {result.config['dof']}"
                 + ("" if st["ok"] else f"  (stopped: {st['reason']})"), fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
