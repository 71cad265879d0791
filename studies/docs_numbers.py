"""The numbers the user pages quote, regenerated from the runs that make them.

    python studies/docs_numbers.py [--out results/studies/docs_numbers] [--check]
                                   [--from NUMBERS_JSON] [--design-swap DESIGN_SWAP_JSON]

A quoted number is written in README.md, docs/USER_GUIDE.md, docs/PAPER_COMPARISON.md and
docs/MODEL.md between markers, ``<!--n:KEY-->8.28<!--/n-->`` (invisible on the rendered page);
KEY names an entry of :data:`NUMBERS`: the run (:data:`RUNS`), the value in its result and the
format. This script makes the runs (about 2 min on 2 cores), writes numbers.json (the runs'
values, with the versions that made them) into ``--out``, and rewrites every marked number.

``--check``: rewrite nothing; list the marked numbers that differ from the runs and exit 1 if
any does. ``--from``: the values of an earlier numbers.json instead of running.
``--design-swap``: the design_swap.json of ``python studies/design_swap.py`` (3 min), for the
USER_GUIDE's design-swap table (its numbers keep their text when not given).
``--sweep``: the sweep.json of ``orni-exudyn sweep --frequencies 6.5:16:0.5 --workers 2 --out
DIR`` (``python benchmarks/bench_sweep.py --out DIR`` writes the same, 2 min), for the table of
every frequency between ``<!--table:sweep-->`` and ``<!--/table-->`` (kept when not given; its
12 Hz row quotes the trim run's numbers, as every page does).

tests/test_docs.py checks, without running, that every marker names a known number and that
the 12 Hz orbit's markers print the pinned trim of tests/reference_values.py.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the pages whose quoted numbers are generated
PAGES = ("README.md", "docs/USER_GUIDE.md", "docs/PAPER_COMPARISON.md", "docs/MODEL.md")
MARK = re.compile(r"<!--n:([\w.-]+)-->(.*?)<!--/n-->")
TABLE = re.compile(r"(<!--table:sweep-->\n)(.*?)(<!--/table-->)", re.S)

#: the runs, each one call of the public API: name -> (function, args, kwargs)
RUNS = {
    "trim12": ("trim", (12.0,), {}),
    "fsi12": ("fsi_compare", (), {}),
    "tethered12_6": ("tethered", (12.0, 6.0, 3.21), {}),
    "tethered12_6_thick_le1": ("tethered", (12.0, 6.0, 3.21), {"main_wing": "@thick_le1"}),
}

#: KEY -> (run, path of the value in its result (dots), format, the pinned reference of
#: tests/reference_values.py it must print, or None)
NUMBERS = {
    "trim12.delta_e": ("trim12", "tail_angle_deg", "{:.2f}", "trim_12Hz_tail_angle_deg"),
    "trim12.speed": ("trim12", "mean_speed_mps", "{:.2f}", "trim_12Hz_mean_speed_mps"),
    "trim12.pitch": ("trim12", "mean_pitch_deg", "{:.2f}", "trim_12Hz_mean_pitch_deg"),
    "trim12.delta_e3": ("trim12", "tail_angle_deg", "{:.3f}", None),
    "trim12.speed3": ("trim12", "mean_speed_mps", "{:.3f}", None),
    "trim12.pitch3": ("trim12", "mean_pitch_deg", "{:.3f}", None),
    "trim12.mu": ("trim12", "max_floquet_modulus", "{:.3f}", None),
    "trim12.p2p_pitch": ("trim12", "p2p_pitch_deg", "{:.2f}", None),
    "trim12.power": ("trim12", "mean_flapping_power_W", "{:.1f}", None),
    "fsi12.speed": ("fsi12", "speed_mps", "{:.2f}", None),
    "fsi12.wing_thrust": ("fsi12", "propulsion.wing_thrust_N", "{:+.3f}", None),
    "fsi12.rigid_thrust": ("fsi12", "propulsion.rigid_wing_thrust_N", "{:+.3f}", None),
    "fsi12.ttp": ("fsi12", "propulsion.thrust_to_power_N_per_W", "{:+.5f}", None),
    "fsi12.rigid_ttp": ("fsi12", "propulsion.rigid_thrust_to_power_N_per_W", "{:+.5f}", None),
    "fsi12.bending_on": ("fsi12", "bending_phase_deg_fsi_on", "{:.0f}", None),
    "fsi12.bending_off": ("fsi12", "bending_phase_deg_fsi_off", "{:.0f}", None),
    "fsi12.twist_on": ("fsi12", "twist_phase_deg_fsi_on", "{:.0f}", None),
    "fsi12.twist_off": ("fsi12", "twist_phase_deg_fsi_off", "{:.0f}", None),
    "fsi12.max_twist_strip": ("fsi12", "max_twist_strip", "{:d}", None),
    "tethered12_6.tip_p2p_mm": ("tethered12_6", "p2p_tip_P1_dz_m", "mm:{:.1f}", None),
    "tethered12_6_thick_le1.tip_p2p_mm": ("tethered12_6_thick_le1", "p2p_tip_P1_dz_m",
                                          "mm:{:.1f}", None),
}
#: the design-swap table's columns (design_swap.json rows), KEY swap.VARIANT.COLUMN
SWAP_COLUMNS = {"mass_g": "{:.2f}", "f1_hz": "{:.1f}", "first_bending_hz": "{:.1f}",
                "tail_angle_deg": "{:.2f}", "mean_speed_mps": "{:.2f}",
                "mean_pitch_deg": "{:.2f}", "mean_flapping_power_W": "{:.2f}",
                "phugoid_modulus": "{:.3f}"}


def thick_le1_design(folder: Path) -> str:
    """The USER_GUIDE's example design: the default main wing with a 3 mm LE1 rod."""
    from orni_exudyn.fem.design import design_dir

    src = (design_dir() / "main_wing.toml").read_text()
    i = src.index('name = "LE1"')
    j = src.index("[[stiffeners]]", i)
    text = src[:i] + src[i:j].replace("thickness = 2.0e-3", "thickness = 3.0e-3") + src[j:]
    p = folder / "thick_le1.toml"
    p.write_text(text.replace('name = "main_wing"', 'name = "thick_le1"', 1))
    return str(p)


