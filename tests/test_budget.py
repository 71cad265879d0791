"""The trim budget (orni_exudyn/multibody/budget.py): the strip-theory terms add up to the strip loads,
the conventions of the period means, the momenta against Exudyn's own mass matrix, and the
closure of the budget (every source and the momentum change) on one period of a real flight."""
import math
import numpy as np
import pytest

from orni_exudyn.multibody import budget as B
from orni_exudyn.aero.mst import ATTACHED, DYNAMIC_STALL, SEPARATED, MSTParams, strip_loads
from orni_exudyn.aero.tail import TailParams, tail_loads


def _strip_args(n=400, seed=3):
    """Random strips of a flapping wing, from attached to separated."""
    rng = np.random.default_rng(seed)
    return {"c": rng.uniform(0.03, 0.12, n), "dy": rng.uniform(0.005, 0.01, n),
            "U": 5.4, "hdot": rng.uniform(-8, 8, n), "hddot": rng.uniform(-3e3, 3e3, n),
            "theta": rng.uniform(-0.6, 0.6, n), "theta_dot": rng.uniform(-60, 60, n),
            "theta_ddot": rng.uniform(-2e4, 2e4, n), "theta_bar": rng.uniform(-0.1, 0.3, n),
            "theta_a": 0.15, "omega": 2 * math.pi * 12}


@pytest.mark.parametrize("params", [MSTParams(aspect_ratio=5.58),
                                    MSTParams(aspect_ratio=5.58, cmac=-0.02, ds_suction=False),
                                    MSTParams(aspect_ratio=5.58, ds_limit="clip")],
                         ids=["default", "cmac_no_ds_suction", "clip"])
def test_strip_terms_add_up_to_the_strip_loads_in_every_regime(params):
    args = _strip_args()
    alpha0 = np.random.default_rng(4).uniform(-0.05, 0.05, len(args["c"]))
    terms, full = B.strip_terms(args, params, alpha0)
    ref = strip_loads(**args, params=params, alpha0=alpha0)
    for k in ("N", "Fx", "M_le"):
        assert np.array_equal(full[k], ref[k])
    reg = full["regime"]
    assert {ATTACHED, DYNAMIC_STALL, SEPARATED} <= set(np.unique(reg).tolist())
    for i, k in enumerate(("N", "Fx", "M_le")):
        tot = sum(t[i] for t in terms.values())
        # the terms are differences of strip_loads calls: rounding of loads of <= 1 N
        assert np.abs(tot - full[k]).max() < 1e-12, k
    att = reg == ATTACHED
    # each term belongs to its regime only
    for name in ("circulatory", "apparent_mass", "suction", "friction", "camber_drag"):
        assert not np.any(np.concatenate(terms[name])[np.tile(~att, 3)])
    for name, r in (("dynamic_stall", DYNAMIC_STALL), ("separated", SEPARATED)):
        assert not np.any(np.concatenate(terms[name])[np.tile(reg != r, 3)])
    # the attached terms are DeLaurier's (mst.py's docstring), from the returned angles
    assert np.array_equal(terms["circulatory"][0][att], full["N_c"][att])
    assert np.array_equal(terms["apparent_mass"][0][att], full["N_a"][att])
    c, dy, U = args["c"], args["dy"], args["U"]
    qUV = 0.5 * params.rho * c * dy * U * full["V"]
    a_qc = full["alpha_eff"] + args["theta_bar"]
    fade = (np.exp(-(full["alpha_le"] / params.suction_fade) ** 2) if params.suction_fade
            else 1.0)                  # the efficiency fading with the leading-edge angle
    Ts = params.eta_s * fade * 2 * math.pi * (a_qc - 0.25 * c * args["theta_dot"] / U) ** 2 * qUV
    Vx = U * np.cos(args["theta"]) - args["hdot"] * np.sin(args["theta"] - args["theta_a"])
    Df = 0.89 / np.log10(U * c / params.nu) ** 2.58 * 0.5 * params.rho * c * dy * Vx ** 2
    for name, want in (("suction", Ts), ("friction", -Df),
                       ("camber_drag", 2 * math.pi * alpha0 * a_qc * qUV)):
        assert np.allclose(terms[name][1][att], want[att], rtol=1e-12, atol=1e-15), name
    Mac = params.cmac * qUV * c
    assert np.allclose(terms["circulatory"][2][att], (-0.25 * c * full["N_c"] + Mac)[att],
                       rtol=1e-12, atol=1e-15)


