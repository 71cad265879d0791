"""FE exchange (fem/exchange.py): a built-in design exported as an FE tool's Matrix Market
export and read back gives the same wing, whatever the export's DOF ordering or node
numbering; bad exports get one line naming the manifest field."""
from __future__ import annotations

import json
import re
import shutil

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp

from orni_exudyn import cli
from orni_exudyn.fem.design import load_design
from orni_exudyn.errors import DesignError
from orni_exudyn.fem.exchange import DOF_LABELS, export_matrix_market
from orni_exudyn.multibody.wingmodel import reduce_wing


@pytest.fixture(scope="module")
def tail_export(tmp_path_factory):
    d = tmp_path_factory.mktemp("tail_export")
    export_matrix_market(load_design("tail_wing"), d)
    return d


@pytest.fixture(scope="module")
def tail_reference():
    return reduce_wing("tail_wing", use_cache=False)


def _copy(src, tmp_path, name="x"):
    d = tmp_path / name
    shutil.copytree(src, d)
    return d


def _modes_json(capsys, path) -> dict:
    assert cli.main(["modes", str(path), "--json", "--no-cache"]) == 0
    return json.loads(capsys.readouterr().out)


def test_round_trip_through_the_cli_reproduces_frequencies_and_mass(tmp_path, capsys,
                                                                     tail_reference):
    # the check: export, then `modes DIR --json`, frequencies to 1e-6 and the mass
    assert cli.main(["export", "tail_wing", "--format", "matrix-market",
                     "--out", str(tmp_path / "t")]) == 0
    capsys.readouterr()
    s = _modes_json(capsys, tmp_path / "t")
    f_ref = tail_reference.frequencies_hz
    np.testing.assert_allclose(s["frequencies_hz"], f_ref, rtol=1e-6)
    assert s["mass_kg"] == pytest.approx(tail_reference.mass, rel=1e-9)
    assert s["mode_kinds"] == [d["kind"] for d in tail_reference.classify_modes()]
    assert s["source"].endswith("wing.toml")


@pytest.mark.slow
def test_main_wing_round_trip_gives_the_same_strips_and_elastic_axis(tmp_path):
    from orni_exudyn.aero.strips import build_strips

    export_matrix_market(load_design("main_wing"), tmp_path)
    a = reduce_wing("main_wing", use_cache=False)
    b = reduce_wing(tmp_path, use_cache=False)
    np.testing.assert_allclose(b.frequencies_hz, a.frequencies_hz, rtol=1e-6)
    assert b.mass == pytest.approx(a.mass, rel=1e-9)
    np.testing.assert_allclose(b.elastic_axis["x_over_c"], a.elastic_axis["x_over_c"],
                               atol=1e-9, equal_nan=True)
    sa, sb = build_strips(a), build_strips(b)
    for k in ("p2", "p3", "p4", "ea", "pair"):   # the same mesh nodes carry the strips
        np.testing.assert_array_equal(getattr(sb, k), getattr(sa, k))
    np.testing.assert_allclose(sb.chord, sa.chord, rtol=1e-12)


def _permuted_export(src, tmp_path, order):
    """Rewrite the matrices with the six DOFs of every node in ``order``."""
    d = _copy(src, tmp_path, "perm")
    N = sum(1 for ln in open(d / "nodes.csv") if ln[0].isdigit())
    k = [DOF_LABELS.index(o) for o in order]
    perm = (6 * np.arange(N)[:, None] + np.asarray(k)[None, :]).ravel()  # file row -> ours
    for f in ("stiffness.mtx", "mass.mtx"):
        A = sp.csr_matrix(scipy.io.mmread(str(d / f)))
        scipy.io.mmwrite(str(d / f), sp.coo_matrix(A[perm][:, perm]), precision=17)
    t = (d / "wing.toml").read_text()
    t = re.sub(r"dof_order = \[.*\]", "dof_order = " + json.dumps(order), t)
    (d / "wing.toml").write_text(t)
    return d


