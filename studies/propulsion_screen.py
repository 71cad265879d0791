"""The levers for a wing that propels, screened at 12 Hz: the trend criterion (N, D and their
terms at the lever's own orbit), the FSI on/off phases and the wings' own propulsion, and the
tethered wing thrust at 0 deg against speed (docs/MODEL.md, "Propulsion: the wings' own thrust
and the trend screen").

    python studies/propulsion_screen.py [--levers default,skin45,...] [--no-screen]
        [--out DIR] [--workers 2]

A lever is a set of design settings by key (fem/design_settings.py; the wing re-closed to
Table 2's 3.84 g by the leading-edge line mass) and of vehicle settings (``--set`` keys).
Rows are saved as they finish (``DIR/points.json``, keyed by the lever, the package's source
hash and the lever's design hash; a rerun reuses them), the table at the end
(``DIR/propulsion_screen.md``, ``.json`` with the versions).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import orni_exudyn as o
from orni_exudyn.fem.design import write_design
from orni_exudyn.fem.design_settings import close_mass, with_design_settings
from orni_exudyn.multibody.tunnel import fsi_compare, tethered, tethered_summary
from orni_exudyn.versions import source_hash, versions

WING_MASS_KG = 3.84e-3          # Table 2: one main wing
CLOSURE_ON = ["LE*"]            # the hardware line mass on the leading edge
FSI = (12.0, 3.21, 11.7)        # f [Hz], pitch [deg], inflow [m/s] of the FSI comparison
TETHER_SPEEDS = (4.0, 8.0, 14.0)
SUCTION = {"mst.eta_s": 0.98, "mst.ds_suction": False}
#: DeLaurier's efficiency fading with the leading-edge angle (mst.SUCTION_FADE_FLAT_PLATE)
FADE = {"mst.eta_s": 0.98, "mst.suction_fade": 0.2356}
#: the fade with the tail seeing its elastic incidence, J1 x calibrated to the 12 Hz pitch
FADE_TAIL = {**FADE, "tail_aero.elastic_flow": True, "geometry.J1": [0.015, 0.0, 0.015]}

#: name: (design settings, vehicle settings)
LEVERS = {
    "default": ({}, {}),
    "suction_J1x0.01": ({}, {**SUCTION, "geometry.J1": [0.01, 0.0, 0.015]}),
    "suction_J1x0.006": ({}, {**SUCTION, "geometry.J1": [0.006, 0.0, 0.015]}),
    "suction_every_regime": ({}, {"mst.eta_s": 0.98}),
    "suction_fade": ({}, FADE),
    "suction_fade_J1x0.006": ({}, {**FADE, "geometry.J1": [0.006, 0.0, 0.015]}),
    "tail_elastic": ({}, {"tail_aero.elastic_flow": True}),
    "fade_tail_J1x0.015": ({}, FADE_TAIL),
    "fade_tail_J1x0.015_cdcf1.2": ({}, {**FADE_TAIL, "mst.cd_cf": 1.2}),
    "fade_tail_J1x0.015_skin45": ({"skin.nonstructural_mass": 0.025}, FADE_TAIL),
    "flat_cs_ea4": ({"stiffeners.CS*.thickness": 0.4e-3, "stiffeners.CS*.width": 3e-3,
                     "stiffeners.EA*.thickness": 4e-3}, {}),
    "flat_cs_ea4_suction_J1x0.01": ({"stiffeners.CS*.thickness": 0.4e-3,
                                     "stiffeners.CS*.width": 3e-3,
                                     "stiffeners.EA*.thickness": 4e-3},
                                    {**SUCTION, "geometry.J1": [0.01, 0.0, 0.015]}),
    "skin35": ({"skin.nonstructural_mass": 0.015}, {}),
    "skin45": ({"skin.nonstructural_mass": 0.025}, {}),
    "skin55": ({"skin.nonstructural_mass": 0.035}, {}),
    "skin45_suction": ({"skin.nonstructural_mass": 0.025}, SUCTION),
    "skin45_suction_every_regime": ({"skin.nonstructural_mass": 0.025}, {"mst.eta_s": 0.98}),
    "fuselage_drag_3e-4": ({}, {"fuselage.drag_area": 3e-4}),
    # the last screen (docs/MODEL.md, "The body's pitch inertia"): each lever from the
    # previous default, whose fuselage box was 0.22 m (pitch inertia 2.99e-4 kg m^2; the
    # default's 0.155 m box, 1.53e-4, is the calibration that screen chose)
    "box_0.22": ({}, {"fuselage.length": 0.22}),
    "box_0.311": ({}, {"fuselage.length": 0.311}),
    "friction_laminar_box_0.22": ({}, {"mst.friction": "laminar", "fuselage.length": 0.22}),
    "ds_factor1.5_box_0.22": ({}, {"mst.ds_factor": 1.5, "fuselage.length": 0.22}),
    "ds_ratio3_box_0.22": ({}, {"mst.ds_ratio": 3.0, "fuselage.length": 0.22}),
}
#: levers whose EA1-2 (and the J2 interface at its root) move forward to 0.7 of their x
FORWARD_EA = {"skin45_ea_forward": {"skin.nonstructural_mass": 0.025}}


def _fe_mass(d) -> float:
    fe = o.build_fe_model(d)
    return o.mass_properties(fe.M, fe.nodes)["mass"]


def lever_design(name: str, folder: Path) -> Path:
    """The lever's main wing as a design file (settings applied, mass re-closed)."""
    base = o.load_design(o.load_vehicle().main_wing)
    if name in FORWARD_EA:
        keys = dict(FORWARD_EA[name])
        for s in base.stiffeners:
            if s["name"].startswith("EA"):
                keys[f"stiffeners.{s['name']}.points"] = [[0.7 * x, y] for x, y in s["points"]]
        for i in base.interfaces:
            if i["name"] == "J2":
                keys["interfaces.J2.point"] = [0.7 * i["point"][0], i["point"][1]]
    else:
        keys = LEVERS[name][0]
    d = close_mass(with_design_settings(base, keys, name=f"main_wing_{name}"), WING_MASS_KG,
                   CLOSURE_ON, _fe_mass)
    return write_design(d, folder / f"main_wing_{name}.toml",
                        f"propulsion_screen lever {name}: {json.dumps(keys)}")