def test_strip_resultants_are_linear_and_the_tail_split_adds_up():
    rng = np.random.default_rng(5)
    n = 27
    th = rng.uniform(-0.5, 0.5, n)
    r2, rea, rpr = (rng.uniform(-0.2, 0.2, (n, 3)) for _ in range(3))
    has = rng.uniform(size=n) > 0.2
    a, b = (rng.normal(size=(3, n)) for _ in range(2))
    Fa, Ta = B.strip_resultants(*a, th, r2, rea, rpr, has)
    Fb, Tb = B.strip_resultants(*b, th, r2, rea, rpr, has)
    F, T = B.strip_resultants(*(a + b), th, r2, rea, rpr, has)
    assert np.allclose(Fa + Fb, F, atol=1e-13) and np.allclose(Ta + Tb, T, atol=1e-13)
    # one strip with a PAIR node: the moment about the wing origin is r2 x F - M e_y
    one = B.strip_resultants(np.array([1.0]), np.array([0.2]), np.array([0.3]),
                             np.array([0.1]), r2[:1], rea[:1], rpr[:1], np.array([True]))
    F1 = np.array([0.2 * math.cos(0.1) - math.sin(0.1), 0.0,
                   0.2 * math.sin(0.1) + math.cos(0.1)])
    C = np.cross(r2[0] - rea[0], F1) - [0, 0.3, 0]
    d = rpr[0] - rea[0]
    # the pair carries C's part normal to d (the kernel's force pair; d C = 0 for the wings)
    want = np.cross(rea[0], F1) + C - d * (d @ C) / (d @ d)
    assert np.allclose(one[0], F1) and np.allclose(one[1], want, atol=1e-14)
    tl = tail_loads(5.3, 0.4, 0.7, 0.1, 0.05, 0.0, 0.2, TailParams())
    tt = B.tail_terms(tl, 0.1, 0.05, [-0.2, 0.0, 0.01])
    F = tt["lift"][0] + tt["drag"][0]
    assert np.allclose(F[[0, 2]], tl["F_xz"], atol=1e-15) and F[1] == 0.0
    # lift normal to the tail's relative wind, drag along it: the air moves along
    # (-cos a, sin a) in tail-chord axes (tail.py), which are inclined by theta - delta_e
    a, g = tl["alpha_hat"], 0.1 - 0.05
    wind = np.array([-math.cos(a - g), 0.0, math.sin(a - g)])
    assert abs(tt["lift"][0] @ wind) < 1e-15
    assert tt["drag"][0] @ wind == pytest.approx(tl["D"], rel=1e-12)
    assert np.linalg.norm(tt["lift"][0]) == pytest.approx(abs(tl["L"]), rel=1e-12)


def test_period_means_conventions_and_the_closure_of_a_point_mass():
    """A force F at an arm from r_B: x, z its components, m = -M_y (a lift behind r_B pitches
    the nose down); with P changing by (F + W) T the closure is exact."""
    N, T = 10, 0.1
    F = np.tile([0.3, 0.0, 1.0], (N, 1))
    arm = np.tile([-0.1, 0.0, 0.0], (N + 1, 1))        # behind r_B
    W = np.array([0.0, 0.0, -0.5])
    P0 = np.array([0.4, 0.0, 0.0])
    P1 = P0 + (F[0] + W) * T
    loads = {"tail.lift": ("tail", F, np.zeros((N, 3)))}
    arms = {"tail": arm}
    Mg = np.zeros((N + 1, 3))
    H0 = np.zeros(3)
    H1 = H0 + np.cross(arm[0], F[0]) * T                # v_B parallel to P: no moving-point term
    vB = np.tile([5.0, 0.0, 0.0], (N + 1, 1))
    P = np.tile(P0, (N + 1, 1))
    out = B.period_means(T, loads, arms, W, Mg, P0, P1, H0, H1, vB, P)
    s = out["sources"]
    assert s["tail.lift"] == pytest.approx({"x_N": 0.3, "z_N": 1.0, "m_Nm": -0.1})
    assert s["gravity"] == pytest.approx({"x_N": 0.0, "z_N": -0.5, "m_Nm": 0.0})
    assert s["inertial"] == pytest.approx({"x_N": -0.3, "z_N": -0.5, "m_Nm": 0.1})
    assert all(abs(v) < 1e-14 for v in out["sum"].values())


# ---------------------------------------------------------------------------- real flight
@pytest.fixture(scope="module")
def period_map():
    from orni_exudyn.multibody.orbit import PeriodMap

    pm = PeriodMap(12.0, launch={"initial_altitude": 500.0})
    return pm, pm.warmup(None, 4.0)      # to the first flap-phase-0 instant after the ramp


