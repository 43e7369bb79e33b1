"""Vectorised steady uniform shear: many (e, St, phi) states in one compiled loop.

:func:`steady_shear_many` is :func:`~granhydro.homogeneous.shear.steady_shear` over arrays:
the same validation (a :class:`~granhydro.errors.ParameterError` naming the parameter, the
first offending index and the allowed range), the same Newton iterates point by point (the
compiled loop runs the closed-form guess and Newton of the scalar path, so every state equals
the scalar one to the last bit), and per-point failure reasons instead of exceptions: a
point whose fast solve does not give a physical ignited state goes through the scalar
function, and a :class:`~granhydro.errors.NoSteadyStateError` there (below the critical
Stokes number, e = 1 without drag, ...) becomes that point's ``reason``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import NoSteadyStateError, ParameterError, check_range
from .params import DILUTE_WARNING_PHI, DiluteWarning, level_tag
from .fold import _critical
from .boltzmann import ShearState, _no_ignited, _shear_point
from .shear import steady_shear


@dataclass(frozen=True)
class ShearSweep:
    """Steady uniform-shear states of :func:`steady_shear_many` (arrays of the broadcast
    input shape; the attributes of :class:`ShearState`, NaN where ``ok`` is False).

    Attributes
    ----------
    e, St, phi : ndarray
    T_star, mu_star, N1, N2, alpha2, eps, gamma_dot_over_nu0, residual : ndarray
    iterations : ndarray of int
    P_star : ndarray, shape + (3, 3)
    ok : ndarray of bool
        A physical ignited (or requested-branch) state was found.
    reason : ndarray of str
        Why not (the message of the scalar path's NoSteadyStateError), "" where ``ok``.
    model, sources, branch : str
    """

    e: np.ndarray
    St: np.ndarray
    phi: np.ndarray
    T_star: np.ndarray
    mu_star: np.ndarray
    N1: np.ndarray
    N2: np.ndarray
    alpha2: np.ndarray
    eps: np.ndarray
    gamma_dot_over_nu0: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    P_star: np.ndarray
    ok: np.ndarray
    reason: np.ndarray
    model: str
    sources: str
    branch: str

    @property
    def shape(self) -> tuple[int, ...]:
        return self.T_star.shape

    def __len__(self) -> int:
        return int(self.T_star.size)

    def state(self, index) -> ShearState:
        """The :class:`ShearState` of one point (``index`` into the sweep's shape)."""
        if not self.ok[index]:
            raise NoSteadyStateError(str(self.reason[index]))
        return _state_at(self, index)


def _state_at(sw: ShearSweep, index) -> ShearState:
    st = object.__new__(ShearState)
    st.__dict__.update(
        e=float(sw.e[index]), St=float(sw.St[index]), phi=float(sw.phi[index]),
        model=sw.model, sources=sw.sources, branch=sw.branch,
        T_star=float(sw.T_star[index]), mu_star=float(sw.mu_star[index]),
        N1=float(sw.N1[index]), N2=float(sw.N2[index]), alpha2=float(sw.alpha2[index]),
        P_star=np.array(sw.P_star[index]), gamma_dot_over_nu0=float(sw.gamma_dot_over_nu0[index]),
        eps=float(sw.eps[index]), residual=float(sw.residual[index]),
        iterations=int(sw.iterations[index]))
    return st


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_many(s, e, phi, level, second, g0, out):
    """:func:`.shear._shear_point` at every point: ``out[i]`` as its ``out``."""
    for i in range(s.shape[0]):
        _shear_point(s[i], level, e[i], second, phi[i], g0, out[i])


def _check_array(name: str, x: np.ndarray, lo: float, hi: float | None, hi_open: bool = True):
    """The scalar checks of :mod:`.params` over an array: the first offending index."""
    bad = ~np.isfinite(x) if hi is not None else np.isnan(x)
    bad |= ~(x > lo)
    if hi is not None:
        bad |= ~((x < hi) if hi_open else (x <= hi))
    if bad.any():
        i = int(np.flatnonzero(bad.ravel())[0])
        v = x.ravel()[i]
        right = ")" if hi_open else "]"
        hi_s = "inf" if hi is None else f"{hi:g}"
        what = "NaN" if v != v else f"{v:g}"
        raise ParameterError(f"{name}[{i}] = {what} is outside the allowed range "
                             f"({lo:g}, {hi_s}{right}")


def steady_shear_many(e, St, phi, *, model: str = "G14", sources: str = "second",
                      g0: float = 1.0, branch: str = "ignited") -> ShearSweep:
    """Steady uniform shear at every point of the broadcast arrays ``e``, ``St``, ``phi``.

    Parameters and validation as :func:`~granhydro.homogeneous.shear.steady_shear`
    (``St = inf``: dry); ``g0`` and ``branch`` are scalars.  The ignited branch is solved in
    one compiled loop (about the scalar Newton's cost per point, none of its Python
    overhead); other points -- and every point of ``branch="unstable"`` -- go through
    :func:`steady_shear`, whose NoSteadyStateError message becomes the point's ``reason``.

    Returns
    -------
    ShearSweep
    """
    E, S_, P = np.broadcast_arrays(np.asarray(e, dtype=float), np.asarray(St, dtype=float),
                                   np.asarray(phi, dtype=float))
    shape = E.shape
    E, S_, P = (np.ascontiguousarray(a).ravel() for a in (E, S_, P))
    _check_array("e", E, 0.0, 1.0, hi_open=False)
    _check_array("St", S_, 0.0, None)
    _check_array("phi", P, 0.0, 0.5)
    if np.any(P > DILUTE_WARNING_PHI):
        warnings.warn(f"phi up to {P.max():g} > {DILUTE_WARNING_PHI:g}: the dilute theory (g0 = "
                      "1, no collisional transfer) is stretched", DiluteWarning, stacklevel=2)
    g0 = check_range("g0", g0, 0.0)
    level, second = level_tag(model, sources)
    if branch not in ("ignited", "unstable"):
        raise ParameterError(f"branch must be one of ('ignited', 'unstable'), got {branch!r}")
    n = E.size
    out = np.zeros((n, 19))
    if branch == "ignited" and n:
        skip = (E == 1.0) & np.isinf(S_)      # e = 1 without drag: the scalar path says why
        ue = np.unique(E)
        if ue.size <= max(64, n // 20):
            # a grid in e: the fold of each e (cached) spares the Newton of every state
            # beyond it, which would fail only after many iterations
            for ei in ue:
                if ei == 1.0 and not np.any(np.isfinite(S_[E == ei])):
                    continue
                try:
                    s_c = _critical(float(ei), level, second)[0]
                except NoSteadyStateError:
                    continue
                skip |= (E == ei) & (2.0 / S_ >= s_c)
        go = np.flatnonzero(~skip)
        sub = np.zeros((go.size, 19))
        _solve_many(2.0 / S_[go], E[go], P[go], level, second, g0, sub)
        out[go] = sub
    ok = out[:, 0] == 1.0
    out[~ok, 1:] = np.nan
    reason = np.full(n, "", dtype=object)
    keys = ("T_star", "mu_star", "N1", "N2", "alpha2", "gamma_dot_over_nu0", "eps")
    res = {k: out[:, 3 + c].copy() for c, k in enumerate(keys)}
    res["residual"] = out[:, 2].copy()
    iters = np.where(ok, out[:, 1], 0).astype(np.int64)
    Pst = out[:, 10:19].reshape(n, 3, 3).copy()
    rest = np.flatnonzero(~ok)
    if branch == "ignited" and rest.size:
        # beyond the saddle-node: the scalar path's message without its per-point Python
        # (one fold per distinct e, cached); e = 1 without drag goes through it (its reason)
        heat = (E[rest] == 1.0) & np.isinf(S_[rest])
        s_pts = 2.0 / S_[rest]
        beyond = np.zeros(rest.size, dtype=bool)
        for ei in np.unique(E[rest][~heat]):
            sel = ~heat & (E[rest] == ei)
            try:
                s_c = _critical(float(ei), level, second)[0]
            except NoSteadyStateError:
                continue
            hit = sel & (s_pts >= s_c)
            for i in rest[hit]:
                reason[i] = str(_no_ignited(float(E[i]), float(S_[i]), model, sources,
                                            2.0 / s_c))
            beyond |= hit
        rest = rest[~beyond]
    for i in rest:                         # the scalar path: other branch, near the fold
        try:
            st = steady_shear(float(E[i]), float(S_[i]), float(P[i]), model=model,
                              sources=sources, g0=g0, branch=branch)
        except NoSteadyStateError as exc:
            reason[i] = str(exc)
            continue
        for k in res:
            res[k][i] = getattr(st, k)
        Pst[i] = st.P_star
        iters[i] = st.iterations
        ok[i] = True
    return ShearSweep(e=E.reshape(shape), St=S_.reshape(shape), phi=P.reshape(shape),
                      **{k: v.reshape(shape) for k, v in res.items()},
                      iterations=iters.reshape(shape), P_star=Pst.reshape(shape + (3, 3)),
                      ok=ok.reshape(shape), reason=reason.reshape(shape), model=model,
                      sources=sources, branch=branch)


__all__ = ["ShearSweep", "steady_shear_many"]
