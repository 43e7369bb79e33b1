"""Time integrators for the 1-D system that py-pde does not provide.

The collisional and drag sources become stiff when the grid is coarse compared with the
mean free path (small Knudsen number per cell) or at small Stokes number: their
relaxation rate ``~nu0`` exceeds the CFL rate ``~c/dy``.  py-pde's explicit solvers then
need ``dt ~ 1/nu0``, and its ``implicit`` solver is a fixed-point iteration that diverges
for stiff sources.  :class:`IMEXSolver` is a :class:`pde.solvers.base.SolverBase` that
plugs into py-pde's Controller and trackers.  It is the 2nd-order Rosenbrock-W method
ROS2 (Verwer, Spee, Blom & Hundsdorfer 1999) with the *local* source Jacobian ``J`` as
its W-matrix (block diagonal: one ``nf x nf`` block per cell):

    (I - g h J) k1 = F(V_n)
    (I - g h J) k2 = F(V_n + h k1) - 2 k1,        g = 1 + 1/sqrt(2)
    V_{n+1} = V_n + h (3 k1 + k2) / 2

- 2nd order for any W-matrix, L-stable for the stiff sources, so ``h`` is set by the
  CFL condition of the transport alone (``h = cfl dy / max speed``); with ``J = 0`` it
  is Heun's (SSP-RK2) method;
- steady states are fixed points exactly (``F(V*) = 0`` gives ``k1 = k2 = 0``): unlike a
  Strang splitting, relaxation to steady state converges to the zero of the full rate.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from pde.solvers.base import SolverBase

from ..errors import ValidityError
from ..levels._regularised_generated import REGULARISED, kurtosis_rate, rates as regularised_rates
from ..levels.tags import level_code
from ._startup import preload_lapack
from .enskog import add_enskog_rate, g0_local
from .kernels import N_PRODUCTIONS, cell_source_jacobian, max_speed, rhs
from .state import check_validity, field_dimensions

preload_lapack()   # the step's np.linalg solves, without the scipy.linalg package (._startup)

_GAMMA = 1.0 + 1.0 / math.sqrt(2.0)


@njit(cache=True, nogil=True)
def _cell_to_prim(v, u):
    for k in range(v.shape[0]):
        u[k] = v[k]
    u[1] = v[1] / v[0]
    u[2] = v[2] / v[0]


@njit(cache=True, nogil=True)
def w_matrices(V, y, h, level, gamma_gas, inv_tau, e, g0, second, scale, M):
    """Per-cell ``M_i = I - g h J_i`` with ``J_i`` the forward-difference source Jacobian
    (:func:`granhydro.couette.kernels.cell_source_jacobian`, step ``1e-7`` of each field's
    scale; reduced units, sigma = m = 1)."""
    nf, N = V.shape
    prod = np.empty(N_PRODUCTIONS)
    u = np.empty(nf)
    x = np.empty(nf)
    f = np.empty(nf)
    acc = np.empty(nf)
    J = np.empty((nf, nf))
    d = 1e-7 * scale
    for i in range(N):
        cell_source_jacobian(level, V[:, i], gamma_gas * y[i], inv_tau, e, 1.0, 1.0, g0,
                             second, d, _FORWARD_OFFSETS, _FORWARD_WEIGHTS, prod, u, x, f, acc, J)
        for a in range(nf):
            for c in range(nf):
                M[i, a, c] = (1.0 if a == c else 0.0) - _GAMMA * h * J[a, c]


#: forward difference f(v + h) - f(v), over h
_FORWARD_OFFSETS = np.array([1.0, 0.0])
_FORWARD_WEIGHTS = np.array([1.0, -1.0])


@njit(cache=True, nogil=True)
def w_solve(M, R, out):
    """``out[:, i] = M_i^-1 R[:, i]`` for every cell."""
    for i in range(R.shape[1]):
        out[:, i] = np.linalg.solve(M[i], R[:, i])


@njit(cache=True, nogil=True)
def cfl_dt(V, dy, level, cfl):
    nf, N = V.shape
    u = np.empty(nf)
    smax = 0.0
    for i in range(N):
        _cell_to_prim(V[:, i], u)
        smax = max(smax, max_speed(level, u))
    return cfl * dy / smax


#: bound on the eigenvalues of R14's diffusion matrix in units of T/min(nu_m, nu_R, nu_Y)
#: (docs/regularised.md §5: at most 3.99 over 3000 random anisotropic states)
DIFFUSION_BOUND = 5.0
#: explicit diffusion step h = DIFFUSION_NUMBER dy^2 / D_max (Heun: stable below 0.5)
DIFFUSION_NUMBER = 0.25


@njit(cache=True, nogil=True)
def diffusion_dt(V, dy, e, sigma, m, g0):
    """Explicit step limit of R14's second-derivative terms (docs/regularised.md §5):
    ``DIFFUSION_NUMBER dy^2 / D_max`` with ``D_max = DIFFUSION_BOUND T / nu_min``."""
    km, kR = regularised_rates(e)
    kmin = min(km, kR, kurtosis_rate(e))
    dmax = 0.0
    for i in range(V.shape[1]):
        rho = V[0, i]
        T = (V[3, i] + V[4, i] + V[5, i]) / (3.0 * rho)
        nu = kmin * g0 * sigma * sigma * (rho / m) * np.sqrt(max(T, 1e-300))
        dmax = max(dmax, DIFFUSION_BOUND * T / nu)
    return DIFFUSION_NUMBER * dy * dy / dmax


#: bound on the growth of the scheme's spectral radius by the Enskog fluxes (the collisional
#: pressure and stresses raise the characteristic speeds): ``1 + ENSKOG_SPEED_BOUND g0 rho
#: sigma^3 / m`` (docs/enskog.md §6.1)
ENSKOG_SPEED_BOUND = 0.25
#: bound on the second-derivative (diffusive) part of the Enskog terms: spectral radius
#: ``<= 4 D_E / dy^2`` with ``D_E = ENSKOG_DIFFUSION_BOUND g0 rho sigma^4 sqrt(T) / m``
#: (docs/enskog.md §6.1)
ENSKOG_DIFFUSION_BOUND = 0.4


@njit(cache=True, nogil=True)
def enskog_speed_factor(V, g0, phi_rho=0.0):
    """Largest factor ``1 + ENSKOG_SPEED_BOUND g0 rho`` by which the Enskog fluxes raise the
    characteristic speeds (docs/enskog.md §6.1); with ``phi_rho > 0`` each cell's g0 is the
    local one (:func:`granhydro.couette.enskog.g0_local` at ``phi_rho rho``)."""
    fmax = 1.0
    for i in range(V.shape[1]):
        rho = V[0, i]
        g = g0_local(phi_rho * rho) if phi_rho > 0.0 else g0
        fmax = max(fmax, 1.0 + ENSKOG_SPEED_BOUND * g * rho)
    return fmax


@njit(cache=True, nogil=True)
def enskog_dt(V, dy, g0, h_cfl, phi_rho=0.0):
    """Explicit step limit with the Enskog terms (docs/enskog.md §6.1; sigma = m = 1): the
    CFL step ``h_cfl`` of the Boltzmann transport shortened by :func:`enskog_speed_factor`,
    and at most ``DIFFUSION_NUMBER dy^2 / D_E``; with ``phi_rho > 0`` each cell's g0 is the
    local one."""
    dmax = 0.0
    for i in range(V.shape[1]):
        rho = V[0, i]
        T = (V[3, i] + V[4, i] + V[5, i]) / (3.0 * rho)
        g = g0_local(phi_rho * rho) if phi_rho > 0.0 else g0
        dmax = max(dmax, ENSKOG_DIFFUSION_BOUND * g * rho * np.sqrt(max(T, 1e-300)))
    h = h_cfl / enskog_speed_factor(V, g0, phi_rho)
    if dmax > 0.0:
        h = min(h, DIFFUSION_NUMBER * dy * dy / dmax)
    return h


@njit(cache=True, nogil=True)
def _smallest_g0(V, g0, phi_rho):
    """The g0 of R14's diffusion bound: ``g0``, or with the local g0 (``phi_rho > 0``) the
    smallest of it and the cells' local values (the regularised fluxes scale as 1/g0)."""
    if phi_rho > 0.0:
        for i in range(V.shape[1]):
            g0 = min(g0, g0_local(phi_rho * V[0, i]))
    return g0