def test_momenta_are_those_of_exudyns_mass_matrix(period_map):
    """P and H of every body (body_momenta) against Exudyn's system mass matrix times the
    velocities, rows of the rigid nodes: the momenta conjugate to their translations and
    (body-frame) rotations, in a flapping, elastically deformed state."""
    import exudyn as exu

    pm, s = period_map
    m = pm.model
    pm.write_state(s)
    solver = exu.MainSolverImplicitSecondOrder()
    solver.InitializeSolver(m.mbs, m.simulation_settings())
    solver.ComputeMassMatrix(m.mbs)
    sd = m.mbs.systemData
    u = np.asarray(sd.GetODE2Coordinates())
    ut = np.asarray(sd.GetODE2Coordinates_t())
    p_gen = np.asarray(solver.GetSystemMassMatrix()) @ ut
    smp = B.MomentumSampler(m)
    for key, kind, nr, nm, props in smp.bodies:
        p, A, v, om = smp._pose(nr, u, ut)
        q = None if nm is None else u[smp.ltg[nm]]
        qd = None if nm is None else ut[smp.ltg[nm]]
        P, H = B.body_momenta(kind, props, p, A, v, om, q, qd)
        if q is not None:    # the elastic terms matter far above the tolerances below
            P0, H0 = B.body_momenta(kind, props, p, A, v, om, 0 * q, 0 * qd)
            assert np.abs(P - P0).max() > 1e-7 * np.abs(P).max(), key
            assert np.abs(H - H0).max() > 1e-7 * np.abs(H).max(), key
        i = smp.ltg[nr]
        assert np.allclose(p_gen[i[:3]], P, rtol=0, atol=1e-14 + 1e-12 * np.abs(P).max()), key
        assert np.allclose(p_gen[i[3:6]], A.T @ H, rtol=0,
                           atol=1e-16 + 1e-12 * np.abs(H).max()), key


def test_budget_of_one_period_of_a_free_flight_closes(period_map):
    """One period flown from the state after the start ramp (accelerating, not trimmed): the
    sources add up to the loads the coupling applied (split errors of rounding), and every
    source plus the momentum change closes to the step's accuracy. The closure is not exact:
    the generalized-alpha velocity update integrates the algorithmic accelerations, so the
    momentum change over a window differs from h sum(F) by about h (F_before - F_last) / 2,
    the boundary term of the change of the loads over the window (0.26 N of thrust change
    here: 8e-4 N)."""
    pm, s = period_map
    b = B.fly_budget(pm, s)
    assert "error" not in b, b.get("error")
    ck = b["checks"]
    assert ck["split_error_N"] < 1e-12 and ck["applied_error_N"] < 1e-12
    src = b["sources"]
    names = {f"{w}_wing.{t}" for w in ("left", "right") for t in B.WING_TERMS} | {
        "tail.lift", "tail.drag", "fuselage_drag", "gravity", "inertial"}
    assert set(src) == names
    # symmetric longitudinal flight: the two wings alike
    for t in B.WING_TERMS:
        for k in ("x_N", "z_N", "m_Nm"):
            assert src[f"left_wing.{t}"][k] == pytest.approx(src[f"right_wing.{t}"][k],
                                                             abs=1e-9)
    assert src["gravity"]["z_N"] == pytest.approx(-pm.model.total_mass * 9.81, rel=1e-3)
    tot = b["sum"]
    bt = ck["boundary_term"]
    assert abs(tot["x_N"]) < 1e-3 and abs(tot["z_N"]) < 1e-3 and abs(tot["m_Nm"]) < 1e-4
    # the closure is the integrator's boundary term (see the docstring) to 10 %
    assert abs(tot["x_N"] - bt["x_N"]) < 0.1 * abs(bt["x_N"]) + 5e-5
    assert abs(tot["z_N"] - bt["z_N"]) < 0.1 * abs(bt["z_N"]) + 5e-5


def test_the_batched_split_equals_the_step_by_step_one():
    """fly_budget splits all steps at once (step_sources_batch): the strip terms on (steps,
    strips) arrays and the vectorised resultants equal the per-step functions to rounding."""
    steps = [_strip_args(n=54, seed=s) for s in (4, 5, 6)]
    params = MSTParams(aspect_ratio=5.58, ds_limit="clip")
    stacked = {k: B._stack_steps([a[k] for a in steps]) for k in steps[0]}
    terms_b, _ = B.strip_terms(stacked, params)
    rng = np.random.default_rng(7)
    r2, rea, rpr = (rng.normal(0, 0.1, (3, 54, 3)) for _ in range(3))
    has_pair = rng.random(54) > 0.3
    for name in B.WING_TERMS:
        N, Fx, M = (np.broadcast_to(np.asarray(x), (3, 54)) for x in terms_b[name])
        Fb, Tb = B.strip_resultants_batch(N, Fx, M, stacked["theta"], r2, rea, rpr, has_pair)
        for k, a in enumerate(steps):
            t1, _ = B.strip_terms(a, params)
            for x_b, x_1 in zip(terms_b[name], t1[name]):
                assert np.allclose(np.broadcast_to(x_b, (3, 54))[k], x_1, rtol=1e-13,
                                   atol=1e-15), name
            F1, T1 = B.strip_resultants(*t1[name], a["theta"], r2[k], rea[k], rpr[k],
                                        has_pair)
            assert np.allclose(Fb[k], F1, rtol=1e-12, atol=1e-15)
            assert np.allclose(Tb[k], T1, rtol=1e-12, atol=1e-15)
