"""Wing designs by name or path: the shipped designs in ``fem_models/``, a design TOML file
(schema and validation: ``design_schema.py``) or an FE tool's export (``fem/exchange.py``).

Coordinates are in the *wing reference frame* (AXES.md). Everything of ``design_schema`` is
re-exported here (``from orni_exudyn.fem.design import Design, SCHEMA, validate``).
"""
from __future__ import annotations

from pathlib import Path

from orni_exudyn.fem.design_schema import (CALIBRATION_SCHEMA, INTERFACE_SCHEMA, MATERIAL_SCHEMA,  # noqa: F401
                            MAX_MESH_NODES, PLANFORM_FAMILIES, REQUIRED, SCHEMA,
                            SECTION_SHAPES, STIFFENER_SCHEMA, TOP_KEYS, Design, check_section,
                            resolve_field, to_raw, read_toml, validate)
from orni_exudyn.errors import DesignError
from orni_exudyn.fem.exchange import is_fe_export, load_fe_export

__all__ = ["CALIBRATION_SCHEMA", "INTERFACE_SCHEMA", "MATERIAL_SCHEMA", "MAX_MESH_NODES",
           "PLANFORM_FAMILIES", "REQUIRED", "SCHEMA", "SECTION_SHAPES", "STIFFENER_SCHEMA",
           "TOP_KEYS", "Design", "DesignError", "check_section", "resolve_field", "to_raw",
           "validate", "design_dir", "builtin_designs", "load_design"]


def design_dir() -> Path:
    """Folder of the shipped designs (the repository's fem_models/, installed as package data)."""
    pkg = Path(__file__).resolve().parents[1]   # orni_exudyn/
    for cand in (pkg / "fem_models", pkg.parent / "fem_models"):
        if cand.is_dir() and any(cand.glob("*.toml")):
            return cand
    try:  # installed wheel: package data orni_exudyn.fem_models
        import importlib.resources as ir

        cand = Path(str(ir.files("orni_exudyn.fem_models")))
        if cand.is_dir():
            return cand
    except (ModuleNotFoundError, TypeError):
        pass
    raise DesignError("the shipped design folder fem_models/ was not found", "design")


def builtin_designs() -> list[str]:
    """Names of the shipped designs (not the vehicle files ``*.vehicle.toml``)."""
    return sorted(p.stem for p in design_dir().glob("*.toml")
                  if not p.name.endswith(".vehicle.toml"))


def load_design(name_or_path: str | Path) -> Design:
    """Load a built-in design by name (``main_wing``, ``tail_wing``), a TOML file path, or an
    FE export (a folder with a ``wing.toml`` manifest, or that manifest; fem/exchange.py)."""
    s = str(name_or_path)
    p = Path(s)
    if p.is_dir():
        if not is_fe_export(p):
            raise DesignError(f"{p} is a folder without a wing.toml manifest (an FE export, "
                              "written by `orni-exudyn export`)", "design")
        return load_fe_export(p)
    if p.suffix.lower() != ".toml" and not p.exists() and "/" not in s and "\\" not in s:
        cand = design_dir() / f"{s}.toml"
        if not cand.is_file():
            raise DesignError(f"unknown design {s!r} (built-in: {', '.join(builtin_designs())};"
                              " or give a path to a .toml file)", "design")
        p = cand
    if not p.exists():
        raise DesignError(f"file not found: {p}", "design")
    raw = read_toml(p)
    if "fe" in raw:   # an FE export's manifest given as a file
        return load_fe_export(p)
    return validate(raw, str(p))


def design_toml(design: Design, header: str = "") -> str:
    """A complete design file of a (validated, not FE-export) design: every table of the
    schema, values in their JSON form (valid TOML for the designs' bools, numbers, strings and
    lists), optional values left out; loading it gives the same content hash."""
    import json

    if design.fe:
        raise DesignError("an FE export is its files (orni-exudyn export writes them)", "design",
                          design.source)
    d = to_raw(design.to_dict())
    lines = [f"# {ln}" for ln in header.splitlines()] + [""] if header else []

    def table(name, values):
        lines.append(name)
        lines.extend(f"{k} = {json.dumps(v)}" for k, v in values.items() if v is not None)
        lines.append("")

    for sec in ("design", "planform"):
        table(f"[{sec}]", d[sec])
    for name, mat in d["materials"].items():
        table(f"[materials.{name}]", mat)
    for sec in ("skin", "mesh", "reduction", "aero"):
        table(f"[{sec}]", d[sec])
    for arr in ("stiffeners", "interfaces", "calibrations"):
        for item in d[arr]:
            table(f"[[{arr}]]", item)
    return "\n".join(lines)


def write_design(design: Design, path, header: str = "") -> Path:
    """Write :func:`design_toml` to ``path`` (atomically); returns the path."""
    import os
    import tempfile

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, suffix=".toml.tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(design_toml(design, header))
    os.replace(tmp, p)
    return p
