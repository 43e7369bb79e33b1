"""The time-dependent homogeneous balance laws (9)-(11): relaxation under shear and drag.

The right-hand side is each level's generated kernel ``homogeneous_rate`` (the same symbolic
moment hierarchy as the Couette kernels, :mod:`granhydro.levels.symbolic`), integrated with
:func:`scipy.integrate.solve_ivp`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import units
from ..errors import ParameterError, ValidityError, check_range
from ..levels._generated import homogeneous_rate
from .params import check_e, check_phi, check_St, level_spec

_GAMMA = units.GAMMA_DOT_REDUCED
_P_INDEX = {(0, 0): "P_xx", (0, 1): "P_xy", (0, 2): "P_xz", (1, 1): "P_yy", (1, 2): "P_yz",
            (2, 2): "P_zz"}


@dataclass(frozen=True)
class HomogeneousHistory:
    """Solution of the homogeneous ODE (9)-(11).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times (units of the caller; :func:`relax_shear`: strain ``gamma_dot t``).
    P : ndarray, shape (N, 3, 3)
    q : ndarray, shape (N, 3)
    alpha2 : ndarray, shape (N,)
    T : ndarray, shape (N,)
        ``tr P/(3 rho)``.
    """

    t: np.ndarray
    P: np.ndarray
    q: np.ndarray
    alpha2: np.ndarray
    T: np.ndarray


def _pack(fields: tuple[str, ...], P, q, a) -> np.ndarray:
    vals = {name: P[i, j] for (i, j), name in _P_INDEX.items()}
    vals.update(q_x=q[0], q_y=q[1], q_z=q[2], alpha2=a)
    return np.array([vals[f] for f in fields], dtype=float)


def _unpack(fields: tuple[str, ...], Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = Y.shape[1]
    row = {f: Y[k] for k, f in enumerate(fields)}
    zero = np.zeros(n)
    P = np.empty((n, 3, 3))
    for (i, j), name in _P_INDEX.items():
        P[:, i, j] = row[name]
        P[:, j, i] = row[name]
    q = np.stack([row.get(f, zero) for f in ("q_x", "q_y", "q_z")], axis=1)
    return P, q, row.get("alpha2", zero).copy()


def integrate_homogeneous(P0, q0=None, alpha2_0: float = 0.0, *, t_end: float, rho: float,
                          e: float, gamma_dot: float = 0.0, tau_v: float = math.inf,
                          model: str = "G14", sources: str = "second", sigma: float = 1.0,
                          m: float = 1.0, g0: float = 1.0, t_eval=None, rtol: float = 1e-10,
                          atol: float = 1e-13, method: str = "LSODA") -> HomogeneousHistory:
    """Integrate the homogeneous balance laws (9)-(11) (docs/theory.md §3) in the caller's units.

    Parameters
    ----------
    P0 : array_like, shape (3, 3)
        Initial stress tensor (symmetric positive definite).
    q0 : array_like, shape (3,), optional
        Initial heat flux (G10: must be zero).
    alpha2_0 : float
        Initial kurtosis (G10/G13: must be zero).
    t_end : float
        Final time.
    rho, e, gamma_dot, tau_v : float
        Density, restitution, shear rate (0: homogeneous cooling), drag time (inf: none).
    model, sources : str
        A registered level (its homogeneous fields are evolved: G10 freezes q = 0 and
        alpha2 = 0, G13 alpha2 = 0) and production order.
    sigma, m, g0 : float
        Diameter, mass, contact pair correlation.
    t_eval : array_like, optional
        Output times (default: the solver's steps).
    rtol, atol, method
        Passed to :func:`scipy.integrate.solve_ivp`; ``atol`` is relative to the initial
        ``max|y|``.

    Returns
    -------
    HomogeneousHistory

    Raises
    ------
    ValidityError
        If T <= 0 or P loses positive definiteness along the way.
    """
    spec, second = level_spec(model, sources)
    e = check_e(e)
    rho = check_range("rho", rho, 0.0)
    tau_v = check_range("tau_v", tau_v, 0.0, None)
    P0 = np.asarray(P0, dtype=float)
    q0 = np.zeros(3) if q0 is None else np.asarray(q0, dtype=float)
    if P0.shape != (3, 3) or q0.shape != (3,):
        raise ParameterError("P0 must have shape (3, 3) and q0 shape (3,)")
    if not np.allclose(P0, P0.T, rtol=0, atol=1e-14 * np.abs(P0).max()):
        raise ParameterError("P0 must be symmetric")
    if np.linalg.eigvalsh(P0).min() <= 0:
        raise ParameterError("P0 must be positive definite")
    fields = spec.homogeneous_fields
    if "q_x" not in fields and np.any(q0 != 0):
        raise ParameterError(f"{model} has q = 0: q0 must be zero")
    if "alpha2" not in fields and alpha2_0 != 0:
        raise ParameterError(f"{model} has alpha2 = 0: alpha2_0 must be zero")
    y0 = _pack(fields, P0, q0, float(alpha2_0))
    inv_tau = 0.0 if math.isinf(tau_v) else 1.0 / tau_v
    buf = np.empty(10)
    code = spec.tag

    def rhs(t, y):
        dy = np.empty(len(fields))
        homogeneous_rate(code, np.ascontiguousarray(y), rho, float(gamma_dot), inv_tau, e,
                         float(sigma), float(m), float(g0), second, buf, dy)
        return dy

    scale = np.abs(y0).max()
    from scipy.integrate import solve_ivp  # only here: scipy.integrate is a heavy import

    sol = solve_ivp(rhs, (0.0, float(t_end)), y0, method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol * scale)
    if not sol.success:
        raise ValidityError(f"homogeneous ODE failed: {sol.message}")
    P, q, a = _unpack(fields, sol.y)
    T = np.trace(P, axis1=1, axis2=2) / (3 * rho)
    lam = np.linalg.eigvalsh(P).min(axis=1)
    bad = np.nonzero(~(lam > 0) | ~(T > 0))[0]
    if bad.size:
        raise ValidityError("homogeneous ODE: P lost positive definiteness", field="P",
                            time=float(sol.t[bad[0]]))
    return HomogeneousHistory(t=sol.t, P=P, q=q, alpha2=a, T=T)


def relax_shear(e: float, St: float, phi: float, *, P0_star, alpha2_0: float = 0.0,
                strain: float, model: str = "G14", sources: str = "second",
                t_eval=None, rtol: float = 1e-10) -> HomogeneousHistory:
    """Relax a uniform shear flow from ``P0* = P0/(rho (gamma_dot sigma/2)^2)`` (reduced units).

    Time is the strain ``gamma_dot t`` (the DSMC convention); the returned ``P`` and ``T``
    are the reduced ``P*`` and ``T*``.  See :func:`integrate_homogeneous`.
    """
    St = check_St(St)
    phi = check_phi(phi)
    n = units.number_density(phi)
    te = None if t_eval is None else np.asarray(t_eval, dtype=float) / _GAMMA
    h = integrate_homogeneous(np.asarray(P0_star, float) * n, None, alpha2_0,
                              t_end=strain / _GAMMA, rho=n, e=e, gamma_dot=_GAMMA,
                              tau_v=St / _GAMMA, model=model, sources=sources,
                              t_eval=te, rtol=rtol)
    return HomogeneousHistory(t=h.t * _GAMMA, P=h.P / n, q=h.q / n, alpha2=h.alpha2, T=h.T)
