r"""The per-step coupling kernel compiled with numba (optional extra ``orni-exudyn[fast]``).

The same equations as ``coupling_kernel.py`` (the reference; read its docstring and the MST
equations in ``mst.py`` and the tail's in ``tail.py``), written as one loop over the strips so
that numba compiles it to machine code: the numpy kernel spends most of its time in the fixed
cost of ~100 small array operations per step, not in arithmetic. ``coupling_step_numba`` has
the signature and the result of ``coupling_kernel.coupling_step``; ``tests/
test_coupling_kernel.py`` checks that both give the same loads to 1e-10 on recorded states.

Used when ``FlightConfig.coupling_kernel`` is "numba" (or "auto" with numba installed).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from orni_exudyn.aero.coupling_kernel import (EA, P2, P3, P4, PAIR, KernelDivergence, KernelGeometry,
                              KernelMemory, KernelState, prepare_memory)
from orni_exudyn.aero.mst import FRICTION_CODES, LAMINAR_CDF, MSTParams, jones_coefficients
from orni_exudyn.aero.mst import attached_flow as mst_attached_flow, suction_inv2
from orni_exudyn.aero.strips import CAMBER_FACTOR
from orni_exudyn.aero.tail import TailParams

_TWO_PI = 2.0 * math.pi


# 3-vectors are tuples here (values on the stack: a small array per operation would be a heap
# allocation, which costs more than the arithmetic)
@njit(cache=True)
def _mv(A, x):
    """A x"""
    return (A[0, 0] * x[0] + A[0, 1] * x[1] + A[0, 2] * x[2],
            A[1, 0] * x[0] + A[1, 1] * x[1] + A[1, 2] * x[2],
            A[2, 0] * x[0] + A[2, 1] * x[1] + A[2, 2] * x[2])


@njit(cache=True)
def _mtv(A, x):
    """A^T x"""
    return (A[0, 0] * x[0] + A[1, 0] * x[1] + A[2, 0] * x[2],
            A[0, 1] * x[0] + A[1, 1] * x[1] + A[2, 1] * x[2],
            A[0, 2] * x[0] + A[1, 2] * x[1] + A[2, 2] * x[2])


@njit(cache=True)
def _cr(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def _node(x_W, u, w, r, k, n):
    """(deformed position in the wing frame, |elastic displacement|) of role r, strip k;
    u = Psi q of wing w (all roles)"""
    o = (r * n + k) * 3
    u0, u1, u2 = u[o], u[o + 1], u[o + 2]
    return ((x_W[w, r, k, 0] + u0, x_W[w, r, k, 1] + u1, x_W[w, r, k, 2] + u2),
            math.sqrt(u0 * u0 + u1 * u1 + u2 * u2))


@njit(cache=True, error_model="numpy")
def _kinematics(x_W, psi, psi_rate, d0_W, A_GB, om_B__G, A_GW, v_W__G, om_W__G, q_W, qd_W, nw):
    """Per strip: theta, theta_dot, alpha0 / CAMBER_FACTOR (camber), hdot, rigid rates (4n),
    global offsets of p2, ea, pair (2n, 3, 3) and the largest elastic displacement. ``nw`` 1:
    the right wing is the left's mirror image about the x-z plane (a half vehicle,
    ``KernelGeometry.mirrored``): its angles and rates are the left's, its offsets y -> -y."""
    n = x_W.shape[2]
    n2 = 2 * n
    th = np.empty(n2)
    thd = np.empty(n2)
    a0 = np.empty(n2)
    hdot = np.empty(n2)
    rates = np.empty(2 * n2)
    xa = np.empty((n2, 3, 3))
    el = 0.0
    omB = (om_B__G[0], om_B__G[1], om_B__G[2])
    for w in range(nw):
        A = A_GW[w]
        u = np.dot(psi[w], np.ascontiguousarray(q_W[w]))          # Psi q, all roles (BLAS)
        ud = np.dot(psi_rate[w], np.ascontiguousarray(qd_W[w]))   # Psi_p2 q_dot, Psi_d q_dot
        o0, o1 = om_W__G[w, 0], om_W__G[w, 1]
        for k in range(n):
            i = w * n + k
            X2, e2 = _node(x_W, u, w, P2, k, n)
            X3, e3 = _node(x_W, u, w, P3, k, n)
            X4, e4 = _node(x_W, u, w, P4, k, n)
            Xe, e5 = _node(x_W, u, w, EA, k, n)
            Xp, e6 = _node(x_W, u, w, PAIR, k, n)
            el = max(el, e2, e3, e4, e5, e6)
            ud2 = (ud[3 * k], ud[3 * k + 1], ud[3 * k + 2])
            od = 3 * (n + k)
            udd = (ud[od], ud[od + 1], ud[od + 2])
            e = _mv(A_GB, _sub(X2, X3))
            ed = _add(_cr(omB, e), _mv(A_GB, udd))
            th[i] = math.atan2(e[2], e[0])
            thd[i] = (e[0] * ed[2] - e[2] * ed[0]) / (e[0] * e[0] + e[2] * e[2])
            ec = _mv(A_GB, _sub(X3, X4))
            a0[i] = math.atan2(ec[2], ec[0]) - th[i]
            x2 = _mv(A, X2)
            xe = _mv(A, Xe)
            xp = _mv(A, Xp)
            for c in range(3):
                xa[i, 0, c] = x2[c]
                xa[i, 1, c] = xe[c]
                xa[i, 2, c] = xp[c]
            hdot[i] = -(v_W__G[w, 2] + (o0 * x2[1] - o1 * x2[0]) + _mv(A, ud2)[2])
            e0 = _mv(A_GB, (d0_W[i, 0], d0_W[i, 1], d0_W[i, 2]))
            ed0 = _cr(omB, e0)
            x0 = _mv(A, (x_W[w, P2, k, 0], x_W[w, P2, k, 1], x_W[w, P2, k, 2]))
            rates[i] = -(v_W__G[w, 2] + (o0 * x0[1] - o1 * x0[0]))
            rates[n2 + i] = (e0[0] * ed0[2] - e0[2] * ed0[0]) / (e0[0] * e0[0] + e0[2] * e0[2])
    if nw == 1:
        for k in range(n):
            j = n + k
            th[j] = th[k]
            thd[j] = thd[k]
            a0[j] = a0[k]
            hdot[j] = hdot[k]
            rates[j] = rates[k]
            rates[n2 + j] = rates[n2 + k]
            for r in range(3):
                xa[j, r, 0] = xa[k, r, 0]
                xa[j, r, 1] = -xa[k, r, 1]
                xa[j, r, 2] = xa[k, r, 2]
    return th, thd, a0, hdot, rates, xa, el


