"""FE exchange: a wing FE model as an FE tool's export (Matrix Market), written and read.

An *FE export* is a folder with a manifest ``wing.toml`` and the files it names:

- ``stiffness`` / ``mass``: the full, unconstrained 6-DOF stiffness and mass matrices of the
  wing in Matrix Market format (``.mtx``, coordinate or array, general or symmetric storage;
  what ANSYS ``*EXPORT,...,MMF`` writes and what ``HBMAT`` / Abaqus ``*MATRIX GENERATE``
  exports convert to with ``scipy.io.mmwrite``). SI units: N/m, N, N m; kg, kg m, kg m^2.
- ``nodes``: the node table, CSV ``id, x, y, z`` in the wing reference frame W (m, AXES.md).
- ``shells``: the skin triangles, CSV ``n1, n2, n3`` (node ids, counter-clockwise about +z_W):
  the tail's load weights, the figures and Exudyn's surface need them.
- ``beams`` (optional): the beam elements, CSV ``n1, n2, part``; the parts named in
  ``aero.elastic_axis`` carry the strips' elastic-axis nodes of a main wing.
- the DOF ordering: the matrices' rows are node-major in the node table's order, the six DOFs
  of a node in ``dof_order``; or an explicit equation map ``dof_map`` (CSV ``equation, node id,
  DOF label``, e.g. ANSYS's ``.mapping`` file), which replaces it.
- ``[sets]``: node-id lists; every interface of ``reduction.interfaces`` is one. Optional:
  ``leading_edge`` / ``trailing_edge`` (else taken from the chordwise rows).

The manifest's ``[design]``, ``[planform]``, ``[reduction]`` and ``[aero]`` tables are the
same as a design file's (``design.SCHEMA``): the planform is the aerodynamic outline (strip
chords, aspect ratio, the tail's centre of pressure). A main wing's strips need chordwise node
rows at constant y_W (nodes whose y differ by less than ``fe.row_tolerance`` form a row,
ordered leading edge -> trailing edge by decreasing x_W), as every structured wing mesh has.

Exudyn's ``FEMinterface`` readers were considered: its ANSYS readers map equations for 3 DOF
per node (solid elements) and its Abaqus readers take Abaqus' own coordinate format, so
neither fits a 6-DOF shell + beam wing; ``scipy.io.mmread`` reads the Matrix Market files.

:func:`export_matrix_market` writes a built-in design in this format (the round trip is
tested: same frequencies and mass); :func:`load_fe_export` validates a folder into a
:class:`~orni_exudyn.fem.design.Design` whose ``fe`` table holds the files' content hashes, and
:func:`build_imported_fe_model` turns it into the same FE model the mesher would give.
Everything wrong with an export raises one :class:`~orni_exudyn.errors.DesignError` line
naming the manifest field.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from orni_exudyn.fem.design_schema import (CALIBRATION_SCHEMA, REQUIRED, SCHEMA, Design, check_section,
                             read_toml)
from orni_exudyn.errors import DesignError
from orni_exudyn.settings import S
from orni_exudyn.fem.model import build_fe_model
from orni_exudyn.fem.model import FEModel, mass_properties
from orni_exudyn.fem.mesh import Mesh

MANIFEST = "wing.toml"
DOF_LABELS = ("UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ")
# other spellings of the six DOFs (Abaqus numbers them 1-6, NASTRAN T1..R3)
_DOF_ALIASES = {**{str(i + 1): i for i in range(6)},
                **{k: i for i, k in enumerate(("T1", "T2", "T3", "R1", "R2", "R3"))},
                **{k: i for i, k in enumerate(DOF_LABELS)}}
SYMMETRY_TOLERANCE = 1e-9   # max |A - A^T| / max |A| accepted as symmetric (file rounding)


def _dof_order_ok(v) -> bool:
    return (isinstance(v, list) and len(v) == 6
            and sorted(_DOF_ALIASES.get(str(x).upper(), -1) for x in v) == list(range(6)))


# key: Setting (settings.py) -- as design_schema.SCHEMA
FE_SCHEMA = {
    "format": S("matrix-market", "-", "file format of the matrices", choices=("matrix-market",)),
    "stiffness": S(REQUIRED, "N/m, N, N m", "stiffness matrix file (.mtx), unconstrained",
                   kind="str"),
    "mass": S(REQUIRED, "kg, kg m, kg m^2", "mass matrix file (.mtx), consistent or lumped",
              kind="str"),
    "nodes": S(REQUIRED, "m", "node table: CSV id, x, y, z (wing reference frame W)", kind="str"),
    "shells": S(REQUIRED, "-", "skin triangles: CSV n1, n2, n3 (node ids, counter-clockwise "
                "about +z_W)", kind="str"),
    "beams": S("", "-", "beam elements: CSV n1, n2, part (optional)"),
    "dof_order": S(list(DOF_LABELS), "-", "the 6 DOFs of a node in the matrices' order; rows "
                   "node-major in the node table's order", kind="list", test=_dof_order_ok,
                   rule="a permutation of UX UY UZ ROTX ROTY ROTZ (or 1-6, T1..R3)"),
    "dof_map": S("", "-", "equation map: CSV equation, node id, DOF label (e.g. ANSYS "
                 ".mapping); replaces dof_order"),
    "row_tolerance": S(1e-6, "m", "nodes whose y_W differ by less form one chordwise row",
                       lo=0, lo_open=True),
}
_MANIFEST_KEYS = ("design", "planform", "reduction", "aero", "fe", "sets", "calibrations")


# ---------------------------------------------------------------- export
def export_matrix_market(design, out_dir) -> Path:
    """Write a design's FE model as an FE export in ``out_dir`` (created); returns the
    manifest's path. Node ids are 1-based in mesh order; matrices in full double precision."""
    import scipy.io

    fe = build_fe_model(design)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name, A in (("stiffness.mtx", fe.K), ("mass.mtx", fe.M)):
        A = sp.coo_matrix(0.5 * (A + A.T))   # exactly symmetric: stored as one triangle
        scipy.io.mmwrite(str(out / name), A, symmetry="symmetric", precision=17,
                         comment=f"orni-exudyn export of {design.name}: "
                         f"{'stiffness' if 'stiff' in name else 'mass'}, SI units, "
                         "6 DOF per node UX UY UZ ROTX ROTY ROTZ, node-major")
    m = fe.mesh
    X = m.nodes
    with open(out / "nodes.csv", "w") as f:
        f.write("# id, x, y, z (m, wing reference frame)\n")
        for i, p in enumerate(X):
            f.write(f"{i + 1},{float(p[0])!r},{float(p[1])!r},{float(p[2])!r}\n")
    with open(out / "shells.csv", "w") as f:
        f.write("# n1, n2, n3 (node ids)\n")
        for t in m.triangles:
            f.write(f"{t[0] + 1},{t[1] + 1},{t[2] + 1}\n")
    with open(out / "beams.csv", "w") as f:
        f.write("# n1, n2, part\n")
        for (a, b), s in zip(m.beams, m.beam_stiffener):
            f.write(f"{a + 1},{b + 1},{design.stiffeners[int(s)]['name']}\n")
    sets = {k: [int(i) + 1 for i in v] for k, v in m.node_sets.items()
            if not k.startswith("stiffener:") and k != "elastic_axis"}
    lines = [f"# FE export of the design {design.name!r} ({design.source}) written by "
             "orni-exudyn export;", "# see orni_exudyn/fem/exchange.py for the format.", ""]
    for sec in ("design", "planform", "reduction", "aero"):
        lines.append(f"[{sec}]")
        for k, v in getattr(design, sec).items():
            lines.append(f"{k} = {_toml_value(v)}")
        lines.append("")
    lines += ["[fe]", 'format = "matrix-market"', 'stiffness = "stiffness.mtx"',
              'mass = "mass.mtx"', 'nodes = "nodes.csv"', 'shells = "shells.csv"',
              'beams = "beams.csv"', f"dof_order = {_toml_value(list(DOF_LABELS))}", "",
              "[sets]"]
    for k, v in sets.items():
        lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    lines.append("")
    for c in design.calibrations:
        lines.append("[[calibrations]]")
        for k, v in c.items():
            lines.append(f"{k} = {_toml_value(v)}")
        lines.append("")
    path = out / MANIFEST
    path.write_text("\n".join(lines))
    return path


