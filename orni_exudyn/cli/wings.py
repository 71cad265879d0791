"""The wing and vehicle commands: modes (FE model and Craig-Bampton modes), designs, export
(an FE tool's files) and vehicle (show or write a vehicle file)."""
from __future__ import annotations

import json
from pathlib import Path

from orni_exudyn.cli.common import add_set_option, positive_int
from orni_exudyn.errors import InputError


def add(sub) -> dict:
    """The commands' parsers; returns {command: (handler, {API argument: CLI option})}."""
    m = sub.add_parser("modes", help="FE model + Craig-Bampton modes of a wing design")
    m.add_argument("design", help="built-in design name (main_wing, tail_wing), a .toml path "
                   "or an FE-export folder (orni-exudyn export)")
    m.add_argument("--modes", type=positive_int, default=None,
                   help="number of fixed-interface normal modes (default: the design's)")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    m.add_argument("--plot", metavar="DIR", help="write mesh and mode-shape PNGs to DIR")
    m.add_argument("--no-cache", action="store_true", help="do not read or write the cache")
    sub.add_parser("designs", help="list the built-in designs")
    ve = sub.add_parser("vehicle", help="vehicle files: `vehicle show [FILE]` prints the resolved "
                        "vehicle, `vehicle new FILE` writes the default one to edit")
    ve.add_argument("action", choices=("show", "new"), help="show | new")
    ve.add_argument("file", nargs="?", default=None,
                    help="vehicle file (show: default fem_models/default.vehicle.toml)")
    ve.add_argument("--json", action="store_true", help="show: print one JSON object")
    add_set_option(ve)
    ex = sub.add_parser("export", help="write a design's FE model as an FE tool's export "
                        "(Matrix Market matrices, node table, sets; fem/exchange.py)")
    ex.add_argument("design", help="built-in design name or a design .toml path")
    ex.add_argument("--format", choices=("matrix-market",), default="matrix-market",
                    help="export format")
    ex.add_argument("--out", metavar="DIR", required=True,
                    help="folder for wing.toml, stiffness.mtx, mass.mtx, nodes.csv, "
                    "shells.csv, beams.csv")
    return {"modes": (modes_command, {}), "designs": (designs, {}), "export": (export, {}),
            "vehicle": (vehicle, {})}


def modes_command(args) -> int:
    """`modes DESIGN`: the summary as text or JSON."""
    s = modes(args.design, args.modes, args.plot, not args.no_cache)
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        print_modes_text(s)
    return 0


def designs(args) -> int:
    """`designs`: the built-in design names."""
    from orni_exudyn.fem.design import builtin_designs

    print("\n".join(builtin_designs()))
    return 0


def export(args) -> int:
    """`export DESIGN --out DIR`: the design as Matrix Market matrices and tables."""
    from orni_exudyn.fem.design import load_design
    from orni_exudyn.fem.exchange import export_matrix_market

    design = load_design(args.design)
    if design.fe:
        raise InputError("is already an FE export", "design")
    path = export_matrix_market(design, args.out)
    print(f"wrote {path} and its matrices and tables (fly it with "
          f"--main-wing/--tail-wing {path.parent}, or `orni-exudyn modes "
          f"{path.parent}`)")
    return 0