#: mst.attached_flow compiled as it is (one source of the strip kinematics for both kernels)
_attached_flow = njit(cache=True, error_model="numpy", inline="always")(mst_attached_flow)


@njit(cache=True, inline="always")
def _blend_step(x, b):
    """mst.blend_step for one value."""
    if b == 0.0:
        return 1.0 if x > 0.0 else 0.0
    t = min(max(x / b + 0.5, 0.0), 1.0)
    return t * t * t * (t * (6.0 * t - 15.0) + 10.0)


@njit(cache=True, inline="always")
def _blend_ramp(x, b):
    """mst.blend_ramp for one value."""
    if b == 0.0:
        return max(x, 0.0)
    if x >= 0.5 * b:
        return x
    t = min(max(x / b + 0.5, 0.0), 1.0)
    return b * (t * t) * (t * t) * (t * (t - 3.0) + 2.5)


@njit(cache=True, error_model="numpy")
def _att_loads(c, dy, U, hdot, theta_dot, theta_ddot, a0, rho, nu, cmac, friction, sphi, hn,
               ctd, a_qc, Vx, qcd, qUV, Nc, Na, Ts):
    """mst._attached_loads for one strip: (Fx, N, M_le, P)."""
    Fx = Ts + (_TWO_PI * a0) * a_qc * qUV
    if friction != 0:
        Re = max(U * c / nu, 10.0)
        if friction == 1:
            Cdf = 0.89 / math.log10(Re) ** 2.58
        else:
            Cdf = LAMINAR_CDF / math.sqrt(Re)
        Fx = Fx - Cdf * qcd * (Vx * Vx)
    N = Nc + Na
    Ma = -(math.pi * rho / 16.0) * dy * (c * c * c) * (theta_dot * U + c * theta_ddot / 8.0)
    if cmac != 0.0:
        Ma = Ma + cmac * qUV * c
    M_le = -0.25 * c * Nc - 0.5 * c * Na + Ma
    P = Fx * hdot * sphi + N * (hn + 0.25 * ctd) + Na * (0.25 * ctd) - Ma * theta_dot
    return Fx, N, M_le, P