def _toml_key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else f'"{k}"'


def _toml_value(v) -> str:
    """A TOML value: the designs' values are bools, numbers, strings and lists of them, whose
    JSON form is valid TOML (floats in their shortest round-trip form)."""
    return json.dumps(v)


# ---------------------------------------------------------------- import: manifest
def is_fe_export(path) -> bool:
    """True for a folder holding a manifest (a manifest file is told by its [fe] table)."""
    return Path(path).is_dir() and (Path(path) / MANIFEST).is_file()


def load_fe_export(path):
    """Validate an FE export (folder or manifest) into a Design with an ``fe`` table.

    Reads and checks the node table, elements, sets and DOF map (cheap); the matrices are
    checked when the FE model is built (:func:`build_imported_fe_model`), but their content
    hashes enter the design's content hash here."""
    p = Path(path)
    manifest = p / MANIFEST if p.is_dir() else p
    src = str(manifest)
    if not manifest.is_file():
        raise DesignError(f"no {MANIFEST} manifest in {p}", "design", None)
    raw = read_toml(manifest, src, None)
    for key in raw:
        if key not in _MANIFEST_KEYS:
            raise DesignError(f"unknown section (allowed: {', '.join(_MANIFEST_KEYS)})", key, src)
    for key in ("design", "planform", "reduction", "fe", "sets"):
        if key not in raw:
            raise DesignError("missing required section", key, src)
    sec = {n: check_section(raw.get(n, {}), SCHEMA[n], n, src)
           for n in ("design", "planform", "reduction", "aero")}
    fe = _check_fe_table(raw["fe"], src)
    if not sec["design"]["name"].strip():
        raise DesignError("must not be empty", "design.name", src)
    base = manifest.parent
    files = {}
    for key in ("stiffness", "mass", "nodes", "shells", "beams", "dof_map"):
        if fe[key]:
            f = (base / fe[key]).resolve()
            if not f.is_file():
                raise DesignError(f"file not found: {f}", f"fe.{key}", src)
            files[key] = f
    ids, X = _read_nodes(files["nodes"], src)
    index = {int(i): k for k, i in enumerate(ids)}
    tris = _read_ids(files["shells"], 3, index, "fe.shells", src)
    if len(tris) == 0:
        raise DesignError("no triangles", "fe.shells", src)
    area2 = np.cross(X[tris[:, 1]] - X[tris[:, 0]], X[tris[:, 2]] - X[tris[:, 0]])
    bad = np.flatnonzero(np.linalg.norm(area2, axis=1) <= 1e-18)
    if len(bad):
        raise DesignError(f"triangle {bad[0] + 1} (line order) has zero area", "fe.shells", src)
    beams, parts = np.zeros((0, 2), int), []
    beam_part = np.zeros(0, int)
    if "beams" in files:
        beams, names = _read_beams(files["beams"], index, src)
        parts = list(dict.fromkeys(names))
        beam_part = np.array([parts.index(n) for n in names], int)
    if not isinstance(raw["sets"], dict):
        raise DesignError("must be a table of node-id lists", "sets", src)
    sets = {}
    for name, v in raw["sets"].items():
        if (not isinstance(v, list) or not v
                or not all(isinstance(i, int) and not isinstance(i, bool) for i in v)):
            raise DesignError("expected a non-empty list of node ids", f"sets.{name}", src)
        miss = [i for i in v if i not in index]
        if miss:
            raise DesignError(f"node id {miss[0]} is not in the node table", f"sets.{name}", src)
        sets[name] = np.array([index[i] for i in v], int)
    red = sec["reduction"]
    if not red["interfaces"]:
        raise DesignError("name the interface sets (e.g. [\"J3\"])", "reduction.interfaces", src)
    for n in red["interfaces"]:
        if n not in sets:
            raise DesignError(f"interface {n!r} has no node set in [sets] (defined: "
                              f"{', '.join(sets) or 'none'})", "reduction.interfaces", src)
    for n in sec["aero"]["elastic_axis"]:
        if n not in parts:
            raise DesignError(f"unknown beam part {n!r} (parts in fe.beams: "
                              f"{', '.join(parts) or 'none'})", "aero.elastic_axis", src)
    eq = None
    if "dof_map" in files:
        eq = _read_dof_map(files["dof_map"], index, src)
    calibrations = []
    for i, c in enumerate(raw.get("calibrations", [])):
        calibrations.append(check_section(c, CALIBRATION_SCHEMA, f"calibrations[{i}]", src))
    # stiffener polylines of the beam parts (nodes by y): plots and the EA diagnostics
    stiffeners = []
    for j, name in enumerate(parts):
        ns = np.unique(beams[beam_part == j].ravel())
        ns = ns[np.argsort(X[ns, 1], kind="stable")]
        stiffeners.append({"name": name, "points": X[ns, :2].tolist()})
    fe_record = dict(fe)
    fe_record["files_sha256"] = {k: _sha256(f) for k, f in files.items()}
    fe_record["sets"] = {k: [int(i) for i in v] for k, v in raw["sets"].items()}
    d = Design(source=src, design=sec["design"], planform=sec["planform"], materials={},
               skin={}, stiffeners=stiffeners, interfaces=[{"name": n} for n in red["interfaces"]],
               mesh={}, reduction=red, aero=sec["aero"], calibrations=calibrations,
               fe=fe_record)
    d._fe_arrays = {"X": X, "tris": tris, "beams": beams, "beam_part": beam_part,
                    "sets": sets, "eq": eq, "files": files}
    return d


