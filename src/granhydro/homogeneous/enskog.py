"""Steady uniform shear with the Enskog (finite-size) collision terms (docs/enskog.md §4).

Numerics for the homogeneous state with the particle-frame productions of
:mod:`granhydro.kinetics.enskog_sources`; :func:`granhydro.homogeneous.steady_shear` with
``enskog=True`` is its public face.  The kinetic balances (9) and (11) of uniform shear
``u = gamma_dot y e_x`` read,
divided by ``rho T gamma_dot`` and ``rho T^2 gamma_dot`` (as in :mod:`granhydro.homogeneous`),

    R_xx = -2 pi_xy      - s_d (1 + pi_xx) + eps F_xx(pi, alpha2; s)
    R_xy = -(1 + pi_yy)  - s_d pi_xy       + eps F_xy
    R_yy =               - s_d (1 + pi_yy) + eps F_yy
    R_zz =               - s_d (1 + pi_zz) + eps F_zz
    R_a  = -8 (1 - 5 alpha2/2) pi_xy + eps [F_4 - 10 (1 + alpha2) F_aa]

with ``s_d = 2/St``, ``eps = g0 n sigma^2 sqrt(T)/gamma_dot`` and the particle-frame
production ``F = sum_n s^n F_n`` of the shift ``s = sigma gamma_dot/sqrt(T) = kappa/eps``,
``kappa = g0 n sigma^3 = 6 phi g0/pi``.  Unlike the Boltzmann level the scaled problem now
depends on ``phi g0`` through ``kappa``.  The transport terms contain the *kinetic* stress
only: the collisional stress does work through ``F^pf`` (docs/enskog.md, (E4)).  The
collisional stress ``P^c = kappa rho T sum_n s^n Pc_n`` is an output; the total stress is
``P = P^k + P^c``.

Solution: Newton (central-difference Jacobian, backtracking) from the Boltzmann state of
:func:`granhydro.homogeneous.steady_shear`, with continuation in ``kappa`` if the direct
step fails.  ``enskog="off"`` solves the Boltzmann problem with the same kernel
(``production_kernel``) as :func:`granhydro.homogeneous.steady_shear`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import units
from ..errors import NoSteadyStateError, ParameterError, check_range
from ..kinetics._generated import production_kernel
from ..kinetics.enskog_sources import (ENSKOG_ORDERS, S_EXACT_MAX, UniformShearSeries,
                                       contact_g0, enskog_order, CP, PC, PF)
from .boltzmann import steady_shear_boltzmann
from .params import DiluteWarning

_GAMMA = units.GAMMA_DOT_REDUCED
_TOL = 1e-12


@dataclass(frozen=True)
class EnskogShearState:
    """Steady uniform shear with Enskog terms (reduced units of eq. (15), m = sigma = 1).

    Attributes
    ----------
    e, St, phi, g0 : float
    model, sources, enskog : str
        Level (G13/G14), production order in the fields, truncation of the shift terms.
    T_star, alpha2 : float
    mu_star, mu_star_kinetic, mu_star_collisional : float
        ``-P_xy/(rho_p (gamma_dot sigma/2)^2)`` (material density) of the total, kinetic and
        collisional stress.
    N1, N2 : float
        Normal stress differences of the total stress; ``N1_kinetic``, ``N2_kinetic`` those
        of the kinetic stress (what a DSMC measures from velocities).
    P_star_kinetic, P_star_collisional, P_star : ndarray (3, 3)
        ``P/(rho (gamma_dot sigma/2)^2)``.
    s : float
        ``sigma gamma_dot/sqrt(T)``.
    eps : float
        ``g0 n sigma^2 sqrt(T)/gamma_dot``.
    residual : float
        max |R| at the returned state.
    iterations : int
    """

    e: float
    St: float
    phi: float
    g0: float
    model: str
    sources: str
    enskog: str
    T_star: float
    alpha2: float
    mu_star: float
    mu_star_kinetic: float
    mu_star_collisional: float
    N1: float
    N2: float
    N1_kinetic: float
    N2_kinetic: float
    s: float
    eps: float
    residual: float
    iterations: int
    P_star_kinetic: np.ndarray = field(repr=False)
    P_star_collisional: np.ndarray = field(repr=False)
    P_star: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict (keys of ``granhydro shear --json`` plus the Enskog split)."""
        d = {k: getattr(self, k) for k in (
            "T_star", "mu_star", "mu_star_kinetic", "mu_star_collisional", "N1", "N2",
            "N1_kinetic", "N2_kinetic", "alpha2", "e", "phi", "g0", "model", "sources",
            "enskog", "s", "eps", "residual")}
        d["St"] = "inf" if math.isinf(self.St) else self.St
        for k in ("P_star_kinetic", "P_star_collisional", "P_star"):
            d[k] = getattr(self, k).tolist()
        d["mu_star_convention"] = "material density rho_p = rho/phi"
        return d


