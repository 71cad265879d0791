"""The per-step coupling kernel (aero/coupling_kernel.py) against a per-node reference hook.

The reference below is a preStep hook written per node in the global frame, kept in its
mathematics: every strip node rebuilt in the GLOBAL frame from ``GetNodeOutput`` reads
(r = p + A (x + Psi q), v = v_p + omega x A(x + Psi q) + A Psi q_dot), the strip kinematics of
``aero/strips.py`` (``strip_kinematics``, ``section_angle`` on global vectors, one wing frame
per strip), ``section_loads``, nodal forces scattered onto the loaded nodes and summed per body.
The kernel works in the wing frames from one bulk state read and sums over strips instead:
the same equations by another route, so equal loads on the same recorded states are a check
of both (and of the Euler-parameter kinematics in ``rotations.py`` against Exudyn's own)."""
import math

import numpy as np
import pytest

import exudyn as exu

from orni_exudyn.aero import numba_available
from orni_exudyn.aero.strips import section_angle, section_loads, strip_kinematics
from orni_exudyn.aero.tail import tail_loads
from orni_exudyn.multibody.coupling import backward_acceleration
from orni_exudyn.multibody.flight import FlightConfig, FlightModel

OVT = exu.OutputVariableType


class ReferenceHook:
    """The per-node reference load computation (global frame), loads of each state."""

    def __init__(self, aero):
        self.a = aero
        self.theta_hist = None
        self.prev = self.prev2 = None
        self.loads = []
        self.near_regime_boundary = []

    def body_state(self, mbs, key):
        wb = self.a.m.wings[key]
        nR, nG = wb.body["nRigidBody"], wb.body["nGenericODE2"]
        g = lambda n, o: np.atleast_1d(np.asarray(mbs.GetNodeOutput(n, o)))  # noqa: E731
        return (g(nR, OVT.Position), g(nR, OVT.RotationMatrix).reshape(3, 3),
                g(nR, OVT.Velocity), g(nR, OVT.AngularVelocity), g(nG, OVT.Coordinates),
                g(nG, OVT.Coordinates_t))

    def __call__(self, model, t_end):
        a, mbs, cfg = self.a, model.mbs, model.cfg
        dt = cfg.dt
        t = t_end - dt
        nF = model.nFus
        g = lambda o: np.asarray(mbs.GetNodeOutput(nF, o))  # noqa: E731
        pB, AB = g(OVT.Position), g(OVT.RotationMatrix).reshape(3, 3)
        vB, omB = g(OVT.Velocity), g(OVT.AngularVelocity)
        theta_b = math.atan2(AB[2, 0], AB[0, 0])
        U, n = float(vB[0]), a._n
        rows = {k: [] for k in ("r2", "r3", "r4", "v2", "v3", "rea", "rpr", "q2", "q3", "w2",
                                "w3", "Aw", "ow")}
        states = {}
        for key in ("left", "right"):
            W = a.wings[key]
            rw = model.wings[key].rw
            nodes = W["nodes"]
            x = rw.mesh.nodes[nodes]
            psi = rw.phi.reshape(rw.n_nodes, 6, -1)[nodes, :3, :]
            p, A, v, om, q, qd = self.body_state(mbs, key)
            xa = (x + psi @ q) @ A.T
            r, vel = p + xa, v + np.cross(om, xa) + (psi @ qd) @ A.T
            x0 = x @ A.T
            r0, v0 = p + x0, v + np.cross(om, x0)
            i2, i3, i4, iea, ipr = W["idx"]
            states[key] = (p, A, r, psi)
            for name, arr, idx in (("r2", r, i2), ("r3", r, i3), ("r4", r, i4), ("v2", vel, i2),
                                   ("v3", vel, i3), ("rea", r, iea), ("rpr", r, ipr),
                                   ("q2", r0, i2), ("q3", r0, i3), ("w2", v0, i2),
                                   ("w3", v0, i3)):
                rows[name].append(arr[idx])
            rows["Aw"].append(np.broadcast_to(A, (n, 3, 3)))
            rows["ow"].append(np.broadcast_to(om, (n, 3)))
        R = {k: np.concatenate(v) for k, v in rows.items()}
        kin = strip_kinematics(R["r2"], R["r3"], R["r4"], R["v2"], R["v3"], theta_b, R["Aw"],
                               R["ow"], AB, omB)
        th = kin["theta"]
        _, thd0 = section_angle(R["q2"] - R["q3"], R["w2"] - R["w3"], R["Aw"], R["ow"], AB, omB)
        rates = np.concatenate([-R["w2"][:, 2], thd0])
        f = cfg.frequency_hz
        n_hist = max(int(round(1.0 / (f * dt))), 1)
        if self.theta_hist is None:
            self.theta_hist = np.repeat(th[None, :], n_hist, axis=0)
            self.i = 0
            self.prev = rates.copy()
        self.theta_hist[self.i % n_hist] = th
        self.i += 1
        theta_bar = self.theta_hist.mean(0)
        acc = backward_acceleration(rates, self.prev, self.prev2, dt, a.order)
        self.prev2, self.prev = self.prev, rates
        chord = np.tile(a.wings["left"]["strips"].chord, 2)
        width = np.tile(a.wings["left"]["strips"].width, 2)
        out = section_loads(kin, chord, width, U, acc[:2 * n], acc[2 * n:], theta_bar, theta_b,
                            2 * math.pi * f, a.mst, True)
        N, Fx = out["N"], out["Fx"]
        # the MST-improved flow regime is a discontinuous switch (aero/mst.py): a strip within
        # rounding of a switching surface may fall on either side in two implementations
        P = a.mst
        ale = np.abs(out["alpha_le"])
        gap = min(np.abs(ale - P.alpha_stall).min(), np.abs(ale - P.ds_factor * P.alpha_stall).min(),
                  (np.abs(out["V_res"] - P.ds_ratio * np.abs(kin["hdot"])) / out["V_res"]).min())
        self.near_regime_boundary.append(bool(gap < 1e-9))
        ct, st = np.cos(th), np.sin(th)
        F = np.zeros((2 * n, 3))
        F[:, 0] = Fx * ct - N * st
        F[:, 2] = Fx * st + N * ct
        C = np.cross(R["r2"] - R["rea"], F)
        C[:, 1] -= out["M_le"]
        dpair = R["rpr"] - R["rea"]
        d2 = (dpair * dpair).sum(1)
        fp = np.cross(C, dpair) / np.where(d2 > 0.0, d2, 1.0)[:, None]
        loads = []
        for w_i, key in enumerate(("left", "right")):
            sl = slice(w_i * n, (w_i + 1) * n)
            W = a.wings[key]
            _, _, _, iea, ipr = W["idx"]
            fn = np.zeros((len(W["nodes"]), 3))
            np.add.at(fn, iea, F[sl] - fp[sl])
            np.add.at(fn, ipr, fp[sl])
            p, A, r, psi = states[key]
            loads += [fn.sum(0), np.cross(r - p, fn).sum(0),
                      np.einsum("kim,ki->m", psi, fn @ A)]
        # tail and fuselage drag
        de, de_dot = model.tail_angle(t), 0.0
        pt, At, _, _, qt, qdt = self.body_state(mbs, "tail")
        if a.tail_p.elastic_flow:   # the tail-wing motion: the load point's rise over its arm
            arm = -a.geom.tail_x_cp__T[0]
            z, zd = a.geom.tail_psi_cp[2] @ qt, a.geom.tail_psi_cp[2] @ qdt
            de, de_dot = de + math.atan(z / arm), zd / arm / (1.0 + (z / arm) ** 2)
        tl = tail_loads(U, -float(vB[2]), -(AB.T @ omB)[1], theta_b, de, de_dot, a.tail_lx,
                        a.tail_p)
        r_cp = pt + At @ (a.geom.tail_x_cp__T + a.geom.tail_psi_cp @ qt)
        Ft = np.array([tl["F_xz"][0], 0.0, tl["F_xz"][1]])
        loads += [Ft, np.cross(r_cp - pt, Ft), a.geom.tail_psi_cp.T @ (At.T @ Ft)]
        loads.append(-0.5 * a.tail_p.rho * a.geom.fuselage_drag_area * np.linalg.norm(vB) * vB)
        self.loads.append(np.concatenate(loads))