@njit(cache=True, error_model="numpy")
def _strip_blended(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a,
                   omega, a0, C1, C2, arf, w0f, rho, nu, eta_s, eta_inv2, cmac, alpha_stall, cd_cf,
                   friction, dynamic_stall, ds_ratio, ds_factor, ds_suction, ds_clip, blend,
                   ratio_blend):
    """One strip of mst._blended_loads: (N, Fx, M_le, P, regime)."""
    (inv_U, sphi, hn, ctd, alpha, alpha_dot, k, sb, alpha_eff, a_qc, cth, sth, Vx, V, qcd,
     qUV, Nc, Na, Ts) = _attached_flow(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot,
                                       theta_bar, theta_a, omega, a0, C1, C2, arf, w0f, rho,
                                       eta_s, eta_inv2, 0.0)
    alpha_le = a_qc - 0.75 * ctd * inv_U
    Vn = hn + 0.5 * ctd + U * sth
    V_res = math.sqrt(Vx * Vx + Vn * Vn)
    ale = abs(alpha_le)
    s1 = _blend_step(ale - alpha_stall, blend)
    Fx0, N0, M0, P0 = _att_loads(c, dy, U, hdot, theta_dot, theta_ddot, a0, rho, nu, cmac,
                                 friction, sphi, hn, ctd, a_qc, Vx, qcd, qUV, Nc, Na, Ts)
    Ns = cd_cf * qcd * V_res * Vn + 0.5 * Na
    Ms = -0.5 * c * Ns
    Ps = Ns * (hn + 0.5 * ctd)
    wd = 0.0
    d_alpha = 0.0
    drop = 0.0
    Fxa, Nd, Md, Pd = Fx0, N0, M0, P0
    if dynamic_stall:
        ratio = V_res / abs(hdot) if hdot != 0.0 else math.inf
        wd = _blend_step(ds_ratio - ratio, ratio_blend)
        lim = ds_factor * alpha_stall
        if ds_clip:
            d_alpha = math.copysign(_blend_ramp(ale - lim, blend), alpha_le)
            Tsd = Ts
            if d_alpha != 0.0:
                (_i, _s, _h, _c, _a, _ad, _k, _sb, _ae, a_qcd, _ct, _st, _vx, _v, _q, qUVd,
                 Ncd, Nad, Tsd) = _attached_flow(c, dy, U, hdot, hddot, theta, theta_dot,
                                                 theta_ddot, theta_bar, theta_a, omega, a0, C1,
                                                 C2, arf, w0f, rho, eta_s, eta_inv2, d_alpha)
                Fxa, Nd, Md, Pd = _att_loads(c, dy, U, hdot, theta_dot, theta_ddot, a0, rho, nu,
                                             cmac, friction, sphi, hn, ctd, a_qcd, Vx, qcd,
                                             qUVd, Ncd, Nad, Tsd)
            ws = (1.0 - wd) * s1
            wa = wd if d_alpha != 0.0 else 0.0
            drop = wd * s1 * Tsd
        else:
            s2 = _blend_step(ale - lim, blend)
            ws, wa = (1.0 - wd) * s1 + wd * s2, 0.0
            drop = wd * (1.0 - s2) * s1 * Ts
    else:
        ws, wa = s1, 0.0
    w0 = 1.0 - ws - wa
    N = w0 * N0 + wa * Nd + ws * Ns
    Fx = w0 * Fx0 + wa * Fxa
    M_le = w0 * M0 + wa * Md + ws * Ms
    P = w0 * P0 + wa * Pd + ws * Ps
    if not ds_suction:
        Fx = Fx - drop
        P = P - drop * hdot * sphi
    regime = 2 if ws > 0.0 else (1 if wd > 0.0 and (s1 > 0.0 or d_alpha != 0.0) else 0)
    return N, Fx, M_le, P, regime


