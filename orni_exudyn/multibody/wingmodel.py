"""Reduced flexible wing: FE model -> Craig-Bampton -> exact FFRF invariants, with a cache.

``reduce_wing(design)`` returns a :class:`ReducedWing`; it is cached on disk under a hash of
the validated design content, the number of modes, the source code of every module that
produces it, and the numpy/scipy/exudyn versions, so a stale cache can never be used.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import scipy.sparse as sp

from orni_exudyn.versions import code_version_hash, versions  # noqa: F401 - versions: re-exported
from orni_exudyn.aero.strips import build_strips
from orni_exudyn.fem.design import Design, load_design
from orni_exudyn.fem.elastic_axis import compute_elastic_axis
from orni_exudyn.errors import DesignError, InputError
from orni_exudyn.fem.exchange import build_imported_fe_model
from orni_exudyn.fem.mesh import Mesh
from orni_exudyn.fem.model import build_fe_model, mass_properties, rigid_body_modes
from orni_exudyn.fem.reduction import LoadFamily, craig_bampton

CACHE_FORMAT = 4  # 2: elastic axis stored with the reduced wing; 3: content checksum;
#                   4: the count of normal modes (static-correction shapes after them)


@dataclass
class ReducedWing:
    design: Design
    mesh: Mesh
    omega2: np.ndarray          # (m,)
    phi: np.ndarray             # (6N, m) fixed-interface normal modes (M-orthonormal)
    psi_c: np.ndarray           # (6N, 6) constraint modes (rigid-body motion for one interface)
    mass: float                 # kg
    com: np.ndarray             # (3,) in the wing frame, m
    inertia_origin: np.ndarray  # (3,3) about the wing-frame origin, kg m^2
    inertia_com: np.ndarray     # (3,3) about the COM
    m_trans_flex: np.ndarray    # (3, m)  T_t^T M Phi  (exact, 6-DOF)
    m_rot_flex: np.ndarray      # (3, m)  T_r^T M Phi  (exact, 6-DOF; about the origin)
    M_tt: sp.csr_matrix         # (3N, 3N) translational block of M (Exudyn mesh-point mass)
    element_mass: dict
    cms_data: dict = field(default_factory=dict)   # Exudyn ObjectFFRFreducedOrderInterface
    # per-strip elastic axis of a main wing (elastic_axis.compute_elastic_axis; arrays of
    # length n_strips, keys elastic_axis.ARRAY_KEYS); empty for a symmetric (tail) planform
    elastic_axis: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)       # timings, cache key
    # the first n_normal_modes columns of phi are normal modes, the rest static-correction
    # shapes (Ritz vectors, fem/reduction.py); -1: all normal modes
    n_normal_modes: int = -1

    @property
    def n_static_shapes(self) -> int:
        return 0 if self.n_normal_modes < 0 else self.n_modes - self.n_normal_modes

    @property
    def n_modes(self) -> int:
        return self.phi.shape[1]

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.omega2, 0.0)) / (2 * np.pi)

    @property
    def n_nodes(self) -> int:
        return self.mesh.n_nodes

    def translational_modes(self) -> np.ndarray:
        """(3N, m) translational rows of the modes, node-major xyz (Exudyn layout)."""
        N = self.n_nodes
        return self.phi.reshape(N, 6, -1)[:, :3, :].reshape(3 * N, -1)

    def classify_modes(self) -> list[dict]:
        """Per mode: out-of-plane share of the translational norm and a label.

        Symmetric planforms: 'bending' (mirror-symmetric u_z) or 'antisymmetric'. Half wings:
        'skin' when the leading edge moves < 20 % of the largest u_z (trailing-edge/panel
        mode), else 'bending' when leading and trailing edge move together, 'twist' when
        against each other. 'in-plane' when u_z carries < 50 % of the motion."""
        X = self.mesh.nodes
        out = []
        sym = self.design.planform["symmetric"]
        if sym:
            # mirror partner of each node (nearest node to (x, -y))
            from scipy.spatial import cKDTree

            tree = cKDTree(X[:, :2])
            _, partner = tree.query(np.column_stack([X[:, 0], -X[:, 1]]))
        le = self.mesh.node_sets["leading_edge"]
        te = self.mesh.node_sets["trailing_edge"]
        n_normal = self.n_modes - self.n_static_shapes
        for j in range(self.n_modes):
            u = self.phi[:, j].reshape(-1, 6)[:, :3]
            oop = float((u[:, 2] ** 2).sum() / max((u ** 2).sum(), 1e-300))
            d = {"mode": j + 1, "frequency_hz": float(self.frequencies_hz[j]),
                 "out_of_plane_share": oop}
            if j >= n_normal:   # a Ritz vector of the static-correction shapes
                d["kind"] = "static"
            elif oop < 0.5:
                d["kind"] = "in-plane"
            elif sym:
                uz = u[:, 2]
                s = float(uz @ uz[partner] / max(uz @ uz, 1e-300))
                d["mirror_symmetry"] = s
                d["kind"] = "bending" if s > 0.5 else "antisymmetric"
            else:
                # twist: leading and trailing edge move in opposite directions near the tip
                w_le, w_te = u[le, 2], u[te, 2]
                corr = float(w_le @ w_te / max(np.linalg.norm(w_le) * np.linalg.norm(w_te),
                                                1e-300))
                d["le_te_correlation"] = corr
                le_share = float(np.abs(w_le).max() / max(np.abs(u[:, 2]).max(), 1e-300))
                d["leading_edge_share"] = le_share
                if le_share < 0.2:  # the spar hardly moves: a skin / trailing-edge mode
                    d["kind"] = "skin"
                else:
                    d["kind"] = "bending" if corr > 0.5 else "twist"
            out.append(d)
        return out

    def first_bending_mode(self) -> int | None:
        """1-based index of the lowest mode classified as (symmetric) bending."""
        for d in self.classify_modes():
            if d["kind"] == "bending":
                return d["mode"]
        return None

    def summary(self) -> dict:
        """JSON-ready summary. The elastic-axis keys ``elastic_axis_x_over_c``,
        ``elastic_axis_tip_torque_x_over_c`` and ``ea_stiffener_x_over_c`` are lists of
        n_strips chordwise positions (0 = LE, 1 = TE; null where undefined) for a main wing,
        and present with the value null for a symmetric (tail) planform, which has none."""
        c = self.classify_modes()
        ea = self.elastic_axis

        def _ea(key):
            if not ea:
                return None
            return [None if not np.isfinite(v) else float(v) for v in ea[key]]

        return {
            "design": self.design.name,
            "source": self.design.source,
            "mass_kg": self.mass,
            "center_of_mass_m": [float(v) for v in self.com],
            "inertia_about_com_kg_m2": self.inertia_com.tolist(),
            "n_nodes": int(self.mesh.n_nodes),
            "n_elements": int(self.mesh.n_elements),
            "n_shell_elements": int(len(self.mesh.triangles)),
            "n_beam_elements": int(len(self.mesh.beams)),
            "n_dof": int(6 * self.mesh.n_nodes),
            "n_modes": int(self.n_modes),
            "n_normal_modes": int(self.n_modes - self.n_static_shapes),
            "n_static_shapes": int(self.n_static_shapes),
            "frequencies_hz": [float(f) for f in self.frequencies_hz],
            "first_bending_mode": self.first_bending_mode(),
            "mode_kinds": [d["kind"] for d in c],
            "part_mass_kg": {k: float(v) for k, v in self.element_mass.items()},
            "interfaces": {n: [int(i) for i in self.mesh.node_sets[n]]
                           for n in self.design.reduction["interfaces"]},
            "elastic_axis_x_over_c": _ea("x_over_c"),
            "elastic_axis_tip_torque_x_over_c": _ea("tip_torque_x_over_c"),
            "ea_stiffener_x_over_c": _ea("stiffener_x_over_c"),
            "calibrations": self.design.calibrations,
            "cache": self.info.get("cache"),
            "design_hash": self.design.content_hash(),
            "versions": versions(),
        }


def cache_dir() -> Path:
    d = os.environ.get("ORNI_EXUDYN_CACHE_DIR")
    return Path(d) if d else Path.home() / ".cache" / "orni-exudyn"


def cache_key(design: Design, n_modes: int) -> str:
    blob = json.dumps({"design": design.content_hash(), "n_modes": int(n_modes),
                       "code": code_version_hash(), "format": CACHE_FORMAT}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def inertial_load_fields(M, nodes, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(6N, 12) inertial load fields of the interface's rigid motion: ``M`` times the 6
    rigid-body acceleration fields (translations, rotations about ``origin``) and the 6
    symmetric linear fields ``a_j = r_k`` (+ ``r_j`` for k != j) that make up every centrifugal
    acceleration ``omega x (omega x r)`` (the antisymmetric ones are rotations)."""
    N = len(nodes)
    r = np.asarray(nodes, float) - np.asarray(origin, float)
    A = np.zeros((6 * N, 6))
    for c, (j, k) in enumerate(((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))):
        A[j::6, c] += r[:, k]
        if j != k:
            A[k::6, c] += r[:, j]
    return np.hstack([M @ rigid_body_modes(nodes, origin), M @ A])


