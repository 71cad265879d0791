"""studies/trend_decomposition.py's pure helpers (no Exudyn): central differences, the trend
dS/df = -J^-1 dF/df and its exact decomposition by source, the trims' finite differences."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

_P = Path(__file__).resolve().parents[1] / "studies" / "trend_decomposition.py"
_spec = importlib.util.spec_from_file_location("trend_decomposition", _P)
td = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(td)


def _linear_case(seed=1):
    """Sources with random linear forces F_s(U, theta, delta, f); tail carries the moment."""
    rng = np.random.default_rng(seed)
    A = {s: rng.normal(size=(2, 4)) for s in td.SOURCES}
    A["fuselage"][1] = 0.0
    Am = rng.normal(size=4)
    Am[2] = 3.0   # tail authority: M_delta well away from 0
    return A, Am


def _means(A, Am, x, weight):
    X = {s: A[s] @ x for s in td.SOURCES}
    return {"aero_thrust_N": sum(v[0] for v in X.values()),
            "aero_lift_N": sum(v[1] for v in X.values()) + weight,
            "aero_moment_cg_Nm": float(Am @ x),
            "aero_wing_thrust_N": X["wings"][0], "aero_wing_lift_N": X["wings"][1],
            "aero_fuselage_drag_N": -X["fuselage"][0]}


def test_parse_steps():
    assert td.parse_steps("") == {"U": 0.25, "theta": 0.5, "delta": 0.5, "f": 0.5}
    assert td.parse_steps("df=1, dU=0.1")["f"] == 1.0
    for bad in ("dx=1", "dU", "dU=0", "dU=-1", "dU=nan"):
        with pytest.raises(ValueError):
            td.parse_steps(bad)


def test_derivatives_and_trend_on_a_linear_model():
    A, Am = _linear_case()
    w = 0.78
    x0 = np.array([8.0, 5.0, 1.4, 12.0])
    steps = {"U": 0.25, "theta": 0.5, "delta": 0.5, "f": 0.5}
    plus, minus = {}, {}
    for k, v in enumerate(td.VARS):
        e = np.zeros(4)
        e[k] = steps[v]
        plus[v] = td.split_forces(_means(A, Am, x0 + e, w), w)
        minus[v] = td.split_forces(_means(A, Am, x0 - e, w), w)
    D = td.central_derivatives(plus, minus, steps)
    for s in td.SOURCES:
        np.testing.assert_allclose(D[s], A[s], atol=1e-12)
    np.testing.assert_allclose(D["total"][2], Am, atol=1e-12)
    T = np.vstack([sum(A[s] for s in td.SOURCES), Am])
    want = -np.linalg.solve(T[:, :3], T[:, 3])
    for r_f in (None, np.array([0.01, -0.02, 0.003])):
        dec = td.decompose(D, r_f)
        Tr = T.copy()
        if r_f is not None:
            Tr[:, 3] += r_f
        want = -np.linalg.solve(Tr[:, :3], Tr[:, 3])
        np.testing.assert_allclose(dec["dS_df"], want, rtol=1e-10)
        # the contributions and the elimination's terms sum to the same trend
        np.testing.assert_allclose(np.sum(list(dec["dS_df_contributions"].values()), axis=0),
                                   want, rtol=1e-10)
        el = dec["elimination"]
        assert el["dU_df"] == pytest.approx(want[0], rel=1e-10)
        assert el["N"] == pytest.approx(sum(el["N_terms"].values()))
        assert el["D"] == pytest.approx(sum(el["D_terms"].values()))
        assert el["Zt_f"] == pytest.approx(sum(el["Zt_f_terms"].values()))
        assert sum(el["theta_terms"].values()) == pytest.approx(want[1], rel=1e-10)
        assert sum(el["delta_terms"].values()) == pytest.approx(want[2], rel=1e-10)
        np.testing.assert_allclose(dec["dS_df_force_only"],
                                   -np.linalg.solve(Tr[:2, :2], Tr[:2, 3]), rtol=1e-10)
        assert len(td.explain(dec)) == 3
    sl = dec["slope_X_along_Z0_delta_held"]
    assert sl["value"] == pytest.approx(T[0, 0] - T[0, 1] * T[1, 0] / T[1, 1])
    assert sum(sl["terms"].values()) == pytest.approx(sl["value"])


def test_dominant():
    assert td.dominant({"a": 3.0, "b": -1.0, "c": 0.5}) == ("a", 3.0, True)
    assert td.dominant({"a": 1.0, "b": -1.5, "c": 1.0}) == ("a", 1.0, False)


def test_neighbour_slopes_exact_on_a_parabola():
    S = lambda f: np.array([2 + 0.3 * f - 0.02 * f * f, -f, 0.5 * f * f])  # noqa: E731
    out = td.neighbour_slopes(12.0, S(12.0), [(8.0, S(8.0)), (16.0, S(16.0))])
    np.testing.assert_allclose(out["parabola"]["dS_df"], [0.3 - 0.48, -1.0, 12.0])
    assert [e["to_hz"] for e in out["one_sided"]] == [8.0, 16.0]
    out = td.neighbour_slopes(12.0, S(12.0), [(10.0, S(10.0)), (16.0, S(16.0))])
    np.testing.assert_allclose(out["parabola"]["dS_df"], [0.3 - 0.48, -1.0, 12.0])
    assert "parabola" not in td.neighbour_slopes(12.0, S(12.0), [(16.0, S(16.0))])


def test_trim_state_reads_trim_and_sweep_point():
    t = {"frequency_hz": 12, "mean_speed_mps": 8.6, "mean_pitch_deg": 4.9,
         "tail_angle_deg": 1.4, "converged": True}
    assert td.trim_state(t) == td.trim_state({"trim": t})
    assert td.trim_state(t)["delta"] == 1.4
    with pytest.raises(ValueError):
        td.trim_state({"trim": {"frequency_hz": 12}})


def test_one_sided_derivatives_exact_on_a_linear_model():
    A, Am = _linear_case(2)
    x0 = np.array([6.0, 10.0, 8.0, 8.0])
    steps = {"U": 0.25, "theta": 0.5, "delta": 0.5, "f": 0.5}
    base = td.split_forces(_means(A, Am, x0, 0.5), 0.5)
    for sg in (1, -1):
        other = {}
        for k, v in enumerate(td.VARS):
            e = np.zeros(4)
            e[k] = sg * steps[v]
            other[v] = td.split_forces(_means(A, Am, x0 + e, 0.5), 0.5)
        D = td.one_sided_derivatives(base, other, steps, sg)
        np.testing.assert_allclose(D["tail"], A["tail"], atol=1e-12)
        np.testing.assert_allclose(D["total"][2], Am, atol=1e-12)


def test_screen_from_runs_on_a_linear_model():
    """The screen (orni_exudyn.parametric.trend.screen_from_runs) on the runs of jobs_at over a
    linear model: dU/df = -N/D is the exact trend, ``passes`` is N > 0 and D < 0, and with a
    neighbour orbit on each side dR/df is the central difference of R = -F_tethered there."""
    from orni_exudyn.parametric import trend

    A, Am = _linear_case(3)
    w = 0.6
    o = {"frequency_hz": 12.0, "U": 9.0, "theta": 4.0, "delta": 2.0, "converged": True}
    steps = trend.parse_steps("")

    def run(job):
        x = np.array([job["U"], job["theta"], job["delta"], job["f"]])
        return {"job": job, "means": _means(A, Am, x, w)}

    nb = [(11.0, {**o, "frequency_hz": 11.0, "U": 8.5}),
          (13.0, {**o, "frequency_hz": 13.0, "U": 9.6})]
    jobs = trend.jobs_at(o, steps)
    jobs += [{"f": f, "U": n["U"], "theta": n["theta"], "delta": n["delta"],
              "tag": f"orbit@{f:g}"} for f, n in nb]
    out = trend.screen_from_runs(o, [run(j) for j in jobs], steps, w, nb)
    T = np.vstack([sum(A[s] for s in td.SOURCES), Am])
    assert out["dU_df"] == pytest.approx(-np.linalg.solve(T[:, :3], T[:, 3])[0], rel=1e-9)
    assert out["dU_df"] == pytest.approx(-out["N"] / out["D"], rel=1e-12)
    assert out["passes"] == (out["N"] > 0 and out["D"] < 0)
    Rm = -np.array(td.split_forces(run(jobs[-2])["means"], w)["total"])
    Rp = -np.array(td.split_forces(run(jobs[-1])["means"], w)["total"])
    np.testing.assert_allclose(out["dR_df"], (Rp - Rm) / 2.0, rtol=1e-12)