@njit(cache=True, error_model="numpy")
def _strip_mst(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a, omega,
               a0, C1, C2, arf, w0f, rho, nu, eta_s, eta_inv2, cmac, alpha_stall, cd_cf, friction,
               dynamic_stall, ds_ratio, ds_factor, ds_suction, separation, ds_clip, blend,
               ratio_blend):
    """One strip of mst._loads: (N, Fx, M_le, P, regime)."""
    if separation and (blend > 0.0 or ratio_blend > 0.0):
        return _strip_blended(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar,
                              theta_a, omega, a0, C1, C2, arf, w0f, rho, nu, eta_s, eta_inv2, cmac,
                              alpha_stall, cd_cf, friction, dynamic_stall, ds_ratio, ds_factor,
                              ds_suction, ds_clip, blend, ratio_blend)
    (inv_U, sphi, hn, ctd, alpha, alpha_dot, k, sb, alpha_eff, a_qc, cth, sth, Vx, V, qcd,
     qUV, Nc, Na, Ts) = _attached_flow(c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot,
                                       theta_bar, theta_a, omega, a0, C1, C2, arf, w0f, rho,
                                       eta_s, eta_inv2, 0.0)
    regime = 0
    alpha_le = a_qc - 0.75 * ctd * inv_U
    Vn = hn + 0.5 * ctd + U * sth
    V_res = math.sqrt(Vx * Vx + Vn * Vn)
    if separation:
        ale = abs(alpha_le)
        if dynamic_stall:
            dyn = V_res < ds_ratio * abs(hdot)
            lim = ds_factor * alpha_stall if dyn else alpha_stall
            regime = (1 if ale > alpha_stall else 0) + (1 if ale > lim else 0)
            if ds_clip and dyn and ale > lim:
                (inv_U, sphi, hn, ctd, alpha, alpha_dot, k, sb, alpha_eff, a_qc, cth, sth, Vx,
                 V, qcd, qUV, Nc, Na, Ts) = _attached_flow(
                    c, dy, U, hdot, hddot, theta, theta_dot, theta_ddot, theta_bar, theta_a,
                    omega, a0, C1, C2, arf, w0f, rho, eta_s, eta_inv2,
                    alpha_le - math.copysign(lim, alpha_le))
                regime = 1
        else:
            regime = 2 if ale > alpha_stall else 0
    Fx, N, M_le, P = _att_loads(c, dy, U, hdot, theta_dot, theta_ddot, a0, rho, nu, cmac,
                                friction, sphi, hn, ctd, a_qc, Vx, qcd, qUV, Nc, Na, Ts)
    if separation:
        if regime == 1 and not ds_suction:
            Fx = Fx - Ts
            P = P - Ts * hdot * sphi
        if regime == 2:
            N = cd_cf * qcd * V_res * Vn + 0.5 * Na
            Fx = 0.0
            M_le = -0.5 * c * N
            P = N * (hn + 0.5 * ctd)
    return N, Fx, M_le, P, regime


@njit(cache=True, error_model="numpy")
def _tail(U, w_down__G, q, theta, delta_e, delta_e_dot, l_x, rho, area, ar, c, oswald, cd0):
    """tail.tail_loads: (L, D, Fx__G, Fz__G)."""
    g = theta - delta_e
    cd = math.cos(delta_e)
    Vt = U * math.cos(g) - w_down__G * math.sin(g)
    Vn = (U * math.sin(g) + w_down__G * math.cos(g) + q * (l_x + 0.25 * c * cd) * cd
          - 0.25 * c * delta_e_dot)
    a_star = (math.sin(g) + (w_down__G / U) * math.cos(g) + q * (l_x + 0.75 * c * cd) * cd / U
              - 0.75 * c * delta_e_dot / U)
    V = math.hypot(Vt, Vn)
    a_hat = math.atan2(Vn, Vt)
    eAR = oswald * ar
    CL = 2 * math.pi * eAR / (2 + eAR) * a_star
    L = 0.5 * rho * U * V * area * CL
    qV = 0.5 * rho * V * V * area
    D = qV * cd0 + (L * L / (qV * math.pi * eAR) if qV > 0 else 0.0)
    sa, ca = math.sin(a_hat), math.cos(a_hat)
    fx_t, fz_t = L * sa - D * ca, L * ca + D * sa
    cg, sg = math.cos(g), math.sin(g)
    return L, D, fx_t * cg - fz_t * sg, fx_t * sg + fz_t * cg