class _Model:
    """Scaled residual of the steady uniform-shear balances with Enskog terms."""

    def __init__(self, e: float, St: float, kappa: float, g14: bool, sources: str, N: int,
                 frame: str = "particle"):
        self.e = e
        self.cols = PF if frame == "particle" else CP
        self.sd = 0.0 if math.isinf(St) else 2.0 / St
        self.kappa = kappa
        self.g14 = g14
        self.second = sources == "second"
        self.N = N
        self.series = UniformShearSeries(e, sources) if N > 0 else None
        self.buf = np.empty(10)

    def F(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(particle-frame production (10,), collisional stress (6,)) at x = (eps, pi..., a2)."""
        eps, pxx, pxy, pyy, a = x
        pzz = -pxx - pyy
        production_kernel(1.0, 1.0, pxx, pxy, 0.0, pyy, 0.0, pzz, 0.0, 0.0, 0.0, a,
                          self.e, 1.0, 1.0, 1.0, self.second, self.buf)
        F = self.buf.copy()
        Pc = np.zeros(6)
        if self.series is not None:
            Pi = np.array([[pxx, pxy, 0.0], [pxy, pyy, 0.0], [0.0, 0.0, pzz]])
            Fn = self.series.coefficients(Pi, (0.0, 0.0, 0.0), a)[: self.N + 1]
            s = self.kappa / eps
            pw = s ** np.arange(self.N + 1)
            F += pw[1:] @ Fn[1:, self.cols]  # n = 0 is production_kernel's (the same integral)
            Pc = pw @ Fn[:, PC]
        return F, Pc

    def residual(self, x: np.ndarray) -> np.ndarray:
        eps, pxx, pxy, pyy, a = x
        pzz = -pxx - pyy
        F, _ = self.F(x)
        sd = self.sd
        R = np.empty(5)
        R[0] = -2.0 * pxy - sd * (1.0 + pxx) + eps * F[0]
        R[1] = -(1.0 + pyy) - sd * pxy + eps * F[1]
        R[2] = -sd * (1.0 + pyy) + eps * F[3]
        R[3] = -sd * (1.0 + pzz) + eps * F[5]
        if self.g14:
            R[4] = -8.0 * (1.0 - 2.5 * a) * pxy + eps * (F[9] - 10.0 * (1.0 + a) * (F[0] + F[3] + F[5]))
            R[4] /= 10.0  # row scale comparable to the stress rows
        else:
            R[4] = a
        return R

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        J = np.empty((5, 5))
        for k in range(5):
            h = 1e-6 * max(1.0, abs(x[k])) if k else 1e-6 * x[0]
            xp = x.copy()
            xm = x.copy()
            xp[k] += h
            xm[k] -= h
            J[:, k] = (self.residual(xp) - self.residual(xm)) / (2.0 * h)
        return J


def _newton(model: _Model, x: np.ndarray, maxit: int = 60) -> tuple[np.ndarray, float, int]:
    R = model.residual(x)
    rn = np.max(np.abs(R))
    for it in range(maxit):
        if rn < _TOL:
            return x, rn, it
        d = np.linalg.solve(model.jacobian(x), -R)
        lam = 1.0
        for _ in range(30):
            xt = x + lam * d
            if xt[0] > 0:
                Rt = model.residual(xt)
                rt = np.max(np.abs(Rt))
                if np.isfinite(rt) and (rt < (1 - 1e-4 * lam) * rn or rt < 10 * _TOL):
                    break
            lam *= 0.5
        else:
            raise NoSteadyStateError(f"uniform shear (Enskog): Newton stalled at max|R| = {rn:.3g}")
        x, R, rn = xt, Rt, rt
        if lam * np.max(np.abs(d)) < 1e-15 * (1 + np.max(np.abs(x))):
            return x, rn, it + 1
    if rn < 1e-9:
        return x, rn, maxit
    raise NoSteadyStateError(f"uniform shear (Enskog): Newton did not converge (max|R| = {rn:.3g})")


def steady_shear_enskog(e: float, St: float, phi: float, *, g0: float | None = None,
                        model: str = "G14", sources: str = "second", enskog: str = "exact",
                        frame: str = "particle") -> EnskogShearState:
    """Steady uniform shear (the ignited branch) with the Enskog shift terms.

    Parameters
    ----------
    e : float
        Restitution, ``0 < e <= 1``.
    St : float
        Stokes number (``math.inf``: dry).
    phi : float
        Volume fraction (0, 0.5).
    g0 : float, optional
        Pair correlation at contact; default Carnahan–Starling ``(1 - phi/2)/(1 - phi)^3``.
        It multiplies the collision rate (as in :func:`granhydro.homogeneous.steady_shear`)
        and the collisional transfer.  The dilute DSMC corresponds to ``g0 = 1``.
    model : {"G14", "G13"}
        G13 sets alpha2 = 0 (q = 0 in uniform shear, so G10 = G13).
    sources : {"second", "linear"}
        Products of two Grad fields kept or dropped (in every order of the shift).
    enskog : {"exact", "second", "first", "off"}
        Shift terms to all orders (the series to ``s^10``), to ``s^2``, to ``s``, or none.
    frame : {"particle", "contact"}
        Production used in the kinetic balance: the particle frame (correct, (E4)) or the
        contact-point frame, i.e. Saha & Alam's (13) inserted in their (14) as printed (for
        the comparison of docs/enskog.md; it omits the work of the collisional stress).

    Returns
    -------
    EnskogShearState

    Raises
    ------
    ParameterError
        Inputs out of range.
    NoSteadyStateError
        No ignited state (below the critical Stokes number) or no convergence.
    """
    if model not in ("G10", "G13", "G14"):
        raise ParameterError(f"model must be one of ('G10', 'G13', 'G14'), got {model!r}")
    if sources not in ("linear", "second"):
        raise ParameterError(f"sources must be 'linear' or 'second', got {sources!r}")
    N = enskog_order(enskog)
    if frame not in ("particle", "contact"):
        raise ParameterError(f"frame must be 'particle' or 'contact', got {frame!r}")
    e = check_range("e", e, 0.0, 1.0, hi_open=False)
    St = check_range("St", St, 0.0, None)
    phi = check_range("phi", phi, 0.0, 0.5)
    g0v = contact_g0(phi, g0)
    g14 = model == "G14"
    # Boltzmann state at the same g0: the start (and, with enskog="off", the answer's twin)
    with warnings.catch_warnings():
        # its dilute warning is about the Boltzmann level, which is only the start here
        warnings.simplefilter("ignore", DiluteWarning)
        base = steady_shear_boltzmann(e, St, phi, model=model, sources=sources, g0=g0v)
    x = np.array([base.eps, base.P_star[0, 0] / base.T_star - 1.0,
                  base.P_star[0, 1] / base.T_star, base.P_star[1, 1] / base.T_star - 1.0,
                  base.alpha2])
    kappa = g0v * units.number_density(phi)  # g0 n sigma^3, sigma = 1
    it = 0
    if N > 0:
        try:
            m = _Model(e, St, kappa, g14, sources, N, frame)
            x, rn, it = _newton(m, x)
        except (NoSteadyStateError, np.linalg.LinAlgError):
            # continuation in kappa from the Boltzmann state
            for lam in np.linspace(0.1, 1.0, 10):
                m = _Model(e, St, lam * kappa, g14, sources, N, frame)
                x, rn, it = _newton(m, x)
    m = _Model(e, St, kappa, g14, sources, N, frame)
    if N == 0:
        x, rn, it = _newton(m, x)
    rn = float(np.max(np.abs(m.residual(x))))
    eps, pxx, pxy, pyy, a = (float(v) for v in x)
    s = kappa / eps
    if enskog == "exact" and s > S_EXACT_MAX:
        raise ParameterError(f"s = sigma gamma_dot/sqrt(T) = {s:.3g} > {S_EXACT_MAX}: outside "
                             "the range where the series is the exact shift")
    n = units.number_density(phi)
    T = (eps * _GAMMA / (g0v * n)) ** 2
    u2 = units.shear_unit(_GAMMA)
    Tst = T / u2
    pzz = -pxx - pyy
    Pk = Tst * np.array([[1 + pxx, pxy, 0.0], [pxy, 1 + pyy, 0.0], [0.0, 0.0, 1 + pzz]])
    _, pc = m.F(x)
    Pc = np.empty((3, 3))
    for (i, j), v in zip(((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), pc):
        Pc[i, j] = Pc[j, i] = v
    Pc *= kappa * Tst  # P^c/(rho u2) = kappa T* Pc (sigma = 1)
    P = Pk + Pc

    def n12(M):
        tr = np.trace(M)
        return 3 * (M[0, 0] - M[1, 1]) / tr, 3 * (M[1, 1] - M[2, 2]) / tr

    N1, N2 = n12(P)
    N1k, N2k = n12(Pk)
    return EnskogShearState(
        e=e, St=St, phi=phi, g0=g0v, model=model, sources=sources, enskog=enskog,
        T_star=float(Tst), alpha2=a if g14 else 0.0, mu_star=float(-phi * P[0, 1]),
        mu_star_kinetic=float(-phi * Pk[0, 1]), mu_star_collisional=float(-phi * Pc[0, 1]),
        N1=float(N1), N2=float(N2), N1_kinetic=float(N1k), N2_kinetic=float(N2k), s=float(s),
        eps=eps, residual=rn, iterations=int(it), P_star_kinetic=Pk, P_star_collisional=Pc,
        P_star=P)


__all__ = ["ENSKOG_ORDERS", "EnskogShearState", "steady_shear_enskog"]