def _check_fe_table(table, src) -> dict:
    out = check_section(table, FE_SCHEMA, "fe", src)
    out["dof_order"] = [DOF_LABELS[_DOF_ALIASES[str(x).upper()]] for x in out["dof_order"]]
    return out


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _rows(path: Path):
    """Data rows of a CSV / whitespace table: (line number, fields); '#'/'%' lines and lines
    whose first field is not a number (headers) are skipped."""
    with open(path, encoding="utf-8", errors="replace") as f:
        for ln, line in enumerate(f, 1):
            s = line.strip()
            if not s or s[0] in "#%!":
                continue
            parts = [q for q in s.replace(",", " ").replace(";", " ").split()]
            try:
                float(parts[0])
            except ValueError:
                continue
            yield ln, parts


def _read_nodes(path, src):
    ids, X = [], []
    for ln, p in _rows(path):
        try:
            if len(p) != 4:
                raise ValueError(f"{len(p)} columns")
            ids.append(int(p[0]))
            X.append([float(q) for q in p[1:]])
        except ValueError as e:
            raise DesignError(f"line {ln}: expected 'id, x, y, z' ({e})", "fe.nodes", src) \
                from None
    if not ids:
        raise DesignError("no nodes", "fe.nodes", src)
    X = np.asarray(X, float)
    if not np.all(np.isfinite(X)):
        raise DesignError("non-finite coordinate", "fe.nodes", src)
    u, c = np.unique(ids, return_counts=True)
    if np.any(c > 1):
        raise DesignError(f"duplicate node id {u[c > 1][0]}", "fe.nodes", src)
    return np.asarray(ids, int), X