@njit(cache=True, error_model="numpy")
def _loads(psi, chord, width, has_pair, tail_x_cp, tail_psi_cp, r_B__G, A_GB, v_B__G, om_B__G, r_W__G,
           A_GW, r_T__G, A_GT, q_T, U, theta_b, hdot, acc, th, thd, a0, theta_bar, xa, omega,
           mst_f, mst_b, use_camber, use_moment, tail_f, tail_angle, tail_angle_rate,
           fus_drag_area, out_L, F, fp, nw):
    """Strip loads, body loads (written to out_L: the LoadLayout), records. ``nw`` 1: the right
    wing's are the left's mirror image (forces y -> -y, torques x, z -> -x, -z, the same modal
    loads: ``_kinematics``)."""
    n2 = chord.shape[0]
    n = n2 // 2
    m = psi.shape[2]
    mt = tail_psi_cp.shape[1]
    (C1, C2, arf, w0f, rho, nu, eta_s, eta_inv2, cmac, alpha_stall, cd_cf, ds_ratio, ds_factor,
     p_alpha0, blend, ratio_blend) = mst_f
    friction, dynamic_stall, ds_suction, separation, ds_clip = mst_b
    P_sum = 0.0
    n_sep = 0
    finite = True
    mom = np.zeros(3)
    for w in range(nw):
        A = A_GW[w]
        Fw = np.zeros(3)
        Tw = np.zeros(3)
        Q = np.zeros(m)
        for k in range(n):
            i = w * n + k
            a0i = a0[i] if use_camber else p_alpha0
            N, Fx, M_le, P, regime = _strip_mst(
                chord[i], width[i], U, hdot[i], acc[i], th[i], thd[i], acc[n2 + i],
                theta_bar[i], theta_b, omega, a0i, C1, C2, arf, w0f, rho, nu, eta_s, eta_inv2, cmac,
                alpha_stall, cd_cf, friction, dynamic_stall, ds_ratio, ds_factor, ds_suction,
                separation, ds_clip, blend, ratio_blend)
            if not (math.isfinite(N) and math.isfinite(Fx)):
                finite = False
            P_sum += P
            if regime == 2:
                n_sep += 1
            ct, st = math.cos(th[i]), math.sin(th[i])
            Fi = (Fx * ct - N * st, 0.0, Fx * st + N * ct)
            xe = (xa[i, 1, 0], xa[i, 1, 1], xa[i, 1, 2])
            xp = (xa[i, 2, 0], xa[i, 2, 1], xa[i, 2, 2])
            fpi = (0.0, 0.0, 0.0)
            if use_moment and has_pair[i]:
                C = _cr(_sub((xa[i, 0, 0], xa[i, 0, 1], xa[i, 0, 2]), xe), Fi)
                C = (C[0], C[1] - M_le, C[2])
                dp = _sub(xp, xe)
                d2 = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]
                cp = _cr(C, dp)
                fpi = (cp[0] / d2, cp[1] / d2, cp[2] / d2)
            fea = _sub(Fi, fpi)
            t = _add(_cr(xe, fea), _cr(xp, fpi))
            for c in range(3):
                F[i, c] = Fi[c]
                fp[i, c] = fpi[c]
                Fw[c] += Fi[c]
                Tw[c] += t[c]
            la = _mtv(A, fea)
            lp = _mtv(A, fpi)
            re, rp = (EA * n + k) * 3, (PAIR * n + k) * 3
            for j in range(m):
                Q[j] += (psi[w, re, j] * la[0] + psi[w, re + 1, j] * la[1]
                         + psi[w, re + 2, j] * la[2] + psi[w, rp, j] * lp[0]
                         + psi[w, rp + 1, j] * lp[1] + psi[w, rp + 2, j] * lp[2])
        o = w * (6 + m)
        out_L[o:o + 3] = Fw
        out_L[o + 3:o + 6] = Tw
        out_L[o + 6:o + 6 + m] = Q
        t = _cr(_sub((r_W__G[w, 0], r_W__G[w, 1], r_W__G[w, 2]), (r_B__G[0], r_B__G[1], r_B__G[2])),
                (Fw[0], Fw[1], Fw[2]))
        for c in range(3):
            mom[c] += Tw[c] + t[c]
        if nw == 1:   # the mirrored right wing
            o = 6 + m
            out_L[o] = Fw[0]
            out_L[o + 1] = -Fw[1]
            out_L[o + 2] = Fw[2]
            out_L[o + 3] = -Tw[0]
            out_L[o + 4] = Tw[1]
            out_L[o + 5] = -Tw[2]
            out_L[o + 6:o + 6 + m] = Q
            mom[0] -= Tw[0] + t[0]
            mom[1] += Tw[1] + t[1]
            mom[2] -= Tw[2] + t[2]
            P_sum *= 2.0
            n_sep *= 2
            for k in range(n):
                F[n + k, 0] = F[k, 0]
                F[n + k, 1] = -F[k, 1]
                F[n + k, 2] = F[k, 2]
                fp[n + k, 0] = fp[k, 0]
                fp[n + k, 1] = -fp[k, 1]
                fp[n + k, 2] = fp[k, 2]
    # tail
    Rb = _mtv(A_GB, om_B__G)
    tL, tD, ftx, ftz = _tail(U, -v_B__G[2], -Rb[1], theta_b, tail_angle, tail_angle_rate,
                             tail_f[0], tail_f[1], tail_f[2], tail_f[3], tail_f[4], tail_f[5],
                             tail_f[6])
    Ft = (ftx, 0.0, ftz)
    xt = tail_x_cp.copy()
    for c in range(3):
        for j in range(mt):
            xt[c] += tail_psi_cp[c, j] * q_T[j]
    x_cp = _mv(A_GT, xt)
    o = 12 + 2 * m
    tq = _cr(x_cp, Ft)
    for c in range(3):
        out_L[o + c] = Ft[c]
        out_L[o + 3 + c] = tq[c]
    ft = _mtv(A_GT, Ft)
    for j in range(mt):
        out_L[o + 6 + j] = tail_psi_cp[0, j] * ft[0] + tail_psi_cp[1, j] * ft[1] \
            + tail_psi_cp[2, j] * ft[2]
    t = _cr(_sub(_add((r_T__G[0], r_T__G[1], r_T__G[2]), x_cp), (r_B__G[0], r_B__G[1], r_B__G[2])), Ft)
    for c in range(3):
        mom[c] += t[c]
    vn = math.sqrt(v_B__G[0] * v_B__G[0] + v_B__G[1] * v_B__G[1] + v_B__G[2] * v_B__G[2])
    Fd = -0.5 * rho * fus_drag_area * vn * v_B__G   # the air density of the vehicle (MST)
    out_L[o + 6 + mt:o + 9 + mt] = Fd
    lift = F[:, 2].sum() + Ft[2] + Fd[2]
    thrust = F[:, 0].sum() + Ft[0] + Fd[0]
    tw = 0.0
    for i in range(n2):
        tw = max(tw, abs(th[i] - theta_b))
    return lift, thrust, -mom[1], tL, tD, -Fd[0], P_sum, n_sep, tw, finite


