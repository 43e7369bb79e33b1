"""Steady uniform shear at the Boltzmann level: the ignited and the unstable branch.

The solver behind :func:`granhydro.homogeneous.steady_shear` without the Enskog terms
(:mod:`.shear` is the public face that also dispatches to :mod:`.enskog` and to the levels
with their own solvers; :mod:`.enskog` starts from the state computed here).  Physics:
Saha & Alam, eq. (14) (steady stress balance of uniform shear) with the kurtosis
balance (11) and the reduced rheology (15); the equations of every level come from its
generated homogeneous kernel (:mod:`._core`).  Closed form (G13/linear) and the scaled
formulation: docs/homogeneous.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .. import units
from ..errors import NoSteadyStateError, ParameterError, check_range
from ._core import _eps_solve, _newton, _residual, _solve_fixed_s, _workspace
from .fold import _critical
from .params import (ALPHA2_MIN, BRANCHES, DILUTE_WARNING_PHI, check_e, check_heating,
                     check_phi, check_St, level_tag)

_GAMMA = units.GAMMA_DOT_REDUCED


@dataclass(frozen=True)
class ShearState:
    """Steady uniform shear state (Saha & Alam, eqs. (14), (11), (15)).

    Attributes
    ----------
    e, St, phi : float
        Restitution, Stokes number (``inf``: no drag), volume fraction.
    model, sources, branch : str
        Model level, production order, steady branch.
    T_star : float
        ``T/(gamma_dot sigma/2)^2``.
    mu_star : float
        ``-P_xy/(rho_p (gamma_dot sigma/2)^2)`` with the *material* density ``rho_p = rho/phi``.
    N1, N2 : float
        ``3(P_xx-P_yy)/tr P``, ``3(P_yy-P_zz)/tr P``.
    alpha2 : float
        Excess kurtosis (0 for G13).
    P_star : ndarray, shape (3, 3)
        ``P/(rho (gamma_dot sigma/2)^2)``.
    gamma_dot_over_nu0 : float
        Shear rate over the elastic stress relaxation rate ``nu0`` (units.nu0).
    eps : float
        ``g0 n sigma^2 sqrt(T)/gamma_dot`` (phi-free collision-to-shear ratio).
    residual : float
        max |R| of the scaled equations at the returned state, each row normalised by
        the rounding scale of its terms (< 1e-13 on return, or rounding-limited).
    iterations : int
        Newton iterations of the final solve.
    g0 : float
        Pair correlation at contact used.
    enskog : str
        Enskog (finite-size) terms: ``"off"`` (Boltzmann level), or the truncation of the
        shift terms (``"exact"``, ``"second"``, ``"first"``; docs/enskog.md §4).
    s : float
        ``sigma gamma_dot/sqrt(T)``, the shift of the colliding centres' relative velocity.
    mu_star_kinetic, mu_star_collisional, N1_kinetic, N2_kinetic : float
        The kinetic and collisional parts of ``mu*`` and the normal stress differences of
        the kinetic stress alone (``T_star``, ``mu_star``, ``N1``, ``N2``, ``P_star`` are those
        of the total stress ``P = P^k + P^c``; without Enskog terms ``P^c = 0``).
    P_star_kinetic, P_star_collisional : ndarray (3, 3)
    """

    e: float
    St: float
    phi: float
    model: str
    sources: str
    branch: str
    T_star: float
    mu_star: float
    N1: float
    N2: float
    alpha2: float
    P_star: np.ndarray = field(repr=False)
    gamma_dot_over_nu0: float
    eps: float
    residual: float
    iterations: int
    g0: float = 1.0
    enskog: str = "off"

    @property
    def s(self) -> float:
        """``sigma gamma_dot/sqrt(T)`` (= ``2/sqrt(T*)``, sigma = 1 reduced units)."""
        return _GAMMA / math.sqrt(self.T_star * _SHEAR_UNIT)

    @property
    def P_star_collisional(self) -> np.ndarray:
        return self.__dict__.get("_Pc", np.zeros((3, 3)))

    @property
    def P_star_kinetic(self) -> np.ndarray:
        return self.P_star - self.P_star_collisional

    @property
    def mu_star_collisional(self) -> float:
        return float(-self.phi * self.P_star_collisional[0, 1])

    @property
    def mu_star_kinetic(self) -> float:
        return float(-self.phi * self.P_star_kinetic[0, 1])

    @property
    def N1_kinetic(self) -> float:
        Pk = self.P_star_kinetic
        return float(3.0 * (Pk[0, 0] - Pk[1, 1]) / np.trace(Pk))

    @property
    def N2_kinetic(self) -> float:
        Pk = self.P_star_kinetic
        return float(3.0 * (Pk[1, 1] - Pk[2, 2]) / np.trace(Pk))

    @property
    def T_star_phi2(self) -> float:
        """``T* phi^2`` (phi-independent in the dilute theory)."""
        return self.T_star * self.phi**2

    @property
    def mu_star_phi(self) -> float:
        """``mu* phi`` (phi-independent in the dilute theory)."""
        return self.mu_star * self.phi

    def P(self, rho: float, gamma_dot: float, sigma: float = 1.0) -> np.ndarray:
        """Dimensional stress tensor ``P = rho (gamma_dot sigma/2)^2 P*`` in the caller's units."""
        return rho * units.shear_unit(gamma_dot, sigma) * self.P_star

    def to_dict(self) -> dict:
        """JSON-ready dict with the keys of the ``granhydro shear --json`` output."""
        return {
            "T_star": self.T_star, "mu_star": self.mu_star, "N1": self.N1, "N2": self.N2,
            "alpha2": self.alpha2, "P_star": self.P_star.tolist(), "model": self.model,
            "sources": self.sources, "e": self.e,
            "St": "inf" if math.isinf(self.St) else self.St, "phi": self.phi,
            "branch": self.branch, "gamma_dot_over_nu0": self.gamma_dot_over_nu0,
            "T_star_phi2": self.T_star_phi2, "mu_star_phi": self.mu_star_phi,
            "mu_star_convention": "material density rho_p = rho/phi",
            "residual": self.residual, "g0": self.g0, "enskog": self.enskog != "off",
            "enskog_order": self.enskog, "s": self.s,
            "mu_star_kinetic": self.mu_star_kinetic,
            "mu_star_collisional": self.mu_star_collisional,
            "N1_kinetic": self.N1_kinetic, "N2_kinetic": self.N2_kinetic,
            "P_star_kinetic": self.P_star_kinetic.tolist(),
            "P_star_collisional": self.P_star_collisional.tolist(),
        }


