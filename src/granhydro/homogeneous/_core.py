"""Compiled core of the homogeneous solvers: the scaled uniform-shear residual and Newton.

Every level's homogeneous balance laws come from its generated kernel
``homogeneous_rate(level, ...)`` (:mod:`granhydro.levels._generated`), the 3-D form of
(9)-(11) (Saha & Alam) with uniform shear ``u_{a,d} = gamma_dot delta_ax delta_dy`` and
Stokes drag.  Nothing here is written per level.

Scaled steady problem
---------------------
Dividing the steady stress balance (14) by ``rho T gamma_dot`` and the kurtosis balance (11)
by ``rho T^2 gamma_dot / 15`` leaves, with ``pi = Pi/p``, ``s = 2/St`` and
``eps = g0 n sigma^2 sqrt(T)/gamma_dot``, the rates of the homogeneous system at
``rho = T = gamma_dot = 1``, drag ``1/tau_v = s/2`` and collision-rate factor ``g0 = eps``:

    R_xx = -2 pi_xy      - s (1 + pi_xx) + eps F_xx(pi, alpha2)
    R_xy = -(1 + pi_yy)  - s pi_xy       + eps F_xy
    R_yy =               - s (1 + pi_yy) + eps F_yy
    R_zz =               - s (1 + pi_zz) + eps F_zz
    R_a  = -8 (1 - 5 alpha2/2) pi_xy + eps [F_4 - 10 (1 + alpha2) F_aa]

(``F`` the productions at ``rho = T = n sigma^2 = 1``; ``q = 0``, ``pi_xz = pi_yz = 0`` by
symmetry).  No phi appears: ``eps``, ``pi`` and ``alpha2`` depend on (e, St) only, and
``T* phi^2 = (pi eps / (3 g0))^2`` (docs/homogeneous.md).  The unknown vector is
``v = [eps, pi_xx, pi_xy, pi_yy, alpha2, s]``; a level without kurtosis pins ``alpha2 = 0``.
The residual is linear in ``eps`` and ``s``, so those Jacobian columns are exact from two
extra evaluations; the others are central differences (exact for the quadratic stress rows
of Grad's closure, O(h^2) for the kurtosis row).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import NoSteadyStateError
from ..kinetics._generated import production_kernel
from ..levels._generated import HOMOGENEOUS_ALPHA2, NHOMOGENEOUS, homogeneous_rate
from ..levels.tags import level_code

_TOL = 1e-13
#: max|R| below which the fixed-s Newton of :func:`_solve_fixed_s` keeps its Jacobian's
#: pi/alpha2 columns (modified Newton, see :func:`_newton`)
_CHORD_BELOW = 1e-4
#: central-difference step of the pi and alpha2 Jacobian columns
_H = 1e-4


@njit(cache=True, error_model="numpy")
def _rate(level, pxx, pxy, pyy, a, e, second, eps, s, gd, y, prod, dy):
    """Scaled rates (xx, xy, yy, zz, 15 d alpha2/dt) into dy[0:5] of the state v."""
    nh = NHOMOGENEOUS[level_code(level)]
    for k in range(nh):
        y[k] = 0.0
    y[0] = 1.0 + pxx
    y[1] = pxy
    y[3] = 1.0 + pyy
    y[5] = 1.0 - pxx - pyy
    ia = HOMOGENEOUS_ALPHA2[level_code(level)]
    if ia >= 0:
        y[ia] = a
    try:
        homogeneous_rate(level, y, 1.0, gd, 0.5 * s, e, 1.0, 1.0, eps, second, prod, dy)
    except Exception:  # noqa: BLE001 -- a state where the kernel divides by zero: no rate
        for k in range(nh):
            dy[k] = np.nan
    r4 = 15.0 * dy[ia] if ia >= 0 else a
    dy[2] = dy[3]
    dy[3] = dy[5]
    dy[4] = r4


@njit(cache=True, error_model="numpy")
def _residual(level, v, e, second, work, R):
    """Scaled residual (see module docstring) into ``R`` (5,); returns the row-normalised
    maxima ``(stress rows, kurtosis row)``: each row divided by the rounding scale of its
    terms, ``max(1, |collisional part|, 2.5 eps)`` (64 eps for the kurtosis row, whose
    isotropic production terms cancel at e = 1)."""
    y, prod, dy, coll = work[0], work[1], work[2], work[3]
    eps, pxx, pxy, pyy, a, s = v[0], v[1], v[2], v[3], v[4], v[5]
    _rate(level, pxx, pxy, pyy, a, e, second, eps, s, 1.0, y, prod, dy)
    for k in range(5):
        R[k] = dy[k]
    _rate(level, pxx, pxy, pyy, a, e, second, eps, 0.0, 0.0, y, prod, coll)
    big = 2.5 * abs(eps)
    for k in range(4):
        big = max(big, abs(coll[k]))
    sP = max(1.0, big)
    s4 = 1.0
    if HOMOGENEOUS_ALPHA2[level_code(level)] >= 0:
        s4 = max(1.0, 8.0 * abs(pxy), 64.0 * abs(eps), abs(coll[4]),
                 30.0 * abs(1.0 + a) * big)
    return max(abs(R[0]), abs(R[1]), abs(R[2]), abs(R[3])) / sP, abs(R[4]) / s4


@njit(cache=True, error_model="numpy")
def _jacobian(level, v, e, second, work, J):
    """Jacobian J[i, k] = dR_i/dv_k (5 x 6), columns as in :func:`_residual`."""
    y, prod, dy, dp, dm = work[0], work[1], work[2], work[4], work[5]
    eps, pxx, pxy, pyy, a, s = v[0], v[1], v[2], v[3], v[4], v[5]
    # eps: the rate is linear in the collision factor (no shear, no drag: pure collisions)
    _rate(level, pxx, pxy, pyy, a, e, second, 1.0, 0.0, 0.0, y, prod, dy)
    for i in range(5):
        J[i, 0] = dy[i]
    # s: linear in the drag (no shear, no collisions)
    _rate(level, pxx, pxy, pyy, a, e, second, 0.0, 1.0, 0.0, y, prod, dy)
    for i in range(5):
        J[i, 5] = dy[i]
    x = np.empty(4)
    x[0], x[1], x[2], x[3] = pxx, pxy, pyy, a
    g14 = HOMOGENEOUS_ALPHA2[level_code(level)] >= 0
    for k in range(4):
        if k == 3 and not g14:
            for i in range(5):
                J[i, 4] = 0.0
            J[4, 4] = 1.0
            continue
        h = _H * max(1.0, abs(x[k]))
        x[k] += h
        _rate(level, x[0], x[1], x[2], x[3], e, second, eps, s, 1.0, y, prod, dp)
        x[k] -= 2.0 * h
        _rate(level, x[0], x[1], x[2], x[3], e, second, eps, s, 1.0, y, prod, dm)
        x[k] += h
        for i in range(5):
            J[i, k + 1] = (dp[i] - dm[i]) / (2.0 * h)


@njit(cache=True, error_model="numpy")
def _workspace():
    return np.zeros((6, 16))


@njit(cache=True, error_model="numpy")
def _eval(level, v, e, second, work, R, C):
    """Scaled residual ``R`` at ``v`` and the pure-collision rates ``C`` at unit collision
    factor (``R`` is linear in eps: ``C = dR/deps``, and ``eps C`` the collisional part
    that sets the rounding scale of :func:`_residual`).  Returns the normalised maxima."""
    y, prod, dy = work[0], work[1], work[2]
    eps, pxx, pxy, pyy, a, s = v[0], v[1], v[2], v[3], v[4], v[5]
    _rate(level, pxx, pxy, pyy, a, e, second, 1.0, 0.0, 0.0, y, prod, dy)
    for k in range(5):
        C[k] = dy[k]
    _rate(level, pxx, pxy, pyy, a, e, second, eps, s, 1.0, y, prod, dy)
    for k in range(5):
        R[k] = dy[k]
    big = 2.5 * abs(eps)
    for k in range(4):
        big = max(big, abs(eps * C[k]))
    sP = max(1.0, big)
    s4 = 1.0
    if HOMOGENEOUS_ALPHA2[level_code(level)] >= 0:
        s4 = max(1.0, 8.0 * abs(pxy), 64.0 * abs(eps), abs(eps * C[4]),
                 30.0 * abs(1.0 + a) * big)
    return max(abs(R[0]), abs(R[1]), abs(R[2]), abs(R[3])) / sP, abs(R[4]) / s4


#: forward-difference step of the Newton iterations' pi and alpha2 columns (relative)
_H_FWD = 1e-7


@njit(cache=True, error_model="numpy")
def _gauss(A, b, x):
    """``x = A^-1 b`` for a small dense system by Gaussian elimination with partial
    pivoting, in place on ``A`` and ``b`` (LAPACK's call overhead through np.linalg.solve,
    ~2 us, exceeds the whole elimination of a 5 x 5 system).  Returns False if singular."""
    n = b.shape[0]
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if p != c:
            for k in range(c, n):
                t = A[c, k]
                A[c, k] = A[p, k]
                A[p, k] = t
            t = b[c]
            b[c] = b[p]
            b[p] = t
        piv = A[c, c]
        if piv == 0.0:
            return False
        for r in range(c + 1, n):
            f = A[r, c] / piv
            if f != 0.0:
                for k in range(c + 1, n):
                    A[r, k] -= f * A[c, k]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for k in range(c + 1, n):
            acc -= A[c, k] * x[k]
        x[c] = acc / A[c, c]
    return True


@njit(cache=True, error_model="numpy")
def _forward_columns(level, v, e, second, R, work, J):
    """Columns 1..4 (pi_xx, pi_xy, pi_yy, alpha2) of the Jacobian by forward differences
    from the residual ``R`` at ``v``; a level without kurtosis pins alpha2."""
    y, prod, dy = work[0], work[1], work[2]
    x0, x1, x2, x3 = v[1], v[2], v[3], v[4]
    g14 = HOMOGENEOUS_ALPHA2[level_code(level)] >= 0
    for k in range(4):
        if k == 3 and not g14:
            for i in range(5):
                J[i, 4] = 0.0
            J[4, 4] = 1.0
            continue
        xk = (x0, x1, x2, x3)[k]
        h = _H_FWD * max(1.0, abs(xk))
        a0 = x0 + h if k == 0 else x0
        a1 = x1 + h if k == 1 else x1
        a2 = x2 + h if k == 2 else x2
        a3 = x3 + h if k == 3 else x3
        _rate(level, a0, a1, a2, a3, e, second, v[0], v[5], 1.0, y, prod, dy)
        for i in range(5):
            J[i, k + 1] = (dy[i] - R[i]) / h


@njit(cache=True, error_model="numpy")
def _newton(v, fixed_eps, level, e, second, maxit, accurate_slope=True, chord_below=0.0):
    """Newton with backtracking on max|R|, in place on v.

    ``fixed_eps=False``: unknowns (eps, pi_xx, pi_xy, pi_yy, alpha2) at given s;
    ``fixed_eps=True``: unknowns (s, pi, alpha2) at given eps (regular through the fold).
    Converged: normalised max|R| (see :func:`_residual`) < 1e-13, or a step at rounding level.
    Returns (status, iterations, normalised max|R|, ds/deps); status 0 = converged, 2 no
    descent, 3 not finite, 4 singular Jacobian.

    Cost per iteration: the eps column of the Jacobian is the collision rate that the
    residual evaluation computes anyway, the s column one drag-only evaluation (fixed eps
    only), the pi and alpha2 columns forward differences from the residual at ``v``, and the
    accepted line-search trial is the next iterate's residual: 6 kernel calls.  The slope
    ``ds/deps`` of the converged state comes from the central-difference Jacobian of
    :func:`_jacobian` if ``accurate_slope`` (the fold's root finding needs it), else from
    the last iteration's columns (its sign decides the branch of :func:`_solve_fixed_s`).

    ``chord_below > 0`` (at given s only): once max|R| is below it, the pi/alpha2 columns of
    the last full Jacobian are kept (modified Newton; the exact eps column is refreshed
    every step), so a step costs one residual evaluation (two kernel calls) instead of six
    kernel calls.  From max|R| ~ 1e-4 the kept columns are ~1e-3 off and each step gains
    two to three digits, so the 1e-13 tolerance is reached with 2-4 chord steps where Newton
    needed 1-2 full ones.  A chord step that does not descend rebuilds the full Jacobian.
    """
    work = _workspace()
    y, prod, dy = work[0], work[1], work[2]
    R = np.empty(5)
    C = np.empty(5)
    Rt = np.empty(5)
    Ct = np.empty(5)
    Dg = np.empty(16)   # _rate writes every homogeneous field (up to 10), not only 5
    J = np.empty((5, 6))
    A = np.empty((5, 5))
    b = np.empty(5)
    d = np.empty(5)
    vt = v.copy()
    c0 = 5 if fixed_eps else 0
    status = 1
    it = 0
    r1, r2 = _eval(level, v, e, second, work, R, C)
    rn = max(r1, r2)
    have_J = False
    for it in range(maxit):
        if not np.isfinite(rn):
            return 3, it, rn, 0.0
        if rn < _TOL:
            status = 0
            break
        # Jacobian columns: eps (exact), s (exact, drag only), pi/alpha2 (forward)
        for i in range(5):
            J[i, 0] = C[i]
        chord = have_J and not fixed_eps and rn < chord_below
        if not chord:
            if fixed_eps:
                _rate(level, v[1], v[2], v[3], v[4], e, second, 0.0, 1.0, 0.0, y, prod, Dg)
                for i in range(5):
                    J[i, 5] = Dg[i]
            _forward_columns(level, v, e, second, R, work, J)
        have_J = True
        for i in range(5):
            A[i, 0] = J[i, c0]
            for k in range(1, 5):
                A[i, k] = J[i, k]
            b[i] = -R[i]
        if not _gauss(A, b, d):
            return 4, it, rn, 0.0
        lam = 1.0
        ok = False
        rt = rn
        for _ in range(40):
            vt[:] = v
            vt[c0] += lam * d[0]
            vt[1:5] += lam * d[1:]
            if fixed_eps or vt[0] > 0.0:
                r1, r2 = _eval(level, vt, e, second, work, Rt, Ct)
                rt = max(r1, r2)
                if rt < (1.0 - 1e-4 * lam) * rn or (rn < 1e-10 and rt < 10.0 * rn):
                    ok = True
                    break
            lam *= 0.5
        if not ok:
            if chord:           # the kept columns are too far off: rebuild them
                chord_below = 0.0
                continue
            return 2, it, rn, 0.0
        v[:] = vt
        R[:] = Rt
        C[:] = Ct
        small = rn < 1e-11 and lam * np.max(np.abs(d)) < 4e-16 * (1.0 + np.max(np.abs(v[:5])))
        rn = rt
        if small:
            status = 0
            break
    if status != 0:
        return status, it, rn, 0.0
    # slope of the branch s(eps): J_y dy/deps = -dR/deps, y = (s, pi, alpha2)
    if accurate_slope:
        _jacobian(level, v, e, second, work, J)
    else:
        if not have_J:    # converged at the guess (G13/linear: the closed form is exact)
            _forward_columns(level, v, e, second, R, work, J)
        _rate(level, v[1], v[2], v[3], v[4], e, second, 0.0, 1.0, 0.0, y, prod, Dg)
        for i in range(5):
            J[i, 5] = Dg[i]
            J[i, 0] = C[i]
    for i in range(5):
        A[i, 0] = J[i, 5]
        for k in range(1, 5):
            A[i, k] = J[i, k]
        b[i] = -J[i, 0]
    if not _gauss(A, b, d):
        return 4, it, rn, 0.0
    return 0, it, rn, d[0]


@njit(cache=True, error_model="numpy")
def _closed_form_guess(s, e, v):
    """G13/linear state at given s (ignited root of the cubic), the start of every Newton solve.

    The cubic f(eps) = (3/2)(eps a0 - s)(eps a1 - s)^2 - eps (a1 - a0) is concave for
    eps > 0; Newton from eps_inf (its St = inf root) converges monotonically from above to
    the ignited root, or stops at the maximum (fold) when no root exists.
    """
    buf = np.empty(10)
    production_kernel(1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                      e, 1.0, 1.0, 1.0, False, buf)
    a1 = buf[1]           # F_xy = a1 pi_xy
    a0 = buf[0]           # F_xx at pi = 0 (traceless pi_xy does not enter the diagonal)
    if a0 < 0.0:
        x = math.sqrt(2.0 * (a1 - a0) / (3.0 * a0 * a1 * a1))
    else:
        x = 2.0 / (3.0 * abs(a1) * s)
    for _ in range(100):
        f = 1.5 * (x * a0 - s) * (x * a1 - s) ** 2 - x * (a1 - a0)
        df = 1.5 * a0 * (x * a1 - s) ** 2 + 3.0 * a1 * (x * a0 - s) * (x * a1 - s) - (a1 - a0)
        if df >= 0.0:
            break
        dx = f / df
        x -= dx
        if abs(dx) < 1e-15 * x:
            break
    y = (s - x * a0) / (x * a1 - s)
    v[0] = x
    v[1] = -2.0 * y
    v[2] = 1.5 * (x * a0 - s)
    v[3] = y
    v[4] = 0.0
    v[5] = s


@njit(cache=True, error_model="numpy")
def _solve_fixed_s(s, level, e, second, v):
    """Closed-form guess + Newton at given s = 2/St; returns (status, iterations, max|R|,
    ds/deps), the slope from the last iteration's Jacobian (enough for its sign)."""
    _closed_form_guess(s, e, v)
    return _newton(v, False, level, e, second, 60, False, _CHORD_BELOW)


def _eps_solve(eps: float, v: np.ndarray, level: tuple, e: float, second: bool) -> float:
    """Newton at fixed eps (continuation from v, in place); returns ds/deps."""
    v[0] = eps
    status, _, rn, dsde = _newton(v, True, level, e, second, 60)
    if status != 0:
        raise NoSteadyStateError(f"uniform shear: Newton at fixed eps = {eps:g} failed "
                                 f"(status {status}, max|R| = {rn:.3g})")
    return dsde
