r"""Periodic orbits by shooting and their Floquet multipliers (pure numpy; no Exudyn).

**Shooting.** A T-periodic system with a period map ``y -> P(y, p)`` (the state after one period
from state y, parameters p) has a periodic orbit where ``R(u) = 0`` for the unknowns
``u = (y, p)`` and residuals ``R = (P(y, p) - y, g(y, p))`` (g: extra conditions, e.g. zero mean
climb rate, one per parameter). :func:`solve_shooting` finds it with Newton's method:

- the Jacobian by forward differences, ``dR/du_i = (R(u + h_i e_i) - R(u)) / h_i``; the n + 1
  evaluations of one iteration are independent and are handed to ``evaluate`` as one batch, so
  a caller can run them in parallel (the flight uses two processes);
- the Newton step solves ``J du = -R`` in scaled variables by least squares, with the step
  limited component-wise (``max_step``) and kept inside ``lower``/``upper``; a step whose
  residual grows beyond ``accept_norm`` (or whose trial flight fails) is halved from the last
  accepted point, up to ``max_halvings`` times (a damped Newton line search; below
  ``accept_norm`` the residual is at the evaluations' noise floor and any step is taken);
- a chord iteration (the last Jacobian reused, one evaluation) is taken while the residual falls
  at least by the factor ``chord_ratio`` per iteration, and while the residual is within
  tolerance but ``accept`` still refuses (only the ride-along states are left to settle);
  otherwise the Jacobian is rebuilt;
- with ``broyden``, every one-evaluation iterate updates the Jacobian by Broyden's rank-one
  secant update from the step (in the scaled unknowns, :func:`broyden_update`), and one-evaluation
  iterates go on while the updated Jacobian predicts the new residual to within
  ``broyden_error`` of the previous residual's norm or to ``accept_norm`` (the noise floor: no
  prediction is better); a worse prediction rebuilds it by finite differences (a rejected step
  is halved with the same Jacobian, as without ``broyden``, and updated at the halved point). At the noise floor (the last residual within ``accept_norm``) the secant of a
  small step is noise: no update there, chord iterations. n + 1 evaluations become one per
  iteration where the residual changes smoothly (the step-limited approach to the orbit);
- with ``hold_in_tolerance``, an iterate whose residual is within tolerance but not accepted
  is flown again unchanged from the moved ride-along state (a Picard step on the ride-along
  states alone): a Newton step there chases the evaluations' noise with a Jacobian whose
  finite differences are noisy too;
- converged when every scaled residual ``|R_i| / tol_i <= 1`` and the caller's ``accept``
  (e.g. the ride-along states have settled) agrees.

**Ride-along states** (the elastic modes of the flight model) are not unknowns: the caller
starts every evaluation of an iteration from the same ride-along state and, after an accepted
iteration, moves it to the end of that iteration's base evaluation (``on_accept``). That is a
Newton-Picard splitting (Lust et al., Int. J. Bifurcation Chaos 8, 1998): Newton on the slow
states, fixed-point (Picard) iteration on the fast, strongly damped ones, which converges when
their Floquet multipliers are well inside the unit circle (measured for the flight: < 0.5 per
period, docs/MODEL.md#shooting-trim-and-floquet-stability).

**Floquet multipliers.** For a linear or linearised T-periodic system ``x' = A(t) x`` the
monodromy matrix M (state after one period from the unit vectors) has the Floquet multipliers
mu as eigenvalues; a perturbation along an eigenvector grows by mu per period, so the orbit is
stable when every |mu| < 1. Each mu gives the continuous-time exponent
``lambda = ln(mu) / T``: period ``2 pi / |Im lambda|`` and damping ratio
``-Re lambda / |lambda|`` (:func:`floquet_modes`). With fast ride-along states, the slow block
of M is found by :func:`reduced_monodromy` from perturbed flights whose fast states settle onto
the slow manifold after the first period: the least-squares fit of ``X_{k+1} = M X_k`` over the
later periods (dynamic mode decomposition), where the columns of X_k are the slow-state
deviations of the perturbed flights after k periods.
"""
from __future__ import annotations

import cmath
import math

import numpy as np


class ShootingFailure(Exception):
    """The base evaluation of the first iteration failed: no orbit search is possible."""


# ---------------------------------------------------------------------------- Newton
def _scaled_norm(r, tol) -> float:
    return float(np.max(np.abs(np.asarray(r, float) / np.asarray(tol, float))))


def _limit(du, max_step) -> np.ndarray:
    """Scale the whole step so that every component is within its limit (direction kept)."""
    s = np.max(np.abs(du) / np.asarray(max_step, float))
    return du / s if s > 1.0 else du