def _physical(v) -> bool:
    eps, pxx, pxy, pyy, a = float(v[0]), float(v[1]), float(v[2]), float(v[3]), float(v[4])
    pzz = -pxx - pyy
    # P/p = I + pi positive definite: the x-y block and the zz entry
    return bool(eps > 0 and 1 + pzz > 0 and 1 + pxx > 0
                and (1 + pxx) * (1 + pyy) - pxy * pxy > 0 and a > ALPHA2_MIN)


_SHEAR_UNIT = units.shear_unit(_GAMMA)
_NU0_FACTOR = 16.0 / 5.0 * math.sqrt(math.pi)   # units.nu0 = factor n sigma^2 sqrt(T)


def _state_from_v(v, e, St, phi, model, sources, branch, g0, rn, iterations) -> ShearState:
    """ShearState of the scaled solution ``v`` (reduced units, m = sigma = 1): the rheology
    (15) in closed form of (eps, pi, alpha2) -- ``T = (eps gamma_dot/(g0 n))^2``,
    ``P* = T* (I + pi)``, ``N1 = pi_xx - pi_yy``, ``N2 = pi_yy - pi_zz`` -- without the
    generic tensor path of :func:`granhydro.units.reduced_quantities` (a few microseconds
    per state in a sweep)."""
    eps, pxx, pxy, pyy, a = float(v[0]), float(v[1]), float(v[2]), float(v[3]), float(v[4])
    pzz = -pxx - pyy
    n = 6.0 * phi / math.pi                    # units.number_density(phi), sigma = 1
    sqT = eps * _GAMMA / (g0 * n)
    T_star = sqT * sqT / _SHEAR_UNIT
    P_star = np.array([[T_star * (1.0 + pxx), T_star * pxy, 0.0],
                       [T_star * pxy, T_star * (1.0 + pyy), 0.0],
                       [0.0, 0.0, T_star * (1.0 + pzz)]])
    st = object.__new__(ShearState)            # frozen dataclass: fill without __setattr__
    st.__dict__.update(e=e, St=St, phi=phi, model=model, sources=sources, branch=branch,
                       T_star=T_star, mu_star=-phi * T_star * pxy, N1=pxx - pyy,
                       N2=pyy - pzz, alpha2=a, P_star=P_star,
                       gamma_dot_over_nu0=_GAMMA / (_NU0_FACTOR * n * sqT), eps=eps,
                       residual=float(rn), iterations=int(iterations), g0=g0)
    return st