def strip_load_patterns(n_dof: int, strips) -> np.ndarray:
    """(n_dof, p) unit forces in x, y and z at every distinct load node (EA and PAIR) of the
    strips: the aerodynamic loads are applied there (aero/coupling_kernel.py) and turn with the
    flapping in the wing frame, so all three directions."""
    nodes = np.unique(np.concatenate([strips.ea, strips.pair]))
    F = np.zeros((n_dof, 3 * len(nodes)))
    for c, (n, k) in enumerate((n, k) for n in nodes for k in range(3)):
        F[6 * int(n) + k, c] = 1.0
    return F


def strip_readouts(n_dof: int, strips) -> np.ndarray:
    """(4 n_strips, n_dof) what the strip theory reads of the deformation, as angles: per strip
    the section pitch (P2 - P3) and camber (P3 - P4) slopes of Eqs. 5-6 and the plunge of P2
    and of the load node EA over the half chord (u_z in the wing frame)."""
    C = np.zeros((4 * strips.n, n_dof))
    for k in range(strips.n):
        half = 0.5 * float(strips.chord[k])
        for r, (a, b) in enumerate(((strips.p2, strips.p3), (strips.p3, strips.p4))):
            C[4 * k + r, 6 * int(a[k]) + 2] += 1.0 / half
            C[4 * k + r, 6 * int(b[k]) + 2] -= 1.0 / half
        C[4 * k + 2, 6 * int(strips.p2[k]) + 2] = 1.0 / half
        C[4 * k + 3, 6 * int(strips.ea[k]) + 2] = 1.0 / half
    return C