def test_another_dof_order_reads_the_same_wing(tail_export, tmp_path, tail_reference):
    order = ["ROTZ", "UY", "ROTX", "UZ", "UX", "ROTY"]
    d = _permuted_export(tail_export, tmp_path, order)
    rw = reduce_wing(d, use_cache=False)
    np.testing.assert_allclose(rw.frequencies_hz, tail_reference.frequencies_hz, rtol=1e-9)
    assert rw.mass == pytest.approx(tail_reference.mass, rel=1e-12)
    np.testing.assert_allclose(rw.phi, tail_reference.phi, atol=1e-9 * abs(rw.phi).max())
    # read with the default order they are another wing: a permutation inside every node
    # leaves the frequencies alone (a similarity transform) but not the mass or the shapes
    t = (d / "wing.toml").read_text()
    (d / "wing.toml").write_text(re.sub(r"dof_order = \[.*\]",
                                        'dof_order = ["UX","UY","UZ","ROTX","ROTY","ROTZ"]', t))
    try:
        w = reduce_wing(d, use_cache=False)
    except DesignError:   # e.g. not positive definite
        return
    assert abs(w.mass / tail_reference.mass - 1) > 1e-3


def test_an_equation_map_with_foreign_node_ids_reads_the_same_wing(tail_export, tmp_path,
                                                                   tail_reference):
    """ANSYS-like: node ids with gaps, equations numbered in a shuffled order, a map file."""
    d = _copy(tail_export, tmp_path, "map")
    rng = np.random.default_rng(3)
    lines = [ln.split(",") for ln in open(d / "nodes.csv") if ln[0].isdigit()]
    N = len(lines)
    new_id = {i + 1: 1000 + 7 * i for i in range(N)}
    ren = lambda v: str(new_id[int(v)])  # noqa: E731
    (d / "nodes.csv").write_text("NODE X Y Z\n" + "".join(
        f"{ren(p[0])} {p[1]} {p[2]} {p[3]}" for p in lines))
    for f, ncol in (("shells.csv", 3), ("beams.csv", 2)):
        rows = [ln.strip().split(",") for ln in open(d / f) if ln[0].isdigit()]
        (d / f).write_text("".join(",".join([ren(v) for v in r[:ncol]] + r[ncol:]) + "\n"
                                   for r in rows))
    t = (d / "wing.toml").read_text()
    t = re.sub(r"^(\w+) = \[([\d, ]+)\]$",
               lambda m: f"{m.group(1)} = [{', '.join(ren(v) for v in m.group(2).split(','))}]",
               t, flags=re.M)
    t = t.replace('dof_order = ["UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ"]',
                  'dof_map = "dofs.mapping"')
    (d / "wing.toml").write_text(t)
    eq_of = rng.permutation(6 * N)            # our DOF j is the file's equation eq_of[j] + 1
    with open(d / "dofs.mapping", "w") as f:
        f.write("Matrix Eqn   Node   DOF\n")
        for j in np.argsort(eq_of):
            f.write(f"{eq_of[j] + 1} {new_id[j // 6 + 1]} {DOF_LABELS[j % 6]}\n")
    inv = np.argsort(eq_of)                   # file equation e -> our DOF inv[e]
    for f in ("stiffness.mtx", "mass.mtx"):
        A = sp.csr_matrix(scipy.io.mmread(str(d / f)))
        scipy.io.mmwrite(str(d / f), sp.coo_matrix(A[inv][:, inv]), precision=17)
    rw = reduce_wing(d, use_cache=False)
    np.testing.assert_allclose(rw.frequencies_hz, tail_reference.frequencies_hz, rtol=1e-9)
    assert rw.mass == pytest.approx(tail_reference.mass, rel=1e-12)


@pytest.mark.slow
def test_a_flight_with_the_imported_wings_equals_the_built_in_one(tmp_path):
    """Tethered FSI run with both wings imported: the same loads as the built-in designs."""
    from orni_exudyn.multibody.tunnel import tethered, tethered_summary

    export_matrix_market(load_design("main_wing"), tmp_path / "m")
    export_matrix_market(load_design("tail_wing"), tmp_path / "t")
    a = tethered_summary(*tethered(12.0, 5.4, 3.21, duration=0.04))
    b = tethered_summary(*tethered(12.0, 5.4, 3.21, duration=0.04,
                                   main_design=str(tmp_path / "m"),
                                   tail_design=str(tmp_path / "t")))
    assert b["mean_lift_N"] != 0.0
    for k in ("mean_lift_N", "mean_thrust_N", "mean_tip_P1_dz_m", "p2p_lift_N"):
        assert b[k] == pytest.approx(a[k], rel=1e-9, abs=1e-12), k