@njit(cache=True, nogil=True, error_model="numpy")
def _shear_point(s, level, e, second, phi, g0, out):
    """The ignited-branch fast path of :func:`steady_shear` in one compiled call: guess and
    Newton (:func:`._core._solve_fixed_s`), the branch and physicality checks, and the
    rheology of :func:`_state_from_v` (same formulas, same rounding).

    ``out`` (20,): ``ok, iterations, max|R|, T*, mu*, N1, N2, alpha2, gamma_dot/nu0, eps,
    P*`` (3 x 3, row-major); ok = 0 sends the caller to the robust path."""
    v = np.empty(6)
    status, it, rn, dsde = _solve_fixed_s(s, level, e, second, v)
    eps, pxx, pxy, pyy, a = v[0], v[1], v[2], v[3], v[4]
    pzz = -pxx - pyy
    phys = (eps > 0 and 1 + pzz > 0 and 1 + pxx > 0
            and (1 + pxx) * (1 + pyy) - pxy * pxy > 0 and a > ALPHA2_MIN)
    # ignited: s(eps) falls; the slope comes from Jacobian columns a chord step may have
    # kept (~1e-3 off), so a state this close to the fold goes to the robust path
    out[0] = 1.0 if (status == 0 and dsde * eps < -1e-2 * s and dsde < 0 and phys) else 0.0
    if out[0] == 0.0:     # the robust path takes over (and eps may be 0 here)
        out[1:] = np.nan
        return
    n = 6.0 * phi / np.pi
    sqT = eps * _GAMMA / (g0 * n)
    T_star = sqT * sqT / _SHEAR_UNIT
    out[1] = it
    out[2] = rn
    out[3] = T_star
    out[4] = -phi * T_star * pxy
    out[5] = pxx - pyy
    out[6] = pyy - pzz
    out[7] = a
    out[8] = _GAMMA / (_NU0_FACTOR * n * sqT)
    out[9] = eps
    out[10] = T_star * (1.0 + pxx)
    out[11] = T_star * pxy
    out[12] = 0.0
    out[13] = T_star * pxy
    out[14] = T_star * (1.0 + pyy)
    out[15] = 0.0
    out[16] = 0.0
    out[17] = 0.0
    out[18] = T_star * (1.0 + pzz)


def _no_ignited(e, St, model, sources, St_c) -> NoSteadyStateError:
    return NoSteadyStateError(
        f"the ignited uniform-shear state does not exist for e = {e:g}, St = {St:g} "
        f"({model}/{sources}): it ends at a saddle-node at the critical Stokes number "
        f"St_c = {St_c:.6g} (needs St > St_c)")


def _bracket_branch(s: float, level: tuple, e: float, second: bool, branch: str,
                    s_c: float, v_c: np.ndarray) -> np.ndarray:
    """Solve s(eps) = s on one side of the fold by bracketing in eps (robust fallback)."""
    v = v_c.copy()
    eps_c = v_c[0]
    # walk away from the fold until s(eps) < s
    eps = eps_c
    factor = 1.25 if branch == "ignited" else 0.8
    for _ in range(400):
        eps_far = eps * factor
        _eps_solve(eps_far, v, level, e, second)
        if v[5] < s:
            break
        eps = eps_far
    else:
        raise NoSteadyStateError(f"uniform shear: could not bracket the {branch} state at s = {s:g}")
    v_near = v_c.copy()
    _eps_solve(eps, v_near, level, e, second)
    work = v_near.copy()

    def h(x: float) -> float:
        work[:] = v_near
        _eps_solve(x, work, level, e, second)
        return work[5] - s

    lo, hi = sorted((eps, eps_far))
    from scipy.optimize import brentq  # only here: scipy.optimize costs ~0.3 s to import

    root = brentq(h, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200)
    h(root)
    # polish at fixed s so that the residual is that of the requested St exactly
    work[5] = s
    status, _, _, _ = _newton(work, False, level, e, second, 20)
    if status != 0:
        raise NoSteadyStateError(f"uniform shear: Newton polish of the {branch} state failed")
    return work