def wing_load_families(fe, design: Design, elastic_axis: dict) -> list[LoadFamily]:
    """The design's static-correction load families (``[reduction] inertial_shapes``,
    ``strip_shapes``): its inertial fields and, for a main wing, its strip load patterns."""
    red = design.reduction
    fams = []
    if red.get("inertial_shapes", 0):
        fams.append(LoadFamily("inertial", inertial_load_fields(fe.M, fe.nodes),
                               red["inertial_shapes"]))
    if red.get("strip_shapes", 0) and not design.planform["symmetric"]:
        s = build_strips(SimpleNamespace(design=design, mesh=fe.mesh,
                                         elastic_axis=elastic_axis))
        fams.append(LoadFamily("strip", strip_load_patterns(fe.K.shape[0], s),
                               red["strip_shapes"], strip_readouts(fe.K.shape[0], s)))
    return fams


def compute_reduced_wing(design: Design, n_modes: int | None = None) -> ReducedWing:
    n_modes = design.reduction["n_modes"] if n_modes is None else n_modes
    t0 = time.perf_counter()
    if design.fe:   # an FE tool's export: matrices and tables from its files
        fe = build_imported_fe_model(design)
    else:
        fe = build_fe_model(design)
    t1 = time.perf_counter()
    boundary = np.unique(np.concatenate(
        [fe.mesh.node_sets[n] for n in design.reduction["interfaces"]]))
    ea = {}
    if not design.planform["symmetric"]:  # main wing: strips and their elastic axis
        ea = compute_elastic_axis(fe.K, fe.mesh, design)
        ea.pop("timing_s", None)
    t_ea = time.perf_counter() - t1
    cb = craig_bampton(fe.K, fe.M, fe.nodes, boundary, n_modes,
                       load_families=wing_load_families(fe, design, ea))
    if cb.n_negative_stiffness > 0 or not np.all(cb.omega2 > 0):
        what = (f"{cb.n_negative_stiffness} negative pivots" if cb.n_negative_stiffness > 0
                else f"eigenvalue {cb.omega2.min():.3g} 1/s^2")
        raise DesignError(
            f"the stiffness matrix is not positive definite once the interface is fixed "
            f"({what}): check the interface set and the DOF order",
            "fe.stiffness" if design.fe else "interfaces", design.source)
    t2 = time.perf_counter()
    mp = mass_properties(fe.M, fe.nodes)
    R = rigid_body_modes(fe.nodes)
    MPhi = fe.M @ cb.phi
    N = fe.mesh.n_nodes
    tr = np.zeros(6 * N, bool)
    for k in range(3):
        tr[k::6] = True
    M_tt = fe.M[tr][:, tr].tocsr()
    t3 = time.perf_counter()
    rw = ReducedWing(
        design=design, mesh=fe.mesh, omega2=cb.omega2, phi=cb.phi, psi_c=cb.psi_c,
        mass=mp["mass"], com=mp["com"], inertia_origin=mp["inertia_origin"],
        inertia_com=mp["inertia_com"], m_trans_flex=R[:, :3].T @ MPhi,
        m_rot_flex=R[:, 3:].T @ MPhi, M_tt=M_tt, element_mass=fe.element_mass,
        elastic_axis=ea, n_normal_modes=cb.n_normal_modes,
        info={"t_fe_s": t1 - t0, "t_cb_s": t2 - t1 - t_ea, "t_elastic_axis_s": t_ea,
              "n_normal_modes": cb.n_normal_modes, "static_shapes": cb.static_shapes})
    try:
        from orni_exudyn.multibody.bridge import ffrf_interface_data

        rw.cms_data = ffrf_interface_data(rw)
    except ImportError:  # exudyn missing: FE/CB still usable
        rw.cms_data = {}
    rw.info["t_total_s"] = time.perf_counter() - t0
    return rw