KERNELS = ["numpy"] + (["numba"] if numba_available() else [])


@pytest.fixture(scope="module", params=KERNELS)
def recorded(request):
    """0.14 s of 12 Hz free flight from the start (flapping ramp, elastic wings, launch), with
    the numpy kernel (the reference) and the compiled one (optional extra, when installed)."""
    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.14, dt=5e-4,
                                 vehicle={"tail_angle_deg": 18.0}, half_vehicle=False,
                                 coupling_kernel=request.param))   # the hook reads both wings
    assert m.aero.kernel_name == request.param
    ref = ReferenceHook(m.aero)
    kernel = []
    m.load_hooks.append(ref)
    m.load_hooks.append(lambda model, t: kernel.append(m.aero._prev_raw.copy()))
    r = m.run()
    assert r.status["ok"]
    return m, np.array(ref.loads), np.array(kernel), np.array(ref.near_regime_boundary)


@pytest.mark.slow
def test_kernel_loads_equal_the_first_release_hook_on_recorded_states(recorded):
    """Equal to 1e-9 of each load's scale on every state where no strip lies within 1e-9 of
    a flow-regime switching surface (there the load is discontinuous in the state, and
    rounding decides the side; none of the 280 steps here)."""
    m, ref, ker, near = recorded
    assert ref.shape == ker.shape and len(ref) > 250
    assert near.sum() <= 0.02 * len(near)
    ref, ker = ref[~near], ker[~near]
    scale = np.abs(ref).max(0)
    assert scale[:3].max() > 0.1            # a real load, not zeros
    lay = m.aero.geom.layout
    for body in ("left", "right", "tail"):
        for sl in lay.slices(body):
            err = np.abs(ker[:, sl] - ref[:, sl]).max()
            assert err < 1e-9 * max(np.abs(ref[:, sl]).max(), 1e-3), (body, sl, err)
    assert np.abs(ker[:, lay.drag] - ref[:, lay.drag]).max() < 1e-12