def steady_shear_boltzmann(e: float, St: float, phi: float, *, model: str = "G14",
                           sources: str = "second", g0: float | None = None,
                           branch: str = "ignited") -> ShearState:
    """The Boltzmann-level (no Enskog terms) uniform-shear state of a level with a generated
    homogeneous kernel: :func:`granhydro.homogeneous.steady_shear` with ``enskog=False``
    (validation, the ignited fast path, the fold and the unstable branch)."""
    return _boltzmann_state(check_e(e), check_St(St), phi, model, sources, g0, branch)


#: (model, sources) -> (level tag, second) of the pairs validated once by
#: :func:`_boltzmann_state`: the pairs :func:`fast_ignited` may take
_FAST_TAGS: dict[tuple[str, str], tuple[tuple, bool]] = {}


def _ignited(e: float, St: float, phi: float, model: str, sources: str, level: tuple,
             second: bool, g0: float) -> ShearState | None:
    """The compiled ignited-branch point (:func:`_shear_point`) as a :class:`ShearState`, or
    None when the robust path must take over."""
    out = np.empty(19)
    _shear_point(2.0 / St, level, e, second, phi, g0, out)
    if out[0] != 1.0:
        return None
    ok, it, rn, T_star, mu, N1, N2, a, gnu, eps = out[:10].tolist()
    st = object.__new__(ShearState)    # frozen dataclass: fill without __setattr__
    st.__dict__.update(e=e, St=St, phi=phi, model=model, sources=sources,
                       branch="ignited", T_star=T_star, mu_star=mu, N1=N1, N2=N2,
                       alpha2=a, P_star=out[10:].reshape(3, 3),
                       gamma_dot_over_nu0=gnu, eps=eps, residual=rn,
                       iterations=int(it), g0=g0)
    return st


def fast_ignited(e, St, phi, model, sources) -> ShearState | None:
    """The ignited state of :func:`steady_shear` for the common call, without its separate
    range checks, or None (then the full path validates and solves).

    Taken only when the checks cannot fail and change nothing: ``e``, ``St``, ``phi`` exact
    Python floats with ``0 < e < 1`` (so no unbalanced heating), ``St > 0`` and
    ``0 < phi <= DILUTE_WARNING_PHI`` (no warning; NaN fails every comparison), and a
    (model, sources) pair the full path has validated before.  ~1 us of the ~11 us of a
    point (benchmarks/bench_homogeneous.py).
    """
    if not (type(e) is float and type(St) is float and type(phi) is float
            and 0.0 < e < 1.0 and St > 0.0 and 0.0 < phi <= DILUTE_WARNING_PHI):
        return None
    try:
        level, second = _FAST_TAGS[(model, sources)]
    except (KeyError, TypeError):
        return None
    return _ignited(e, St, phi, model, sources, level, second, 1.0)


def _boltzmann_state(e: float, St: float, phi: float, model: str, sources: str,
                     g0: float | None, branch: str) -> ShearState:
    """:func:`steady_shear_boltzmann` for an ``e`` and ``St`` already validated (the public
    face checks them before it dispatches; this is on every state's path)."""
    phi = check_phi(phi)
    level, second = level_tag(model, sources)
    g0 = 1.0 if g0 is None else check_range("g0", g0, 0.0)
    if branch not in BRANCHES:
        raise ParameterError(f"branch must be one of {BRANCHES}, got {branch!r}")
    check_heating(e, St)
    _FAST_TAGS[(model, sources)] = (level, second)
    s = 2.0 / St
    if branch == "ignited":
        st = _ignited(e, St, phi, model, sources, level, second, g0)
        if st is not None:
            return st
    elif math.isinf(St):
        raise NoSteadyStateError("without drag (St = inf) there is no unstable middle branch: "
                                 "the only other state is T = 0")
    s_c, v_c = _critical(e, level, second)
    if s >= s_c:
        raise _no_ignited(e, St, model, sources, 2.0 / s_c)
    v = _bracket_branch(s, level, e, second, branch, s_c, v_c)
    rn = max(_residual(level, v, e, second, _workspace(), np.empty(5)))
    if not _physical(v):
        raise NoSteadyStateError(f"uniform shear: the {branch} state at e = {e:g}, St = {St:g} "
                                 "is unphysical (P not positive definite)")
    return _state_from_v(v, e, St, phi, model, sources, branch, g0, rn, 0)