# ---------------------------------------------------------------- cache (npz, no pickle)
def _save(rw: ReducedWing, path: Path, key: str) -> None:
    m = rw.mesh
    arrs = {
        "key": np.array(key), "nodes": m.nodes, "triangles": m.triangles, "beams": m.beams,
        "beam_stiffener": m.beam_stiffener, "stations": m.stations,
        "rows_flat": np.concatenate(m.rows), "rows_len": np.array([len(r) for r in m.rows]),
        "set_names": np.array(list(m.node_sets)),
        "sets_flat": np.concatenate([m.node_sets[k] for k in m.node_sets]),
        "sets_len": np.array([len(m.node_sets[k]) for k in m.node_sets]),
        "omega2": rw.omega2, "phi": rw.phi, "psi_c": rw.psi_c, "mass": np.array(rw.mass),
        "com": rw.com, "inertia_origin": rw.inertia_origin, "inertia_com": rw.inertia_com,
        "m_trans_flex": rw.m_trans_flex, "m_rot_flex": rw.m_rot_flex,
        "Mtt_data": rw.M_tt.data, "Mtt_indices": rw.M_tt.indices, "Mtt_indptr": rw.M_tt.indptr,
        "element_mass": np.array(json.dumps(rw.element_mass)),
        "n_normal_modes": np.array(rw.n_normal_modes),
    }
    for k, v in rw.elastic_axis.items():
        arrs["ea__" + k] = np.asarray(v, float)
    for k, v in rw.cms_data.items():
        if k == "postProcessingModes":  # a dict (empty for us); restored by the bridge
            continue
        arrs["cms__" + k] = np.asarray(v)
    arrs["checksum"] = np.array(_checksum(arrs))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez(tmp, **arrs)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _checksum(arrs: dict) -> str:
    """sha256 of the cache content: every array's name, dtype, shape and bytes (sorted)."""
    h = hashlib.sha256()
    for k in sorted(arrs):
        if k == "checksum":
            continue
        a = np.ascontiguousarray(arrs[k])
        h.update(f"{k}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


class CacheCorrupt(Exception):
    pass


def _load(design: Design, path: Path, key: str) -> ReducedWing | None:
    """The cached wing, or None when the file is another key's; raises CacheCorrupt (with
    the cause) when it cannot be read or its content does not match its checksum."""
    try:
        z = np.load(path, allow_pickle=False)
        arrs = {k: z[k] for k in z.files}
    except Exception as e:  # noqa: BLE001 - truncated, empty, flipped bytes: BadZipFile, EOF...
        raise CacheCorrupt(f"unreadable ({type(e).__name__}: {e})") from None
    if "checksum" not in arrs or str(arrs["checksum"]) != _checksum(arrs):
        raise CacheCorrupt("its content does not match its checksum")
    try:
        z = arrs
        if str(z["key"]) != key:
            return None
        split = lambda flat, ln: np.split(flat, np.cumsum(ln)[:-1])  # noqa: E731
        rows = split(z["rows_flat"], z["rows_len"])
        sets = dict(zip([str(s) for s in z["set_names"]], split(z["sets_flat"], z["sets_len"])))
        mesh = Mesh(nodes=z["nodes"], triangles=z["triangles"], beams=z["beams"],
                    beam_stiffener=z["beam_stiffener"], node_sets=sets, stations=z["stations"],
                    rows=rows)
        n3 = 3 * len(z["nodes"])
        M_tt = sp.csr_matrix((z["Mtt_data"], z["Mtt_indices"], z["Mtt_indptr"]), shape=(n3, n3))
        cms = {k[5:]: z[k] for k in z if k.startswith("cms__")}
        ea = {k[4:]: z[k] for k in z if k.startswith("ea__")}
        return ReducedWing(
            design=design, mesh=mesh, omega2=z["omega2"], phi=z["phi"], psi_c=z["psi_c"],
            mass=float(z["mass"]), com=z["com"], inertia_origin=z["inertia_origin"],
            inertia_com=z["inertia_com"], m_trans_flex=z["m_trans_flex"],
            m_rot_flex=z["m_rot_flex"], M_tt=M_tt,
            element_mass=json.loads(str(z["element_mass"])), cms_data=cms, elastic_axis=ea,
            n_normal_modes=int(z["n_normal_modes"]))
    except (KeyError, ValueError, TypeError) as e:  # a consistent file of an older layout
        raise CacheCorrupt(f"incomplete ({type(e).__name__}: {e})") from None


def reduce_wing(design: Design | str | Path, n_modes: int | None = None,
                use_cache: bool = True) -> ReducedWing:
    """FE model + Craig-Bampton reduction of a design (name, path or Design), cached."""
    if not isinstance(design, Design):
        design = load_design(design)
    if n_modes is not None and (not isinstance(n_modes, (int, np.integer)) or n_modes <= 0):
        raise InputError(f"must be a positive integer, got {n_modes!r}", "modes")
    n = design.reduction["n_modes"] if n_modes is None else int(n_modes)
    t0 = time.perf_counter()
    if use_cache:
        key = cache_key(design, n)
        path = cache_dir() / f"{safe_file_name(design.name)}-{key[:20]}.npz"
        if path.exists():
            try:
                rw = _load(design, path, key)
            except CacheCorrupt as e:
                _warn(f"cache file {path} is corrupt ({e}): rebuilding it")
                rw = None
            if rw is not None:
                rw.info = {"cache": "hit", "cache_file": str(path), "cache_key": key,
                           "t_total_s": time.perf_counter() - t0}
                return rw
        rw = compute_reduced_wing(design, n)
        try:
            _save(rw, path, key)
            rw.info.update({"cache": "stored", "cache_file": str(path), "cache_key": key})
        except OSError as e:  # read-only home etc.: work without cache
            _warn(f"the cache folder {path.parent} is not writable ({e.strerror or e}): "
                  "the wing models are rebuilt in every run (set ORNI_EXUDYN_CACHE_DIR)",
                  once="unwritable")
            rw.info.update({"cache": f"not stored ({e})"})
        return rw
    rw = compute_reduced_wing(design, n)
    rw.info["cache"] = "off"
    return rw


_WARNED: set = set()


def _warn(msg: str, once: str | None = None) -> None:
    """One line on stderr (``once``: at most once per process for that topic)."""
    import sys

    if once is not None:
        if once in _WARNED:
            return
        _WARNED.add(once)
    print(f"orni-exudyn: warning: {msg}", file=sys.stderr, flush=True)


def safe_file_name(name: str) -> str:
    """A design name as a file-name part: letters, digits, '-', '_' and '.' only, no leading
    dot (a name like '../../x' must not write outside the cache or the --plot folder)."""
    import re

    s = re.sub(r"[^A-Za-z0-9_.-]", "_", str(name)).lstrip(".") or "design"
    return s[:80]


def mirror_wing(rw: ReducedWing) -> ReducedWing:
    """The wing mirrored about its x-z plane (y -> -y): the right main wing from the left.

    Positions and translations are vectors (y component flips), nodal rotations are pseudo-
    vectors (x and z components flip); triangles are re-ordered so that their normal stays +z.
    Every mass property transforms exactly, so nothing is recomputed from the FE model."""
    import copy

    S3 = np.diag([1.0, -1.0, 1.0])   # proper vectors
    P3 = np.diag([-1.0, 1.0, -1.0])  # pseudo-vectors (rotations)
    N = rw.n_nodes
    s6 = np.tile(np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0]), N)
    m = rw.mesh
    mesh = Mesh(nodes=m.nodes @ S3, triangles=m.triangles[:, [0, 2, 1]].copy(), beams=m.beams,
                beam_stiffener=m.beam_stiffener, node_sets=m.node_sets, stations=-m.stations,
                rows=m.rows)
    s3 = np.tile(np.array([1.0, -1.0, 1.0]), N)
    M_tt = sp.diags(s3) @ rw.M_tt @ sp.diags(s3)
    out = ReducedWing(
        design=rw.design, mesh=mesh, omega2=rw.omega2, phi=rw.phi * s6[:, None],
        psi_c=(s6[:, None] * rw.psi_c) @ np.diag([1, -1, 1, -1, 1, -1.0]), mass=rw.mass,
        com=S3 @ rw.com, inertia_origin=S3 @ rw.inertia_origin @ S3,
        inertia_com=S3 @ rw.inertia_com @ S3, m_trans_flex=S3 @ rw.m_trans_flex,
        m_rot_flex=P3 @ rw.m_rot_flex, M_tt=M_tt.tocsr(), element_mass=rw.element_mass,
        elastic_axis={k: (-v if k in ("y_w", "y_center") else v.copy())
                      for k, v in rw.elastic_axis.items()},
        info=dict(rw.info, mirrored=True), n_normal_modes=rw.n_normal_modes)
    out.info = copy.deepcopy(out.info)
    from orni_exudyn.multibody.bridge import ffrf_interface_data

    out.cms_data = ffrf_interface_data(out)
    return out


