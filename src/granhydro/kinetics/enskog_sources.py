"""Runtime face of the Enskog (finite-size) collision terms (docs/enskog.md).

Physics only, no sympy: evaluates the generated kernels of
:mod:`granhydro.kinetics._enskog_generated` (derived in :mod:`granhydro.kinetics.enskog`).

- :func:`g0_carnahan_starling` and :func:`contact_g0`: the pair correlation at contact.
- :class:`UniformShearSeries`: the uniform-shear productions (particle frame ``pf`` and
  contact-point frame ``cp``) and the collisional stress as series in
  ``s = sigma gamma_dot/sqrt(T)``; :data:`ENSKOG_ORDERS` selects the truncation
  (``"exact"``: the whole series to ``s^10``, which equals the exactly shifted collision
  integral to < 1e-9 for ``s <= 1``, tests/kinetics/test_enskog_shift.py).
- :func:`couette_terms`: the plane-Couette source ``chi`` (E2) and y-flux ``theta_y`` (E3),
  cell by cell, from reduced fields and their reduced y-derivatives.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit

from ..errors import ParameterError, check_range
from . import _enskog_generated as _gen

#: truncations of the gradient (Enskog) terms: none, O(s), O(s^2), all orders (series to s^10)
ENSKOG_ORDERS = ("off", "first", "second", "exact")
_ORDER_N = {"off": 0, "first": 1, "second": 2, "exact": _gen.USF_NMAX}
#: largest s = sigma gamma_dot/sqrt(T) at which the s^10 series is used as the exact value:
#: measured against the reference quadrature, its error is 6e-10 at s = 1 and grows like
#: s^11 (docs/data/enskog_convergence.csv); beyond, ParameterError
S_EXACT_MAX = 1.2

USF_COMPONENTS = _gen.USF_COMPONENTS
USF_FIELDS = _gen.USF_FIELDS
_MONS = np.array(_gen.USF_MONOMIALS, dtype=np.int64)
_MON_ORDER = _MONS.sum(axis=1)
#: index of each component in the table
_IDX = {c: i for i, c in enumerate(USF_COMPONENTS)}
PF = [_IDX[("pf", n)] for n in ("xx", "xy", "xz", "yy", "yz", "zz", "xbb", "ybb", "zbb", "aabb")]
CP = [_IDX[("cp", n)] for n in ("xx", "xy", "xz", "yy", "yz", "zz", "xbb", "ybb", "zbb", "aabb")]
PC = [_IDX[("Pc", n)] for n in ("xx", "xy", "xz", "yy", "yz", "zz")]


def g0_carnahan_starling(phi: float) -> float:
    """Carnahan–Starling contact value ``g0 = (1 - phi/2)/(1 - phi)^3`` of hard spheres."""
    phi = check_range("phi", phi, 0.0, 1.0, lo_open=False)
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


def contact_g0(phi: float, g0: float | None = None) -> float:
    """The pair correlation at contact: ``g0`` if given (> 0), else Carnahan–Starling at ``phi``."""
    if g0 is None:
        return g0_carnahan_starling(phi)
    return check_range("g0", g0, 0.0)


def enskog_order(order: str) -> int:
    """Highest power of ``s`` kept for an :data:`ENSKOG_ORDERS` name."""
    if order not in _ORDER_N:
        raise ParameterError(f"enskog order must be one of {ENSKOG_ORDERS}, got {order!r}")
    return _ORDER_N[order]


@lru_cache(maxsize=1)
def _table() -> np.ndarray:
    return _gen.usf_table()


@lru_cache(maxsize=64)
def _table_at(e: float, second: bool) -> np.ndarray:
    """C[n, component, monomial] at restitution e (field products dropped unless ``second``)."""
    C = _table()
    ep = e ** np.arange(C.shape[3])
    Ce = np.tensordot(C, ep, axes=([3], [0]))
    if not second:
        Ce[:, :, _MON_ORDER >= 2] = 0.0
    Ce.setflags(write=False)
    return Ce


def _field_vector(Pi_hat, q_hat, alpha2: float) -> np.ndarray:
    P = np.asarray(Pi_hat, dtype=float)
    q = np.asarray(q_hat, dtype=float)
    return np.array([P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], q[0], q[1], q[2], alpha2])


def _monomials(x: np.ndarray) -> np.ndarray:
    return np.prod(x[None, :] ** _MONS, axis=1)


class UniformShearSeries:
    """Uniform-shear Enskog productions and collisional stress as series in ``s``.

    ``F(s) = sum_{n<=N} s^n F_n(pi, qh, alpha2)``, ``s = sigma gamma_dot/sqrt(T)``, at ``T = 1``
    in units of ``K = g0 sigma^2 n rho`` (productions ``aleph/(K T^((d+1)/2))``, the ``F`` of
    :mod:`granhydro.homogeneous`) and ``K sigma T`` (collisional stress ``P^c``).

    Parameters
    ----------
    e : float
        Restitution.
    sources : {"second", "linear"}
        Keep (second) or drop (linear) the products of two Grad fields, in every order of s.
    """

    def __init__(self, e: float, sources: str = "second") -> None:
        if sources not in ("linear", "second"):
            raise ParameterError(f"sources must be 'linear' or 'second', got {sources!r}")
        self.e = check_range("e", e, 0.0, 1.0, hi_open=False)
        self.sources = sources
        self.C = _table_at(self.e, sources == "second")

    def coefficients(self, Pi_hat, q_hat=(0.0, 0.0, 0.0), alpha2: float = 0.0) -> np.ndarray:
        """``F_n`` of every component: array (N_max + 1, 26), columns :data:`USF_COMPONENTS`."""
        m = _monomials(_field_vector(Pi_hat, q_hat, alpha2))
        return self.C @ m

    def evaluate(self, Pi_hat, q_hat=(0.0, 0.0, 0.0), alpha2: float = 0.0, *, s: float,
                 order: str = "exact") -> dict:
        """Productions and collisional stress at shift ``s`` truncated at ``order``.

        Returns
        -------
        dict
            ``"pf"``, ``"cp"``: (10,) in the order of ``production_kernel``
            (xx, xy, xz, yy, yz, zz, xbb, ybb, zbb, aabb); ``"Pc"``: 3x3.
        """
        N = enskog_order(order)
        s = check_range("s", s, 0.0, None, lo_open=False)
        if order == "exact" and s > S_EXACT_MAX:
            raise ParameterError(f"s = {s:g} > {S_EXACT_MAX}: the s^10 series is not used as the "
                                 "exact shifted integral there")
        Fn = self.coefficients(Pi_hat, q_hat, alpha2)[: N + 1]
        F = (s ** np.arange(N + 1)) @ Fn
        Pc = np.empty((3, 3))
        for (i, j), k in zip(((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), PC):
            Pc[i, j] = Pc[j, i] = F[k]
        return {"pf": F[PF], "cp": F[CP], "Pc": Pc}


def uniform_shear_terms(rho: float, T: float, Pi, q, alpha2: float, *, gamma_dot: float,
                        e: float, sigma: float = 1.0, m: float = 1.0, g0: float = 1.0,
                        order: str = "exact", sources: str = "second") -> dict:
    """Dimensional Enskog productions and collisional stress of uniform shear ``u = gamma_dot y e_x``.

    Returns ``"aleph_pf"``, ``"aleph_cp"`` (10 components, as ``production_kernel``; ``pf``
    is what the kinetic balance (9)-(11) of a homogeneous state needs) and ``"Pc"`` (3x3).
    """
    rho = check_range("rho", rho, 0.0)
    T = check_range("T", T, 0.0)
    # gamma_dot < 0 is the mirror image x -> -x of a positive shear
    gamma_dot = check_range("gamma_dot", gamma_dot, 0.0, None, lo_open=False)
    n = rho / m
    p = rho * T
    K = g0 * sigma**2 * n * rho
    s = sigma * gamma_dot / math.sqrt(T)
    ser = UniformShearSeries(e, sources)
    r = ser.evaluate(np.asarray(Pi, float) / p, np.asarray(q, float) / (rho * T**1.5), alpha2,
                     s=s, order=order)
    deg = np.array([2, 2, 2, 2, 2, 2, 3, 3, 3, 4])
    scale = K * T ** ((deg + 1) / 2)
    return {"aleph_pf": r["pf"] * scale, "aleph_cp": r["cp"] * scale, "Pc": r["Pc"] * K * sigma * T}


# ----------------------------------------------------------------------------------------
# plane Couette
# ----------------------------------------------------------------------------------------
COUETTE_PARAMS = _gen.COUETTE_PARAMS
COUETTE_SOURCES = _gen.COUETTE_SOURCES
COUETTE_FLUXES = _gen.COUETTE_FLUXES


@lru_cache(maxsize=64)
def couette_coefficients(e: float) -> np.ndarray:
    """Coefficients of the Couette kernel at restitution ``e`` (computed once per e)."""
    e = check_range("e", e, 0.0, 1.0, hi_open=False)
    c = _gen.couette_kernel_coefficients(e)
    c.setflags(write=False)
    return c


@lru_cache(maxsize=64)
def general_coefficients(e: float) -> np.ndarray:
    """Coefficients of the general 3-D first-order kernel at restitution ``e``."""
    e = check_range("e", e, 0.0, 1.0, hi_open=False)
    c = _gen.general_kernel_coefficients(e)
    c.setflags(write=False)
    return c


def couette_reduced(x, e: float, order: int = 2, second: bool = True,
                    grad_second: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Reduced Couette ``chi`` (7) and ``theta_y`` (9) of one cell; ``x``: the 26 values of
    :data:`COUETTE_PARAMS` (see :func:`couette_terms`)."""
    x = np.asarray(x, dtype=float)
    chi = np.empty(7)
    th = np.empty(9)
    _gen.couette_kernel(*x, couette_coefficients(e), int(order), bool(second),
                        bool(grad_second), chi, th)
    return chi, th