def _read_ids(path, n, index, field, src):
    out = []
    for ln, p in _rows(path):
        try:
            if len(p) != n:
                raise ValueError(f"{len(p)} columns, expected {n}")
            row = [index[int(q)] for q in p]
        except KeyError as e:
            raise DesignError(f"line {ln}: node id {e.args[0]} is not in the node table",
                              field, src) from None
        except ValueError as e:
            raise DesignError(f"line {ln}: {e}", field, src) from None
        out.append(row)
    return np.asarray(out, int).reshape(-1, n)


def _read_beams(path, index, src):
    out, names = [], []
    for ln, p in _rows(path):
        try:
            if len(p) != 3:
                raise ValueError(f"{len(p)} columns, expected 'n1, n2, part'")
            a, b = index[int(p[0])], index[int(p[1])]
        except KeyError as e:
            raise DesignError(f"line {ln}: node id {e.args[0]} is not in the node table",
                              "fe.beams", src) from None
        except ValueError as e:
            raise DesignError(f"line {ln}: {e}", "fe.beams", src) from None
        if a == b:
            raise DesignError(f"line {ln}: a beam needs two different nodes", "fe.beams", src)
        out.append([a, b])
        names.append(p[2])
    return np.asarray(out, int).reshape(-1, 2), names


def _read_dof_map(path, index, src):
    """Equation map -> for each matrix equation (0-based, in file order of equation numbers)
    our DOF index 6 * node + k."""
    eqs, dofs = [], []
    for ln, p in _rows(path):
        try:
            if len(p) != 3:
                raise ValueError(f"{len(p)} columns, expected 'equation, node id, DOF'")
            e, node, lab = int(p[0]), int(p[1]), p[2].upper()
            if lab not in _DOF_ALIASES:
                raise ValueError(f"unknown DOF label {p[2]!r} (UX UY UZ ROTX ROTY ROTZ)")
            dofs.append(6 * index[node] + _DOF_ALIASES[lab])
            eqs.append(e)
        except KeyError as e:
            raise DesignError(f"line {ln}: node id {e.args[0]} is not in the node table",
                              "fe.dof_map", src) from None
        except ValueError as e:
            raise DesignError(f"line {ln}: {e}", "fe.dof_map", src) from None
    eqs, dofs = np.asarray(eqs, int), np.asarray(dofs, int)
    if len(np.unique(eqs)) != len(eqs) or len(np.unique(dofs)) != len(dofs):
        raise DesignError("an equation or a node DOF appears twice", "fe.dof_map", src)
    return dofs[np.argsort(eqs)]