def _params(g, mst, tail):
    """The MST and tail parameters as the compiled loop takes them (computed once per model)."""
    AR = float(mst.aspect_ratio)
    C1, C2 = jones_coefficients(AR)
    arf, w0f = (1.0, 0.0) if math.isinf(AR) else (AR / (2.0 + AR), 2.0 / (2.0 + AR))
    mst_f = tuple(float(v) for v in (C1, C2, arf, w0f, mst.rho, mst.nu, mst.eta_s,
                                     suction_inv2(mst), mst.cmac,
                                     mst.alpha_stall, mst.cd_cf, mst.ds_ratio, mst.ds_factor,
                                     mst.alpha0, mst.regime_blend, mst.ds_ratio_blend))
    mst_b = (FRICTION_CODES[mst.friction], bool(mst.dynamic_stall), bool(mst.ds_suction),
             bool(mst.separation), mst.ds_limit == "clip")
    tail_f = np.array([g.tail_lx, tail.rho, tail.area, tail.aspect_ratio, tail.chord,
                       tail.oswald, tail.cd0], float)
    return mst_f, mst_b, tail_f


@njit(cache=True)
def _update_memory(hist, hist_sum, j, th, rates, prev, prev2, has2, bdf2, dt):
    """The running mean's ring buffer (hist, hist_sum updated in place at row j) and the
    backward-difference accelerations: the numpy kernel's lines, element by element."""
    n_hist = hist.shape[0]
    tb = np.empty(th.shape[0])
    for i in range(th.shape[0]):
        hist_sum[i] += th[i] - hist[j, i]
        hist[j, i] = th[i]
        tb[i] = hist_sum[i] / n_hist
    m = rates.shape[0]
    acc = np.empty(m)
    d1 = np.empty(m)
    d2 = np.empty(m)
    for i in range(m):
        if bdf2:
            acc[i] = (3.0 * rates[i] - 4.0 * prev[i] + prev2[i]) / (2.0 * dt)
        else:
            acc[i] = (rates[i] - prev[i]) / dt
        d1[i] = rates[i] - prev[i]
        d2[i] = prev[i] - prev2[i] if has2 else 0.0
    return tb, acc, d1, d2


