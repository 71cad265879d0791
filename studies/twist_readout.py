"""The strips' elastic twist read two ways, and how each converges with the reduction basis
(docs/MODEL.md, "Reading the twist"): from the two skin nodes P2 (leading edge) and P3 (mid
chord) of each strip's mesh row, as the strip theory reads it (Eq. 5), and as the least-squares
slope of the row's out-of-plane displacement over all its nodes (a section rotation fitted
through the whole chordwise row). FSI on and off, tethered at the fsi-compare condition.

    python studies/twist_readout.py [--frequency 12] [--pitch 3.21] [--speed 10.86]
        [--bases 12+0+12,100+12+30] [--out DIR]

Per basis (a copy of the default main wing with its [reduction] counts replaced, as
studies/mode_convergence.py makes it): per strip the first-harmonic amplitude and phase against
the imposed flapping of both readouts, the most-twisting strip of each, and the P2-P3 readout
checked against the coupling's own recorded twist (theta_k - theta_body). Writes
``DIR/twist_readout.json`` (with the versions) and prints a table.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from orni_exudyn.dynamics.analysis import amplitude, phase_deg
from orni_exudyn.fem.elastic_axis import strip_rows
from orni_exudyn.multibody.tunnel import fsi_compare
from orni_exudyn.versions import versions

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mode_convergence import design_copy, parse_basis  # noqa: E402


def twist_series(m, r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, twist from P2-P3, twist from the row fit), rad, (steps, strips), of the left wing
    in its own frame: the elastic out-of-plane displacement w of the row's nodes from the
    modal coordinates; nose up positive (the leading edge up against the trailing edge)."""
    rw = m.main
    sr = strip_rows(rw.mesh, rw.design, None)
    X = np.asarray(rw.mesh.nodes, float)
    psi = np.asarray(rw.translational_modes(), float).reshape(len(X), 3, -1)[:, 2, :]
    q = np.column_stack([r[f"q_left_{j + 1}"] for j in range(rw.n_modes)])
    w = q @ psi.T                                          # (steps, nodes)
    p23, fit = [], []
    for row, p2, p3 in zip(sr["rows"], sr["p2"], sr["p3"]):
        row = np.asarray(row, int)
        x = X[row, 0]
        p23.append((w[:, p2] - w[:, p3]) / (X[p2, 0] - X[p3, 0]))
        xc = x - x.mean()
        fit.append((w[:, row] - w[:, row].mean(1, keepdims=True)) @ xc / (xc @ xc))
    return r.t, np.column_stack(p23), np.column_stack(fit)


def readouts(frequency_hz, pitch_deg, speed_mps, wing) -> dict:
    res, runs, _ = fsi_compare(frequency_hz, pitch_deg, speed_mps, main_design=wing)
    out = {"fsi_compare": {k: res[k] for k in ("max_twist_strip", "twist_phase_deg_fsi_on",
                                               "twist_phase_deg_fsi_off",
                                               "twist_amplitude_deg_fsi_on",
                                               "twist_amplitude_deg_fsi_off")}}
    for key in ("on", "off"):
        m, r = runs[key]
        t, p23, fit = twist_series(m, r)
        w = r.window_last_cycles(10)
        ref = r["kappa_cmd_deg"][w]
        side = {}
        for name, tw in (("p2_p3", p23), ("row_fit", fit)):
            deg = np.degrees(tw[w])
            amp = [float(amplitude(t[w], deg[:, k], frequency_hz)) for k in range(deg.shape[1])]
            ph = [float(phase_deg(t[w], deg[:, k], ref, frequency_hz))
                  for k in range(deg.shape[1])]
            side[name] = {"amplitude_deg": amp, "phase_deg": ph,
                          "max_strip": int(np.argmax(amp)) + 1}
        # the P2-P3 readout against the coupling's own (theta_k - theta_body, global positions)
        rec = np.degrees(np.asarray(m.aero.strip_twist_left))
        tr = np.asarray(m.aero.records["t"])
        k = res["max_twist_strip"] - 1
        own = np.interp(t[w], tr, rec[:, k])
        side["p2_p3_vs_coupling_max_abs_deg"] = float(np.abs(np.degrees(p23[w, k]) - own).max())
        side["coupling_amplitude_deg"] = float(amplitude(t[w], own, frequency_hz))
        out[key] = side
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frequency", type=float, default=12.0)
    ap.add_argument("--pitch", type=float, default=3.21)
    ap.add_argument("--speed", type=float, default=10.86,
                    help="inflow, m/s (default: the default vehicle's 12 Hz orbit speed)")
    ap.add_argument("--bases", default="12+0+12,100+12+30")
    ap.add_argument("--out", default="results/studies/twist_readout")
    a = ap.parse_args()
    try:
        bases = [parse_basis(b) for b in a.bases.split(",") if b.strip()]
    except ValueError as e:
        print(f"twist_readout: --bases: {e}", file=sys.stderr)
        return 2
    out = Path(a.out)
    (out / "designs").mkdir(parents=True, exist_ok=True)
    rows = {}
    for b in bases:
        wing = str(design_copy("main_wing", b, out / "designs"))
        rows["+".join(map(str, b))] = readouts(a.frequency, a.pitch, a.speed, wing)
        (out / "twist_readout.json").write_text(json.dumps(
            {"condition": [a.frequency, a.pitch, a.speed], "bases": rows,
             "versions": versions()}, indent=1))
    print("| basis | readout | FSI | most-twisting strip | its amplitude [°] | its phase [°] "
          "| strip 19: amplitude / phase |")
    print("|---|---|---|---|---|---|---|")
    for bname, row in rows.items():
        for name in ("p2_p3", "row_fit"):
            for key in ("on", "off"):
                s = row[key][name]
                k = s["max_strip"] - 1
                print(f"| {bname} | {name} | {key} | {s['max_strip']} | "
                      f"{s['amplitude_deg'][k]:.2f} | {s['phase_deg'][k]:+.1f} | "
                      f"{s['amplitude_deg'][18]:.2f} / {s['phase_deg'][18]:+.1f} |")
    for bname, row in rows.items():
        print(f"{bname}: P2-P3 readout vs the coupling's twist, largest difference "
              f"{row['on']['p2_p3_vs_coupling_max_abs_deg']:.3f}° (FSI on), "
              f"{row['off']['p2_p3_vs_coupling_max_abs_deg']:.3f}° (off)")
    print(f"wrote {out / 'twist_readout.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