def point(name: str, folder: Path, workers: int, screen: bool) -> dict:
    wing = str(lever_design(name, folder))
    settings = {} if name in FORWARD_EA else LEVERS[name][1]
    kw = {"main_design": wing, **({"vehicle_settings": settings} if settings else {})}
    row = {"lever": name, "design_settings": FORWARD_EA.get(name) or LEVERS[name][0],
           "vehicle_settings": settings, "design_hash": o.load_design(wing).content_hash()}
    res, _, _ = fsi_compare(*FSI, **kw)
    row["fsi"] = {k: v for k, v in res.items() if not isinstance(v, (dict, list))}
    row["propulsion"] = res["propulsion"]
    row["tethered_0deg_wing_thrust_N"] = {
        f"{U:g}": tethered_summary(*tethered(FSI[0], U, 0.0, **kw))["mean_wing_thrust_N"]
        for U in TETHER_SPEEDS}
    if screen:
        s = o.screen(FSI[0], neighbour_hz=None, workers=workers, main_wing=wing,
                     settings=settings or None)
        row["screen"] = {k: s.get(k) for k in ("orbit", "N", "D", "dU_df", "passes",
                                               "N_terms", "D_terms", "reason")}
    return row


def table(rows: list[dict]) -> str:
    out = ["| lever | orbit U / θ / δe | N | D | wings d/dU | wings via θ | twist on / off [°] "
           "| wing X on / rigid [N] | X/P on / rigid [N/W] | tethered X at 4 / 8 / 14 m/s [N] |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        s, f, p = r.get("screen") or {}, r["fsi"], r["propulsion"]
        ob = s.get("orbit") or {}
        orbit = (f"{ob['U']:.2f} / {ob['theta']:.2f} / {ob['delta']:.2f}"
                 if ob.get("converged") else ("no orbit" if s else ""))
        num = lambda x: "" if x is None else f"{x:+.4f}"  # noqa: E731
        dt = s.get("D_terms") or {}
        t = r["tethered_0deg_wing_thrust_N"]
        out.append(" | ".join([
            f"| {r['lever']}", orbit, num(s.get("N")), num(s.get("D")),
            num(dt.get("wings d/dU")), num(dt.get("wings via theta")),
            f"{f['twist_phase_deg_fsi_on']:.0f} / {f['twist_phase_deg_fsi_off']:.0f}",
            f"{p['wing_thrust_N']:+.3f} / {p['rigid_wing_thrust_N']:+.3f}",
            f"{p['thrust_to_power_N_per_W']:+.4f} / {p['rigid_thrust_to_power_N_per_W']:+.4f}",
            " / ".join(f"{v:+.3f}" for v in t.values())]) + " |")
    return "\n".join(out) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    names = list(LEVERS) + list(FORWARD_EA)
    ap.add_argument("--levers", default=",".join(names), help=f"of {', '.join(names)}")
    ap.add_argument("--no-screen", action="store_true", help="skip the trims and N, D")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/studies/propulsion_screen")
    a = ap.parse_args()
    levers = [x.strip() for x in a.levers.split(",") if x.strip()]
    bad = [x for x in levers if x not in names]
    if bad or not levers:
        print(f"propulsion_screen: --levers: unknown {', '.join(bad) or '(none given)'} "
              f"(known: {', '.join(names)})", file=sys.stderr)
        return 2
    out = Path(a.out)
    (out / "designs").mkdir(parents=True, exist_ok=True)
    done_p = out / "points.json"
    done = json.loads(done_p.read_text()) if done_p.exists() else {}
    rows = []
    for name in levers:
        key = f"{name}|{int(not a.no_screen)}|{source_hash()[:16]}"
        if key not in done:
            done[key] = point(name, out / "designs", a.workers, not a.no_screen)
            done_p.write_text(json.dumps(done, indent=1))   # progress kept as it goes
        rows.append(done[key])
    md = table(rows)
    (out / "propulsion_screen.md").write_text(md)
    (out / "propulsion_screen.json").write_text(json.dumps(
        {"rows": rows, "fsi_condition": FSI, "tether_speeds": TETHER_SPEEDS,
         "wing_mass_kg": WING_MASS_KG, "versions": versions()}, indent=1))
    print(md)
    print(f"wrote {out / 'propulsion_screen.md'} and {out / 'propulsion_screen.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
