"""Fully linearly implicit time stepping: ROS2 with the Jacobian of the whole rate.

:class:`~granhydro.couette.imex.IMEXSolver` treats only the local sources implicitly, so its
step obeys the transport's CFL limit and, for R14, the explicit limit of the regularised
second-derivative terms, ``h <= 0.25 dy^2 / D_max`` (docs/regularised.md §5).  Below
``dy ~ lambda`` the latter dominates: on 0.04 lambda R14 takes ~60 times G14's steps.
:class:`ImplicitROS2Solver` is the same two-stage Rosenbrock-W method ROS2 (Verwer, Spee, Blom &
Hundsdorfer 1999),

    (I - g h J) k1 = F(V_n)
    (I - g h J) k2 = F(V_n + h k1) - 2 k1,        g = 1 + 1/sqrt(2)
    V_{n+1} = V_n + h (3 k1 + k2) / 2,

with ``J`` the block-banded finite-difference Jacobian of the *whole* semi-discrete rate
(transport, regularised diffusion, local sources, Enskog terms;
:func:`granhydro.couette.newton.jacobian_blocks`, the steady solver's), factored once by the
banded LU of :mod:`granhydro.couette.newton` and kept while the state and the step change
little (:data:`STATE_CHANGE`, :data:`STEP_CHANGE`, at most :data:`REFRESH_STEPS` steps).  A W-method is of
second order for any ``J``, so a kept factorisation costs accuracy only through the error
constant, not the order; with the exact ``J`` the method is L-stable, so the diffusion no
longer limits the step: ``h = cfl dy / max speed`` alone (a Courant number above 1 is stable
for the linear part as well, but the waves are then resolved less accurately), shortened where
the embedded first-order solution ``V + h k1`` says the local error exceeds :data:`RTOL`:
an L-stable step much longer than a fast event damps it (R14's wall-cell runaway of alpha2
from the uniform start on fine grids went unnoticed without the control).

What it does *not* do: it does not make an ill-posed system well posed.  The growth rates of
the semi-discrete system are the same whatever the time stepper; G13/G14's time marching is
still refused below its finest stable grid (:func:`granhydro.couette.stability.check_grid`,
docs/stability.md), and an implicit step that damped those modes would be a different model.
"""

from __future__ import annotations

import math

import numpy as np
from pde.solvers.base import SolverBase

from ..errors import ValidityError
from .imex import _GAMMA, cfl_dt, enskog_speed_factor
from .newton import band_solve, factor_bordered, jacobian_blocks
from .state import check_validity, field_scales

#: refactor the W-matrix after this many steps, when the step changed by more than
#: :data:`STEP_CHANGE` relative to the factored one, or when the state moved by more than
#: :data:`STATE_CHANGE` of a field's scale since the factorisation.  Measured on G10's
#: start-up (main case, N = 40, 5 strains at CFL 0.4, error against an IMEX march at CFL
#: 0.0125): W of every step 0.9 %, kept 3 steps 1.5 %, kept 10 steps regardless of the
#: state 17 %; a near-steady march keeps it for its whole length
REFRESH_STEPS = 20
STEP_CHANGE = 0.2
STATE_CHANGE = 0.01
#: a step that leaves validity is halved down to this fraction of the CFL step; below it the
#: state's loss of validity is reported
MIN_STEP_FRACTION = 1e-3
#: local error tolerance of a step (embedded first-order estimate, :func:`error_norm`)
RTOL = 1e-3