def run_all(out: Path) -> dict:
    """Every run of :data:`RUNS`: name -> its result (JSON-ready)."""
    import orni_exudyn as o

    values = {}
    for name, (fn, args, kw) in RUNS.items():
        kw = {k: (thick_le1_design(out) if v == "@thick_le1" else v) for k, v in kw.items()}
        print(f"docs_numbers: {name}: {fn}{args} ...", file=sys.stderr, flush=True)
        r = json.loads(json.dumps(getattr(o, fn)(*args, **kw), default=float))
        if fn == "trim":   # the largest Floquet modulus, as the docs quote it
            r["max_floquet_modulus"] = max((m["modulus"] for m in r.get("floquet_modes", [])),
                                           default=None)
        values[name] = r
    return values


def lookup(values: dict, key: str):
    """The formatted text of number ``key`` from the runs' ``values`` (None: not there)."""
    if key.startswith("swap."):
        _, variant, col = key.split(".", 2)
        row = values.get("design_swap", {}).get(variant)
        return None if row is None or row.get(col) is None else SWAP_COLUMNS[col].format(row[col])
    run, path, fmt, _ = NUMBERS[key]
    v = values.get(run)
    for part in path.split("."):
        if not isinstance(v, dict) or part not in v:
            return None
        v = v[part]
    if fmt.startswith("mm:"):
        return fmt[3:].format(1e3 * v)
    return fmt.format(v)


def known(key: str) -> bool:
    if key.startswith("swap."):
        parts = key.split(".")
        return len(parts) == 3 and parts[2] in SWAP_COLUMNS
    return key in NUMBERS


def markers(text: str) -> list[tuple[str, str]]:
    """(KEY, the text between the markers) of a page, in order."""
    return MARK.findall(text)


def rewrite(text: str, values: dict) -> tuple[str, list]:
    """The page with every marked number from ``values``, and the changes (key, old, new)."""
    changes = []

    def sub(m):
        new = lookup(values, m.group(1))
        if new is None or new == m.group(2):
            return m.group(0)
        changes.append((m.group(1), m.group(2), new))
        return f"<!--n:{m.group(1)}-->{new}<!--/n-->"
    return MARK.sub(sub, text), changes