def coupling_step_numba(g: KernelGeometry, s: KernelState, mem: KernelMemory, dt: float,
                        frequency_hz: float, mst: MSTParams, tail: TailParams, order: int = 2,
                        use_camber: bool = True, use_moment: bool = True,
                        strip_forces: bool = False) -> dict:
    """``coupling_kernel.coupling_step``, compiled (same arguments, same result)."""
    n = g.n
    A_GB = np.ascontiguousarray(s.A_GB, float)
    U = float(s.v_B__G[0])
    if not (U > 0.05):
        raise KernelDivergence(f"forward speed {U:.3f} m/s is too low for the strip theory "
                               f"(U must stay > 0.05 m/s)")
    theta_b = math.atan2(A_GB[2, 0], A_GB[0, 0])
    nw = 1 if g.mirrored else 2
    th, thd, a0, hdot, rates, xa, el = _kinematics(
        g.x__W, g.psi, g.psi_rate, g.d0__W, A_GB, s.om_B__G, s.A_GW,
        s.v_W__G, s.om_W__G, s.q_W, s.qd_W, nw)
    if el > g.max_elastic:
        raise KernelDivergence(
            f"elastic displacement {el:.3g} m of a main wing exceeds half its span: "
            "the coupled solution diverged")
    a0 *= CAMBER_FACTOR
    # running mean and accelerations (coupling_kernel.prepare_memory, then compiled)
    n_hist = prepare_memory(mem, th, rates, frequency_hz, dt)
    has2 = mem.prev2 is not None
    theta_bar, acc, d1, d2 = _update_memory(mem.theta_hist, mem.hist_sum, mem.hist_i % n_hist,
                                            th, rates, mem.prev,
                                            mem.prev2 if has2 else mem.prev, has2,
                                            order == 2 and has2, dt)
    mem.hist_i += 1
    mem.diffs = (d1, d2 if has2 else None)
    mem.prev2, mem.prev = mem.prev, rates
    cached = getattr(g, "_compiled_params", None)     # computed once per model
    if cached is None or cached[0] is not mst or cached[1] is not tail:
        cached = (mst, tail, *_params(g, mst, tail))
        g._compiled_params = cached
    mst_f, mst_b, tail_f = cached[2:]
    L = np.zeros(g.layout.size)
    F = np.empty((2 * n, 3))
    fp = np.empty((2 * n, 3))
    (lift, thrust, moment, tL, tD, fd, P, n_sep, tw, finite) = _loads(
        g.psi, g.chord, g.width, g.has_pair, g.tail_x_cp__T,
        g.tail_psi_cp, np.asarray(s.r_B__G, float), A_GB, np.asarray(s.v_B__G, float),
        np.asarray(s.om_B__G, float), s.r_W__G, s.A_GW, np.asarray(s.r_T__G, float),
        np.ascontiguousarray(s.A_GT, float), np.asarray(s.q_T, float), U, theta_b, hdot, acc,
        th, thd, a0, theta_bar, xa, 2.0 * math.pi * frequency_hz, mst_f, mst_b,
        bool(use_camber), bool(use_moment), tail_f, float(s.tail_angle), float(s.tail_angle_rate),
        g.fuselage_drag_area, L, F, fp, nw)
    if not finite:
        raise KernelDivergence("the strip aerodynamics produced NaN")
    res = {"loads": L, "lift_N": lift, "thrust_N": thrust, "moment_cg_Nm": moment,
           "tail_lift_N": tL, "tail_drag_N": tD, "fuselage_drag_N": fd, "aero_power_W": P,
           "wing_lift_N": float(F[:, 2].sum()), "wing_thrust_N": float(F[:, 0].sum()),
           "separated_strips": int(n_sep), "twist_max_deg": math.degrees(tw),
           "twist_left": th[:n] - theta_b}
    if strip_forces:
        res["F"], res["fp"] = F, fp
    return res


