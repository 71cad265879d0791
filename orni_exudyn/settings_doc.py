"""docs/SETTINGS.md: every settings table of the package, generated from the declarations
(``python -m orni_exudyn.settings_doc > docs/SETTINGS.md``; a test checks it is current)."""
from __future__ import annotations
from orni_exudyn.aero.mst import MSTParams
from orni_exudyn.aero.tail import TailParams
from orni_exudyn.fem.design_schema import CALIBRATION_SCHEMA, INTERFACE_SCHEMA, MATERIAL_SCHEMA, SCHEMA, STIFFENER_SCHEMA
from orni_exudyn.fem.exchange import FE_SCHEMA
from orni_exudyn.vehicle.config import FlightConfig
from orni_exudyn.settings import field_settings
from orni_exudyn.trimming.time_marching import TRIM_SETTINGS
from orni_exudyn.trimming.shooting import SHOOTING_SETTINGS
from orni_exudyn.vehicle.parameters import LAUNCH_SETTINGS, VEHICLE_SETTINGS
from orni_exudyn.vehicle.vehicle_file import VEHICLE_FILE_SCHEMA
from orni_exudyn.settings import markdown_table


def settings_tables() -> list[tuple[str, str, dict]]:
    """(title, where it is declared, name -> Setting) of every table."""
    out = [(f"Design file [{sec}]", "design_schema.SCHEMA", t) for sec, t in SCHEMA.items()]
    out += [("Design file [materials.NAME]", "design_schema.MATERIAL_SCHEMA", MATERIAL_SCHEMA),
            ("Design file [[stiffeners]]", "design_schema.STIFFENER_SCHEMA", STIFFENER_SCHEMA),
            ("Design file [[interfaces]]", "design_schema.INTERFACE_SCHEMA", INTERFACE_SCHEMA),
            ("Design file [[calibrations]]", "design_schema.CALIBRATION_SCHEMA",
             CALIBRATION_SCHEMA),
            ("FE export manifest [fe]", "fem.exchange.FE_SCHEMA", FE_SCHEMA),
            ("Vehicle file", "vehicle_file.VEHICLE_FILE_SCHEMA",
             {k: st for k, (st, _t) in VEHICLE_FILE_SCHEMA.items()}),
            ("Vehicle settings (FlightConfig.vehicle)", "vehicle.VEHICLE_SETTINGS",
             VEHICLE_SETTINGS),
            ("Hand launch (FlightConfig.launch)", "vehicle.LAUNCH_SETTINGS", LAUNCH_SETTINGS),
            ("Flight (FlightConfig)", "config.FlightConfig", field_settings(FlightConfig)),
            ("Strip theory (FlightConfig.aero_params)", "aero.mst.MSTParams",
             field_settings(MSTParams)),
            ("Tail (FlightConfig.tail_params)", "aero.tail.TailParams", field_settings(TailParams)),
            ("Time-marching trim (trim options)", "trim.TRIM_SETTINGS", TRIM_SETTINGS),
            ("Shooting trim (options)", "trim_shooting.SHOOTING_SETTINGS", SHOOTING_SETTINGS)]
    return out


def settings_markdown() -> str:
    parts = ["# Settings", "",
             "Generated from the declarations (`python -m orni_exudyn.settings_doc > "
             "docs/SETTINGS.md`; `tests/test_settings.py` checks that it is current). "
             "`required`: the value must be given; an empty default of a file or design "
             "setting means the vehicle's or none.", ""]
    for title, where, table in settings_tables():
        parts += [f"## {title}", "", f"Declared in `orni_exudyn.{where}`.", "",
                  markdown_table(table), ""]
    return "\n".join(parts)


if __name__ == "__main__":
    print(settings_markdown())