# ---------------------------------------------------------------- import: FE model
def build_imported_fe_model(design):
    """The FE model (``model.FEModel``) of a design loaded by :func:`load_fe_export`."""
    import scipy.io

    a = getattr(design, "_fe_arrays", None)
    if a is None:   # e.g. a Design rebuilt from its dict: read the files again
        a = load_fe_export(design.source)._fe_arrays
    src, fe = design.source, design.fe
    X = a["X"]
    N = len(X)
    n = 6 * N
    mats = {}
    for key in ("stiffness", "mass"):
        f = a["files"][key]
        if _sha256(f) != fe["files_sha256"][key]:
            raise DesignError("the file changed since the export was loaded", f"fe.{key}", src)
        try:
            A = scipy.io.mmread(str(f))
        except Exception as e:  # noqa: BLE001 - any parse failure is the file's fault
            raise DesignError(f"not a readable Matrix Market file ({type(e).__name__}: {e})",
                              f"fe.{key}", src) from None
        A = sp.csr_matrix(A, dtype=float)
        if A.shape[0] != A.shape[1]:
            raise DesignError(f"not square ({A.shape[0]} x {A.shape[1]})", f"fe.{key}", src)
        if a["eq"] is not None:
            if A.shape[0] != len(a["eq"]):
                raise DesignError(f"{A.shape[0]} x {A.shape[0]} but fe.dof_map has "
                                  f"{len(a['eq'])} equations", f"fe.{key}", src)
            if len(a["eq"]) != n:
                raise DesignError(f"fe.dof_map covers {len(a['eq'])} of the {n} DOFs (6 per "
                                  "node; export the unconstrained matrices)", "fe.dof_map", src)
            perm = a["eq"]
        else:
            if A.shape[0] != n:
                raise DesignError(f"{A.shape[0]} x {A.shape[0]} but the node table has {N} "
                                  f"nodes x 6 DOF = {n}", f"fe.{key}", src)
            order = [DOF_LABELS.index(lab) for lab in fe["dof_order"]]
            perm = (6 * np.arange(N)[:, None] + np.asarray(order)[None, :]).ravel()
        if not np.all(np.isfinite(A.data)):
            raise DesignError("non-finite entries", f"fe.{key}", src)
        scale = float(np.abs(A.data).max()) if A.nnz else 0.0
        if scale == 0.0:
            raise DesignError("all entries are zero", f"fe.{key}", src)
        asym = float(np.abs((A - A.T).data).max()) if (A - A.T).nnz else 0.0
        if asym > SYMMETRY_TOLERANCE * scale:
            raise DesignError(f"not symmetric (max |A - A^T| = {asym:.3g}, "
                              f"{asym / scale:.2g} of max |A|)", f"fe.{key}", src)
        P = sp.csr_matrix((np.ones(n), (perm, np.arange(n))), shape=(n, n))  # ours <- theirs
        mats[key] = (P @ A @ P.T).tocsr()
    K, M = mats["stiffness"], mats["mass"]
    dM = M.diagonal()
    if np.any(dM < 0):
        i = int(np.flatnonzero(dM < 0)[0])
        raise DesignError(f"negative diagonal entry at node id index {i // 6 + 1}, DOF "
                          f"{DOF_LABELS[i % 6]}: not positive semi-definite", "fe.mass", src)
    mass = float(mass_properties(M, X)["mass"])
    if not mass > 0:
        raise DesignError(f"the rigid-body mass is {mass:.3g} kg (not positive)", "fe.mass", src)
    mesh = _mesh_from_tables(X, a, design, src)
    element_mass = {"FE export": mass}
    return FEModel(design=design, mesh=mesh, K=K, M=M, element_mass=element_mass)