def newton_step(J, r, u_scale) -> np.ndarray:
    """Least-squares Newton step du with J du = -r, solved in the scaled unknowns u / u_scale."""
    u_scale = np.asarray(u_scale, float)
    Js = np.asarray(J, float) * u_scale[None, :]
    z, *_ = np.linalg.lstsq(Js, -np.asarray(r, float), rcond=1e-10)
    return z * u_scale


def broyden_update(J, du, dr, u_scale) -> np.ndarray:
    """Broyden's ("good") rank-one update of the Jacobian J from the step du and the residual
    change dr, J_new du = dr, smallest change in the scaled unknowns u / u_scale."""
    us = np.asarray(u_scale, float)
    Js = np.asarray(J, float) * us[None, :]
    sv = np.asarray(du, float) / us
    if not float(sv @ sv) > 0.0:
        return np.asarray(J, float).copy()
    Js = Js + np.outer(np.asarray(dr, float) - Js @ sv, sv) / float(sv @ sv)
    return Js / us[None, :]


def _fd_columns(outs, pts, idx, u, r0) -> list | None:
    """Finite-difference columns idx of the Jacobian from evaluations outs[1:] at pts[1:]
    (None if one of them failed)."""
    cols = []
    for k, i in enumerate(idx):
        ri = outs[k + 1][0]
        if ri is None:
            return None
        cols.append((np.asarray(ri, float) - r0) / (pts[k + 1][i] - u[i]))
    return cols