def test_the_cache_key_follows_the_file_content(tail_export, tmp_path):
    d = _copy(tail_export, tmp_path, "c")
    h0 = load_design(d).content_hash()
    assert load_design(_copy(tail_export, tmp_path, "c2")).content_hash() == h0  # not the path
    A = sp.csr_matrix(scipy.io.mmread(str(d / "stiffness.mtx")))
    scipy.io.mmwrite(str(d / "stiffness.mtx"), sp.coo_matrix(1.01 * A), precision=17)
    assert load_design(d).content_hash() != h0


# ---------------------------------------------------------------- bad exports
def _edit_manifest(d, old, new):
    t = (d / "wing.toml").read_text()
    assert re.search(old, t, flags=re.M), old
    (d / "wing.toml").write_text(re.sub(old, new, t, count=1, flags=re.M))


def _write_matrix(d, name, A):
    scipy.io.mmwrite(str(d / name), sp.coo_matrix(A), precision=17)


def _K(d):
    return sp.csr_matrix(scipy.io.mmread(str(d / "stiffness.mtx")))


def _bad_not_square(d):
    _write_matrix(d, "stiffness.mtx", _K(d)[:-6])


def _bad_not_symmetric(d):
    K = _K(d).tolil()
    K[10, 20] = K[10, 20] + 1e-3 * abs(K).max()
    _write_matrix(d, "stiffness.mtx", K)


def _bad_size(d):
    lines = (d / "nodes.csv").read_text().splitlines()
    (d / "nodes.csv").write_text("\n".join(lines + [f"99999,{-0.01},{0.0},{0.0}"]) + "\n")


def _bad_indefinite(d):
    K = _K(d).tolil()
    K[6 * 200 + 2, 6 * 200 + 2] = -1e3 * abs(K).max()   # a node away from the clamp
    _write_matrix(d, "stiffness.mtx", K)


def _bad_missing_set(d):
    _edit_manifest(d, r"^J3 = .*$", "")


def _bad_set_node(d):
    _edit_manifest(d, r"^J3 = \[", "J3 = [4242, ")


def _bad_missing_file(d):
    (d / "mass.mtx").unlink()


def _bad_not_mtx(d):
    (d / "mass.mtx").write_text("this is not a matrix\n")


def _bad_dof_order(d):
    _edit_manifest(d, r"^dof_order = .*$", 'dof_order = ["UX", "UY", "UZ", "UX", "ROTY", "ROTZ"]')


def _bad_key(d):
    _edit_manifest(d, r"^\[fe\]$", "[fe]\nmatrix_scale = 2.0")


def _bad_shell_node(d):
    with open(d / "shells.csv", "a") as f:
        f.write("1,2,777777\n")


def _bad_negative_mass(d):
    M = sp.csr_matrix(scipy.io.mmread(str(d / "mass.mtx")))
    _write_matrix(d, "mass.mtx", -M)


BAD = [  # (edit, field named in the message, words in the message)
    (_bad_not_square, "fe.stiffness", "not square"),
    (_bad_not_symmetric, "fe.stiffness", "not symmetric"),
    (_bad_size, "fe.stiffness", "nodes x 6 DOF"),
    (_bad_indefinite, "fe.stiffness", "not positive definite once the interface is fixed"),
    (_bad_missing_set, "reduction.interfaces", "has no node set"),
    (_bad_set_node, "sets.J3", "not in the node table"),
    (_bad_missing_file, "fe.mass", "file not found"),
    (_bad_not_mtx, "fe.mass", "Matrix Market"),
    (_bad_dof_order, "fe.dof_order", "not allowed"),
    (_bad_key, "fe.matrix_scale", "unknown key"),
    (_bad_shell_node, "fe.shells", "not in the node table"),
    (_bad_negative_mass, "fe.mass", "negative diagonal"),
]


@pytest.mark.parametrize("edit,field,words", BAD, ids=[b[0].__name__[5:] for b in BAD])
def test_a_bad_export_gets_one_line_naming_the_field(edit, field, words, tail_export, tmp_path,
                                                     capsys):
    d = _copy(tail_export, tmp_path)
    edit(d)
    assert cli.main(["modes", str(d), "--no-cache"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert f"field '{field}'" in err and words in err, err


def test_a_folder_without_manifest_and_exporting_an_export_are_refused(tail_export, tmp_path,
                                                                       capsys):
    assert cli.main(["modes", str(tmp_path), "--no-cache"]) == 2
    assert "without a wing.toml manifest" in capsys.readouterr().err
    assert cli.main(["export", str(tail_export), "--out", str(tmp_path / "y")]) == 2
    assert "already an FE export" in capsys.readouterr().err