def _mesh_from_tables(X, a, design, src):
    """Mesh with the chordwise rows (constant y_W, LE -> TE) and the node sets."""
    tol = design.fe["row_tolerance"]
    order = np.argsort(X[:, 1], kind="stable")
    ys = X[order, 1]
    breaks = np.flatnonzero(np.diff(ys) > tol) + 1
    groups = np.split(order, breaks)
    stations = np.array([float(np.mean(X[g, 1])) for g in groups])
    rows = [g[np.argsort(-X[g, 0], kind="stable")] for g in groups]
    if not design.planform["symmetric"] and max(len(r) for r in rows) < 3:
        raise DesignError("no chordwise node rows at constant y_W (a main wing's strips need "
                          "them; see fe.row_tolerance)", "fe.nodes", src)
    sets = dict(a["sets"])
    sets.setdefault("leading_edge", np.array([r[0] for r in rows]))
    sets.setdefault("trailing_edge", np.array([r[-1] for r in rows]))
    beams, bp = a["beams"], a["beam_part"]
    for j, st in enumerate(design.stiffeners):
        ns = np.unique(beams[bp == j].ravel())
        sets[f"stiffener:{st['name']}"] = ns[np.argsort(X[ns, 1], kind="stable")]
    ea = [i for s in design.aero["elastic_axis"] for i in sets.get(f"stiffener:{s}", [])]
    if ea:
        ea = np.unique(ea)
        sets["elastic_axis"] = ea[np.argsort(X[ea, 1], kind="stable")]
    return Mesh(nodes=X, triangles=a["tris"], beams=beams, beam_stiffener=bp, node_sets=sets,
                stations=stations, rows=rows)