@pytest.mark.parametrize("nodes", ["euler_parameters", "rotation_vector"])
def test_rigid_node_kinematics_equal_exudyn_node_outputs(nodes):
    """The shell's bulk read (numpy and compiled) gives Exudyn's own positions, rotation
    matrices, velocities and angular velocities of the fuselage and the three wing frames, for
    both rigid-node kinds, after 0.05 s of flight (|ep| differs from 1 by ~1e-12 there: the
    diagonal form matters, rotations.py)."""
    from orni_exudyn.multibody.coupling import StateReader

    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.05, rigid_nodes=nodes,
                                 half_vehicle=False))   # every wing frame a node of its own
    assert m.run().status["ok"]
    mbs = m.mbs
    nodes_ = [m.nFus] + [m.wings[k].body["nRigidBody"] for k in ("left", "right", "tail")]
    for compiled in [False] + ([True] if numba_available() else []):
        p, A, v, om, _, _ = StateReader(m, compiled=compiled).read()
        for j, n in enumerate(nodes_):
            g = lambda o: np.asarray(mbs.GetNodeOutput(n, o))  # noqa: E731
            assert np.abs(p[j] - g(OVT.Position)).max() < 1e-15
            assert np.abs(v[j] - g(OVT.Velocity)).max() < 1e-15
            assert np.abs(A[j] - g(OVT.RotationMatrix).reshape(3, 3)).max() < 1e-14
            w = g(OVT.AngularVelocity)
            assert np.abs(om[j] - w).max() < 1e-12 * max(1.0, np.abs(w).max())