def solve_shooting(evaluate, u0, fd_step, tol, max_step, u_scale=None, lower=None,
                   upper=None, max_iterations: int = 20, max_halvings: int = 4,
                   chord_ratio: float = 0.25, accept_norm: float = 2.0, on_accept=None,
                   accept=None, log=None, broyden: bool = False,
                   broyden_error: float = 0.5, hold_in_tolerance: bool = False,
                   distance_tol=None, stall_iterations: int = 0) -> dict:
    """Damped Newton on R(u) = 0 with finite-difference Jacobians (see module docstring).

    ``evaluate(list_of_u) -> list_of (r or None, aux)``: residuals of each point (None when the
    trial failed, aux then holds the reason), evaluated from the same ride-along state.
    ``on_accept(aux)`` is called with the base evaluation of every accepted iterate,
    ``accept(aux) -> bool`` may refuse convergence (default: always accept),
    ``log(dict)`` receives one record per iteration. ``distance_tol`` (per unknown): also
    require the Newton step -J^-1 R, the distance to the orbit, within it. The residual alone
    does not locate the orbit along a slow direction: a residual r leaves a distance of about
    r / (1 - mu) for a multiplier mu near 1 (0.3 m/s for 5e-3 m/s at mu 0.986).
    ``stall_iterations`` (0: off): stop when the scaled residual, still above 1, has not
    fallen 10 % below its best for that many accepted iterations (reason "stalled ...").

    Returns ``converged``, ``u``, ``r``, ``residual_norm`` (scaled max norm), ``jacobian`` (at
    the last full evaluation), ``iterations`` (Newton iterations), ``evaluations``,
    ``history`` (one record per iteration) and ``reason``."""
    u = np.asarray(u0, float).copy()
    n = len(u)
    h = np.asarray(fd_step, float)
    u_scale = h * 100 if u_scale is None else np.asarray(u_scale, float)
    lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, float)
    hi = np.full(n, np.inf) if upper is None else np.asarray(upper, float)
    hist, n_eval = [], 0
    J = None
    u_acc = r_acc = aux_acc = None
    du_last = None
    norm_prev = np.inf
    halvings = 0
    use_chord = good_model = False
    dist_prev = np.inf
    best_norm, best_it = np.inf, 0
    it = 0
    reason = f"not converged in {max_iterations} Newton iterations"
    while it < max_iterations:
        full = not (use_chord and J is not None)
        idx = list(range(n)) if full else []
        hh = np.where(u + h > hi, -h, h)          # stay inside the bounds
        pts = [u] + [u + hh[i] * np.eye(n)[i] for i in idx]
        outs = evaluate(pts)
        n_eval += len(pts)
        r0, aux0 = outs[0]
        rec = {"iteration": it, "u": u.tolist(), "evaluations": len(pts),
               "jacobian": ("finite differences" if full else
                            "Broyden" if broyden else "chord")}
        if r0 is None:                                  # the trial flight failed
            rec["failed"] = str(aux0)
            hist.append(rec)
            if log:
                log(rec)
            if u_acc is None:
                raise ShootingFailure(f"the first shooting evaluation failed: {aux0}")
            if halvings >= max_halvings:
                reason = f"trial flights keep failing after {max_halvings} halvings: {aux0}"
                break
            halvings += 1
            du_last = 0.5 * du_last
            u = np.clip(u_acc + du_last, lo, hi)
            use_chord = J is not None
            continue
        r0 = np.asarray(r0, float)
        norm = _scaled_norm(r0, tol)
        rec.update(r=r0.tolist(), residual_norm=norm)
        if (norm > norm_prev and norm > accept_norm and u_acc is not None
                and halvings < max_halvings):
            # the residual grew: back to the accepted point with half the step
            rec["rejected"] = True
            hist.append(rec)
            if log:
                log(rec)
            halvings += 1
            du_last = 0.5 * du_last
            u = np.clip(u_acc + du_last, lo, hi)
            use_chord = J is not None
            continue
        cols = _fd_columns(outs, pts, idx, u, r0)
        if full:
            if cols is None:   # a perturbed flight failed: keep the old Jacobian if any
                if J is None:
                    rec["failed"] = "a finite-difference flight failed at the first iterate"
                    hist.append(rec)
                    if log:
                        log(rec)
                    reason = rec["failed"]
                    break
            else:
                J = np.stack(cols, axis=1)
        elif broyden and u_acc is not None and norm_prev > accept_norm:
            # (at the noise floor the secant of a small step is noise: the chord instead)
            du_acc = u - u_acc
            miss = _scaled_norm(r0 - r_acc - J @ du_acc, tol)
            rec["prediction_error"] = miss
            good_model = miss <= max(broyden_error * norm_prev, accept_norm)
            J = broyden_update(J, du_acc, r0 - r_acc, u_scale)
        # accept this iterate
        ratio = norm / norm_prev if np.isfinite(norm_prev) else np.inf
        u_acc, r_acc, aux_acc, norm_prev, halvings = u.copy(), r0, aux0, norm, 0
        if on_accept:
            on_accept(aux0)
        it += 1
        rec["accepted"] = True
        du = _limit(newton_step(J, r0, u_scale), max_step)
        dist = 0.0 if distance_tol is None else _scaled_norm(du, distance_tol)
        rec["distance_norm"] = dist
        hist.append(rec)
        if log:
            log(rec)
        located = norm <= 1.0 and dist <= 1.0
        if located and (accept is None or accept(aux0)):
            reason = "periodic orbit found"
            return {"converged": True, "u": u_acc, "r": r_acc, "residual_norm": norm,
                    "distance_norm": dist, "jacobian": J, "iterations": it,
                    "evaluations": n_eval, "history": hist, "reason": reason, "aux": aux_acc}
        if norm < 0.9 * best_norm:
            best_norm, best_it = norm, it
        elif stall_iterations and norm > 1.0 and it - best_it >= stall_iterations:
            reason = (f"stalled: the scaled residual {best_norm:.3g} at best, not 10 % lower "
                      f"in {stall_iterations} Newton iterations")
            break
        if hold_in_tolerance and located:
            du = np.zeros(n)      # only the ride-along states are left: Picard, u held
        du_last = du
        u = np.clip(u + du, lo, hi)
        # a chord step next when the last iteration contracted well, or when only the ride-along
        # states are left to settle (the residual is within tolerance: Picard steps, one flight)
        use_chord = (ratio <= chord_ratio and norm < 10.0) or norm <= 1.0 or (
            broyden and (full or good_model or norm_prev <= accept_norm))
        # within the residual tolerance the distance must still shrink: an old Jacobian that
        # no longer contracts along a slow direction (|1 - mu| small) is rebuilt
        if norm <= 1.0 and dist > 1.0 and dist > 0.5 * dist_prev and not full:
            use_chord = False
        dist_prev = dist
    return {"converged": False, "u": u_acc if u_acc is not None else u, "r": r_acc,
            "residual_norm": norm_prev, "distance_norm": dist_prev, "jacobian": J,
            "iterations": it, "evaluations": n_eval, "history": hist, "reason": reason,
            "aux": aux_acc}


# ---------------------------------------------------------------------------- Floquet
def fd_monodromy(period_map, x0, h) -> np.ndarray:
    """Monodromy matrix of ``period_map`` at x0 by forward differences (h: per-state steps)."""
    x0 = np.asarray(x0, float)
    h = np.broadcast_to(np.asarray(h, float), x0.shape)
    f0 = np.asarray(period_map(x0), float)
    return np.stack([(np.asarray(period_map(x0 + h[i] * np.eye(len(x0))[i]), float) - f0) / h[i]
                     for i in range(len(x0))], axis=1)


