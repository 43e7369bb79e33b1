"""Characteristic speeds of the 1-D transport: eigenvalues of ``A(U) = (dW/dU)^-1 dF/dU``.

``A`` comes from the generated exact Jacobians ``jac_W``, ``jac_F`` of each level
(:mod:`granhydro.levels._generated`), so nothing symbolic runs here.  Complex speeds --
the normal state of G13/G14 in shear -- mean the time-dependent system is not hyperbolic
(docs/stability.md); :func:`imaginary_speed_profile` is the diagnostic stored with every run.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ...errors import ParameterError
from ...levels import get_level
from ...levels._generated import jac_F, jac_W


@njit(cache=True)
def _solve_matrix(M, D, X):
    """``X = M^-1 D`` by Gaussian elimination with partial pivoting (in place on M, D):
    no LAPACK call, whose first use in a process imports scipy.linalg (start-up)."""
    n = M.shape[0]
    m = D.shape[1]
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(M[r, c]) > abs(M[p, c]):
                p = r
        if p != c:
            for k in range(n):
                t = M[c, k]
                M[c, k] = M[p, k]
                M[p, k] = t
            for k in range(m):
                t = D[c, k]
                D[c, k] = D[p, k]
                D[p, k] = t
        for r in range(c + 1, n):
            f = M[r, c] / M[c, c]
            if f != 0.0:
                for k in range(c + 1, n):
                    M[r, k] -= f * M[c, k]
                for k in range(m):
                    D[r, k] -= f * D[c, k]
    for c in range(n - 1, -1, -1):
        for k in range(m):
            acc = D[c, k]
            for j in range(c + 1, n):
                acc -= M[c, j] * X[j, k]
            X[c, k] = acc / M[c, c]


@njit(cache=True)
def _transport_matrices(level, U, out):
    """``out[i] = (dW/dU)^-1 dF/dU`` at the primitive state ``U[:, i]``."""
    nf, n = U.shape
    M = np.empty((nf, nf))
    D = np.empty((nf, nf))
    u = np.empty(nf)
    for i in range(n):
        for k in range(nf):
            u[k] = U[k, i]
        jac_W(level, u, M)
        jac_F(level, u, D)
        _solve_matrix(M, D, out[i])


def transport_jacobian(level: str, U) -> np.ndarray:
    """``A(U) = (dW/dU)^-1 dF/dU`` of the 1-D system (docs/stability.md §1).

    Parameters
    ----------
    level : str
        A registered level.
    U : array_like, shape (nf,) or (nf, N)
        Primitive fields in the order of ``LevelSpec.fields``.

    Returns
    -------
    ndarray, shape (nf, nf) or (N, nf, nf)
    """
    spec = get_level(level)
    U = np.asarray(U, dtype=float)
    if U.shape[0] != spec.nf:
        raise ParameterError(f"{level} has {spec.nf} fields, got an array of shape {U.shape}")
    single = U.ndim == 1
    Ub = np.ascontiguousarray(U.reshape(spec.nf, -1))
    out = np.empty((Ub.shape[1], spec.nf, spec.nf))
    _transport_matrices(spec.tag, Ub, out)
    return out[0] if single else out


def characteristic_speeds(level: str, U) -> np.ndarray:
    """Characteristic speeds ``c``: eigenvalues of the transport Jacobian ``A(U)``.

    Returns
    -------
    ndarray (complex), shape (nf,) or (N, nf)
        Sorted by real part.  G10: ``u_y`` (x3), ``u_y +- sqrt(P_yy/rho)``,
        ``u_y +- sqrt(3 P_yy/rho)``, real; G13/G14: complex once ``P_xy != 0``.
    """
    A = transport_jacobian(level, U)
    c = np.linalg.eigvals(A)
    idx = np.argsort(c.real + 1e-9 * c.imag, axis=-1)
    return np.take_along_axis(c, idx, axis=-1)


def imaginary_speed_profile(level: str, U) -> np.ndarray:
    """``max |Im c| / sqrt(T)`` in every cell of the primitive fields ``U`` (nf, N)."""
    U = np.asarray(U, dtype=float)
    Ub = U.reshape(U.shape[0], -1)
    c = np.atleast_2d(characteristic_speeds(level, Ub))
    T = (Ub[3] + Ub[4] + Ub[5]) / (3 * Ub[0])
    return np.max(np.abs(c.imag), axis=-1) / np.sqrt(T)


def max_imag_speed(level: str, U) -> float:
    """``max |Im c| / sqrt(T)`` over the cells of ``U``: 0 for a hyperbolic state (G10
    always; G13/G14 at equilibrium), about ``0.5 |P_xy/p|`` for G13/G14 in shear."""
    return float(np.max(imaginary_speed_profile(level, U)))
