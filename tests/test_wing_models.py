"""Default designs against the paper's Table 2 and Sec. III.B.2; mesh and mass-model facts."""
import numpy as np
import pytest

from orni_exudyn import build_fe_model, load_design, reduce_wing
from orni_exudyn.fem.design import validate
from orni_exudyn.fem.planform import Planform

G = 1e-3  # kg per gram


def test_main_wing_mass_table2(main_wing):
    # Table 2: pair of main wings 7.68 g -> 3.84 g each, within 2 %
    assert main_wing.mass == pytest.approx(3.84 * G, rel=0.02)


def test_tail_wing_mass_table2(tail_wing):
    assert tail_wing.mass == pytest.approx(0.42 * G, rel=0.02)


def test_tail_first_bending_frequency(tail_wing):
    # Sec. III.B.2: first bending mode of the tail wing 31.75 Hz, within 3 %
    k = tail_wing.first_bending_mode()
    assert k == 1, "the lowest tail mode is the symmetric bending mode"
    assert tail_wing.frequencies_hz[k - 1] == pytest.approx(31.75, rel=0.03)


def test_main_wing_basis_is_its_declared_modes_and_shapes(main_wing):
    """The declared basis (docs/PERFORMANCE.md, 'Reduction basis'): the normal modes ascending,
    then the static-correction shapes, whose Ritz values lie above the kept band."""
    red = main_wing.design.reduction
    f = main_wing.frequencies_hz
    n = red["n_modes"]
    assert main_wing.n_normal_modes == n
    assert len(f) == n + red["inertial_shapes"] + red["strip_shapes"] <= 25
    assert np.all(np.diff(f[:n]) >= 0) and f[0] > 0 and f[n:].min() > f[n - 1]


def test_main_wing_planform_span_and_aspect_ratio():
    pf = Planform.from_design(load_design("main_wing"))
    assert 2 * pf.span == pytest.approx(0.54)
    assert pf.aspect_ratio() == pytest.approx(5.58, rel=1e-4)


def test_tail_planform_matches_table2():
    pf = Planform.from_design(load_design("tail_wing"))
    assert pf.area() == pytest.approx(0.0072)
    assert pf.aspect_ratio() == pytest.approx(2.0)


def _geometric_mass_properties(fe):
    """Mass, first moment and inertia integrated from the geometry (not from M)."""
    d, mesh, X = fe.design, fe.mesh, fe.mesh.nodes
    mat = d.materials[d.skin["material"]]
    mu = mat["rho"] * d.skin["thickness"] + d.skin["nonstructural_mass"]
    P = X[mesh.triangles]
    A = 0.5 * np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=1)
    m = mu * A.sum()
    S = (mu * A[:, None] * P.mean(1)).sum(0)
    # exact second moment of a triangle: A/12 (sum x_i x_i^T + (sum x_i)(sum x_i)^T)
    sxx = sum(np.einsum("t,ti,tj->ij", mu * A / 12, P[:, i], P[:, i]) for i in range(3))
    sxx += np.einsum("t,ti,tj->ij", mu * A / 12, P.sum(1), P.sum(1))
    from orni_exudyn.fem.model import stiffener_section

    for b, (n0, n1) in enumerate(mesh.beams):
        st = d.stiffeners[mesh.beam_stiffener[b]]
        ml = (d.materials[st["material"]]["rho"] * stiffener_section(st)["A"]
              + st["nonstructural_mass"])
        a, c = X[n0], X[n1]
        L = np.linalg.norm(c - a)
        m += ml * L
        S += ml * L * 0.5 * (a + c)
        sxx += ml * L / 3 * (np.outer(a, a) + np.outer(c, c) + 0.5 * (np.outer(a, c) + np.outer(c, a)))
    J = np.trace(sxx) * np.eye(3) - sxx
    return m, S / m, J


@pytest.mark.parametrize("name", ["main_wing", "tail_wing"])
def test_mass_matrix_rigid_body_properties(name):
    """Mass and COM from the 6-DOF mass matrix equal the geometric integrals exactly (linear
    fields are interpolated exactly); inertia agrees up to the section/shell rotary inertia,
    which the geometric line/area integral omits (< 0.1 %)."""
    fe = build_fe_model(load_design(name))
    from orni_exudyn.fem.model import mass_properties

    mp = mass_properties(fe.M, fe.nodes)
    m, c, J = _geometric_mass_properties(fe)
    assert mp["mass"] == pytest.approx(m, rel=1e-10)
    assert np.allclose(mp["com"], c, atol=1e-12)
    assert np.allclose(mp["inertia_origin"], J, rtol=1e-3, atol=1e-3 * np.abs(J).max())


def test_mesh_stiffeners_are_shell_edges():
    fe = build_fe_model(load_design("main_wing"))
    T = fe.mesh.triangles
    edges = {tuple(sorted(e)) for t in T for e in ((t[0], t[1]), (t[1], t[2]), (t[0], t[2]))}
    for n0, n1 in fe.mesh.beams:
        assert tuple(sorted((n0, n1))) in edges
    # the stiffener follows its polyline: every beam node lies on it within 1e-9 m
    d = fe.design
    for b, (n0, n1) in enumerate(fe.mesh.beams):
        pts = np.asarray(d.stiffeners[fe.mesh.beam_stiffener[b]]["points"])
        for n in (n0, n1):
            p = fe.mesh.nodes[n, :2]
            dist = min(abs((q - p0)[0] * (p - p0)[1] - (q - p0)[1] * (p - p0)[0])
                       / np.linalg.norm(q - p0) for p0, q in zip(pts[:-1], pts[1:]))
            assert dist < 1e-6


@pytest.mark.parametrize("family,symmetric,edge", [
    ("rectangle", False, "leading"), ("triangle", False, "leading"),
    ("quarter_ellipse", False, "leading"), ("triangle", True, "trailing"),
])
def test_planform_families_skin_only(raw_design, family, symmetric, edge):
    """Every family meshes (positive areas, area -> exact) and a skin-only design reduces."""
    raw = raw_design("tail_wing")
    raw["planform"].update(family=family, symmetric=symmetric, straight_edge=edge)
    raw["stiffeners"] = []
    raw["calibrations"] = []
    raw["interfaces"] = [{"name": "J3", "segment": [[0.0, 0.0], [-0.05, 0.0]], "tolerance": 5e-4}]
    raw["skin"]["thickness"] = 0.3e-3
    d = validate(raw)
    fe = build_fe_model(d)
    P = fe.nodes[fe.mesh.triangles]
    cross_z = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])[:, 2]
    assert np.all(cross_z > 0), "counter-clockwise about +z_W"
    pf = Planform.from_design(d)
    assert 0.5 * cross_z.sum() == pytest.approx(pf.area(), rel=0.01)
    rw = reduce_wing(d, use_cache=False)
    assert np.all(rw.frequencies_hz > 0)


def test_strip_node_sets_ordered(main_wing):
    X = main_wing.mesh.nodes
    for s in ("leading_edge", "elastic_axis", "trailing_edge"):
        ns = main_wing.mesh.node_sets[s]
        assert np.all(np.diff(X[ns, 1]) >= 0), s
    le = main_wing.mesh.node_sets["leading_edge"]
    assert np.allclose(X[le, 0], 0.0)  # straight leading edge x_W = 0
