"""The saddle-node of the ignited uniform-shear branch: the critical Stokes number.

With drag the ignited (high-temperature) state ceases to exist below ``St_c`` (Tsao & Koch
1995).  The branch is followed at fixed ``eps`` (continuation in the temperature), where it
is regular through the fold; ``s(eps) = 2/St(eps)`` has its maximum ``s_c`` at the fold,
located by Brent's method on the exact slope ``ds/deps``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import NoSteadyStateError
from ._core import _eps_solve, _solve_fixed_s
from .params import check_e, level_spec


@dataclass(frozen=True)
class CriticalPoint:
    """Saddle-node of the ignited branch (Tsao & Koch 1995): the ignited state exists for St > St_c.

    Attributes
    ----------
    St_c : float
        Critical Stokes number.
    e : float
    model, sources : str
    eps : float
        ``g0 n sigma^2 sqrt(T)/gamma_dot`` at the fold.
    T_star_phi2, N1, N2, alpha2 : float
        The state at the fold.
    """

    St_c: float
    e: float
    model: str
    sources: str
    eps: float
    T_star_phi2: float
    N1: float
    N2: float
    alpha2: float


def _eps_top(level: tuple, e: float, second: bool) -> np.ndarray:
    """A state on the ignited branch at small s (St = inf for e < 1, St = 1e4 for e = 1)."""
    v = np.empty(6)
    s = 0.0 if e < 1.0 else 0.04  # St = 50 > St_c (about 5) at e = 1
    status, _, _, dsde = _solve_fixed_s(s, level, e, second, v)
    if status != 0 or not dsde < 0:
        raise NoSteadyStateError(f"uniform shear: no ignited state found at St = {2 / s if s else math.inf:g}, e = {e:g}")
    return v


@lru_cache(maxsize=512)
def _critical(e: float, level: tuple, second: bool) -> tuple[float, np.ndarray]:
    """(s_c, v_c) of the fold max_eps s(eps) of the ignited branch."""
    v = _eps_top(level, e, second)
    return locate_fold(v, lambda x, w: _eps_solve(x, w, level, e, second), e)


def locate_fold(v: np.ndarray, eps_solve, e: float) -> tuple[float, np.ndarray]:
    """(s_c, v_c) of the fold of an ignited branch from a state ``v`` on it (``v[0] = eps``,
    ``v[5] = s``): march down in eps (regular through the fold) until ``ds/deps`` changes
    sign, then Brent's method on the slope.  ``eps_solve(eps, w)`` solves the level's
    balance at fixed eps in place of ``w`` and returns ``ds/deps`` (every level family:
    this module's Grad levels, :mod:`.anisotropic`'s A-levels)."""
    eps_hi, v_hi = v[0], v.copy()
    eps = eps_hi
    for _ in range(400):
        eps *= 0.95
        if eps_solve(eps, v) > 0:
            break
        eps_hi, v_hi = eps, v.copy()
    else:
        raise NoSteadyStateError(f"uniform shear: no fold of the ignited branch found for e = {e:g}")
    work = v_hi.copy()

    def g(x: float) -> float:
        work[:] = v_hi
        return eps_solve(x, work)

    from scipy.optimize import brentq  # only here: scipy.optimize costs ~0.3 s to import

    eps_c = brentq(g, eps, eps_hi, xtol=1e-15, rtol=1e-15, maxiter=200)
    g(eps_c)
    return float(work[5]), work.copy()


def critical_stokes(e: float, *, model: str = "G14", sources: str = "second") -> CriticalPoint:
    """Critical Stokes number below which the ignited uniform-shear state does not exist.

    The ignited branch is followed at fixed ``eps`` (continuation in the temperature,
    ``eps ∝ sqrt(T)``), where it is regular through the saddle-node; ``s(eps) = 2/St(eps)``
    has its maximum ``s_c`` at the fold, located by Brent's method on the exact slope
    ``ds/deps = -(J_y^{-1} dR/deps)_s`` (docs/homogeneous.md; Tsao & Koch 1995).  Independent of phi.

    Parameters
    ----------
    e : float
        Restitution, ``0 < e <= 1``.
    model, sources : str
        As in :func:`steady_shear`.

    Returns
    -------
    CriticalPoint
    """
    from ..levels import get_level

    spec = get_level(model)
    if not spec.homogeneous_fields:  # a level with its own solvers (A10, A14)
        spec.check_sources(sources)
        return spec.own_solver("critical")(e, level=model)
    e = check_e(e)
    spec, second = level_spec(model, sources)
    s_c, v = _critical(e, spec.tag, second)
    eps, pxx, pxy, pyy, a = v[:5]
    return CriticalPoint(St_c=2.0 / s_c, e=e, model=model, sources=sources, eps=float(eps),
                         T_star_phi2=float((math.pi * eps / 3.0) ** 2),
                         N1=float(pxx - pyy), N2=float(2 * pyy + pxx), alpha2=float(a))