def run_wings(res) -> dict:
    """The reduced wings (left, right, tail) a saved run flew, from its recorded designs;
    refuses (InputError naming RUN_DIR) a design whose content changed since the run."""

    rec = res.extra.get("designs") or {}
    out = {}
    for key, name in (("main_wing", "main_design"), ("tail_wing", "tail_design")):
        r = rec.get(key) or {}
        src = r.get("source") or res.config.get(name) or key
        try:
            d = load_design(src)
        except DesignError as e:
            raise InputError(f"the run's {key} cannot be loaded ({e})", "RUN_DIR") from None
        if r.get("content_hash") and d.content_hash() != r["content_hash"]:
            raise InputError(f"the {key} design {src} changed since the run (content hash "
                             f"{d.content_hash()[:12]}, the run's {r['content_hash'][:12]})",
                             "RUN_DIR")
        n = sum(1 for k in res.series if k.startswith(f"q_{'left' if key == 'main_wing' else 'tail'}_"))
        # the run recorded every coordinate: normal modes and the static-correction shapes
        red = d.reduction
        shapes = red.get("inertial_shapes", 0) + (0 if d.planform["symmetric"]
                                                  else red.get("strip_shapes", 0))
        out[key] = reduce_wing(d, n_modes=(n - shapes) if n > shapes else None)
    return {"left": out["main_wing"], "right": mirror_wing(out["main_wing"]),
            "tail": out["tail_wing"]}