@njit(cache=True, nogil=True)
def _scales(V, dims, out):
    """:func:`granhydro.couette.state.field_scales` of hybrid data: ``rho_max^a c^b``."""
    nf, N = V.shape
    rmax = 0.0
    tmax = 0.0
    for i in range(N):
        rho = V[0, i]
        rmax = max(rmax, rho)
        tmax = max(tmax, (V[3, i] + V[4, i] + V[5, i]) / (3.0 * rho))
    c = np.sqrt(tmax)
    for k in range(nf):
        out[k] = max(rmax ** dims[k, 0] * c ** dims[k, 1], 1e-300)


@njit(cache=True, nogil=True)
def _all_finite(A):
    for x in A.ravel():
        if not np.isfinite(x):
            return False
    return True


@njit(cache=True, nogil=True)
def imex_advance(V, y, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, gamma_gas, inv_tau,
                 e, sigma, m, g0, second, limiter, damping, damping_onset, dims, cfl, t, t_end,
                 W, enskog=None):
    """ROS2-W steps (module docstring) of the hybrid data ``V`` in place from ``t`` to
    ``t_end`` (reduced time), all in one compiled call.

    ``enskog``: None (the Boltzmann scheme; the branches below are pruned at compile time,
    so this path neither compiles nor calls the Enskog kernel), or the arguments
    ``(c, g0, second, phi_rho, e, limiter)`` of
    :func:`granhydro.couette.enskog.add_enskog_rate` after the
    boundary data: its terms join the explicit rate ``F`` (not the W-matrix) and the step
    obeys :func:`enskog_dt`.

    Returns ``(t, steps, status, h)``, ``h`` the last step: status 0 done; 1 (2) the rate at ``V`` (at the stage
    state, left in ``W``) is not finite; 3 ``V`` is not finite after the step.  The caller
    turns a non-zero status into a :class:`ValidityError` naming where and when.
    """
    nf, N = V.shape
    M = np.empty((N, nf, nf))
    k1 = np.empty_like(V)
    k2 = np.empty_like(V)
    R = np.empty_like(V)
    scale = np.empty(nf)
    steps = 0
    h = np.nan
    while t < t_end - 1e-12 * max(1.0, abs(t_end)):
        h = cfl_dt(V, dy, level, cfl)
        if REGULARISED[level_code(level)]:
            gd = g0
            if enskog is not None:
                gd = _smallest_g0(V, g0, enskog[3])
            h = min(h, diffusion_dt(V, dy, e, sigma, m, gd))
        if enskog is not None:
            h = enskog_dt(V, dy, enskog[1], h, enskog[3])
        h = min(h, t_end - t)
        _scales(V, dims, scale)
        w_matrices(V, y, h, level, gamma_gas, inv_tau, e, g0, second, scale, M)
        rhs(V, y, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, gamma_gas, inv_tau, e,
            sigma, m, g0, second, limiter, damping, damping_onset, R)
        if enskog is not None:
            add_enskog_rate(V, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, enskog[0],
                            enskog[1], enskog[2], enskog[3], enskog[4], enskog[5], enskog[6],
                            R)
        if not _all_finite(R):
            W[:, :] = V
            return t, steps, 1, h
        w_solve(M, R, k1)
        for k in range(nf):
            for i in range(N):
                W[k, i] = V[k, i] + h * k1[k, i]
        rhs(W, y, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, gamma_gas, inv_tau, e,
            sigma, m, g0, second, limiter, damping, damping_onset, R)
        if enskog is not None:
            add_enskog_rate(W, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, enskog[0],
                            enskog[1], enskog[2], enskog[3], enskog[4], enskog[5], enskog[6],
                            R)
        if not _all_finite(R):
            return t, steps, 2, h
        for k in range(nf):
            for i in range(N):
                R[k, i] -= 2.0 * k1[k, i]
        w_solve(M, R, k2)
        for k in range(nf):
            for i in range(N):
                V[k, i] += 0.5 * h * (3.0 * k1[k, i] + k2[k, i])
        t += h
        steps += 1
        if not _all_finite(V):
            return t, steps, 3, h
    return t, steps, 0, h