def reduced_monodromy(Y_base, Y_pert, first_period: int = 1) -> dict:
    """Slow-state monodromy from perturbed flights (module docstring).

    ``Y_base``: (K+1, n) slow states of the base flight at the start and after each period;
    ``Y_pert``: (p, K+1, n) the same for p >= n flights each perturbed at the start. With X_k
    the (n, p) deviations after k periods, M is the least-squares fit of X_{k+1} = M X_k over
    k = first_period .. K-1 (dynamic mode decomposition: every period's data, robust to the
    noise floor of the flights, whereas X_K X_{K-1}^{-1} alone becomes ill-conditioned once the
    faster modes have decayed). Returns ``M``, ``M_first`` (= X_1 X_0^{-1}: the fast states not
    yet settled) and ``fit_residual`` (relative misfit of the fit)."""
    Yb = np.asarray(Y_base, float)
    Yp = np.asarray(Y_pert, float)
    X = [(Yp[:, k, :] - Yb[k][None, :]).T for k in range(Yb.shape[0])]   # columns: flights
    k0 = min(max(int(first_period), 0), len(X) - 2)
    A = np.hstack(X[k0:-1])
    B = np.hstack(X[k0 + 1:])
    M = B @ np.linalg.pinv(A, rcond=1e-10)
    fit = float(np.linalg.norm(B - M @ A) / max(np.linalg.norm(B), 1e-300))
    M_first = X[1] @ np.linalg.pinv(X[0], rcond=1e-10)
    return {"M": M, "M_first": M_first, "fit_residual": fit}


def _eigen(M):
    mu, V = np.linalg.eig(np.asarray(M, float))
    order = np.argsort(-np.abs(mu))
    return mu[order], V[:, order]


def floquet_modes(M, period_s: float, labeler=None) -> list[dict]:
    """Floquet multipliers of monodromy M (largest modulus first), each with modulus, the
    continuous-time exponent's period (s; inf for a real multiplier > 0) and damping ratio
    (1 for a decaying real mode, -1 for a growing one), the eigenvector, and a label from
    ``labeler(eigenvector, mu)`` if given."""
    mu, V = _eigen(M)
    out = []
    for k in range(len(mu)):
        m = complex(mu[k])
        lam = cmath.log(m) / period_s if m != 0 else complex(-np.inf, 0)
        w = abs(lam.imag)
        d = {"multiplier": [m.real, m.imag], "modulus": abs(m),
             "exponent_per_s": [lam.real, lam.imag],
             "period_s": (2 * math.pi / w) if w > 1e-12 else math.inf,
             "damping_ratio": (-lam.real / abs(lam)) if abs(lam) > 0 else 0.0,
             "eigenvector": V[:, k]}
        if labeler is not None:
            d["label"] = labeler(V[:, k], m)
        out.append(d)
    return out


def time_to_decay(modes: list[dict], fraction: float = 0.05) -> float:
    """Time (s) for the slowest mode to fall to ``fraction`` of its amplitude (inf if any mode
    does not decay)."""
    sig = [-m["exponent_per_s"][0] for m in modes]
    if not sig or min(sig) <= 0:
        return math.inf
    return math.log(1.0 / fraction) / min(sig)


#: a neighbour's multiplier this close to the unit circle marks where a branch can end
NEAR_UNIT = 0.97


def classify_gap(f_hz: float, below: dict | None, above: dict | None) -> dict:
    """Why a frequency has no period-1 orbit, read from the leading Floquet multipliers of the
    nearest orbits found below and above it along the continuation (trim objects with
    ``floquet_modes``): a real multiplier near +1 on a neighbour suggests a **fold** (the
    branch turns back: no period-1 orbit on it here), one near -1 a **period doubling** (a
    period-2 orbit), a complex pair near the unit circle a **torus** (quasi-periodic flight,
    the paper's weak-convergence trim); otherwise it is not classified (Newton's failure with
    both neighbours well inside the circle). A suggestion from the neighbours, not a proof
    (no continuation through the bifurcation is run, no period-2 or quasi-periodic flight is
    searched); weak where the slowest mode is near +1 on every orbit (the default vehicle's
    speed subsidence, 0.94-0.997): returns {"kind", "evidence", "neighbours"}."""
    ev, kinds = [], []
    for side, t in (("below", below), ("above", above)):
        if not t or not t.get("floquet_modes"):
            continue
        m = t["floquet_modes"][0]
        re_, im_ = m["multiplier"]
        mod = m["modulus"]
        ev.append(f"{t['frequency_hz']:g} Hz ({side}): largest multiplier {re_:+.3f}"
                  f"{im_:+.3f}i, |mu| {mod:.3f}, U {t.get('mean_speed_mps', float('nan')):.2f} m/s")
        if mod < NEAR_UNIT:
            continue
        if abs(im_) > 1e-9:
            kinds.append("torus")
        else:
            kinds.append("fold" if re_ > 0 else "period doubling")
    kind = (max(set(kinds), key=kinds.count) if kinds else "not classified")
    return {"kind": kind, "frequency_hz": float(f_hz), "evidence": ev,
            "neighbours": [t["frequency_hz"] for t in (below, above) if t]}