@njit(cache=True)
def rigid_states(u, ut, i_rigid, ref, kind):
    """``rotations.py`` compiled: positions, rotation matrices, velocities and global angular
    velocities of the rigid nodes from the ODE2 coordinates u, ut, the nodes' coordinate
    indices i_rigid (k, 7 | 6) and reference coordinates ref (k, 7 | 6); kind 0: Euler
    parameters, 1: rotation vectors (Lie group; velocity coordinates in the body frame)."""
    k = i_rigid.shape[0]
    p = np.empty((k, 3))
    A = np.empty((k, 3, 3))
    v = np.empty((k, 3))
    om = np.empty((k, 3))
    for j in range(k):
        idx = i_rigid[j]
        for c in range(3):
            p[j, c] = ref[j, c] + u[idx[c]]
            v[j, c] = ut[idx[c]]
        if kind == 0:
            e0 = ref[j, 3] + u[idx[3]]
            e1 = ref[j, 4] + u[idx[4]]
            e2 = ref[j, 5] + u[idx[5]]
            e3 = ref[j, 6] + u[idx[6]]
            d0, d1, d2, d3 = ut[idx[3]], ut[idx[4]], ut[idx[5]], ut[idx[6]]
            A[j, 0, 0] = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
            A[j, 0, 1] = 2.0 * (e1 * e2 - e0 * e3)
            A[j, 0, 2] = 2.0 * (e1 * e3 + e0 * e2)
            A[j, 1, 0] = 2.0 * (e1 * e2 + e0 * e3)
            A[j, 1, 1] = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
            A[j, 1, 2] = 2.0 * (e2 * e3 - e0 * e1)
            A[j, 2, 0] = 2.0 * (e1 * e3 - e0 * e2)
            A[j, 2, 1] = 2.0 * (e2 * e3 + e0 * e1)
            A[j, 2, 2] = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
            om[j, 0] = 2.0 * (-e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3)
            om[j, 1] = 2.0 * (-e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3)
            om[j, 2] = 2.0 * (-e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3)
        else:
            x = ref[j, 3] + u[idx[3]]
            y = ref[j, 4] + u[idx[4]]
            z = ref[j, 5] + u[idx[5]]
            phi = math.sqrt(x * x + y * y + z * z)
            a, b = 1.0, 0.0
            if phi > 0.0:
                a = math.sin(phi) / phi
                b = 2.0 * (1.0 - math.cos(phi)) / (phi * phi)
            K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
            K2 = np.zeros((3, 3))
            for r in range(3):
                for c in range(3):
                    for i in range(3):
                        K2[r, c] += K[r, i] * K[i, c]
            for r in range(3):
                for c in range(3):
                    A[j, r, c] = (1.0 if r == c else 0.0) + a * K[r, c] + 0.5 * b * K2[r, c]
            w = (ut[idx[3]], ut[idx[4]], ut[idx[5]])
            for r in range(3):
                om[j, r] = A[j, r, 0] * w[0] + A[j, r, 1] * w[1] + A[j, r, 2] * w[2]
    return p, A, v, om