def vehicle(args) -> int:
    from orni_exudyn.vehicle.vehicle_file import load_vehicle, write_vehicle_file

    if args.action == "new":
        if args.settings:
            raise InputError("applies to `vehicle show`", "--set")
        if args.file is None:
            raise InputError("give the file to write, e.g. my.vehicle.toml", "file")
        p = Path(args.file)
        if p.exists():
            raise InputError(f"{str(p)!r} exists (not overwritten)", "file")
        if not p.name.endswith(".toml"):
            raise InputError("a vehicle file ends in .toml (e.g. my.vehicle.toml)", "file")
        try:
            write_vehicle_file(p, p.name.split(".")[0], "copy of the default vehicle")
        except OSError as e:
            raise InputError(f"cannot write {str(p)!r}: {e.strerror or e}", "file") from None
        print(f"wrote {p}: the default vehicle, every key with its unit; fly it with "
              f"--vehicle {p}")
        return 0
    veh = load_vehicle(args.file, args.settings)
    res = veh.resolved()
    res["source"] = veh.source
    res["content_hash"] = veh.content_hash()
    if veh.overrides:   # --set: the settings over the file's
        res["settings"] = veh.overrides
    if args.json:
        print(json.dumps(res, indent=1))
        return 0
    print(f"vehicle {veh.name} ({veh.source}), content hash {res['content_hash'][:16]}")
    if veh.overrides:
        print("  --set over the file: " + ", ".join(f"{k}={json.dumps(v)}"
                                                  for k, v in veh.overrides.items()))
    from orni_exudyn.vehicle.vehicle_file import VEHICLE_FILE_SCHEMA

    for sec, table in res.items():
        if not isinstance(table, dict) or sec == "settings":
            continue
        print(f"  [{sec}]")
        for k, v in table.items():
            unit = VEHICLE_FILE_SCHEMA[f"{sec}.{k}"][0].unit
            print(f"    {k:22s} {json.dumps(v):>24s}  {'' if unit == '-' else unit}")
    return 0


def modes(design, n_modes, plot_dir, use_cache):
    from orni_exudyn.multibody.wingmodel import reduce_wing

    rw = reduce_wing(design, n_modes=n_modes, use_cache=use_cache)
    out = rw.summary()
    if plot_dir:
        from orni_exudyn.io.plots import plot_mesh, plot_modes

        d = Path(plot_dir)
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InputError(f"cannot create {d}: {e}", "--plot") from None
        from orni_exudyn.multibody.wingmodel import safe_file_name

        # a design file is named by its file (a copy of main_wing.toml keeps the name inside)
        src = Path(str(design))
        stem = safe_file_name(src.stem if src.suffix == ".toml" or src.is_dir()
                              else rw.design.name)
        label = rw.design.name if stem == rw.design.name else f"{stem} (design '{rw.design.name}')"
        out["figures"] = [str(plot_mesh(rw, d / f"{stem}_mesh.png", label=label)),
                          str(plot_modes(rw, d / f"{stem}_modes.png", label=label))]
    return out


def print_modes_text(s: dict) -> None:
    print(f"design {s['design']} ({s['source']})")
    print(f"  mass {s['mass_kg'] * 1e3:.4f} g, centre of mass "
          f"({', '.join(f'{c:.5f}' for c in s['center_of_mass_m'])}) m")
    print(f"  {s['n_nodes']} nodes, {s['n_shell_elements']} shells + {s['n_beam_elements']} beams"
          f" = {s['n_elements']} elements, {s['n_dof']} DOF")
    extra = (f" + {s['n_static_shapes']} static-correction shapes (Ritz values)"
             if s.get("n_static_shapes") else "")
    print(f"  {s['n_normal_modes']} fixed-interface normal modes{extra} (first bending: mode "
          f"{s['first_bending_mode']}):")
    for i, (f, k) in enumerate(zip(s["frequencies_hz"], s["mode_kinds"]), 1):
        print(f"    {i:3d} {f:10.3f} Hz  {k}")
    if s.get("elastic_axis_x_over_c"):
        fmt = lambda v: "  -  " if v is None else f"{v:5.3f}"  # noqa: E731
        print("  elastic axis x/c per strip (root -> tip; 0 = LE, 1 = TE):")
        for lab, key in (("zero aero twist", "elastic_axis_x_over_c"),
                         ("tip-torque zero line", "elastic_axis_tip_torque_x_over_c"),
                         ("EA stiffeners", "ea_stiffener_x_over_c")):
            print(f"    {lab:21s} " + " ".join(fmt(v) for v in s[key]))
    for f in s.get("figures", []):
        print(f"  wrote {f}")