class WMatrix:
    """Factored ``W = I - g h J`` of the rate of ``scheme`` at ``V`` (the banded LU between
    walls, a sparse LU in the periodic cell); :meth:`solve` gives ``W^-1 R``; ``ok`` is
    False if ``W`` is singular (the stepper then shortens the step)."""

    def __init__(self, scheme, V: np.ndarray, h: float, scale: np.ndarray):
        self.h = h
        self.V = V.copy()
        self.scale = scale
        Jb = jacobian_blocks(scheme, V, scale, order=1)
        N, nd, nf, _ = Jb.shape
        self.shape = (nf, N)
        self.periodic = scheme.model.periodic
        if self.periodic:
            import scipy.sparse as sps
            import scipy.sparse.linalg as spla

            from .newton import blocks_to_sparse

            W = sps.identity(nf * N, format="csc") - _GAMMA * h * blocks_to_sparse(Jb, True)
            try:
                self._lu = spla.splu(W.tocsc())
                self.ok = True
            except RuntimeError:        # exactly singular
                self.ok = False
            return
        # B = (diag I - J) D with diag = 1/(g h), D = 1: B = W/(g h)
        self.kl = self.ku = ((nd - 1) // 2 + 1) * nf - 1
        self.AB, self.ipiv, self.ok = factor_bordered(Jb, 1.0 / (_GAMMA * h), np.ones(nf),
                                                      np.zeros(0, dtype=np.int64))

    def moved(self, V: np.ndarray) -> float:
        """Largest change of a field since the factorisation, in units of its scale."""
        return float(np.max(np.abs(V - self.V) / self.scale[:, None]))

    def solve(self, R: np.ndarray) -> np.ndarray:
        """``W^-1 R`` for ``R`` of shape (nf, N)."""
        nf, N = self.shape
        if self.periodic:
            return self._lu.solve(R.ravel()).reshape(nf, N)
        b = np.ascontiguousarray(R.T).ravel()
        band_solve(self.AB, self.kl, self.ku, self.ipiv, b)
        return b.reshape(N, nf).T / (_GAMMA * self.h)


def implicit_step(scheme, V: np.ndarray, h: float, W: WMatrix
                  ) -> tuple[np.ndarray, int, np.ndarray | None]:
    """One ROS2-W step of ``V`` (hybrid data) by ``h`` with the factored ``W``.

    Returns ``(V_new, status, E)``: ``E = h (k1 + k2)/2`` the difference to the embedded
    first-order solution ``V + h k1`` (the local error estimate); status 0, or 1 (2) if the rate at ``V`` (at the stage state)
    is not finite, 3 if the new state is not (set by the stepper: 4 it left validity, 5 ``W``
    is singular)."""
    F = scheme.rate_data(V)
    if not np.all(np.isfinite(F)):
        return V, 1, None
    k1 = W.solve(F)
    Vs = V + h * k1
    F = scheme.rate_data(Vs)
    if not np.all(np.isfinite(F)):
        return Vs, 2, None
    k2 = W.solve(F - 2.0 * k1)
    Vn = V + 0.5 * h * (3.0 * k1 + k2)
    # minus the embedded first-order solution V + h k1
    E = 0.5 * h * (k1 + k2)
    return Vn, (0 if np.all(np.isfinite(Vn)) else 3), E


def error_norm(E: np.ndarray, V: np.ndarray, scale: np.ndarray, rtol: float) -> float:
    """``max |E| / (rtol (|V| + scale))`` over fields and cells: the local error estimate
    ``E`` of a step relative to the tolerance (accept at <= 1)."""
    return float(np.max(np.abs(E) / (rtol * (np.abs(V) + scale[:, None]))))


def step_size(scheme, V: np.ndarray, cfl: float) -> float:
    """``cfl dy / max speed`` (reduced time), the characteristic speeds raised by the Enskog
    fluxes' bound (docs/enskog.md §6.1) when they are on; no diffusion limit."""
    m = scheme.model
    h = cfl_dt(V, m.dy, m.tag, cfl)
    if scheme.enskog_args is not None:
        h /= enskog_speed_factor(V, scheme.enskog_args[1], scheme.enskog_args[3])
    return h


class ImplicitROS2Solver(SolverBase):
    """Linearly implicit ROS2 with the Jacobian of the whole rate (module docstring).

    Parameters
    ----------
    pde : CouettePDE
    cfl : float
        Courant number of the step (``h = cfl dy / max speed``), > 0.
    refresh : int
        Most steps between refactorisations of ``W`` (also refactored when the step changed
        by more than :data:`STEP_CHANGE` or the state by more than :data:`STATE_CHANGE`), >= 1.
    fixed_dt : float, optional
        A constant step (reduced time) instead of the CFL step (convergence studies; no
        error control).
    rtol : float
        Local error tolerance, relative to ``|V| + scale`` per field and cell, of the
        embedded estimate (:func:`error_norm`); a step above it is shortened.
    """

    name = "granhydro-implicit"

    def __init__(self, pde, *, cfl: float = 0.4, refresh: int = REFRESH_STEPS,
                 fixed_dt: float | None = None, rtol: float = RTOL, backend: str = "numpy"):
        super().__init__(pde, backend=backend)
        if not (cfl > 0.0 and math.isfinite(cfl)):
            raise ValueError(f"cfl = {cfl!r} must be a finite number > 0")
        if int(refresh) != refresh or refresh < 1:
            raise ValueError(f"refresh = {refresh!r} must be an integer >= 1")
        if not (0.0 < rtol < 1.0):
            raise ValueError(f"rtol = {rtol!r} must lie in (0, 1)")
        self.cfl, self.refresh, self.fixed_dt = float(cfl), int(refresh), fixed_dt
        self.rtol = float(rtol)
        self.info.update(cfl=self.cfl, refresh=self.refresh, rtol=self.rtol, factorisations=0)

    def make_stepper(self, state, dt=None):
        pde = self.pde
        m = pde.model
        scheme = pde.scheme
        info = self.info
        info.update(dt_adaptive=self.fixed_dt is None, steps=0, stochastic=False,
                    dt=float("nan"), rejected=0, rejected_error=0)
        G = m.gamma_dot
        held: dict = {}

        def stepper(st, t_start: float, t_end: float) -> float:
            V = st.data
            t = t_start
            while t < t_end - 1e-12 * max(1.0, abs(t_end)):
                h0 = self.fixed_dt if self.fixed_dt is not None else step_size(scheme, V,
                                                                                self.cfl)
                h = min(h0, held.get("cap", math.inf), t_end - t)
                W = held.get("W")
                if (W is None or held["age"] >= self.refresh
                        or abs(h - W.h) > STEP_CHANGE * W.h or W.moved(V) > STATE_CHANGE):
                    W = WMatrix(scheme, V, h, np.maximum(field_scales(pde.primitive(V), m.fields),
                                                          1e-300))
                    held.update(W=W, age=0)
                    info["factorisations"] += 1
                if W.ok:
                    Vn, status, E = implicit_step(scheme, V, h, W)
                    held["age"] += 1
                    if status == 0 and not _valid(pde, m, Vn):
                        status = 4
                else:                      # singular W: as a step that failed
                    Vn, status, E = V, 5, None
                if status:
                    # a linearised step too long for a fast transient (e.g. a hot wall
                    # switched on) can overshoot where the exact flow does not: halve it and
                    # refactor; a state that leaves validity at a step MIN_STEP_FRACTION of
                    # the CFL one is the model's, and is reported where and when
                    if h <= MIN_STEP_FRACTION * h0 or self.fixed_dt is not None:
                        _raise_invalid(pde, m, Vn, t * G, status)
                    held.update(cap=0.5 * h, W=None)
                    info["rejected"] += 1
                    continue
                if self.fixed_dt is None:
                    # the embedded first-order solution V + h k1 measures the local error:
                    # without it an L-stable step much longer than a fast event's time (a
                    # runaway of alpha2 in a cold wall cell) would damp the event, a
                    # different trajectory (docs/regularised.md §5)
                    err = error_norm(E, V, W.scale, self.rtol)
                    if err > 1.0 and h > MIN_STEP_FRACTION * h0:
                        held["cap"] = h * max(0.2, 0.9 / math.sqrt(err))
                        info["rejected_error"] += 1
                        continue
                    held["cap"] = h * min(2.0, 0.9 / math.sqrt(max(err, 1e-12)))
                    if held["cap"] >= h0:
                        del held["cap"]
                V[...] = Vn
                t += h
                info["steps"] += 1
                info["dt"] = h
            return t

        return stepper


def _valid(pde, m, V: np.ndarray) -> bool:
    """Whether the hybrid state ``V`` is inside the model's validity (finite, rho > 0, T > 0,
    P positive definite, ...: :func:`granhydro.couette.state.check_validity`)."""
    try:
        check_validity(pde.primitive(V), m.fields, pde.y, None)
    except ValidityError:
        return False
    return True


def _raise_invalid(pde, m, W: np.ndarray, t: float, status: int) -> None:
    """A :class:`ValidityError` naming field, position and time instead of NaN."""
    check_validity(pde.primitive(W), m.fields, pde.y, t)
    R = pde.rate_data(W)
    bad = np.argwhere(~np.isfinite(R))
    if status == 5:
        raise ValidityError(f"the implicit step's matrix I - g h J is singular at t = {t:.6g} "
                            "down to the shortest step", time=t)
    if status == 3 or not bad.size:
        raise ValidityError(f"the implicit step left finite states at t = {t:.6g}", time=t)
    i = int(bad[0][1])
    raise ValidityError(f"the rate is not finite at y = {pde.y[i]:.6g}, t = {t:.6g} "
                        "(reconstructed face states left the model's validity)",
                        position=float(pde.y[i]), time=t)