@pytest.mark.skipif(not numba_available(), reason="numba (extra [fast]) not installed")
def test_compiled_kernel_equals_numpy_kernel_on_the_same_states(recorded):
    """The compiled kernel against the numpy one on identical inputs and memories, every
    output, for the states of a recorded flight (the strip loop sums in another order than
    numpy's pairwise sums: differences of rounding only), for both readings of the
    dynamic-stall range with the hard regime switch and with the blended one (bands wide
    enough here that strips of every state lie within them)."""
    import copy

    from orni_exudyn.aero.coupling_kernel import KernelMemory, coupling_step
    from orni_exudyn.aero.coupling_kernel_numba import coupling_step_numba

    import dataclasses

    m = recorded[0]
    a = m.aero
    st = a.kernel_state(m, float(m.cfg.duration))
    for ds_limit, blend, ratio_blend, fade, friction in (
            ("separate", 0.0, 0.0, 0.0, "turbulent"), ("clip", 0.0, 0.0, 0.0, "turbulent"),
            ("separate", 0.05, 0.5, 0.0, "turbulent"), ("clip", 0.05, 0.5, 0.0, "turbulent"),
            ("clip", 0.0, 0.5, 0.0, "turbulent"), ("clip", 0.05, 0.0, 0.0, "turbulent"),
            ("clip", 0.0, 0.0, 0.2356, "turbulent"),   # + the suction's fade
            ("clip", 0.05, 0.5, 0.2356, "turbulent"), ("clip", 0.05, 0.5, 0.2356, "laminar"),
            ("clip", 0.05, 0.5, 0.2356, "none")):      # + each friction law
        mst = dataclasses.replace(a.mst, ds_limit=ds_limit, regime_blend=blend,
                                  ds_ratio_blend=ratio_blend, suction_fade=fade,
                                  eta_s=0.98 if fade else a.mst.eta_s, friction=friction)
        mem_a, mem_b = KernelMemory(), KernelMemory()
        rng = np.random.default_rng(1)
        regimes = set()
        in_band = 0
        for i in range(30):   # the same state, varied: q, rates and body angle perturbed
            s = copy.deepcopy(st)
            s.q_W = s.q_W * (1 + 0.3 * rng.standard_normal(s.q_W.shape))
            s.qd_W = s.qd_W * (1 + 0.3 * rng.standard_normal(s.qd_W.shape))
            s.om_B__G = s.om_B__G + 0.5 * rng.standard_normal(3)
            # 0.25x to 6x the speed: dynamic stall (V_res/|hdot| < ds_ratio), stalled, attached
            s.v_B__G = s.v_B__G * (0.25 + 0.2 * i)
            oa = coupling_step(a.geom, s, mem_a, 5e-4, 12.0, mst, a.tail_p, 2,
                               strip_forces=True, details=True)
            regimes.add(oa["separated_strips"] > 0)
            det = oa.pop("details")
            ale = np.abs(det["strip_out"]["alpha_le"])
            ratio = det["strip_out"]["V_res"] / np.abs(det["strip_args"]["hdot"])
            in_band += int(np.sum((np.abs(ale - mst.alpha_stall) < blend / 2)
                                  | (np.abs(ale - mst.ds_factor * mst.alpha_stall) < blend / 2)
                                  | (np.abs(ratio - mst.ds_ratio) < ratio_blend / 2)))
            ob = coupling_step_numba(a.geom, s, mem_b, 5e-4, 12.0, mst, a.tail_p, 2,
                                     strip_forces=True)
            for k, va in oa.items():
                va, vb = np.asarray(va, float), np.asarray(ob[k], float)
                assert np.abs(va - vb).max() <= 1e-10 * max(np.abs(va).max(), 1.0), (
                    ds_limit, blend, ratio_blend, i, k)
        assert np.abs(mem_a.theta_hist - mem_b.theta_hist).max() < 1e-12
        assert regimes == {True, False}  # separated strips in some states, none in others
        assert (in_band > 0) == (blend + ratio_blend > 0)   # the blends are exercised


@pytest.mark.skipif(not numba_available(), reason="numba (extra [fast]) not installed")
def test_compiled_kernel_mirrors_the_left_wing_of_a_half_vehicle():
    """A half vehicle's geometry is marked ``mirrored`` (its right wing is read as the left's
    mirror image), and the compiled kernel then evaluates the left wing only and mirrors it:
    every output equal, to rounding, to the numpy kernel's evaluation of both wings on the
    same states, and to the compiled two-wing evaluation (``mirrored`` off)."""
    import copy
    import dataclasses

    from orni_exudyn.aero.coupling_kernel import KernelMemory, coupling_step
    from orni_exudyn.aero.coupling_kernel_numba import coupling_step_numba

    m = FlightModel(FlightConfig(frequency_hz=12.0, duration=0.06, dt=5e-4,
                                 coupling_kernel="numba"))
    assert m.half and m.aero.geom.mirrored
    assert m.run().status["ok"]
    a = m.aero
    st = a.kernel_state(m, float(m.cfg.duration))
    both = dataclasses.replace(a.geom, mirrored=False)
    mems = [KernelMemory(), KernelMemory(), KernelMemory()]
    rng = np.random.default_rng(2)
    for i in range(12):   # the same state varied, mirror symmetry kept (q_right = q_left)
        s = copy.deepcopy(st)
        f = 1 + 0.3 * rng.standard_normal(s.q_W.shape[1])
        s.q_W = s.q_W * f[None, :]
        s.qd_W = s.qd_W * (1 + 0.3 * rng.standard_normal(s.q_W.shape[1]))[None, :]
        s.v_B__G = s.v_B__G * (0.5 + 0.2 * i)
        outs = [coupling_step(a.geom, s, mems[0], 5e-4, 12.0, a.mst, a.tail_p, 2,
                              strip_forces=True),
                coupling_step_numba(a.geom, s, mems[1], 5e-4, 12.0, a.mst, a.tail_p, 2,
                                    strip_forces=True),
                coupling_step_numba(both, s, mems[2], 5e-4, 12.0, a.mst, a.tail_p, 2,
                                    strip_forces=True)]
        for k, va in outs[0].items():
            va = np.asarray(va, float)
            for ob in outs[1:]:
                vb = np.asarray(ob[k], float)
                assert np.abs(va - vb).max() <= 1e-10 * max(np.abs(va).max(), 1.0), (i, k)
    assert np.abs(mems[0].theta_hist - mems[1].theta_hist).max() < 1e-12