def general_reduced(x, e: float, order: int = 1, second: bool = True,
                    grad_second: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Reduced 3-D ``chi`` (10, as ``production_kernel``) and local fluxes ``theta_j[psi]``
    (3 x 13: psi = C_x, C_y, C_z and the 10 production moments); ``x``: the 51 values of
    ``GENERAL_PARAMS`` (fields, then ``d{j}_{X} = sigma d_j X`` reduced)."""
    x = np.asarray(x, dtype=float)
    chi = np.empty(10)
    th = np.empty(39)
    _gen.general_kernel(*x, general_coefficients(e), int(order), bool(second),
                        bool(grad_second), chi, th)
    return chi, th.reshape(3, 13)


GENERAL_PARAMS = _gen.GENERAL_PARAMS


#: cells per chunk of :func:`_couette_cells`
_CHUNK = 64


@njit(cache=True)
def _couette_cells(rho, T, red, c, sigma, m, g0, order, second, grad_second, chi, theta):
    n = rho.shape[0]
    # chunks of cells, transposed to the kernel's field-major layout in cache-sized buffers
    for s0 in range(0, n, _CHUNK):
        mc = min(_CHUNK, n - s0)
        X = np.empty((26, mc))
        for i in range(mc):
            for j in range(26):
                X[j, i] = red[s0 + i, j]
        out = np.empty((16, mc))
        _gen.couette_kernel_cells(X, c, order, second, grad_second, True, out)
        _couette_scale(rho, T, sigma, m, g0, s0, out, chi, theta)


@njit(cache=True)
def _couette_scale(rho, T, sigma, m, g0, s0, out, chi, theta):
    for k in range(out.shape[1]):
        i = s0 + k
        K = g0 * sigma * sigma * rho[i] * rho[i] / m
        sT = np.sqrt(T[i])
        T15 = T[i] * sT
        T2 = T[i] * T[i]
        T25 = T2 * sT
        for j in range(4):
            chi[i, j] = out[j, k] * K * T15
        chi[i, 4] = out[4, k] * K * T2
        chi[i, 5] = out[5, k] * K * T2
        chi[i, 6] = out[6, k] * K * T25
        Ks = K * sigma
        theta[i, 0] = out[7, k] * Ks * T[i]
        theta[i, 1] = out[8, k] * Ks * T[i]
        for j in range(2, 6):
            theta[i, j] = out[7 + j, k] * Ks * T15
        theta[i, 6] = out[13, k] * Ks * T2
        theta[i, 7] = out[14, k] * Ks * T2
        theta[i, 8] = out[15, k] * Ks * T25


def couette_terms(rho, T, red, e: float, sigma: float = 1.0, m: float = 1.0, g0: float = 1.0,
                  order: int = 2, second: bool = True, grad_second: bool = True,
                  chi=None, theta=None) -> tuple[np.ndarray, np.ndarray]:
    """Dimensional Couette Enskog source ``chi`` and y-flux ``theta_y`` on ``N`` cells.

    Parameters
    ----------
    rho, T : ndarray (N,)
        Density and temperature.
    red : ndarray (N, 26)
        Reduced fields and derivatives in the order of :data:`COUETTE_PARAMS`:
        ``pi_xx, pi_xy, pi_yy, qh_x, qh_y, alpha2`` (``pi = Pi/p``, ``qh = q/(rho T^1.5)``),
        then the first derivatives ``d_X = sigma dX/dy`` and the second ``dd_X = sigma^2
        d^2X/dy^2`` of ``X = rho/rho(y0), T/T(y0), u_x/sqrt(T(y0)), u_y/sqrt(T(y0))`` and of the
        six reduced fields, all taken at the cell ``y0`` (so ``d_r = sigma rho'/rho``,
        ``dd_r = sigma^2 rho''/rho``, ``d_ux = sigma u_x'/sqrt(T)``, ``d_pxx = sigma pi_xx'``).
    e, sigma, m, g0 : float
        Restitution, diameter, mass, pair correlation at contact.
    order : int
        0 (local: Boltzmann production and the local collisional transfer), 1 or 2.
    second, grad_second : bool
        Products of two Grad fields in the local and in the gradient terms.
    chi, theta : ndarray, optional
        Output arrays (N, 7) and (N, 9).

    Returns
    -------
    chi : ndarray (N, 7)
        ``chi`` (E2) of C_xx, C_xy, C_yy, C_zz, C^2 C_x, C^2 C_y, C^4 (C about u(y0)).
    theta : ndarray (N, 9)
        ``theta_y`` (E3) of C_x, C_y (the collisional stress P^c_xy, P^c_yy), C_xx, C_xy,
        C_yy, C_zz, C^2 C_x, C^2 C_y, C^4.
    """
    rho = np.ascontiguousarray(rho, dtype=float)
    T = np.ascontiguousarray(T, dtype=float)
    red = np.ascontiguousarray(red, dtype=float)
    n = rho.shape[0]
    if red.shape != (n, 26) or T.shape != (n,):
        raise ParameterError(f"red must have shape ({n}, 26) and T ({n},)")
    if order not in (0, 1, 2):
        raise ParameterError(f"order must be 0, 1 or 2, got {order!r}")
    chi = np.empty((n, 7)) if chi is None else chi
    theta = np.empty((n, 9)) if theta is None else theta
    _couette_cells(rho, T, red, couette_coefficients(e), float(sigma), float(m), float(g0),
                   int(order), bool(second), bool(grad_second), chi, theta)
    return chi, theta