def _sweep_row(p: dict) -> str:
    f = f"{p['frequency_hz']:g}"
    if not p.get("converged"):
        kind = (p.get("classification") or {}).get("kind", "not classified")
        return (f"| {f} | no ({kind}): {p.get('reason', '')} (last iterate "
                f"{p.get('mean_speed_mps', float('nan')):.2f} m/s, "
                f"{p.get('mean_pitch_deg', float('nan')):.2f}°) | | | | | | | | | |")
    mods = [m["modulus"] for m in p.get("floquet_modes") or []]
    mu = f"{max(mods):.3f}" if mods else ""
    verdict = {True: "stable", False: "unstable"}.get(p.get("stable"), "")
    said = str(p.get("stability_verdict") or "")
    if said.startswith("neutral"):   # |mu| - 1 within the estimate's resolution: not a verdict
        res = re.search(r"\+-\s*([0-9.]+)", said)
        verdict = f"neutral (± {float(res.group(1)):.2f})" if res else "neutral"
    if p.get("period_cycles", 1) == 2:
        verdict += " (period 2)"
    if abs(p["frequency_hz"] - 12.0) < 1e-9:   # the pages quote the trim run's 12 Hz orbit
        cells = ["<!--n:trim12.delta_e-->{:.2f}<!--/n-->".format(p["tail_angle_deg"]),
                 "<!--n:trim12.speed-->{:.2f}<!--/n-->".format(p["mean_speed_mps"]),
                 "<!--n:trim12.pitch-->{:.2f}<!--/n-->".format(p["mean_pitch_deg"]),
                 "<!--n:trim12.p2p_pitch-->{:.2f}<!--/n-->".format(p["p2p_pitch_deg"])]
    else:
        cells = [f"{p['tail_angle_deg']:.2f}", f"{p['mean_speed_mps']:.2f}",
                 f"{p['mean_pitch_deg']:.2f}", f"{p['p2p_pitch_deg']:.2f}"]
    return (f"| {f} | yes | " + " | ".join(cells) + f" | {1e3 * p['p2p_tail_tip_m']:.0f} | "
            f"{p['p2p_tail_angle_deg']:.1f} | {p['mean_flapping_power_W']:.1f} | {mu} | "
            f"{verdict} |")


def sweep_table(points: list) -> str:
    """The Markdown table of every frequency of a sweep.json (one row per point)."""
    head = ("| f (Hz) | orbit | δe (°) | U (m/s) | θ mean (°) | θ p2p (°) | tail tip p2p (mm) "
            "| tail angle p2p (°) | power (W) | largest \\|μ\\| | verdict |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n")
    pts = sorted(points, key=lambda p: p["frequency_hz"])
    return head + "".join(_sweep_row(p) + "\n" for p in pts)


def rewrite_table(text: str, points: list) -> tuple[str, bool]:
    """The page with its sweep table from ``points`` (and whether it changed)."""
    m = TABLE.search(text)
    if not m:
        return text, False
    new = sweep_table(points)
    return text[:m.start(2)] + new + text[m.end(2):], new != m.group(2)


def design_swap_rows(path: Path) -> dict:
    """variant -> row of a design_swap.json."""
    d = json.loads(Path(path).read_text())
    rows = d["rows"] if isinstance(d, dict) else d
    return {r["variant"]: r for r in rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/studies/docs_numbers")
    ap.add_argument("--check", action="store_true", help="rewrite nothing; exit 1 on a difference")
    ap.add_argument("--from", dest="source", help="numbers.json of an earlier run")
    ap.add_argument("--design-swap", help="design_swap.json of studies/design_swap.py")
    ap.add_argument("--sweep", help="sweep.json of orni-exudyn sweep --out DIR")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.source:
        values = json.loads(Path(a.source).read_text())["values"]
    else:
        from orni_exudyn.versions import versions

        values = run_all(out)
        (out / "numbers.json").write_text(json.dumps({"values": values, "runs": {
            k: [f, list(ar), kw] for k, (f, ar, kw) in RUNS.items()}, "versions": versions()},
            indent=1))
    if a.design_swap:
        values["design_swap"] = design_swap_rows(Path(a.design_swap))
    unknown = [f"{p}: {k}" for p in PAGES for k, _ in markers((ROOT / p).read_text())
               if not known(k)]
    if unknown:
        print("docs_numbers: unknown marker keys: " + ", ".join(unknown), file=sys.stderr)
        return 2
    differ = 0
    points = json.loads(Path(a.sweep).read_text()) if a.sweep else None
    for p in PAGES:
        text = (ROOT / p).read_text()
        if points is not None:
            text, changed = rewrite_table(text, points)
            if changed:
                print(f"{p}: the sweep table")
                differ += 1
                if not a.check:
                    (ROOT / p).write_text(text)
        new, changes = rewrite(text, values)
        for k, old, v in changes:
            print(f"{p}: {k}: {old} -> {v}")
        differ += len(changes)
        if changes and not a.check:
            (ROOT / p).write_text(new)
    n = sum(len(markers((ROOT / p).read_text())) for p in PAGES)
    print(f"docs_numbers: {n} marked numbers, {differ} "
          f"{'differ' if a.check else 'rewritten'}", file=sys.stderr)
    return 1 if a.check and differ else 0


if __name__ == "__main__":
    sys.exit(main())
