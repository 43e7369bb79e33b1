"""Uniform shear of a dilute suspension with the anisotropic-Gaussian levels A10 and A14.

Physics: docs/anisotropic.md §4; the productions of :mod:`granhydro.kinetics.anisotropic`.
Conventions as :mod:`granhydro.homogeneous` (docs/homogeneous.md): ``u_{a,d} = gamma_dot delta_ax
delta_dy``, Stokes drag ``tau_v = St/gamma_dot``, reduced units of :mod:`granhydro.units`.

Balance laws (homogeneous, no heat flux by symmetry):

    dP_ab/dt      = -(P_db u_a,d + P_da u_b,d) - (2/tau_v) P_ab + aleph_ab                    (9)
    d(rho<C^4>)/dt = -4 rho <C^2 C_a C_d> u_a,d - (4/tau_v) rho <C^4> + aleph_aabb           (C4)

For A14, ``<C_a C_b C_c C_d> = (1 + a2)(M_ab M_cd + M_ac M_bd + M_ad M_bc)`` exactly, so
``rho <C^4> = rho (1 + a2)((tr M)^2 + 2 M:M)`` and ``<C^2 C_x C_y> = (1 + a2)(tr M M_xy +
2 (M M)_xy)``; (C4) is the balance that fixes ``a2`` (the balance of ``xi^2`` has no shear
term and does not fix it).  A10 has no (C4).

Scaled steady problem (as ``granhydro.homogeneous``; ``pi = Pi/p``, ``s = 2/St``,
``eps = g0 n sigma^2 sqrt(T)/gamma_dot``, ``F = aleph/(g0 sigma^2 n rho T^((d+1)/2))``):

    R_xx = -2 pi_xy - s (1 + pi_xx) + eps F_xx,     R_xy = -(1 + pi_yy) - s pi_xy + eps F_xy
    R_yy = -s (1 + pi_yy) + eps F_yy,               R_zz = -s (1 + pi_zz) + eps F_zz
    R_4  = -4 (1 + a2)(7 pi_xy + 2 (pi.pi)_xy) - 2 s (1 + a2)(15 + 2 pi:pi) + eps F_4   (A14)

``F`` is exactly the A10 tensor times ``1 + 3 a2/16 + 9 a2^2/1024`` for the stress and a
quadratic in ``a2`` for ``F_4``; its dependence on ``pi`` goes through the eigenvalues and
the principal angle of ``I + pi``.  The Newton Jacobian is exact: eigenvalue derivatives of
the sphere moments (:func:`granhydro.kinetics.anisotropic.principal_even_jacobian`) and the
first-order perturbation of the symmetric 2x2 eigenproblem of the shear plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .. import units
from ..errors import NoSteadyStateError, ParameterError, ValidityError, check_range
from ._core import _closed_form_guess  # the G13/linear start, as for the Grad levels
from .fold import CriticalPoint, locate_fold
from .boltzmann import ShearState
from ..kinetics._generated import production_kernel
from ..kinetics.anisotropic import (anisotropic_kernel, pole_order, principal_even_jacobian,
                          principal_production)

LEVELS = ("A10", "A14")
BRANCHES = ("ignited", "unstable")
_GAMMA = units.GAMMA_DOT_REDUCED
_TOL = 1e-13
#: 1 + a2 > 0 keeps rho <C^4> positive (the lower bound of the A14 family)
_A2_MIN = -1.0


@dataclass(frozen=True)
class AnisotropicShearState(ShearState):
    """:class:`granhydro.homogeneous.ShearState` of an A-level, plus the A14 mode.

    ``alpha2`` is the project's kurtosis ``<C^4>/(15 T^2) - 1`` (comparable with DSMC and
    G14); ``a2`` is the amplitude of ``L(xi)`` about the anisotropic Gaussian
    (``1 + alpha2 = (1 + 2 pi:pi/15)(1 + a2)``; 0 for A10).
    """

    a2: float = 0.0

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["a2"] = self.a2
        return d


# --------------------------------------------------------------------------------------
# compiled core
# --------------------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def shear_productions(pxx, pxy, pyy, a2, e, F, dF):
    """Lab-frame scaled productions of a shear-plane state and their exact derivatives.

    ``F = (F_xx, F_xy, F_yy, F_zz, F_4)`` at ``rho = T = 1`` for ``M/T = I + pi`` with
    ``pi_zz = -pi_xx - pi_yy``; ``dF[o, k]`` with respect to ``(pi_xx, pi_xy, pi_yy, a2)``.
    Returns False if ``I + pi`` is not positive definite or too anisotropic.
    """
    c = 1.0 + 0.5 * (pxx + pyy)
    d = 0.5 * (pxx - pyy)
    r = math.sqrt(d * d + pxy * pxy)
    la = c + r
    lb = c - r
    lz = 1.0 - pxx - pyy
    lam = np.empty(3)
    idx = np.empty(3, dtype=np.int64)
    # ascending order of (la, lb, lz), labels 0 = a, 1 = b, 2 = z
    vals = (la, lb, lz)
    order = np.argsort(np.array([la, lb, lz]))
    for k in range(3):
        lam[k] = vals[order[k]]
    i0, i1, i2 = pole_order(lam)
    idx[0], idx[1], idx[2] = order[i0], order[i1], order[i2]
    Fp = np.empty(4)
    jp = np.empty((4, 4))
    ok = principal_even_jacobian(vals[idx[0]], vals[idx[1]], vals[idx[2]], e, a2, Fp, jp)
    if not ok or not lb > 0.0:
        return False
    # back to the labels a, b, z: G[label] and dG[label, label'] (lambda), dGa[label] (a2)
    G = np.empty(3)
    dG = np.empty((3, 3))
    dGa = np.empty(3)
    for k in range(3):
        G[idx[k]] = Fp[k]
        dGa[idx[k]] = jp[k, 3]
        for l in range(3):
            dG[idx[k], idx[l]] = jp[k, l]
    F4 = Fp[3]
    dF4 = np.empty(3)
    for l in range(3):
        dF4[idx[l]] = jp[3, l]
    dF4a = jp[3, 3]
    # angle of the a-axis: cos 2 theta = d/r, sin 2 theta = pxy/r
    c2 = d / r
    s2 = pxy / r
    half_sum = 0.5 * (G[0] + G[1])
    half_dif = 0.5 * (G[0] - G[1])
    F[0] = half_sum + half_dif * c2
    F[1] = half_dif * s2
    F[2] = half_sum - half_dif * c2
    F[3] = G[2]
    F[4] = F4
    # derivatives of (la, lb, lz) and of (c2, s2) with respect to (pxx, pxy, pyy)
    dla = (0.5 + 0.5 * d / r, pxy / r, 0.5 - 0.5 * d / r)
    dlb = (0.5 - 0.5 * d / r, -pxy / r, 0.5 + 0.5 * d / r)
    dlz = (-1.0, 0.0, -1.0)
    r3 = r * r * r
    # c2 = d/r, s2 = pxy/r;  dd/dpxx = 1/2, dd/dpyy = -1/2
    dc2 = (0.5 * pxy * pxy / r3, -d * pxy / r3, -0.5 * pxy * pxy / r3)
    ds2 = (-0.5 * d * pxy / r3, d * d / r3, 0.5 * d * pxy / r3)
    for k in range(3):
        dG0 = dG[0, 0] * dla[k] + dG[0, 1] * dlb[k] + dG[0, 2] * dlz[k]
        dG1 = dG[1, 0] * dla[k] + dG[1, 1] * dlb[k] + dG[1, 2] * dlz[k]
        dG2 = dG[2, 0] * dla[k] + dG[2, 1] * dlb[k] + dG[2, 2] * dlz[k]
        dsum = 0.5 * (dG0 + dG1)
        ddif = 0.5 * (dG0 - dG1)
        dF[0, k] = dsum + ddif * c2 + half_dif * dc2[k]
        dF[1, k] = ddif * s2 + half_dif * ds2[k]
        dF[2, k] = dsum - ddif * c2 - half_dif * dc2[k]
        dF[3, k] = dG2
        dF[4, k] = dF4[0] * dla[k] + dF4[1] * dlb[k] + dF4[2] * dlz[k]
    dF[0, 3] = 0.5 * (dGa[0] + dGa[1]) + 0.5 * (dGa[0] - dGa[1]) * c2
    dF[1, 3] = 0.5 * (dGa[0] - dGa[1]) * s2
    dF[2, 3] = 0.5 * (dGa[0] + dGa[1]) - 0.5 * (dGa[0] - dGa[1]) * c2
    dF[3, 3] = dGa[2]
    dF[4, 3] = dF4a
    return True


@njit(cache=True, nogil=True)
def shear_productions_value(pxx, pxy, pyy, a2, e, F):
    """``F`` of :func:`shear_productions` without the Jacobian (fewer sphere moments)."""
    c = 1.0 + 0.5 * (pxx + pyy)
    d = 0.5 * (pxx - pyy)
    r = math.sqrt(d * d + pxy * pxy)
    vals = (c + r, c - r, 1.0 - pxx - pyy)
    order = np.argsort(np.array([vals[0], vals[1], vals[2]]))
    lam = np.empty(3)
    for k in range(3):
        lam[k] = vals[order[k]]
    i0, i1, i2 = pole_order(lam)
    idx = (order[i0], order[i1], order[i2])
    out = np.empty(10)
    if not principal_production(vals[idx[0]], vals[idx[1]], vals[idx[2]], e, a2, 0.0, 0.0,
                                0.0, False, out) or not vals[1] > 0.0:
        return False
    G = np.empty(3)
    G[idx[0]] = out[0]
    G[idx[1]] = out[3]
    G[idx[2]] = out[5]
    c2 = d / r
    s2 = pxy / r
    F[0] = 0.5 * (G[0] + G[1]) + 0.5 * (G[0] - G[1]) * c2
    F[1] = 0.5 * (G[0] - G[1]) * s2
    F[2] = 0.5 * (G[0] + G[1]) - 0.5 * (G[0] - G[1]) * c2
    F[3] = G[2]
    F[4] = out[9]
    return True


@njit(cache=True, nogil=True)
def _residual_jacobian(v, e, a14, R, J, want_j):
    """Scaled residual R (5) and Jacobian J (5 x 6, columns eps, pxx, pxy, pyy, a2, s).

    Returns (ok, normalised max|R| of the stress rows, of the C4 row); rows are normalised by
    their rounding scale ``max(1, eps max|F|)`` as in ``granhydro.homogeneous``.
    """
    eps, pxx, pxy, pyy, a, s = v[0], v[1], v[2], v[3], v[4], v[5]
    pzz = -pxx - pyy
    F = np.empty(5)
    dF = np.empty((5, 4))
    aa = a if a14 else 0.0
    if want_j:
        if not shear_productions(pxx, pxy, pyy, aa, e, F, dF):
            return False, np.inf, np.inf
        if not a14:
            dF[:, 3] = 0.0          # A10: the stress does not depend on the a2 slot
    elif not shear_productions_value(pxx, pxy, pyy, aa, e, F):
        return False, np.inf, np.inf
    R[0] = -2.0 * pxy - s * (1.0 + pxx) + eps * F[0]
    R[1] = -(1.0 + pyy) - s * pxy + eps * F[1]
    R[2] = -s * (1.0 + pyy) + eps * F[2]
    R[3] = -s * (1.0 + pzz) + eps * F[3]
    pp = pxx * pxx + 2.0 * pxy * pxy + pyy * pyy + pzz * pzz      # pi:pi
    pixy2 = -pxy * pzz                                             # (pi.pi)_xy
    if a14:
        A4 = 7.0 * pxy + 2.0 * pixy2
        B4 = 15.0 + 2.0 * pp
        R[4] = -4.0 * (1.0 + a) * A4 - 2.0 * s * (1.0 + a) * B4 + eps * F[4]
    else:
        R[4] = a
    big = max(2.5, abs(F[0]), abs(F[1]), abs(F[2]), abs(F[3]))
    r1 = max(abs(R[0]), abs(R[1]), abs(R[2]), abs(R[3])) / max(1.0, abs(eps) * big)
    r2 = abs(R[4])
    if a14:
        r2 /= max(1.0, 4.0 * abs(1.0 + a) * abs(A4), abs(eps) * max(64.0, abs(F[4])))
    if want_j:
        J[:, :] = 0.0
        for o in range(4):
            J[o, 0] = F[o]
            for k in range(4):
                J[o, 1 + k] = eps * dF[o, k]
        J[0, 5] = -(1.0 + pxx)
        J[1, 5] = -pxy
        J[2, 5] = -(1.0 + pyy)
        J[3, 5] = -(1.0 + pzz)
        J[0, 1] -= s
        J[0, 2] -= 2.0
        J[1, 2] -= s
        J[1, 3] -= 1.0
        J[2, 3] -= s
        J[3, 1] += s
        J[3, 3] += s
        if a14:
            # d(pi:pi) = (2pxx - 2pzz, 4pxy, 2pyy - 2pzz); d(pixy2) = (pxy, -pzz, pxy)
            dpp = (2.0 * pxx - 2.0 * pzz, 4.0 * pxy, 2.0 * pyy - 2.0 * pzz)
            dA4 = (2.0 * pxy, 7.0 - 2.0 * pzz, 2.0 * pxy)
            J[4, 0] = F[4]
            for k in range(3):
                J[4, 1 + k] = (-4.0 * (1.0 + a) * dA4[k] - 4.0 * s * (1.0 + a) * dpp[k]
                               + eps * dF[4, k])
            J[4, 4] = -4.0 * A4 - 2.0 * s * B4 + eps * dF[4, 3]
            J[4, 5] = -2.0 * (1.0 + a) * B4
        else:
            J[4, 4] = 1.0
    return True, r1, r2


@njit(cache=True, nogil=True)
def _newton(v, fixed_eps, e, a14, maxit, exact_slope=True):
    """Newton with backtracking on the normalised max|R|, in place on v (see homogeneous._newton).

    Once max|R| < 1e-6 the Jacobian is frozen (chord steps, residual only) while they contract
    by 10x.  Returns (status, iterations, residual, ds/deps); status 0 = converged.  The slope
    uses the Jacobian at the converged point (``exact_slope``) or the last one computed
    (within 1e-6 of it; enough for its sign).
    """
    R = np.empty(5)
    Rt = np.empty(5)
    J = np.empty((5, 6))
    Jt = np.empty((5, 6))
    A = np.empty((5, 5))
    vt = v.copy()
    c0 = 5 if fixed_eps else 0
    ok, r1, r2 = _residual_jacobian(v, e, a14, R, J, True)
    rn = max(r1, r2)
    if not ok or not np.isfinite(rn):
        return 3, 0, rn, 0.0
    status = 1
    it = 0
    for it in range(maxit):
        if rn < _TOL:
            status = 0
            break
        A[:, 0] = J[:, c0]
        A[:, 1:] = J[:, 1:5]
        d = np.linalg.solve(A, -R)
        if rn < 1e-6:
            # chord step: keep J, evaluate only the residual (about half the cost); Newton
            # resumes if it does not contract by 10x
            vt[:] = v
            vt[c0] += d[0]
            vt[1:5] += d[1:]
            okt, t1, t2 = _residual_jacobian(vt, e, a14, Rt, Jt, False)
            rt = max(t1, t2)
            if okt and (rt < 0.1 * rn or rt < _TOL):
                v[:] = vt
                R[:] = Rt
                rn = rt
                continue
        lam = 1.0
        good = False
        rt = rn
        for _ in range(40):
            vt[:] = v
            vt[c0] += lam * d[0]
            vt[1:5] += lam * d[1:]
            if fixed_eps or vt[0] > 0.0:
                okt, t1, t2 = _residual_jacobian(vt, e, a14, Rt, Jt, True)
                rt = max(t1, t2)
                if okt and (rt < (1.0 - 1e-4 * lam) * rn or (rn < 1e-10 and rt < 10.0 * rn)):
                    good = True
                    break
            lam *= 0.5
        if not good:
            return 2, it, rn, 0.0
        v[:] = vt
        R[:] = Rt
        J[:, :] = Jt
        step = lam * np.max(np.abs(d))
        rn = rt
        if rn < 1e-11 and step < 4e-16 * (1.0 + np.max(np.abs(v[:5]))):
            status = 0
            break
    if status != 0:
        if rn < _TOL:
            status = 0
        else:
            return status, it, rn, 0.0
    # slope of the branch s(eps): J_y dy/deps = -dR/deps, y = (s, pi, a2)
    if exact_slope:
        _residual_jacobian(v, e, a14, Rt, J, True)
    A[:, 0] = J[:, 5]
    A[:, 1:] = J[:, 1:5]
    w = np.linalg.solve(A, -J[:, 0])
    return 0, it, rn, w[0]


@njit(cache=True)
def _solve_fixed_s(s, e, a14, v):
    """Closed-form guess (a2 = 0) + Newton at given s; returns (status, it, |R|, ds/deps)."""
    _closed_form_guess(s, e, v)
    return _newton(v, False, e, a14, 60, False)


# --------------------------------------------------------------------------------------
# validation and results
# --------------------------------------------------------------------------------------
def _a14(level: str) -> bool:
    if level not in LEVELS:
        raise ParameterError(f"level must be one of {LEVELS}, got {level!r}")
    return level == "A14"


def _physical(v: np.ndarray) -> bool:
    eps, pxx, pxy, pyy, a = v[:5]
    pzz = -pxx - pyy
    return bool(eps > 0 and 1 + pzz > 0 and 1 + pxx > 0
                and (1 + pxx) * (1 + pyy) - pxy * pxy > 0 and a > _A2_MIN)


def _state(v, e, St, phi, level, branch, g0, rn, it) -> AnisotropicShearState:
    eps, pxx, pxy, pyy, a = (float(x) for x in v[:5])
    n = units.number_density(phi)
    rho = n
    T = (eps * _GAMMA / (g0 * n)) ** 2
    Pi = np.array([[pxx, pxy, 0.0], [pxy, pyy, 0.0], [0.0, 0.0, -pxx - pyy]])
    P = rho * T * (np.eye(3) + Pi)
    red = units.reduced_quantities(P, rho, phi, _GAMMA)
    pp = float(np.sum(Pi * Pi))
    alpha2 = (1.0 + 2.0 * pp / 15.0) * (1.0 + a) - 1.0
    return AnisotropicShearState(
        e=e, St=St, phi=phi, model=level, sources="exact", branch=branch,
        T_star=float(red["T_star"]), mu_star=float(red["mu_star"]), N1=float(red["N1"]),
        N2=float(red["N2"]), alpha2=float(alpha2), P_star=red["P_star"],
        gamma_dot_over_nu0=float(_GAMMA / units.nu0(n, T)), eps=eps, residual=float(rn),
        iterations=int(it), g0=float(g0), a2=a)


def _eps_solve(eps: float, v: np.ndarray, e: float, a14: bool) -> float:
    v[0] = eps
    status, _, rn, dsde = _newton(v, True, e, a14, 60)
    if status != 0:
        raise NoSteadyStateError(f"uniform shear: Newton at fixed eps = {eps:g} failed "
                                 f"(status {status}, max|R| = {rn:.3g})")
    return dsde


@lru_cache(maxsize=256)
def _critical(e: float, a14: bool) -> tuple[float, np.ndarray]:
    """(s_c, v_c) of the fold max_eps s(eps) of the ignited branch (as homogeneous._critical)."""
    v = np.empty(6)
    s0 = 0.0 if e < 1.0 else 0.04
    status, _, _, dsde = _solve_fixed_s(s0, e, a14, v)
    if status != 0 or not dsde < 0:
        raise NoSteadyStateError(f"uniform shear ({'A14' if a14 else 'A10'}): no ignited state "
                                 f"found at St = {2 / s0 if s0 else math.inf:g}, e = {e:g}")
    return locate_fold(v, lambda x, w: _eps_solve(x, w, e, a14), e)


def _bracket_branch(s: float, e: float, a14: bool, branch: str, v_c: np.ndarray) -> np.ndarray:
    """Solve s(eps) = s on one side of the fold by bracketing in eps.

    Steps away from the fold grow geometrically from 1 % of eps_c (the A14 unstable branch
    leaves validity -- a2 grows without bound as T -> 0 -- so the walk must not overshoot).
    """
    v = v_c.copy()
    eps_c = v_c[0]
    sign = 1.0 if branch == "ignited" else -1.0
    eps = eps_c
    h = 0.01
    for _ in range(400):
        eps_far = eps_c * (1.0 + sign * h) if sign > 0 else eps_c / (1.0 + h)
        _eps_solve(eps_far, v, e, a14)
        if v[5] < s:
            break
        eps = eps_far
        h *= 1.5
    else:
        raise NoSteadyStateError(f"uniform shear: could not bracket the {branch} state at s = {s:g}")
    v_near = v_c.copy()
    _eps_solve(eps, v_near, e, a14)
    work = v_near.copy()

    def h(x: float) -> float:
        work[:] = v_near
        _eps_solve(x, work, e, a14)
        return work[5] - s

    lo, hi = sorted((eps, eps_far))
    root = brentq(h, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200)
    h(root)
    work[5] = s
    status, _, _, _ = _newton(work, False, e, a14, 20)
    if status != 0:
        raise NoSteadyStateError(f"uniform shear: Newton polish of the {branch} state failed")
    return work


def _checks(e, St, phi, g0, level):
    e = check_range("e", e, 0.0, 1.0, hi_open=False)
    St = check_range("St", St, 0.0, None)
    phi = check_range("phi", phi, 0.0, 0.5)
    g0 = check_range("g0", g0, 0.0)
    a14 = _a14(level)
    if e == 1.0 and math.isinf(St):
        from .params import UnbalancedHeatingError
        raise UnbalancedHeatingError(
            "e = 1 with St = inf has no steady uniform shear state: without inelastic "
            "dissipation or drag nothing balances the viscous heating (T grows without bound)")
    return e, St, phi, g0, a14


def steady_shear_anisotropic(e: float, St: float, phi: float, *, level: str = "A14",
                             g0: float = 1.0, branch: str = "ignited") -> AnisotropicShearState:
    """Steady uniform shear state of A10 or A14 (docs/anisotropic.md §4).

    Parameters
    ----------
    e : float
        Restitution, ``0 < e <= 1``.
    St : float
        Stokes number ``gamma_dot tau_v`` (> 0; ``math.inf``: no drag).
    phi : float
        Volume fraction, ``0 < phi < 0.5`` (dilute theory: results scale as in
        ``granhydro.homogeneous``).
    level : {"A14", "A10"}
    g0 : float
        Contact pair correlation multiplying the collision rate.
    branch : {"ignited", "unstable"}

    Returns
    -------
    AnisotropicShearState
        A :class:`granhydro.homogeneous.ShearState` (``model = level``,
        ``sources = "exact"``) with ``a2``.

    Raises
    ------
    ParameterError
        Inputs out of range (``UnbalancedHeatingError`` for e = 1, St = inf).
    NoSteadyStateError
        St below the critical Stokes number (the message names it).
    """
    e, St, phi, g0, a14 = _checks(e, St, phi, g0, level)
    if branch not in BRANCHES:
        raise ParameterError(f"branch must be one of {BRANCHES}, got {branch!r}")
    s = 2.0 / St
    if branch == "ignited":
        v = np.empty(6)
        status, it, rn, dsde = _solve_fixed_s(s, e, a14, v)
        if status == 0 and dsde < 0 and _physical(v):
            return _state(v, e, St, phi, level, branch, g0, rn, it)
    elif math.isinf(St):
        raise NoSteadyStateError("without drag (St = inf) there is no unstable middle branch: "
                                 "the only other state is T = 0")
    s_c, v_c = _critical(e, a14)
    if s >= s_c:
        raise NoSteadyStateError(
            f"the ignited uniform-shear state does not exist for e = {e:g}, St = {St:g} "
            f"({level}): it ends at a saddle-node at the critical Stokes number "
            f"St_c = {2.0 / s_c:.6g} (needs St > St_c)")
    v = _bracket_branch(s, e, a14, branch, v_c)
    R = np.empty(5)
    _, r1, r2 = _residual_jacobian(v, e, a14, R, np.empty((5, 6)), False)
    if not _physical(v):
        raise NoSteadyStateError(f"uniform shear: the {branch} state at e = {e:g}, St = {St:g} "
                                 "is unphysical (P not positive definite)")
    return _state(v, e, St, phi, level, branch, g0, max(r1, r2), 0)


def critical_stokes_anisotropic(e: float, *, level: str = "A14") -> CriticalPoint:
    """Critical Stokes number of the ignited branch of A10/A14 (saddle-node; phi-free).

    Same algorithm as :func:`granhydro.homogeneous.critical_stokes`: continuation at fixed
    ``eps`` through the fold, Brent's method on the exact slope ``ds/deps``.
    """
    e = check_range("e", e, 0.0, 1.0, hi_open=False)
    a14 = _a14(level)
    s_c, v = _critical(e, a14)
    eps, pxx, pxy, pyy, a = v[:5]
    pp = pxx**2 + 2 * pxy**2 + pyy**2 + (pxx + pyy) ** 2
    return CriticalPoint(St_c=2.0 / s_c, e=e, model=level, sources="exact", eps=float(eps),
                         T_star_phi2=float((math.pi * eps / 3.0) ** 2),
                         N1=float(pxx - pyy), N2=float(2 * pyy + pxx),
                         alpha2=float((1 + 2 * pp / 15) * (1 + a) - 1))


def shear_residual_anisotropic(state: AnisotropicShearState) -> np.ndarray:
    """Scaled residual (R_xx, R_xy, R_yy, R_zz, R_4) of ``state`` (for checks)."""
    Ps = state.P_star
    p = np.trace(Ps) / 3.0
    v = np.array([state.eps, Ps[0, 0] / p - 1, Ps[0, 1] / p, Ps[1, 1] / p - 1, state.a2,
                  2.0 / state.St])
    R = np.empty(5)
    _residual_jacobian(v, state.e, state.model == "A14", R, np.empty((5, 6)), False)
    return R


# --------------------------------------------------------------------------------------
# time-dependent homogeneous ODE
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AnisotropicHistory:
    """Solution of the homogeneous A10/A14 ODE in reduced units (time = strain gamma_dot t).

    Attributes
    ----------
    t : ndarray (N,)
    P_star : ndarray (N, 3, 3)
        ``P/(rho (gamma_dot sigma/2)^2)``.
    a2 : ndarray (N,)
    T_star : ndarray (N,)
    """

    t: np.ndarray
    P_star: np.ndarray
    a2: np.ndarray
    T_star: np.ndarray


@njit(cache=True)
def _ode_rhs(y, rho, gd, inv_tau, e, level, dy):
    """d/dt of y = [Pxx, Pxy, Pxz, Pyy, Pyz, Pzz, W = rho <C^4>] (m = sigma = g0 = 1)."""
    Pxx, Pxy, Pxz, Pyy, Pyz, Pzz, Wc = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    p = (Pxx + Pyy + Pzz) / 3.0
    T = p / rho
    M = np.array([[Pxx, Pxy, Pxz], [Pxy, Pyy, Pyz], [Pxz, Pyz, Pzz]]) / rho
    trM = M[0, 0] + M[1, 1] + M[2, 2]
    MM = M @ M
    Q = trM * trM + 2.0 * (MM[0, 0] + MM[1, 1] + MM[2, 2])
    a = Wc / (rho * Q) - 1.0 if level == 14 else 0.0
    buf = np.empty(10)
    anisotropic_kernel(rho, T, Pxx - p, Pxy, Pxz, Pyy - p, Pyz, Pzz - p, 0.0, 0.0, 0.0, a,
                       e, 1.0, 1.0, 1.0, level, buf)
    dy[0] = -2.0 * gd * Pxy - 2.0 * inv_tau * Pxx + buf[0]
    dy[1] = -gd * Pyy - 2.0 * inv_tau * Pxy + buf[1]
    dy[2] = -gd * Pyz - 2.0 * inv_tau * Pxz + buf[2]
    dy[3] = -2.0 * inv_tau * Pyy + buf[3]
    dy[4] = -2.0 * inv_tau * Pyz + buf[4]
    dy[5] = -2.0 * inv_tau * Pzz + buf[5]
    if level == 14:
        c2xy = (1.0 + a) * (trM * M[0, 1] + 2.0 * MM[0, 1])
        dy[6] = -4.0 * rho * gd * c2xy - 4.0 * inv_tau * Wc + buf[9]
    else:
        dy[6] = 0.0


def relax_shear_anisotropic(e: float, St: float, phi: float, *, P0_star, a2_0: float = 0.0,
                            strain: float, level: str = "A14", t_eval=None,
                            rtol: float = 1e-10) -> AnisotropicHistory:
    """Integrate the homogeneous (9) and (C4) from ``P0* = P0/(rho (gamma_dot sigma/2)^2)``.

    Reduced units (sigma = m = 1, gamma_dot = 2); time is the strain ``gamma_dot t``.  The
    state is ``(P, W = rho <C^4>)``; ``a2 = W/(rho ((tr M)^2 + 2 M:M)) - 1``.
    """
    e = check_range("e", e, 0.0, 1.0, hi_open=False)
    St = check_range("St", St, 0.0, None)
    phi = check_range("phi", phi, 0.0, 0.5)
    a14 = _a14(level)
    flag = 14 if a14 else 10
    n = units.number_density(phi)
    P0 = np.asarray(P0_star, dtype=float) * n
    if P0.shape != (3, 3) or np.linalg.eigvalsh(P0).min() <= 0:
        raise ParameterError("P0_star must be a symmetric positive definite 3x3 matrix")
    M0 = P0 / n
    W0 = n * (1.0 + a2_0) * (np.trace(M0) ** 2 + 2.0 * np.sum(M0 * M0))
    y0 = np.array([P0[0, 0], P0[0, 1], P0[0, 2], P0[1, 1], P0[1, 2], P0[2, 2], W0])
    inv_tau = 0.0 if math.isinf(St) else _GAMMA / St
    te = None if t_eval is None else np.asarray(t_eval, dtype=float) / _GAMMA

    def rhs(t, y):
        dy = np.empty(7)
        _ode_rhs(y, n, _GAMMA, inv_tau, e, flag, dy)
        return dy

    sol = solve_ivp(rhs, (0.0, strain / _GAMMA), y0, method="LSODA", t_eval=te, rtol=rtol,
                    atol=1e-13 * np.abs(y0).max())
    if not sol.success or not np.all(np.isfinite(sol.y)):
        raise ValidityError(f"homogeneous A-level ODE failed: {sol.message}")
    Y = sol.y
    P = np.empty((Y.shape[1], 3, 3))
    for (i, j), k in {(0, 0): 0, (0, 1): 1, (0, 2): 2, (1, 1): 3, (1, 2): 4, (2, 2): 5}.items():
        P[:, i, j] = Y[k]
        P[:, j, i] = Y[k]
    M = P / n
    trM = np.trace(M, axis1=1, axis2=2)
    Q = trM**2 + 2.0 * np.einsum("nij,nij->n", M, M)
    a2 = Y[6] / (n * Q) - 1.0 if a14 else np.zeros(Y.shape[1])
    u2 = units.shear_unit(_GAMMA)
    return AnisotropicHistory(t=sol.t * _GAMMA, P_star=P / (n * u2), a2=a2,
                              T_star=trM / 3.0 / u2)