class IMEXSolver(SolverBase):
    """Linearly implicit ROS2 solver: explicit transport, L-stable local sources.

    Parameters
    ----------
    pde : CouettePDE
    cfl : float
        Courant number (``h = cfl dy / max speed``, <= 1).
    """

    name = "granhydro-imex"

    def __init__(self, pde, *, cfl: float = 0.4, backend: str = "numpy"):
        super().__init__(pde, backend=backend)
        self.cfl = float(cfl)
        self.info["cfl"] = self.cfl

    def make_stepper(self, state, dt=None):
        pde = self.pde
        m = pde.model
        self.info["dt_adaptive"] = True
        self.info["steps"] = 0
        self.info["stochastic"] = False
        self.info["dt"] = float("nan")
        info = self.info
        G = m.gamma_dot

        scheme = pde.scheme
        dims = np.array(field_dimensions(m.fields), dtype=np.int64)

        def stepper(st, t_start: float, t_end: float) -> float:
            V = st.data
            W = np.empty_like(V)
            t, steps, status, h = imex_advance(V, pde.y, *scheme.kernel_args, dims, self.cfl,
                                               t_start, t_end, W, scheme.enskog_args)
            scheme.n_evaluations += 2 * steps + (status in (1, 2))
            info["steps"] += steps
            if steps:
                info["dt"] = h
            if status in (1, 2):
                # a validity error naming field, position and time instead of NaN
                check_validity(pde.primitive(W), m.fields, pde.y, t * G)
                R = pde.rate_data(W)
                i = int(np.argwhere(~np.isfinite(R))[0][1])
                raise ValidityError(f"the rate is not finite at y = {pde.y[i]:.6g}, "
                                    f"t = {t * G:.6g} (reconstructed face states left the "
                                    "model's validity)", position=float(pde.y[i]), time=t * G)
            if status == 3:
                check_validity(pde.primitive(V), m.fields, pde.y, t * G)
            return t

        return stepper
