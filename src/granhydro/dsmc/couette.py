"""DSMC of 1-D plane Couette flow of a dilute suspension (docs/theory.md §1, docs/couette.md; issue 5).

Geometry and units
------------------
Reduced units of :mod:`granhydro.units`: ``sigma = m = 1``, velocity ``gamma_dot sigma/2``,
so ``gamma_dot = 2`` and the walls at ``y = -/+ H/2`` move with ``-/+ U/2 = -/+ H``.  The
simulated temperature *is* ``T*``.  User-facing times (``dt``, ``t_transient``,
``t_average`` and the stored ``t``) are in units of ``1/gamma_dot`` (``gamma_dot t``); the
internal step is ``dt/2``.

The flow is homogeneous in ``x`` and ``z``: a particle is its position ``y`` and its
velocity ``c``.  ``n_particles`` simulated particles stand for the ``n H A`` real ones of a
slab of area ``A`` (``n = 6 phi/pi``, each simulated particle represents
``F_N = n H A / n_particles``).  ``y`` is cut into ``N`` equal cells (the moment solver's
grid); a pair in a cell of volume ``V = A dy`` collides at rate ``(F_N/V) pi sigma^2 |g|``,
i.e. ``pair_factor = n N/n_particles`` (:func:`granhydro.dsmc.kernels.collide_cell`,
exact Poisson thinning; ``E[count (count-1)] = <count>^2`` for Poisson counts, so the mean
rate is unbiased).

Free flight (exact)
-------------------
Between collisions a particle feels the Stokes drag toward the gas Couette profile
``v = gamma_dot y e_x`` (docs/theory.md §1, ``St = gamma_dot tau_v``):
``dc/dt = -(c - gamma_dot y e_x)/tau``, ``dy/dt = c_y``.  With ``w = c_x - gamma_dot y``
one has ``dw/dt = -w/tau - gamma_dot c_y``, and the solution is closed:

    c_y(t) = c_y0 E,  c_z(t) = c_z0 E,  E = exp(-t/tau),
    y(t)   = y0 + c_y0 tau (1 - E),
    c_x(t) = gamma_dot y(t) + (c_x0 - gamma_dot y0 - gamma_dot c_y0 t) E

(the peculiar-velocity streaming of uniform shear, in the lab frame).  ``St = inf``:
straight lines, ``c`` constant.  The flight is therefore integrated *exactly*, including
the exact wall-hit time ``t_h = -tau log(1 - (y_w - y0)/(c_y0 tau))``; there is no
splitting error in the drag.  The only splitting is between free flight and collisions
(Strang: flight ``dt/2``, collisions in the cells ``dt``, flight ``dt/2``; second order).

Walls (docs/couette.md)
-------------------
``specular``: ``c_y -> -c_y``.  ``maxwell``: with probability ``chi`` the particle is
re-emitted from the flux-weighted half-range Maxwellian of the wall (velocity ``u_w e_x``,
temperature ``T_w = T_w_star``: ``c_x = u_w + sqrt(T_w) N(0,1)``, ``c_z = sqrt(T_w) N(0,1)``,
``|c_y| = sqrt(-2 T_w log U)`` into the gas), else specular.  ``periodic``: Lees–Edwards
(``y -> y -/+ H``, ``c_x -> c_x -/+ gamma_dot H``), the DSMC twin of the moment solver's
``uniform_shear`` geometry.  Per wall the kernel counts hits and the momentum and energy
given to the gas (exact for specular walls: no ``x``-momentum is exchanged at all).

Sampling
--------
Every step the per-cell sums of ``1, w_a, w_a w_b, w^2 w_a, w^4`` with
``w = c - gamma_dot y_cell e_x`` (``y_cell`` = cell centre; a reference only) are added to
the current sub-block.  The averaging window is split into up to 200 sub-blocks, grouped
after the run into ``n_blocks`` blocks of at least five integrated autocorrelation times
(:mod:`granhydro.dsmc.statistics`).  Fields are functions of the time-averaged sums
(moments relative to the *time-averaged* local cell mean ``u``, no ``1/count`` bias):

    rho = <count> F_N/V,  u = u_ref + <w>,  P_ab = rho <C_a C_b>,  q_a = (rho/2) <C^2 C_a>,
    alpha2 = <C^4>/(15 T^2) - 1,  T = tr<C C>/3,  C = c - u

(docs/theory.md §1); central moments come from the raw ones by exact binomial shifts
(:func:`central_moments`).  Errors: block jackknife.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import units
from ..cluster import check_scheduler, dask_client, dask_distributed
from ..errors import NoSteadyStateError, ParameterError, check_range
from ..geometry import BC_MAXWELL, BC_PERIODIC, BC_SPECULAR
from ..levels import get_level
from ..kinetics.enskog_sources import g0_carnahan_starling
from .couette_kernels import _MAX_SUB, N_ACC, N_COLL, N_WALL, PHI_LOCAL_MAX, run_steps
from .statistics import block_means, choose_n_blocks, integrated_autocorrelation_time, jackknife
from .statistics import time_for_error, trend_t

#: field names of the output: the G14 Couette set, so that a DSMC run reads like a moment run
FIELDS = get_level("G14").fields
#: wall kinds of the kernel (the package's one boundary-condition enumeration)
_BC_CODES = {"specular": BC_SPECULAR, "maxwell": BC_MAXWELL, "periodic": BC_PERIODIC}
MIN_PARTICLES = 100
#: default transient (1/gamma_dot) of the uniform start
UNIFORM_TRANSIENT = 200.0
#: default transient (1/gamma_dot) of a warm start from a moment profile (docs/dsmc.md,
#: "Warm start": measured time to the steady band; see :func:`warm_transient`)
WARM_TRANSIENT = 50.0
#: a warm start still discards at least this many of the longest local collision times
WARM_MIN_COLLISION_TIMES = 5.0
#: with ``target_error``: blocks (of >= 5 autocorrelation times) the error needs to count
MIN_BLOCKS = 8
#: with ``target_error`` and no ``t_average_max``: the cap is this multiple of ``t_average``
T_AVERAGE_MAX_FACTOR = 16.0


def centre_cells(n_cells: int) -> list[int]:
    """The cell(s) of the channel centre (two for even ``n_cells``; as ``granhydro
    inspect``)."""
    return [n_cells // 2] if n_cells % 2 else [n_cells // 2 - 1, n_cells // 2]


#: quantities an incremental average can target (``target_on``): the centre T*, mu*, N1
#: (as ``granhydro inspect`` reads them) and the wall slip (mean magnitude of the two walls'
#: ``u_x - u_w``, ``u_x`` extrapolated linearly to the wall face)
TARGET_QUANTITIES = units.COUETTE_SUMMARY
_QUANTITY_NAMES = {"T_star": "centre T*", "mu_star": "centre mu*", "N1": "centre N1",
                   "slip": "wall slip"}


def centre_errors(sub: np.ndarray, L: int, av: np.ndarray, yc: np.ndarray, n_ref: float,
                  quantities: tuple[str, ...] = ("T_star",), wall_speed: float = 0.0
                  ) -> tuple[dict[str, float], int, float]:
    """Relative block-jackknife standard errors of the centre rheology from the sub-block sums.

    The blocks are those of the final statistics of :func:`run_couette` (>= 5 integrated
    autocorrelation times of the channel series ``av``, :func:`choose_n_blocks`), so the T*
    value equals ``mean(errors["T_star"][c]) / mean(fields["T_star"][c])`` over the centre
    cells ``c`` of the finished run.  ``mu_star`` is ``-P_xy`` over a constant (its relative
    error is that of the centre ``P_xy``), ``N1 = 3 (P_xx - P_yy)/tr P``, ``slip`` the mean
    magnitude of ``1.5 u_x[0] - 0.5 u_x[1] + wall_speed`` and its mirror at the upper wall
    (:meth:`granhydro.geometry.PlaneCouette.wall_slip`); each is a function of the block
    means, so the jackknife carries the correlations between fields and cells.

    Returns
    -------
    errors : dict
        Relative standard error of each of ``quantities`` (inf if undefined).
    n_blocks : int
    tau : float
        Integrated autocorrelation time in steps.
    """
    unknown = [q for q in quantities if q not in TARGET_QUANTITIES]
    if unknown or not quantities:
        raise ParameterError(f"target quantities must be among {TARGET_QUANTITIES}, got "
                             f"{tuple(quantities)!r}")
    n_sub = sub.shape[0]
    tau = max(integrated_autocorrelation_time(av[:, 0]),
              integrated_autocorrelation_time(av[:, 1]))
    nb = choose_n_blocks(n_sub, tau / L)
    n = yc.size
    idx = centre_cells(n)
    cells = idx + ([0, 1, n - 2, n - 1] if "slip" in quantities and n >= 4 else [])
    X = sub[:, cells, :].reshape(n_sub, -1) / L
    bm = block_means(X, nb)
    ix = {k: FIELDS.index(k) for k in ("rho", "u_x", "P_xx", "P_yy", "P_zz", "P_xy")}
    nc = len(idx)

    def obs(mean):
        F = fields_from_sums(mean.reshape(len(cells), N_ACC), yc[cells], n_ref)
        Pxx, Pyy, Pzz = F[ix["P_xx"], :nc], F[ix["P_yy"], :nc], F[ix["P_zz"], :nc]
        out = []
        for q in quantities:     # per centre cell (the slip: one value), as inspect averages
            if q == "T_star":
                out.append((Pxx + Pyy + Pzz) / (3.0 * F[ix["rho"], :nc]))
            elif q == "mu_star":
                out.append(-F[ix["P_xy"], :nc])
            elif q == "N1":
                out.append(3.0 * (Pxx - Pyy) / (Pxx + Pyy + Pzz))
            else:
                u = F[ix["u_x"], nc:]
                lo = 1.5 * u[0] - 0.5 * u[1] + wall_speed
                hi = 1.5 * u[3] - 0.5 * u[2] - wall_speed
                out.append(np.array([0.5 * (abs(lo) + abs(hi))]))
        return np.concatenate(out)

    val, err = jackknife(bm, obs)
    errors, k = {}, 0
    for q in quantities:
        m = 1 if q == "slip" else nc
        # mean error of the cells over the magnitude of their mean (inspect's centre value)
        den = abs(float(np.mean(val[k:k + m])))
        rel = float(np.mean(err[k:k + m])) / den if den > 0.0 else math.inf
        errors[q] = rel if math.isfinite(rel) else math.inf
        k += m
    return errors, int(nb), float(tau)


def centre_T_error(sub: np.ndarray, L: int, av: np.ndarray, yc: np.ndarray, n_ref: float
                   ) -> tuple[float, int, float]:
    """Relative block-jackknife standard error of the centre T* (:func:`centre_errors`)."""
    errs, nb, tau = centre_errors(sub, L, av, yc, n_ref, ("T_star",))
    return errs["T_star"], nb, tau


_GAMMA = units.GAMMA_DOT_REDUCED
_SIGMA = 1.0
#: string values of ``run_couette(enskog=...)`` and their kernel modes (``False`` is 0, ``True``
#: is 1 = ``"shift"``)
ENSKOG_MODES = {"shift": 1, "esmc": 2}
#: components of the collisional (virial) stress, in the kernel's order
COLL_COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")
#: extra output fields with ``enskog`` (``True``/``"shift"`` or ``"esmc"``): collisional stress
#: ``Pc_ab`` and total ``Ptot_ab = P_ab + Pc_ab`` (the ``P_ab`` of ``FIELDS`` are the kinetic
#: stresses)
ENSKOG_FIELDS = tuple(f"Pc_{c}" for c in COLL_COMPONENTS) + ("Ptot_xx", "Ptot_yy", "Ptot_zz",
                                                              "Ptot_xy")


def central_moments(m1: np.ndarray, m2: np.ndarray, m3: np.ndarray, m4: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Central moments from raw moments about a reference velocity (exact shifts).

    With ``C = w - d``, ``d = <w>``:
    ``<C_a C_b> = m2_ab - d_a d_b``,
    ``<C^2 C_a> = m3_a - d_a tr m2 - 2 (m2 d)_a + 2 d^2 d_a``,
    ``<C^4> = m4 - 4 d.m3 + 4 d.m2.d + 2 d^2 tr m2 - 3 d^4``.

    Parameters
    ----------
    m1 : ndarray, shape (..., 3)
        ``<w_a>``.
    m2 : ndarray, shape (..., 3, 3)
        ``<w_a w_b>``.
    m3 : ndarray, shape (..., 3)
        ``<w^2 w_a>``.
    m4 : ndarray, shape (...)
        ``<w^4>``.

    Returns
    -------
    C2 : ndarray (..., 3, 3), C3 : ndarray (..., 3), C4 : ndarray (...)
    """
    d = m1
    d2 = (d * d).sum(-1)
    tr = np.trace(m2, axis1=-2, axis2=-1)
    m2d = np.einsum("...ab,...b->...a", m2, d)
    C2 = m2 - d[..., :, None] * d[..., None, :]
    C3 = m3 - d * tr[..., None] - 2.0 * m2d + 2.0 * d2[..., None] * d
    C4 = m4 - 4.0 * (d * m3).sum(-1) + 4.0 * (d * m2d).sum(-1) + 2.0 * d2 * tr - 3.0 * d2 * d2
    return C2, C3, C4


def fields_from_sums(S: np.ndarray, y: np.ndarray, n_ref: float, gamma_dot: float = _GAMMA
                     ) -> np.ndarray:
    """The ten Couette fields (docs/theory.md §1, docs/couette.md) from per-sample cell sums.

    Parameters
    ----------
    S : ndarray, shape (N_cells, N_ACC)
        Cell sums of ``1, w, ww, w^2 w, w^4`` divided by the number of samples.
    y : ndarray, shape (N_cells,)
        Cell centres (the reference velocity is ``gamma_dot y``).
    n_ref : float
        Number density represented by one particle per cell on average: ``rho = S[:, 0] * n_ref``
        (``n_ref = n N_cells / n_particles``).

    Returns
    -------
    ndarray, shape (10, N_cells)
        ``FIELDS`` in order.
    """
    cnt = S[:, 0]
    safe = np.where(cnt > 0, cnt, np.nan)
    m1 = S[:, 1:4] / safe[:, None]
    xx, yy, zz, xy, xz, yz = (S[:, 4 + j] / safe for j in range(6))
    m2 = np.stack([np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1),
                   np.stack([xz, yz, zz], -1)], -2)
    m3 = S[:, 10:13] / safe[:, None]
    m4 = S[:, 13] / safe
    C2, C3, C4 = central_moments(m1, m2, m3, m4)
    rho = cnt * n_ref
    T = np.trace(C2, axis1=-2, axis2=-1) / 3.0
    out = np.empty((len(FIELDS), S.shape[0]))
    out[0] = rho
    out[1] = gamma_dot * y + m1[:, 0]
    out[2] = m1[:, 1]
    out[3] = rho * C2[:, 0, 0]
    out[4] = rho * C2[:, 1, 1]
    out[5] = rho * C2[:, 2, 2]
    out[6] = rho * C2[:, 0, 1]
    out[7] = 0.5 * rho * C3[:, 0]
    out[8] = 0.5 * rho * C3[:, 1]
    out[9] = C4 / (15.0 * T * T) - 1.0
    return out


# ------------------------------------------------------------------------------------
# warm start
# ------------------------------------------------------------------------------------
#: the profile fields an initial profile needs (cell-centre values)
PROFILE_KEYS = ("rho", "u_x", "P_xx", "P_yy", "P_zz", "P_xy")


@dataclass
class InitialProfile:
    """An initial state for :func:`run_couette`: moment profiles on points ``y``.

    Attributes
    ----------
    y : ndarray, shape (M,)
        Increasing positions (cell centres of the moment grid, ``sigma``); values beyond the
        first and last point are held constant up to the walls.
    rho, u_x, P_xx, P_yy, P_zz, P_xy : ndarray, shape (M,)
        Density (only its shape matters: the particles keep the channel's mean ``n``), mean
        velocity and kinetic stress in the units of the DSMC output (``P/rho`` in
        ``(gamma_dot sigma/2)^2``); ``P_xz = P_yz = 0``.
    """

    y: np.ndarray
    rho: np.ndarray
    u_x: np.ndarray
    P_xx: np.ndarray
    P_yy: np.ndarray
    P_zz: np.ndarray
    P_xy: np.ndarray

    @classmethod
    def from_mapping(cls, d) -> "InitialProfile":
        """From a dict (or any mapping) with ``y`` and :data:`PROFILE_KEYS`."""
        missing = [k for k in ("y",) + PROFILE_KEYS if k not in d]
        if missing:
            raise ParameterError(f"initial_profile misses {', '.join(missing)} (needs y and "
                                 f"{', '.join(PROFILE_KEYS)})")
        return cls(**{k: np.asarray(d[k], dtype=float) for k in ("y",) + PROFILE_KEYS})

    @classmethod
    def from_run(cls, run) -> "InitialProfile":
        """The last stored profile of a run (:func:`granhydro.results.load_run` result or
        path), e.g. a steady moment solution."""
        from ..results import load_run

        if not hasattr(run, "data"):
            run = load_run(run)
        last = run.last()
        missing = [k for k in PROFILE_KEYS if k not in last]
        if missing:
            raise ParameterError(f"{run.path}: the run stores no {', '.join(missing)}; a warm "
                                 "start needs " + ", ".join(PROFILE_KEYS))
        return cls(y=np.asarray(run.y, dtype=float),
                   **{k: np.asarray(last[k], dtype=float) for k in PROFILE_KEYS})

    def check(self) -> "InitialProfile":
        """Shapes, finiteness, increasing ``y``, ``rho > 0`` and a positive-definite ``P``."""
        M = self.y.size
        if M < 1 or self.y.ndim != 1:
            raise ParameterError("initial_profile.y must be a 1-D array of positions")
        for k in PROFILE_KEYS:
            a = getattr(self, k)
            if a.shape != (M,):
                raise ParameterError(f"initial_profile.{k} has shape {a.shape}, y has ({M},)")
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"initial_profile.{k} is not finite everywhere")
        if M > 1 and not np.all(np.diff(self.y) > 0):
            raise ParameterError("initial_profile.y must increase strictly")
        if not np.all(self.rho > 0):
            raise ParameterError("initial_profile.rho must be > 0 everywhere")
        Txx, Tyy, Tzz = self.P_xx / self.rho, self.P_yy / self.rho, self.P_zz / self.rho
        Txy = self.P_xy / self.rho
        if not (np.all(Txx > 0) and np.all(Tzz > 0) and np.all(Txx * Tyy - Txy ** 2 > 0)):
            raise ParameterError("initial_profile: P is not positive definite everywhere")
        return self


def _as_profile(p) -> InitialProfile:
    if isinstance(p, InitialProfile):
        return p.check()
    if hasattr(p, "keys"):
        return InitialProfile.from_mapping(p).check()
    raise ParameterError(f"initial_profile must be an InitialProfile or a dict of arrays, got "
                         f"{type(p).__name__}")


def warm_transient(profile: InitialProfile, phi: float, H: float) -> float:
    """Default transient (``1/gamma_dot``) of a warm start: :data:`WARM_TRANSIENT`, but at
    least :data:`WARM_MIN_COLLISION_TIMES` of the longest local collision time of the profile,
    ``gamma_dot/nu`` with the hard-sphere rate ``nu = 4 n sigma^2 sqrt(pi T)`` (``n`` the local
    number density: the profile's ``rho`` scaled to the mean ``6 phi/pi``)."""
    p = profile
    n_mean = units.number_density(phi)
    if p.y.size > 1:
        w = np.interp(np.linspace(-0.5 * H, 0.5 * H, 1025), p.y, p.rho).mean()
    else:
        w = float(p.rho[0])
    n_loc = n_mean * p.rho / w
    T = (p.P_xx + p.P_yy + p.P_zz) / (3.0 * p.rho)
    nu = 4.0 * n_loc * _SIGMA ** 2 * np.sqrt(math.pi * T)
    t_coll = float(np.max(_GAMMA / nu))
    return max(WARM_TRANSIENT, WARM_MIN_COLLISION_TIMES * t_coll)


def sample_profile(profile: InitialProfile, H: float, n_particles: int,
                   rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Particles distributed like a moment profile (the warm start of :func:`run_couette`).

    Positions: density proportional to ``rho(y)`` (linear interpolation between the points,
    constant beyond them), sampled by inverting its cumulative integral on a fine grid at
    stratified uniform numbers ``(i + U_i)/N``.  Velocities: Gaussian with mean ``u_x(y) e_x``
    and covariance ``P(y)/rho(y)`` (interpolated to the particle), ``c = u + L z`` with ``L``
    the Cholesky factor of the 3x3 tensor (``P_xz = P_yz = 0``) and ``z`` standard normal; the
    particle mean of ``L z`` is removed (as for the uniform start: no mean ``c_y``, which the
    Lees–Edwards cell would conserve forever).

    Returns
    -------
    y : ndarray (N,), v : ndarray (N, 3)
    """
    N = int(n_particles)
    M = max(2048, 16 * profile.y.size)
    yg = np.linspace(-0.5 * H, 0.5 * H, M + 1)
    rg = np.interp(yg, profile.y, profile.rho)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (rg[1:] + rg[:-1]) * np.diff(yg))])
    cdf /= cdf[-1]
    u = (np.arange(N) + rng.random(N)) / N
    # exact inverse of the piecewise-quadratic cumulative integral within each fine interval
    j = np.clip(np.searchsorted(cdf, u, side="right") - 1, 0, M - 1)
    h = yg[1] - yg[0]
    a0, a1 = rg[j], rg[j + 1]
    total = 0.5 * (rg[1:] + rg[:-1]).sum() * h
    need = (u - cdf[j]) * total          # area to cover inside interval j
    slope = (a1 - a0) / h
    # root of a0 s + slope s^2/2 = need in the cancellation-free form
    s = 2.0 * need / (a0 + np.sqrt(np.maximum(a0 * a0 + 2.0 * slope * need, 0.0)))
    y = np.clip(yg[j] + np.clip(s, 0.0, h), -0.5 * H, 0.5 * H)
    Txx = np.interp(y, profile.y, profile.P_xx / profile.rho)
    Tyy = np.interp(y, profile.y, profile.P_yy / profile.rho)
    Tzz = np.interp(y, profile.y, profile.P_zz / profile.rho)
    Txy = np.interp(y, profile.y, profile.P_xy / profile.rho)
    l11 = np.sqrt(Txx)
    l21 = Txy / l11
    l22 = np.sqrt(np.maximum(Tyy - l21 * l21, 0.0))
    l33 = np.sqrt(Tzz)
    z = rng.standard_normal((N, 3))
    noise = np.stack([l11 * z[:, 0], l21 * z[:, 0] + l22 * z[:, 1], l33 * z[:, 2]], axis=1)
    noise -= noise.mean(axis=0)
    v = noise
    v[:, 0] += np.interp(y, profile.y, profile.u_x)
    return y, v


# ------------------------------------------------------------------------------------
# driver
# ------------------------------------------------------------------------------------
@dataclass
class CouetteDSMCResult:
    """Time-averaged DSMC profiles of plane Couette flow (docs/couette.md).

    Attributes
    ----------
    params : dict
        Inputs (times in ``1/gamma_dot``).
    y : ndarray, shape (N,)
        Cell centres (``sigma``).
    fields, errors : dict of ndarray (N,)
        ``FIELDS`` (reduced units; ``P/rho`` is in ``(gamma_dot sigma/2)^2``) and their block
        jackknife standard errors; also ``T_star`` (``tr P/(3 rho)``).  The ``P_ab`` are the
        kinetic stresses.  With ``enskog`` (shift or ESMC) also ``ENSKOG_FIELDS``: the collisional
        (virial) stress ``Pc_ab`` and the total ``Ptot_ab = P_ab + Pc_ab`` (docs/enskog.md
        §8); without it these keys are absent.
    blocks : ndarray, shape (n_blocks, 10, N)
        The block averages (in time order).
    block_t : ndarray, shape (n_blocks,)
        Centre time of each block (``1/gamma_dot``).
    wall : dict
        Per wall (``"lower"``, ``"upper"``): ``hits``, ``shear_stress`` (``P_xy`` at the wall
        from the x-momentum the wall gives the gas, ``P_xy = +/- F_x/A``) and ``_err``,
        ``normal_stress`` (``P_yy`` from the y-momentum), ``heat_to_gas`` (energy per area
        and time the wall gives the gas), ``emitted``, ``emitted_mean_slip`` (mean
        ``c_x - u_w`` of diffusely emitted particles) and ``_err``, ``emitted_Tx``
        (``<(c_x - u_w)^2>``), ``emitted_cy2`` (``<c_y^2>``; ``2 T_w`` for the flux-weighted
        half-range Maxwellian), ``x_momentum_exchanged`` (exact sum; 0 for specular walls).
    steady : bool
        No significant trend of the channel temperature in the averaging window (same
        criterion as uniform shear: not (|t| >= 5 and fitted change > 1 %)).
    diagnostics : dict
        ``drift_t``, ``drift_change``, ``n_blocks``, ``tau_int`` (``1/gamma_dot``),
        ``n_collisions``, ``collisions_per_second``, ``acceptance``, ``wall_time``,
        ``particles_outside`` (always 0), ``n_particles_final``, ``mean_T_star``, its
        error, ``mass_per_area`` (``sum rho dy``, exactly ``n H``), ``mean_velocity_initial``
        and ``_final`` (particle-mean velocity at start and end: x-momentum is conserved
        exactly for St = inf between specular walls).
    t, T_series : ndarray
        Sampled history (transient included): time and channel mean of ``|c - gamma_dot y_cell|^2/3``.
    blocks_collisional : ndarray, shape (n_blocks, 6, N)
        Block averages of ``Pc_ab`` (``COLL_COMPONENTS``; empty without ``enskog``).
    profile_u : ndarray, shape (N,)
        The running-average cell-mean ``u_x`` profile used by the shift at the end of the run
        (empty without ``enskog``).
    """

    params: dict[str, Any]
    y: np.ndarray
    fields: dict[str, np.ndarray]
    errors: dict[str, np.ndarray]
    blocks: np.ndarray
    block_t: np.ndarray
    wall: dict[str, dict[str, float]]
    steady: bool
    diagnostics: dict[str, Any] = field(default_factory=dict)
    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    T_series: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    blocks_collisional: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 0)),
                                           repr=False)
    profile_u: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)


def _progress(total: int, enabled: bool, desc: str):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="step")


class CouetteDSMCRun:
    """A Couette DSMC run that advances in steps: the state behind :func:`run_couette`.

    ``CouetteDSMCRun(...)`` takes the arguments of :func:`run_couette`, validates them, sets
    up the particles and runs the transient.  :meth:`advance_to` then appends sub-blocks of
    averaging, :meth:`errors` gives the target errors of the current state
    (:func:`centre_errors`), :meth:`record_chunk` appends them to the chunk history, and
    :meth:`result` is the :class:`CouetteDSMCResult` of the averaging so far (the run can go
    on).  :func:`run_couette` is ``advance_to(n_first)``, then with ``target_error`` chunks
    until the target, and ``result()``; :func:`run_replicas` advances ``k`` of them in lock
    step in worker processes.

    Attributes
    ----------
    n_first : int
        Averaging steps of the first chunk (``t_average`` rounded up to whole sub-blocks).
    n_cap : int or None
        Cap of the averaging steps (``t_average_max``; only with ``target_error``).
    n_av : int
        Averaging steps done so far.
    chunks : list of dict
        The chunks recorded by :meth:`record_chunk` (``t_average``, ``standard_error``,
        ``n_blocks``, ``errors``, ``worst``).
    """

    def __init__(self, e: float, St: float, phi: float, H: float, n_cells: int, *,
                 walls: str = "specular", chi: float = 1.0, T_w_star: float = 1.0,
                 wall_speed: float | None = None, initial_slope: float | None = None,
                 T0_star: float = 100.0, n_particles: int = 20000, dt: float = 0.02,
                 t_transient: float | None = None, t_average: float = 1000.0, seed: int = 0,
                 enskog: bool | str = False, enskog_u_time: float = 20.0,
                 esmc_cell: float = 0.25, esmc_walls: str = "exclude",
                 g0: float | str = 1.0, on_unsteady: str = "raise", progress: bool = False,
                 initial_profile: InitialProfile | dict | None = None,
                 target_error: float | None = None, t_average_max: float | None = None,
                 min_blocks: int = MIN_BLOCKS, target_on: tuple[str, ...] = ("T_star",)
                 ) -> None:
        """Validate the arguments (those of :func:`run_couette`), set up and run the transient."""
        e = check_range("e", e, 0.0, 1.0, hi_open=False)
        St = check_range("St", St, 0.0, None)
        phi = check_range("phi", phi, 0.0, 0.5)
        H = check_range("H", H, 0.0, None)
        if walls not in _BC_CODES:
            raise ParameterError(f"walls must be one of {tuple(_BC_CODES)}, got {walls!r}")
        chi = check_range("chi", chi, 0.0, 1.0, hi_open=False)
        T_w_star = check_range("T_w_star", T_w_star, 0.0, None)
        T0_star = check_range("T0_star", T0_star, 0.0, None)
        dt = check_range("dt", dt, 0.0, None)
        if initial_profile is not None:
            initial_profile = _as_profile(initial_profile)
        if t_transient is None:
            t_transient = (UNIFORM_TRANSIENT if initial_profile is None else
                           warm_transient(initial_profile, phi, H))
        t_transient = check_range("t_transient", t_transient, 0.0, None, lo_open=False)
        t_average = check_range("t_average", t_average, 0.0, None)
        if isinstance(n_cells, bool) or int(n_cells) != n_cells or n_cells < 1:
            raise ParameterError(f"n_cells = {n_cells!r} must be an integer >= 1")
        n_cells = int(n_cells)
        if isinstance(n_particles, bool) or int(n_particles) != n_particles or \
                n_particles < MIN_PARTICLES:
            raise ParameterError(f"n_particles = {n_particles!r} must be an integer >= "
                                 f"{MIN_PARTICLES}")
        N = int(n_particles)
        if t_average < 20 * dt:
            raise ParameterError(f"t_average = {t_average:g} must be at least 20 dt = {20 * dt:g}")
        if target_error is not None:
            target_error = check_range("target_error", target_error, 0.0, 1.0)
            t_average_max = (T_AVERAGE_MAX_FACTOR * t_average if t_average_max is None else
                             check_range("t_average_max", t_average_max, t_average, None,
                                         lo_open=False))
            if isinstance(min_blocks, bool) or int(min_blocks) != min_blocks or min_blocks < 2:
                raise ParameterError(f"min_blocks = {min_blocks!r} must be an integer >= 2")
            min_blocks = int(min_blocks)
        elif t_average_max is not None:
            raise ParameterError("t_average_max caps the incremental averaging: it needs "
                                 "target_error")
        if isinstance(target_on, str):
            target_on = (target_on,)
        target_on = tuple(target_on)
        if not target_on or any(q not in TARGET_QUANTITIES for q in target_on):
            raise ParameterError(f"target_on must be a non-empty selection of {TARGET_QUANTITIES}, "
                                 f"got {target_on!r}")
        if "slip" in target_on and walls == "periodic":
            raise ParameterError("target_on = 'slip' needs walls (not the periodic Lees-Edwards "
                                 "cell)")
        if on_unsteady not in ("raise", "return"):
            raise ParameterError(f"on_unsteady must be 'raise' or 'return', got {on_unsteady!r}")
        if isinstance(enskog, (bool, np.bool_)):
            enskog = bool(enskog)
            mode = int(enskog)
        elif isinstance(enskog, str) and enskog in ENSKOG_MODES:
            mode = ENSKOG_MODES[enskog]
            enskog = True if enskog == "shift" else enskog
        else:
            raise ParameterError(f"enskog must be one of False, True, 'shift' (= True) or 'esmc', "
                                 f"got {enskog!r}")
        esmc_cell = check_range("esmc_cell", esmc_cell, 0.0, 1.0, hi_open=False)
        if esmc_walls not in ("exclude", "mirror"):
            raise ParameterError(f"esmc_walls must be 'exclude' or 'mirror', got {esmc_walls!r}")
        if esmc_walls == "mirror" and (mode != 2 or walls != "specular"):
            raise ParameterError("esmc_walls = 'mirror' needs enskog = 'esmc' and specular walls, "
                                 f"got enskog = {enskog!r}, walls = {walls!r}")
        local_g0 = isinstance(g0, str)
        if local_g0:
            if g0 != "local":
                raise ParameterError(f"g0 must be a number in (0, inf) or 'local', got {g0!r}")
        else:
            if isinstance(g0, (bool, np.bool_)):
                raise ParameterError(f"g0 must be a number in (0, inf) or 'local', got {g0!r}")
            g0 = check_range("g0", g0, 0.0, math.inf)
        if (local_g0 or g0 != 1.0) and mode != 2:
            raise ParameterError(f"g0 = {g0!r} needs enskog = 'esmc' (the Boltzmann DSMC and the "
                                 f"Enskog shift are dilute, g0 = 1); got enskog = {enskog!r}")
        enskog_u_time = check_range("enskog_u_time", enskog_u_time, 0.0, None)
        if (mode == 1 or local_g0) and enskog_u_time < dt:
            raise ParameterError(f"enskog_u_time = {enskog_u_time:g} must be at least dt = {dt:g}")

        uw = 0.5 * _GAMMA * H if wall_speed is None else float(wall_speed)
        slope = _GAMMA if initial_slope is None else float(initial_slope)
        inv_tau = 0.0 if math.isinf(St) else _GAMMA / St
        kind = _BC_CODES[walls]
        u2 = units.shear_unit(_GAMMA)
        Tw = T_w_star * u2
        n = units.number_density(phi)
        dy = H / n_cells
        yc = -0.5 * H + (np.arange(n_cells) + 0.5) * dy
        pair_factor = n * n_cells / N     # F_N / V_cell
        n_ref = n * n_cells / N           # density of one particle per cell

        rng = np.random.default_rng(seed)
        if initial_profile is None:
            # stratified uniform positions (mean y ~ H N^-3/2) and a zero-mean Maxwellian
            # about u = slope * y: an initial mean c_y would be conserved forever in the
            # Lees–Edwards cell and wind the particles through the shifted boundary
            # (spurious x-momentum)
            y = -0.5 * H + H * (np.arange(N) + rng.random(N)) / N
            v = rng.standard_normal((N, 3)) * math.sqrt(T0_star * u2)
            v -= v.mean(axis=0)
            v[:, 0] += slope * y
            u_start = slope * yc
        else:
            y, v = sample_profile(initial_profile, H, N, rng)
            u_start = np.interp(yc, initial_profile.y, initial_profile.u_x)
        self._p0 = v.sum(axis=0) / N
        h = dt / _GAMMA
        n_tr = int(round(t_transient / dt))
        n_av = int(round(t_average / dt))
        n_sub = min(_MAX_SUB, n_av)
        L = -(-n_av // n_sub)          # steps per sub-block (n_av rounded up to n_sub * L)
        self.n_first = n_sub * L
        self.n_cap = (int(math.ceil(t_average_max / dt - 1e-9)) if target_error is not None
                      else None)
        self._series = np.empty((n_tr + self.n_first, 3))
        self._counts = np.zeros(4, dtype=np.int64)
        self._args = (h, H, n_cells, _GAMMA, inv_tau, pair_factor, e, kind, -uw, uw, Tw, chi,
                      rng)
        # Enskog shift: running average of the cell-mean c_x (start: the initial profile)
        prof_A = np.zeros((n_cells, 2))
        prof_A[:, 0] = N / n_cells
        prof_A[:, 1] = prof_A[:, 0] * u_start
        self._prof_U = u_start.copy()
        lam = min(1.0, dt / enskog_u_time)
        # the kernel's collisional-stress accumulator of the transient (and of every step
        # without enskog)
        self._pc_tr = np.zeros((1, N_COLL))
        self._ens = (mode, _SIGMA, lam, prof_A, self._prof_U)
        n_fine = int(math.ceil(H / (esmc_cell * _SIGMA) - 1e-9)) if mode == 2 else 1
        mirror = esmc_walls == "mirror"
        # ESMC pair correlation: a constant factor, or the local one from running-average
        # counts of the collision cells (started from the initial positions)
        esmc_dens = None
        if local_g0:
            esmc_dens = np.bincount(np.clip(((y + 0.5 * H) / (H / n_fine)).astype(np.int64),
                                            0, n_fine - 1), minlength=n_fine).astype(float)
        self._esmc_dens = esmc_dens
        self._tail = (n_fine, None, mirror, 1.0 if local_g0 else g0, esmc_dens)
        # the settings result() reports
        self._s = dict(e=e, St=St, phi=phi, H=H, n_cells=n_cells, walls=walls, chi=chi,
                       T_w_star=T_w_star, uw=uw, slope=slope, T0_star=T0_star, N=N, dt=dt,
                       t_transient=t_transient, t_average=t_average, seed=seed, enskog=enskog,
                       mode=mode, enskog_u_time=enskog_u_time, esmc_cell=esmc_cell,
                       esmc_walls=esmc_walls, mirror=mirror, g0=g0, local_g0=local_g0,
                       on_unsteady=on_unsteady, initial_profile=initial_profile,
                       target_error=target_error, t_average_max=t_average_max,
                       min_blocks=min_blocks, target_on=target_on, n=n, dy=dy, u2=u2,
                       n_ref=n_ref, h=h)
        self._y, self._v, self._yc = y, v, yc
        self.dt, self.target_error, self.min_blocks = dt, target_error, min_blocks
        self.target_on = target_on
        self._n_tr, self._L = n_tr, L
        self._subs: list[np.ndarray] = []
        self._walls: list[np.ndarray] = []
        self._pcs: list[np.ndarray] = []
        self._wall_acc = np.zeros((2, N_WALL))
        self.chunks: list[dict] = []
        self._tau_last = math.nan
        self._bar = _progress(n_tr + self.n_first, progress,
                              f"DSMC Couette e={e:g} St={St:g} {walls}")
        self._t0 = time.perf_counter()
        done = 0
        dummy = np.zeros((n_cells, N_ACC))
        wall_tr = np.zeros((2, N_WALL))   # transient wall counters (not reported)
        while done < n_tr:
            m = min(2000, n_tr - done)
            run_steps(y, v, m, *self._args, wall_tr, dummy, False,
                      self._series[done:done + m], self._counts, *self._ens, self._pc_tr,
                      *self._tail)
            done += m
            if self._bar is not None:
                self._bar.update(m)
        self._done = done
        self._counts_tr = self._counts.copy()

    @property
    def n_av(self) -> int:
        """Averaging steps done so far."""
        return self._done - self._n_tr

    def advance_to(self, n_steps: int) -> None:
        """Average until at least ``n_steps`` averaging steps are done, in whole sub-blocks.

        Sub-blocks keep their length ``L``; before a sub-block is added to ``2 _MAX_SUB``
        of them, pairs are merged (``L`` doubles), so the blocking of any schedule is that
        of a single run of the final length.  Runs of equal ``t_average`` and ``dt`` driven
        to the same ``n_steps`` therefore end at the same averaging time.
        """
        enskog = bool(self._s["enskog"])
        n_cells = self._s["n_cells"]
        n_tr = self._n_tr
        while self._done - n_tr < n_steps:
            if len(self._subs) >= 2 * _MAX_SUB:       # merge pairs: L doubles
                self._subs = [a + b for a, b in zip(self._subs[::2], self._subs[1::2])]
                self._walls = [a + b for a, b in zip(self._walls[::2], self._walls[1::2])]
                if enskog:
                    self._pcs = [a + b for a, b in zip(self._pcs[::2], self._pcs[1::2])]
                self._L *= 2
            L, done = self._L, self._done
            if self._series.shape[0] < done + L:
                self._series = np.concatenate([self._series, np.empty(
                    (max(L, n_steps + n_tr - done, self._series.shape[0] // 2), 3))])
            sb = np.zeros((n_cells, N_ACC))
            wa = np.zeros((2, N_WALL))
            pb = np.zeros((n_cells, N_COLL)) if enskog else self._pc_tr
            run_steps(self._y, self._v, L, *self._args, wa, sb, True,
                      self._series[done:done + L], self._counts, *self._ens, pb, *self._tail)
            self._subs.append(sb)
            self._walls.append(wa)
            if enskog:
                self._pcs.append(pb)
            self._wall_acc += wa
            self._done = done + L
            if self._bar is not None:
                self._bar.update(L)

    def errors(self) -> tuple[dict[str, float], int, float]:
        """:func:`centre_errors` of ``target_on`` for the averaging so far (errors, blocks,
        autocorrelation time in steps)."""
        if not self._subs:
            raise ParameterError("no averaging yet: call advance_to first")
        return centre_errors(np.array(self._subs), self._L,
                             self._series[self._n_tr:self._done], self._yc, self._s["n_ref"],
                             self.target_on, self._s["uw"])

    def record_chunk(self) -> dict:
        """Evaluate :meth:`errors` and append the chunk (``t_average``, ``standard_error``
        and ``worst``: the largest error and its quantity, ``n_blocks``, ``errors``) to
        :attr:`chunks`; returns it."""
        errs, nb, tau = self.errors()
        worst = max(errs, key=errs.get)
        ch = dict(t_average=self.n_av * self.dt, standard_error=errs[worst], n_blocks=nb,
                  errors=errs, worst=worst)
        self.chunks.append(ch)
        self._tau_last = tau
        return ch

    def chunk_met(self, chunk: dict) -> bool:
        """Whether ``chunk`` meets ``target_error`` with ``min_blocks`` blocks."""
        return bool(chunk["standard_error"] <= self.target_error
                    and chunk["n_blocks"] >= self.min_blocks)

    def next_goal(self, chunk: dict) -> int:
        """Averaging steps of the next chunk after the last recorded ``chunk``: the
        ``t^-1/2`` law (:func:`_next_goal`), at most :attr:`n_cap`."""
        return _next_goal(self.n_av, self.dt, chunk["standard_error"], self.target_error,
                          self._tau_last * self.dt, self.min_blocks, self.n_cap)

    def close(self) -> None:
        """Close the progress bar (the run may still be advanced and evaluated)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def result(self) -> CouetteDSMCResult:
        """The statistics of the averaging so far (the run is not ended: it may be advanced
        further and evaluated again).

        With ``target_error`` the chunk history is ``diagnostics["chunks"]`` and
        ``diagnostics["target_met"]`` says whether its last chunk met the target.

        Raises
        ------
        NoSteadyStateError
            The channel temperature trends in the averaging window and
            ``on_unsteady="raise"``.
        """
        if not self._subs:
            raise ParameterError("no averaging yet: call advance_to first")
        wall_time = time.perf_counter() - self._t0
        s = self._s
        n_cells, dt, h, n_ref, u2, n = s["n_cells"], self.dt, s["h"], s["n_ref"], s["u2"], s["n"]
        enskog, mode, N, L, n_tr = s["enskog"], s["mode"], s["N"], self._L, self._n_tr
        yc, counts = self._yc, self._counts
        sub, wall_sub = np.array(self._subs), np.array(self._walls)
        pc_sub = np.array(self._pcs) if enskog else None
        n_sub = sub.shape[0]
        n_av = self.n_av
        if n_sub * L != n_av:
            raise AssertionError("sub-block bookkeeping")   # pragma: no cover
        series = self._series[:self._done]
        av = series[n_tr:]
        tau = max(integrated_autocorrelation_time(av[:, 0]),
                  integrated_autocorrelation_time(av[:, 1]))
        nb = choose_n_blocks(n_sub, tau / L)
        X = sub.reshape(n_sub, -1) / L            # per-sample sums, sub-block means
        if enskog:
            # virial sums per step / step length -> collisional stress F_N/V sum(...)/t
            X = np.concatenate([X, pc_sub.reshape(n_sub, -1) * (n_ref / (L * h))], axis=1)
        bm = block_means(X, nb)
        nf = len(FIELDS)
        n_s = n_cells * N_ACC
        i_wT = nf * n_cells + n_cells

        def obs(mean: np.ndarray) -> np.ndarray:
            S = mean[:n_s].reshape(n_cells, N_ACC)
            F = fields_from_sums(S, yc, n_ref)
            T = (F[3] + F[4] + F[5]) / (3.0 * F[0])
            wT = (S[:, 0] * T).sum() / S[:, 0].sum()   # mass-weighted channel temperature
            if not enskog:
                return np.concatenate([F.ravel(), T, [wT]])
            Pc = mean[n_s:].reshape(n_cells, N_COLL).T            # (6, n_cells)
            tot = F[[3, 4, 5, 6]] + Pc[[0, 1, 2, 3]]
            return np.concatenate([F.ravel(), T, [wT], Pc.ravel(), tot.ravel()])

        val, err = jackknife(bm, obs)
        F = val[: nf * n_cells].reshape(nf, n_cells)
        Fe = err[: nf * n_cells].reshape(nf, n_cells)
        Tv = val[nf * n_cells: nf * n_cells + n_cells]
        Te = err[nf * n_cells: nf * n_cells + n_cells]
        blocks = np.array([obs(b)[: nf * n_cells].reshape(nf, n_cells) for b in bm])
        per = n_sub // nb
        # centre time of each block (block_means drops the remainder at the start)
        block_t = (n_tr + (n_sub - per * nb) * L + (np.arange(nb) + 0.5) * per * L) * dt
        z, change = trend_t(av[:, 0], max(4, min(10, nb)), return_change=True)
        steady = not (abs(z) >= 5.0 and abs(change) > 0.01)
        if steady and nb < 8:
            warnings.warn(f"DSMC Couette: only {nb} blocks of >= 5 autocorrelation times "
                          f"({tau * dt:.3g}/gamma_dot) in t_average = {s['t_average']:g}; "
                          "errors are unreliable, increase t_average", RuntimeWarning,
                          stacklevel=3)

        # ---- walls --------------------------------------------------------------------
        H = s["H"]
        t_int = n_av * h                          # internal averaging time
        flux = n * H / N / t_int                  # (F_N / A) / t
        wb = block_means(wall_sub.reshape(n_sub, -1), nb).reshape(nb, 2, N_WALL) * (n_sub / t_int)
        wall: dict[str, dict[str, float]] = {}
        for side, name, sgn in ((0, "lower", 1.0), (1, "upper", -1.0)):
            a = self._wall_acc[side]
            # rate per area and its block error (momentum given to the gas)
            rate_b = wb[:, side, :] * (n * H / N)

            def _m(j):
                return float(rate_b[:, j].mean()), float(rate_b[:, j].std(ddof=1) / math.sqrt(nb))
            fx, fx_e = _m(1)
            fy, fy_e = _m(2)
            q, q_e = _m(3)
            ne = a[4]
            wall[name] = dict(
                hits=float(a[0]), x_momentum_exchanged=float(a[1]),
                shear_stress=sgn * fx, shear_stress_err=fx_e,
                normal_stress=sgn * fy, normal_stress_err=fy_e,
                heat_to_gas=q, heat_to_gas_err=q_e, emitted=float(ne),
                emitted_mean_slip=float(a[5] / ne) if ne else math.nan,
                emitted_mean_slip_err=float(math.sqrt(max(a[6] / ne - (a[5] / ne) ** 2, 0.0)
                                                      / ne)) if ne else math.nan,
                emitted_Tx=float(a[6] / ne) if ne else math.nan,
                emitted_cy2=float(a[7] / ne) if ne else math.nan,
                hit_rate=float(a[0]) * flux)
        nc_av = int(counts[0] - self._counts_tr[0])
        mass = float((F[0] * s["dy"]).sum())
        params = dict(e=s["e"], St=s["St"], phi=s["phi"], H=H, N=n_cells, walls=s["walls"],
                      chi=s["chi"], T_w_star=s["T_w_star"], wall_speed=s["uw"],
                      initial_slope=s["slope"], T0_star=s["T0_star"], n_particles=N, dt=dt,
                      t_transient=s["t_transient"], t_average=n_av * dt, seed=s["seed"],
                      enskog=enskog)
        if s["initial_profile"] is not None:
            params["start"] = "profile"
        if self.target_error is not None:
            params["target_error"] = self.target_error
            if self.target_on != ("T_star",):
                params["target_on"] = list(self.target_on)
            params["t_average_max"] = s["t_average_max"]
        local_g0, g0 = s["local_g0"], s["g0"]
        if mode == 1:
            params["enskog_u_time"] = s["enskog_u_time"]
        if mode == 2:
            params["esmc_cell"] = s["esmc_cell"]
            if s["mirror"]:
                params["esmc_walls"] = s["esmc_walls"]
            if local_g0 or g0 != 1.0:
                params["g0"] = g0
            if local_g0:
                params["enskog_u_time"] = s["enskog_u_time"]
        v = self._v
        diag = dict(drift_t=float(z), drift_change=float(change), n_blocks=int(nb),
                    tau_int=float(tau * dt), n_collisions=int(counts[0]),
                    collisions_per_second=float(counts[0]) / max(wall_time, 1e-12),
                    collision_rate_per_particle=2.0 * nc_av / (N * n_av * dt),
                    acceptance=float(counts[0]) / max(1, int(counts[1])), wall_time=wall_time,
                    particles_outside=int(counts[2]), n_particles_final=int(self._y.size),
                    mean_T_star=float(val[i_wT] / u2), mean_T_star_err=float(err[i_wT] / u2),
                    mass_per_area=mass, mass_per_area_exact=n * H,
                    mean_velocity_initial=self._p0.tolist(),
                    mean_velocity_final=(v.sum(axis=0) / N).tolist())
        if mode == 2:
            n_fine = self._tail[0]
            diag["esmc_cells"] = n_fine
            diag["esmc_bound_violations"] = int(counts[3])
            if local_g0:
                # the local g0 of the collision cells now (running averages), and its
                # sampling-cell profile: the overlap-weighted mean of the collision cells
                gl = np.array([g0_carnahan_starling(min(x, PHI_LOCAL_MAX)) for x in
                               (math.pi / 6.0) * (n * n_fine / N) * self._esmc_dens])
                diag["esmc_g0_min"] = float(gl.min())
                diag["esmc_g0_max"] = float(gl.max())
                ef = np.linspace(-0.5 * H, 0.5 * H, n_fine + 1)
                ec = np.linspace(-0.5 * H, 0.5 * H, n_cells + 1)
                ov = np.clip(np.minimum(ec[1:, None], ef[None, 1:])
                             - np.maximum(ec[:-1, None], ef[None, :-1]), 0.0, None)
                diag["esmc_g0_profile"] = (ov @ gl / ov.sum(axis=1)).tolist()
        if self.target_error is not None:
            diag["chunks"] = [dict(c) for c in self.chunks]
            diag["target_met"] = bool(self.chunks) and self.chunk_met(self.chunks[-1])
        fields_d = {k: F[i] for i, k in enumerate(FIELDS)}
        errors_d = {k: Fe[i] for i, k in enumerate(FIELDS)}
        fields_d["T_star"] = Tv / u2
        errors_d["T_star"] = Te / u2
        extra = {}
        if enskog:
            off = i_wT + 1
            for j, name in enumerate(ENSKOG_FIELDS):
                fields_d[name] = val[off + j * n_cells: off + (j + 1) * n_cells]
                errors_d[name] = err[off + j * n_cells: off + (j + 1) * n_cells]
            extra = dict(blocks_collisional=np.array(
                [obs(b)[off: off + N_COLL * n_cells].reshape(N_COLL, n_cells) for b in bm]),
                profile_u=self._prof_U.copy() if mode == 1 else np.zeros(0))
        res = CouetteDSMCResult(params=params, y=yc.copy(), fields=fields_d, errors=errors_d,
                                blocks=blocks, block_t=block_t, wall=wall, steady=steady,
                                diagnostics=diag, t=np.arange(1, n_tr + n_av + 1) * dt,
                                T_series=series[:, 0] / u2, **extra)
        if not steady and s["on_unsteady"] == "raise":
            raise NoSteadyStateError(
                f"DSMC Couette e={s['e']:g}, St={s['St']:g}, phi={s['phi']:g}, "
                f"walls={s['walls']}: the channel temperature still trends in the averaging "
                f"window (t-statistic {z:+.1f}, change {100 * change:+.1f} %); increase "
                "dsmc.t_transient")
        return res


def _next_goal(n_av: int, dt: float, err: float, target: float, tau_t: float,
               min_blocks: int, n_cap: int) -> int:
    """Averaging steps of the next chunk: :func:`granhydro.dsmc.statistics.time_for_error`
    from the error ``err`` after ``n_av`` steps (``tau_t``: autocorrelation time in
    ``1/gamma_dot``), in steps, at most ``n_cap``."""
    t_next = time_for_error(n_av * dt, err, target, tau_t, min_blocks=min_blocks)
    return min(int(math.ceil(t_next / dt)), n_cap)


def run_couette(e: float, St: float, phi: float, H: float, n_cells: int, *,
                walls: str = "specular", chi: float = 1.0, T_w_star: float = 1.0,
                wall_speed: float | None = None, initial_slope: float | None = None,
                T0_star: float = 100.0, n_particles: int = 20000, dt: float = 0.02,
                t_transient: float | None = None, t_average: float = 1000.0, seed: int = 0,
                enskog: bool | str = False, enskog_u_time: float = 20.0,
                esmc_cell: float = 0.25, esmc_walls: str = "exclude",
                g0: float | str = 1.0, on_unsteady: str = "raise", progress: bool = False,
                initial_profile: InitialProfile | dict | None = None,
                target_error: float | None = None, t_average_max: float | None = None,
                min_blocks: int = MIN_BLOCKS, target_on: tuple[str, ...] = ("T_star",)
                ) -> CouetteDSMCResult:
    """DSMC of plane Couette flow (or Lees–Edwards uniform shear) of docs/theory.md §1, docs/couette.md.

    A :class:`CouetteDSMCRun` with these arguments, advanced through its first chunk (and,
    with ``target_error``, the further chunks until the target or the cap), then its
    :meth:`CouetteDSMCRun.result`.

    Parameters
    ----------
    e : float
        Restitution coefficient in (0, 1].
    St : float
        Stokes number ``gamma_dot tau_v`` > 0 (``math.inf``: no drag).
    phi : float
        Mean volume fraction in (0, 0.5): mean ``n = 6 phi/pi``.
    H : float
        Width in ``sigma``.
    n_cells : int
        Collision / sampling cells (>= 1).
    walls : {"specular", "maxwell", "periodic"}
        Wall model (``periodic``: Lees–Edwards shift ``gamma_dot H``).
    chi, T_w_star : float
        Maxwell accommodation in (0, 1] and wall temperature in ``(gamma_dot sigma/2)^2``.
    wall_speed : float, optional
        Speed of the upper wall (the lower one moves with minus it); default
        ``U/2 = gamma_dot H/2 = H``.  ``0`` gives resting walls (tests).
    initial_slope : float, optional
        Initial mean velocity ``u_x = initial_slope * y``; default ``gamma_dot``.
    T0_star : float
        Initial Maxwellian temperature (uniform start; unused with ``initial_profile``).
    n_particles : int
        Simulated particles (>= 100).
    dt, t_transient, t_average : float
        Step, discarded transient and averaging time in ``1/gamma_dot``.  ``t_transient``
        defaults to :data:`UNIFORM_TRANSIENT` (uniform start) or :func:`warm_transient`
        (``initial_profile`` given).
    seed : int
        Seed of the PCG64 generator driving the run (reproducible).
    enskog : {False, True, "shift", "esmc"}
        ``True`` or ``"shift"``: dilute-Enskog collisions with the mean-velocity shift
        (docs/enskog.md §8.1): the partner
        of particle ``i`` stands for a particle at ``y_i + sigma k``, its velocity is taken
        about the mean there, ``g = c_i - c_j - [u(y_i + sigma k_y) - u(y_j)] e_x`` (``u``: the
        running-average cell-mean profile, interpolated linearly), and the collisional
        (virial) stress is accumulated per cell; the momentum exchange stays local, so the
        collisional transfer in space is not modelled.  ``sigma = 1`` (the unit; ``n = 6 phi/pi``,
        ``g0 = 1``).  ``"esmc"``: the Enskog simulation Monte Carlo of Montanero & Santos
        (docs/enskog.md §8.3, :func:`granhydro.dsmc.couette_kernels.collide_esmc`): the
        partner is drawn from the collision cell (width ``esmc_cell``) containing
        ``y_i + sigma k_y``, with the actual velocities, none beyond a wall, so momentum and
        energy are exchanged across ``sigma`` (collisional transfer) and the partner sees the
        density and temperature there, with the pair correlation at contact ``g0``.  Both
        Enskog modes add the collisional
        stress ``Pc_ab`` and ``Ptot_ab`` (``ENSKOG_FIELDS``).  ``False`` (default) is the
        Boltzmann DSMC, bit-for-bit unchanged.
    enskog_u_time : float
        Relaxation time (``1/gamma_dot``) of the running average of the cell-mean velocity
        profile used by the shift, and of the collision cells' densities with ``g0 = "local"``
        (> 0, at least ``dt``).
    esmc_cell : float
        Width of the ESMC collision cells in ``sigma``, in (0, 1] (``enskog = "esmc"``; the
        cells are ``ceil(H/esmc_cell)`` equal slabs, independent of the ``n_cells`` sampling
        cells).
    esmc_walls : {"exclude", "mirror"}
        ESMC at the walls: ``"exclude"`` (default) no partner beyond a wall (the excluded volume);
        ``"mirror"`` (diagnostic, specular walls only) the mirror image of the gas beyond the
        wall is the partner, so the walls add no excluded volume (docs/enskog.md §8.3).
    g0 : float or "local"
        Pair correlation at contact of the ESMC (``enskog = "esmc"``; the other modes are
        dilute and accept only 1).  A number in (0, inf): a constant factor of the collision
        rate (1, the default: the dilute ESMC, bit for bit; ``g0_carnahan_starling(phi)``: the
        constant of the moment solvers' Enskog terms).  ``"local"``: standard Enskog theory,
        Carnahan–Starling ``(1 - phi_l/2)/(1 - phi_l)^3`` at the local volume fraction
        ``phi_l`` of the collision cell that contains the midpoint ``y_i + sigma k_y/2`` of the
        two centres, from the cells' running-average number densities (relaxation time
        ``enskog_u_time``; :func:`granhydro.dsmc.couette_kernels.local_g0`; docs/enskog.md §8.3).
    on_unsteady : {"raise", "return"}
        What to do if the averaging window shows a trend.
    progress : bool
        tqdm progress bar.
    initial_profile : InitialProfile or dict, optional
        Warm start from moment profiles (e.g. a steady moment solution,
        :meth:`InitialProfile.from_run`): particles sampled by :func:`sample_profile`
        instead of the uniform Maxwellian at ``T0_star`` about ``u_x = initial_slope y``.
        ``None`` (default): the uniform start, bit-for-bit unchanged.
    target_error : float, optional
        Incremental averaging: a relative standard error of the centre T* in (0, 1).  The
        first chunk averages ``t_average``; after each chunk :func:`centre_T_error` (block
        jackknife, blocks of >= 5 autocorrelation times) is evaluated, and the run stops once
        it is <= ``target_error`` with at least :data:`MIN_BLOCKS` blocks.  Otherwise the next
        chunk runs to the total time the ``t^-1/2`` law predicts
        (:func:`granhydro.dsmc.statistics.time_for_error`, 10 % margin, at least 8 blocks'
        worth, at most double the time so far), at most ``t_average_max``; when the cap is reached first a ``RuntimeWarning`` says so and
        ``diagnostics["target_met"]`` is false.  The sub-blocks keep their length ``L``; at
        400 of them pairs are merged (``L`` doubles), so the blocking stays that of a single
        run.  ``None`` (default): one fixed average of ``t_average``, bit-for-bit unchanged.
    t_average_max : float, optional
        Cap of the averaging time with ``target_error`` (>= ``t_average``; rounded up to a
        whole sub-block); default :data:`T_AVERAGE_MAX_FACTOR` ``* t_average``.
    min_blocks : int
        Blocks the ``target_error`` stop needs (default :data:`MIN_BLOCKS`; :func:`run_replicas`
        asks each of ``k`` replicas for ``ceil(MIN_BLOCKS/k)``, at least 2).
    target_on : tuple of str
        The quantities whose relative standard errors must all meet ``target_error``
        (:data:`TARGET_QUANTITIES`, :func:`centre_errors`): default the centre T* alone;
        ``model.level = "auto"`` asks for all four it compares.  Each chunk's errors are in
        ``diagnostics["chunks"][i]["errors"]``.

    Returns
    -------
    CouetteDSMCResult

    Raises
    ------
    ParameterError
        Bad input.
    NoSteadyStateError
        The channel temperature trends in the averaging window and ``on_unsteady="raise"``.
    """
    run = CouetteDSMCRun(e, St, phi, H, n_cells, walls=walls, chi=chi, T_w_star=T_w_star,
                         wall_speed=wall_speed, initial_slope=initial_slope, T0_star=T0_star,
                         n_particles=n_particles, dt=dt, t_transient=t_transient,
                         t_average=t_average, seed=seed, enskog=enskog,
                         enskog_u_time=enskog_u_time, esmc_cell=esmc_cell,
                         esmc_walls=esmc_walls, g0=g0, on_unsteady=on_unsteady,
                         progress=progress, initial_profile=initial_profile,
                         target_error=target_error, t_average_max=t_average_max,
                         min_blocks=min_blocks, target_on=target_on)
    try:
        run.advance_to(run.n_first)
        if run.target_error is not None:
            # incremental averaging: more sub-blocks until the target quantities are known
            # to target_error (or the cap)
            while True:
                ch = run.record_chunk()
                if run.chunk_met(ch) or run.n_av >= run.n_cap:
                    break
                run.advance_to(run.next_goal(ch))
            if not run.chunk_met(ch):
                warnings.warn(
                    f"DSMC Couette: target_error = {run.target_error:g} not reached: relative "
                    f"standard error of the {_QUANTITY_NAMES[ch['worst']]} "
                    f"{ch['standard_error']:.3g} with {ch['n_blocks']} blocks after "
                    f"t_average_max = {run.n_av * run.dt:g}/gamma_dot; raise "
                    "dsmc.t_average_max or n_particles", RuntimeWarning, stacklevel=2)
    finally:
        run.close()
    return run.result()

# ------------------------------------------------------------------------------------
# independent replicas
# ------------------------------------------------------------------------------------
def _pooled(vals: np.ndarray, errs: np.ndarray, dof_blocks: int) -> tuple[np.ndarray, ...]:
    """Replica mean of ``vals`` (k, ...) and its standard error: the block estimate
    ``sqrt(sum err_i^2)/k`` (``dof_blocks`` degrees of freedom) and the spread estimate
    ``std(vals, ddof=1)/sqrt(k)`` (``k - 1``) pooled by degrees of freedom."""
    k = vals.shape[0]
    mean = vals.mean(axis=0)
    eb2 = (errs ** 2).sum(axis=0) / k ** 2
    es2 = vals.var(axis=0, ddof=1) / k
    pooled = np.sqrt(((k - 1) * es2 + dof_blocks * eb2) / (k - 1 + dof_blocks))
    return mean, pooled, np.sqrt(eb2), np.sqrt(es2)


def combine_replicas(results: list[CouetteDSMCResult], target_error: float | None = None,
                     wall_time: float | None = None, min_blocks: int = MIN_BLOCKS
                     ) -> CouetteDSMCResult:
    """One result from independent replicas (:func:`run_replicas`).

    Fields are the plain mean over the ``k`` replicas (``T_star`` is ``tr P/(3 rho)`` of the
    combined ``P`` and ``rho``, as ``granhydro inspect`` reads it).  Their standard error pools two
    estimates of the variance of that mean by their degrees of freedom: the block-jackknife
    errors of the replicas, ``sqrt(sum err_i^2)/k`` (``sum (n_blocks_i - 1)`` degrees of
    freedom), and the spread of the replica means, ``std(mean_i, ddof=1)/sqrt(k)``
    (``k - 1``); ``diagnostics`` keeps both for the centre T* (``centre_T_star_err_blocks``,
    ``_spread``) and the per-replica values (``replica_centre_T_star``,
    ``replica_mean_T_star``, ``replica_seeds``, ``replica_t_average``).  The block history
    (``blocks``, ``block_t``) is the replica mean if all replicas have the same blocking, else
    that of the first replica; ``t``/``T_series`` are the first replica's.  Wall counts
    (hits, emitted, exchanged momentum) are summed, wall fluxes averaged, their errors
    combined like the block errors.

    With ``target_error`` the combined relative error of each targeted quantity (the
    replicas' ``target_on``, read from the last of their ``chunks``) is that of the centre
    T* above, ``mean(errors["T_star"][c]) / |mean(fields["T_star"][c])|`` over the centre
    cells ``c``, and for the other quantities the replicas' own relative errors combined as
    independent means of about equal values, ``sqrt(sum err_i^2)/k``.
    ``diagnostics["chunks"]`` is one entry of these (``t_average``, ``standard_error`` and
    ``worst``: the largest, ``n_blocks``: the replicas' blocks in all, ``errors``);
    ``diagnostics["target_met"]`` is whether the largest is at most ``target_error`` with at
    least ``min_blocks`` blocks in all (a ``RuntimeWarning`` if not).  This is the stop rule
    of the lock-step replicas of :func:`run_replicas`.
    """
    k = len(results)
    r0 = results[0]
    if k == 1:
        return r0
    dof = int(sum(r.diagnostics["n_blocks"] - 1 for r in results))
    fields, errors = {}, {}
    c = centre_cells(r0.y.size)
    for key in r0.fields:
        m, e, eb, es = _pooled(np.array([r.fields[key] for r in results]),
                               np.array([r.errors[key] for r in results]), dof)
        fields[key], errors[key] = m, e
        if key == "T_star":
            eb_c, es_c = float(np.mean(eb[c])), float(np.mean(es[c]))
    # T* of the combined stress and density (as granhydro inspect computes it from the file)
    fields["T_star"] = (fields["P_xx"] + fields["P_yy"] + fields["P_zz"]) / (
        3.0 * fields["rho"] * units.shear_unit(_GAMMA))
    Tc = np.array([float(np.mean(r.fields["T_star"][c])) for r in results])
    Tce = np.array([float(np.mean(r.errors["T_star"][c])) for r in results])
    mT, mTe, _, _ = _pooled(np.array([r.diagnostics["mean_T_star"] for r in results]),
                            np.array([r.diagnostics["mean_T_star_err"] for r in results]), dof)
    same = all(r.blocks.shape == r0.blocks.shape and np.array_equal(r.block_t, r0.block_t)
               for r in results)
    blocks = np.mean([r.blocks for r in results], axis=0) if same else r0.blocks
    wall = {}
    for side in r0.wall:
        w = {}
        for key in r0.wall[side]:
            a = np.array([r.wall[side][key] for r in results], dtype=float)
            if key in ("hits", "emitted", "x_momentum_exchanged"):
                w[key] = float(a.sum())
            elif key.endswith("_err"):
                w[key] = float(np.sqrt((a ** 2).sum()) / k)
            else:
                w[key] = float(a.mean())
        wall[side] = w
    diag = dict(r0.diagnostics)
    wt = max(r.diagnostics["wall_time"] for r in results) if wall_time is None else wall_time
    n_coll = int(sum(r.diagnostics["n_collisions"] for r in results))
    diag.update(
        replicas=k, replica_seeds=[int(r.params["seed"]) for r in results],
        replica_centre_T_star=Tc.tolist(), replica_centre_T_star_err=Tce.tolist(),
        replica_mean_T_star=[r.diagnostics["mean_T_star"] for r in results],
        replica_t_average=[r.params["t_average"] for r in results],
        replica_steady=[bool(r.steady) for r in results],
        centre_T_star_err_blocks=float(eb_c), centre_T_star_err_spread=float(es_c),
        n_blocks=int(min(r.diagnostics["n_blocks"] for r in results)),
        n_blocks_total=int(sum(r.diagnostics["n_blocks"] for r in results)),
        drift_t=float(max((r.diagnostics["drift_t"] for r in results), key=abs)),
        drift_change=float(max((r.diagnostics["drift_change"] for r in results), key=abs)),
        tau_int=float(max(r.diagnostics["tau_int"] for r in results)),
        n_collisions=n_coll, collisions_per_second=n_coll / max(wt, 1e-12), wall_time=wt,
        mean_T_star=float(mT), mean_T_star_err=float(mTe),
        mass_per_area=float(np.mean([r.diagnostics["mass_per_area"] for r in results])))
    # as granhydro inspect and the auto level read it: mean centre error / mean centre T*
    rel_c = float(np.mean(errors["T_star"][c]) / abs(np.mean(fields["T_star"][c])))
    if target_error is not None:
        diag["replica_chunks"] = [r.diagnostics.get("chunks") for r in results]
        # the other targeted quantities: the replicas' own relative errors, combined as
        # independent means of about equal values, sqrt(sum err_i^2)/k
        last = [ch[-1] for ch in diag["replica_chunks"] if ch]
        # the targeted quantities (the replicas' target_on; the centre T* without chunks)
        qs = tuple(last[0].get("errors") or ("T_star",)) if last else ("T_star",)
        errs = {q: rel_c if q == "T_star" else
                float(np.sqrt(sum(ch["errors"][q] ** 2 for ch in last)) / k) for q in qs}
        worst = max(errs, key=errs.get)
        diag["chunks"] = [dict(t_average=float(np.mean(diag["replica_t_average"])),
                               standard_error=errs[worst], n_blocks=diag["n_blocks_total"],
                               errors=errs, worst=worst)]
        diag["target_met"] = bool(errs[worst] <= target_error
                                  and diag["n_blocks_total"] >= min_blocks)
        if not diag["target_met"]:
            warnings.warn(f"DSMC Couette: {k} replicas: target_error = {target_error:g} not "
                          f"reached: combined relative standard error of the "
                          f"{_QUANTITY_NAMES[worst]} {errs[worst]:.3g}", RuntimeWarning,
                          stacklevel=2)
    params = dict(r0.params, replicas=k,
                  t_average=float(np.mean([r.params["t_average"] for r in results])))
    if target_error is not None:
        params["target_error"] = target_error
    return dataclasses.replace(
        r0, params=params, fields=fields, errors=errors, blocks=blocks, wall=wall,
        steady=all(r.steady for r in results), diagnostics=diag,
        blocks_collisional=(np.mean([r.blocks_collisional for r in results], axis=0)
                            if same and r0.blocks_collisional.size else r0.blocks_collisional),
        profile_u=(np.mean([r.profile_u for r in results], axis=0) if r0.profile_u.size
                   else r0.profile_u))


def _lockstep_worker(conn, specs: list[tuple[int, int, tuple, dict]]) -> None:
    """Worker process of the lock-step replicas: holds the :class:`CouetteDSMCRun` of its
    replicas (``specs``: replica index, seed, positional and keyword arguments) and answers
    the parent's commands on ``conn``.

    Replies ``("ok", payload)`` or ``("error", details)``: after the set-up (transient) the
    payload is per replica ``(n_first, n_cap)``; to ``("advance", n)`` every replica is
    advanced to ``n`` averaging steps, records its chunk (with a target) and replies
    ``(n_av, result)``; ``("stop", None)`` ends the worker.
    """
    import signal

    # Ctrl-C goes to the whole process group: the parent alone handles it (and ends the
    # workers), so a worker never dies half-way through a reply
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # judged on the combination: a replica's own few-blocks warnings would repeat k times
    warnings.simplefilter("ignore", RuntimeWarning)
    current = specs[0]
    try:
        runs = []
        for spec in specs:
            current = spec
            runs.append(CouetteDSMCRun(*spec[2], **spec[3]))
        conn.send(("ok", [(r.n_first, r.n_cap) for r in runs]))
        while True:
            cmd, n = conn.recv()
            if cmd == "stop":
                return
            out = []
            for spec, r in zip(specs, runs):
                current = spec
                r.advance_to(n)
                if r.target_error is not None:
                    r.record_chunk()
                out.append((r.n_av, r.result()))
            conn.send(("ok", out))
    except BaseException as exc:     # noqa: BLE001 - every failure goes to the parent
        try:
            conn.send(("error", _failure(exc, current)))
        except Exception:            # noqa: BLE001 - the parent is gone
            pass
    finally:
        conn.close()


def _failure(exc: BaseException, spec: tuple[int, int, tuple, dict]) -> dict:
    """What a replica's worker sends its parent for :func:`_remote_error` (call it in the
    ``except`` block): the exception itself if it survives pickling, its type, message and
    traceback, and the replica index and seed of ``spec``."""
    import pickle
    import traceback

    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:                # noqa: BLE001 - an exception that cannot travel
        exc_sent = None
    else:
        exc_sent = exc
    return dict(exc=exc_sent, type=type(exc).__name__, message=str(exc),
                traceback=traceback.format_exc(), replica=spec[0], seed=spec[1])


class _LockstepPool:
    """The worker processes of :func:`run_replicas`: replicas split into ``workers``
    contiguous groups, one persistent process per group (``multiprocessing.Process`` and a
    ``Pipe``).  ``workers`` is the process count, ``info`` holds ``(n_first, n_cap)`` per
    replica after the transients; :meth:`advance_to` returns ``(n_av, result)`` per replica,
    in replica order.  An exception in a replica is re-raised here (same type and message; a
    note names the replica and holds the worker's traceback); leaving the ``with`` block on
    an exception (also ``KeyboardInterrupt``) terminates the workers, a normal exit stops
    them.  :class:`_DaskLockstepPool` is the same on a Dask cluster.
    """

    def __init__(self, specs: list[tuple[int, int, tuple, dict]], workers: int) -> None:
        import multiprocessing

        ctx = multiprocessing.get_context()
        self._groups = [g.tolist() for g in np.array_split(np.arange(len(specs)), workers)]
        self.workers = len(self._groups)
        self._procs: list = []
        self._conns: list = []
        try:
            for j, g in enumerate(self._groups):
                parent, child = ctx.Pipe()
                p = ctx.Process(target=_lockstep_worker, args=(child, [specs[i] for i in g]),
                                name=f"granhydro-dsmc-replicas-{j}", daemon=True)
                p.start()
                child.close()
                self._procs.append(p)
                self._conns.append(parent)
            self.info = self._gather()
        except BaseException:
            self.terminate()
            raise

    def _gather(self) -> list:
        """One reply per worker, flattened in replica order; the first failure raises."""
        from multiprocessing.connection import wait

        out: list = [None] * len(self._conns)
        pending = dict(enumerate(self._conns))
        while pending:
            for c in wait(list(pending.values())):
                j = next(i for i, x in pending.items() if x is c)
                try:
                    tag, payload = c.recv()
                except EOFError:
                    self._procs[j].join(1.0)
                    raise RuntimeError(
                        f"DSMC replica worker {j} (replicas {self._groups[j]}) ended without "
                        f"an answer (exit code {self._procs[j].exitcode})") from None
                if tag == "error":
                    raise _remote_error(payload)
                out[j] = payload
                del pending[j]
        return [x for part in out for x in part]

    def advance_to(self, n_steps: int) -> list:
        """Advance every replica to ``n_steps`` averaging steps; ``(n_av, result)`` each."""
        for c in self._conns:
            c.send(("advance", int(n_steps)))
        return self._gather()

    def close(self) -> None:
        """Stop the workers (normal end) and wait for them."""
        for c in self._conns:
            try:
                c.send(("stop", None))
            except (OSError, ValueError):
                pass
        for p in self._procs:
            p.join(10.0)
        self.terminate()

    def terminate(self) -> None:
        """End the workers that are still alive (error path) and close the pipes."""
        for p in self._procs:
            if p.is_alive():
                p.terminate()
        for p in self._procs:
            p.join()
        for c in self._conns:
            c.close()

    def __enter__(self) -> "_LockstepPool":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.terminate()


def _remote_error(d: dict) -> BaseException:
    """The exception a replica raised in a worker, for the parent to raise."""
    exc = d["exc"] if d["exc"] is not None else RuntimeError(f"{d['type']}: {d['message']}")
    where = d.get("where", "in a worker process")
    note = (f"raised in DSMC replica {d['replica']} (seed {d['seed']}) {where}; "
            f"its traceback:\n{d['traceback']}")
    if hasattr(exc, "add_note"):        # Python >= 3.11
        exc.add_note(note)
    return exc


# the replicas' few-blocks warnings are judged on the combination; warning filters are
# process-wide, so actors sharing a worker process take turns in changing them
_ACTOR_WARN_LOCK = threading.Lock()


def _secede_if_task() -> bool:
    """Leave the worker's thread pool (``dask.distributed.secede``) if called from a task on
    a Dask worker; whether it did (then ``rejoin`` at the end)."""
    distributed = dask_distributed()
    try:
        distributed.get_worker()
        from distributed.worker import thread_state
    except (ValueError, ImportError):
        return False                     # not on a worker
    if getattr(thread_state, "actor", False) or not hasattr(thread_state, "start_time"):
        return False                     # an actor's call, or not a task: no pool slot
    try:
        distributed.secede()
    except KeyError:                     # seceded already (e.g. in worker_client)
        return False
    return True


class _ReplicaActor:
    """One lock-step replica on a Dask worker (a ``dask.distributed`` Actor of
    :class:`_DaskLockstepPool`): holds the :class:`CouetteDSMCRun` of ``spec`` (replica
    index, seed, positional and keyword arguments).

    The constructor only keeps ``spec`` (it runs as a task and fails nowhere); :meth:`start`
    sets the run up (transient).  Each method answers ``("ok", payload)`` or ``("error",
    details)`` as :func:`_lockstep_worker` does, so a failure reaches the parent with its
    traceback, replica and seed (:func:`_remote_error`).
    """

    def __init__(self, spec: tuple[int, int, tuple, dict]) -> None:
        self._spec = spec
        self._run: CouetteDSMCRun | None = None

    def _error(self, exc: BaseException) -> tuple[str, dict]:
        d = _failure(exc, self._spec)
        try:
            d["where"] = f"on Dask worker {dask_distributed().get_worker().address}"
        except Exception:            # noqa: BLE001 - not in a worker: say no more
            d["where"] = "on a Dask worker"
        return "error", d

    def start(self) -> tuple[str, Any]:
        """Set the run up and run its transient; payload ``(n_first, n_cap)``."""
        try:
            self._run = CouetteDSMCRun(*self._spec[2], **self._spec[3])
            return "ok", (self._run.n_first, self._run.n_cap)
        except BaseException as exc:     # noqa: BLE001 - every failure goes to the parent
            return self._error(exc)

    def advance(self, n_steps: int) -> tuple[str, Any]:
        """Advance to ``n_steps`` averaging steps, record the chunk (with a target); payload
        ``(n_av, result)``."""
        try:
            r = self._run
            r.advance_to(n_steps)
            with _ACTOR_WARN_LOCK, warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                if r.target_error is not None:
                    r.record_chunk()
                return "ok", (r.n_av, r.result())
        except BaseException as exc:     # noqa: BLE001 - every failure goes to the parent
            return self._error(exc)


class _DaskLockstepPool:
    """:class:`_LockstepPool` on a Dask cluster: one :class:`_ReplicaActor` per replica.

    ``scheduler`` is an address or a client (:func:`dask_client`; a client opened here is
    closed here).  Replica ``i`` is placed on the ``i``-th worker of the cluster (round
    robin: a worker runs its actors' calls one at a time); ``workers`` is the count of
    workers that hold replicas, ``scheduler`` the scheduler's address, ``info`` holds
    ``(n_first, n_cap)`` per replica after the transients and :meth:`advance_to` returns
    ``(n_av, result)`` per replica, in replica order.  An exception in a replica is re-raised
    here as by :class:`_LockstepPool` (the note names the replica, its seed and the Dask
    worker); leaving the ``with`` block, normally or on an exception, releases the actors (a
    call already running on a worker finishes there first) and closes a client opened here.
    """

    def __init__(self, specs: list[tuple[int, int, tuple, dict]], scheduler: str | Any
                 ) -> None:
        import uuid

        self._specs = specs
        self._client, self._opened = dask_client(scheduler)
        self._futures: list = []
        self._actors: list = []
        self._seceded = False
        try:
            self.scheduler: str = self._client.scheduler.address
            # called from a task (a sweep point on the same cluster): its thread leaves the
            # worker's pool while the replicas run, else points that fill every thread wait
            # for ever for a thread to create their actors in
            self._seceded = _secede_if_task()
            addrs = sorted(self._client.scheduler_info(n_workers=-1)["workers"])
            tag = uuid.uuid4().hex[:8]
            for i, spec in enumerate(specs):
                # spread over the workers there are now; elsewhere if that one is gone
                where = (dict(workers=[addrs[i % len(addrs)]], allow_other_workers=True)
                         if addrs else {})
                self._futures.append(self._client.submit(
                    _ReplicaActor, spec, actor=True, pure=False,
                    key=f"granhydro-dsmc-replica-{i}-seed-{spec[1]}-{tag}", **where))
            distributed = dask_distributed()
            # the handles are made here, not by f.result(): a handle talks through the client
            # current when it is made, and one made in the client's event loop takes the
            # default client (another cluster's, or none)
            with self._client.as_current():
                distributed.wait(self._futures)
                for f in self._futures:
                    if f.status != "finished":       # e.g. the worker died
                        raise f.exception()
                where = self._client.who_has(self._futures)
                self._actors = [distributed.Actor(_ReplicaActor, where[f.key][0], f.key)
                                for f in self._futures]
            self.workers = len({ws[0] for ws in where.values()})
            self.info = self._gather([a.start() for a in self._actors])
        except BaseException:
            self.close()
            raise

    def _gather(self, calls: list) -> list:
        """The payloads of the actors' ``calls`` (ActorFutures), in replica order; the first
        failure (in replica order) raises."""
        out = []
        for spec, fut in zip(self._specs, calls):
            try:
                tag, payload = fut.result()
            except Exception as exc:     # the call did not come back (e.g. a worker died)
                if hasattr(exc, "add_note"):
                    exc.add_note(f"raised by DSMC replica {spec[0]} (seed {spec[1]}) on the "
                                 "Dask cluster")
                raise
            if tag == "error":
                raise _remote_error(payload)
            out.append(payload)
        return out

    def advance_to(self, n_steps: int) -> list:
        """Advance every replica to ``n_steps`` averaging steps; ``(n_av, result)`` each."""
        return self._gather([a.advance(int(n_steps)) for a in self._actors])

    def close(self) -> None:
        """Release the actors and close a client opened here (also on the error path: a
        failure to release is not raised over the exception that got here)."""
        futures, self._futures, self._actors = self._futures, [], []
        try:
            if futures:
                self._client.cancel(futures, force=True)
        except Exception:                # noqa: BLE001 - the cluster is gone already
            pass
        finally:
            try:
                if self._opened:
                    self._opened = False
                    self._client.close()
            finally:
                if self._seceded:
                    self._seceded = False
                    dask_distributed().rejoin()

    def __enter__(self) -> "_DaskLockstepPool":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close()


def run_replicas(e: float, St: float, phi: float, H: float, n_cells: int, *,
                 replicas: int = 1, seed: int = 0, target_error: float | None = None,
                 on_unsteady: str = "raise", max_workers: int | None = None,
                 min_blocks: int = MIN_BLOCKS, scheduler: str | Any | None = None,
                 **kw) -> CouetteDSMCResult:
    """``replicas`` independent runs of :func:`run_couette` (seeds ``seed, seed + 1, ...``)
    advanced in lock step in worker processes or on a Dask cluster, combined by
    :func:`combine_replicas`.

    ``replicas = 1`` is :func:`run_couette` itself (bit-for-bit, in this process, also with
    ``scheduler``).  Otherwise each replica is a :class:`CouetteDSMCRun` held by one of
    ``min(replicas, os.cpu_count())`` persistent worker processes (or ``max_workers``; each
    holds a contiguous group of replicas) or, with ``scheduler`` (a Dask scheduler address
    ``"tcp://host:port"``, connected to and closed here, or a ``dask.distributed.Client``,
    left open), by one Dask Actor per replica, spread over the cluster's workers
    (:class:`_DaskLockstepPool`; needs ``pip install "granhydro[sweep]"`` and granhydro on
    the workers).  Both run the same lock-step loop, so the same seeds give the same numbers.
    Without ``target_error`` every replica averages ``t_average``; each is then bit-for-bit
    the :func:`run_couette` of its seed.  With ``target_error`` the replicas advance together
    in chunks: all average ``t_average`` first, and after each chunk the combined errors of
    the ``target_on`` quantities (exactly those :func:`combine_replicas` reports, so the stop
    rule and the reported error agree) decide.  The run stops at the first chunk at which the
    largest is at most ``target_error`` with at least ``min_blocks`` blocks in all, or at
    ``t_average_max`` (per replica).  Otherwise all replicas continue to the common averaging
    time the ``t^-1/2`` law predicts from the combined error
    (:func:`granhydro.dsmc.statistics.time_for_error` with ``ceil(min_blocks/k)`` blocks per
    replica, at most double the time so far).  The replicas thus always have the same
    averaging time and their transients are paid once.  ``diagnostics["chunks"]`` is the
    history of the combined errors (``t_average`` per replica, ``standard_error``,
    ``worst``, ``errors``, ``n_blocks`` in all), ``["replica_chunks"]`` each replica's own;
    ``["target_met"]`` says whether the target was reached (a ``RuntimeWarning`` if not),
    ``["workers"]`` the process count (with ``scheduler``: the Dask workers that held
    replicas, and ``["dask_scheduler"]`` the scheduler's address).  An exception in a replica
    is re-raised here with its message, and the workers are ended (the actors released).
    Other keywords go to :func:`run_couette` (``progress`` is ignored with several
    replicas).
    """
    import os

    if isinstance(replicas, bool) or int(replicas) != replicas or replicas < 1:
        raise ParameterError(f"replicas = {replicas!r} must be an integer >= 1")
    k = int(replicas)
    if on_unsteady not in ("raise", "return"):
        raise ParameterError(f"on_unsteady must be 'raise' or 'return', got {on_unsteady!r}")
    if scheduler is not None:
        check_scheduler(scheduler)
    args = (e, St, phi, H, n_cells)
    if k == 1:
        return run_couette(*args, seed=seed, target_error=target_error,
                           on_unsteady=on_unsteady, min_blocks=min_blocks, **kw)
    if target_error is not None:
        target_error = check_range("target_error", target_error, 0.0, 1.0)
    if isinstance(min_blocks, bool) or int(min_blocks) != min_blocks or min_blocks < 2:
        raise ParameterError(f"min_blocks = {min_blocks!r} must be an integer >= 2")
    min_blocks = int(min_blocks)
    if max_workers is not None and (isinstance(max_workers, bool) or
                                    int(max_workers) != max_workers or max_workers < 1):
        raise ParameterError(f"max_workers = {max_workers!r} must be an integer >= 1")
    if max_workers is not None and scheduler is not None:
        raise ParameterError("max_workers counts worker processes; with scheduler the Dask "
                             "cluster's workers hold the replicas: give one of the two")
    kw.pop("progress", None)
    # blocks each replica needs so that together they have min_blocks
    per_blocks = max(2, -(-min_blocks // k))
    run_kw = dict(kw, target_error=target_error, on_unsteady="return", min_blocks=per_blocks)
    specs = [(i, seed + i, args, dict(run_kw, seed=seed + i)) for i in range(k)]
    history: list[dict] = []
    t0 = time.perf_counter()
    if scheduler is None:
        workers = min(k, os.cpu_count() or 1) if max_workers is None else min(k, int(max_workers))
        pool: _LockstepPool | _DaskLockstepPool = _LockstepPool(specs, workers)
    else:
        pool = _DaskLockstepPool(specs, scheduler)
    # one lock-step loop for both pools (each cleans up after itself if its start fails)
    with pool:
        n_goal, n_cap = pool.info[0]
        while True:
            out = pool.advance_to(n_goal)
            n_av = out[0][0]
            if any(m != n_av for m, _ in out):
                raise AssertionError("lock-step replicas out of step")   # pragma: no cover
            results = [r for _, r in out]
            if target_error is None:
                break
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)   # judged at the end
                res = combine_replicas(results, target_error, min_blocks=min_blocks)
            ch = res.diagnostics["chunks"][-1]
            history.append(ch)
            if res.diagnostics["target_met"] or n_av >= n_cap:
                break
            n_goal = _next_goal(n_av, results[0].params["dt"], ch["standard_error"],
                                target_error, res.diagnostics["tau_int"], per_blocks, n_cap)
    res = combine_replicas(results, target_error, wall_time=time.perf_counter() - t0,
                           min_blocks=min_blocks)
    if target_error is not None:
        res.diagnostics["chunks"] = history
    res.diagnostics["workers"] = pool.workers
    if scheduler is not None:
        res.diagnostics["dask_scheduler"] = pool.scheduler
    if not res.steady and on_unsteady == "raise":
        bad = sum(not s for s in res.diagnostics["replica_steady"])
        raise NoSteadyStateError(
            f"DSMC Couette e={e:g}, St={St:g}, phi={phi:g}: {bad} of {k} replicas still trend "
            "in the averaging window; increase dsmc.t_transient")
    return res


def _finite(obj):
    """JSON-safe copy: non-finite floats -> None (e.g. emitted stats of specular walls)."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def run_case(case, model, out: str | Path, progress: bool = False,
             initial_profile: InitialProfile | dict | None = None) -> CouetteDSMCResult:
    """Run a case file with ``solver.method = "dsmc"`` and write the moment solver's layout.

    Called by ``granhydro run CASE.toml``.  The HDF5 file (:class:`granhydro.results.RunWriter`)
    holds the ten G14 fields (``FIELDS``); the stored "times" are the block averages (at the
    centre time of each block) followed by the final time average (last entry, at the end of the
    run), so ``granhydro inspect`` shows the average.  ``residual`` of a block entry is the
    relative deviation of its channel temperature from the final average; that of the final
    entry is the relative standard error of the channel temperature.  The standard errors of
    the final average are stored as ``errors/<field>`` (shape (N,)); attributes ``method =
    "dsmc"``, ``dsmc`` (JSON diagnostics and wall fluxes).  ``model.enskog = true`` runs the
    Enskog-shift collisions (:func:`run_couette` ``enskog``), ``model.enskog = "esmc"`` the
    Enskog simulation Monte Carlo (``enskog="esmc"``, with ``g0`` from
    :meth:`granhydro.case.Case.dsmc_g0`: Carnahan–Starling at the local density unless
    ``model.g0`` gives a number); both add the groups
    ``collisional_stress/<name>`` and ``collisional_stress_errors/<name>`` for the names of
    ``ENSKOG_FIELDS`` (``Pc_ab`` and ``Ptot_ab``; the stored ``P_ab`` fields are kinetic).

    Parameters
    ----------
    case : granhydro.case.Case
        Validated case (``case.dsmc`` holds ``n_particles, dt, t_transient, t_average, seed``,
        optionally ``replicas`` and ``scheduler``: :func:`run_replicas`; ``case.T_star`` the
        initial temperature).
    model : granhydro.couette.model.CouetteModel
        Physics and grid (``N`` cells, ``H``, walls; ``geometry = "uniform_shear"`` runs
        Lees–Edwards; ``enskog``: the Enskog shift).  The closure level is irrelevant to the
        DSMC.
    out : path
        HDF5 file.
    progress : bool
        Progress bar.
    initial_profile : InitialProfile or dict, optional
        Warm start (:func:`run_couette`); the transient is then ``dsmc.t_transient`` if the
        case file gives it, else :func:`warm_transient`.

    Returns
    -------
    CouetteDSMCResult
    """
    from ..results import RunWriter

    d = dict(case.dsmc or {})
    walls = "periodic" if model.periodic else model.walls
    ens = (case.raw.get("model") or {}).get("enskog")
    ens = "esmc" if ens == "esmc" and model.enskog else bool(model.enskog)
    g0 = case.dsmc_g0() if ens == "esmc" else model.g0
    if ens != "esmc" and g0 != 1.0:
        raise ParameterError(f"the DSMC is dilute (g0 = 1), also with its Enskog shift; "
                             f"model.g0 = {g0:g}: set model.g0 = 1, leave it out, or use "
                             "model.enskog = \"esmc\" (the Enskog simulation Monte Carlo)")
    kw = dict(walls=walls, chi=model.chi, T_w_star=model.T_w_star, T0_star=case.T_star,
              n_particles=int(d.get("n_particles", 20000)), dt=float(d.get("dt", 0.02)),
              t_transient=float(d.get("t_transient", UNIFORM_TRANSIENT)),
              t_average=float(d.get("t_average", 1000.0)), seed=int(d.get("seed", 0)))
    if d.get("target_error") is not None:
        kw["target_error"] = float(d["target_error"])
        if d.get("t_average_max") is not None:
            kw["t_average_max"] = float(d["t_average_max"])
        if d.get("target_on") is not None:
            kw["target_on"] = tuple(d["target_on"])
    if initial_profile is not None:
        given = (case.raw.get("dsmc") or {}).get("t_transient")
        kw["t_transient"] = None if given is None else float(given)
        kw["initial_profile"] = initial_profile
    from ..resources import check_particles

    check_particles(kw["n_particles"], "dsmc.n_particles")
    if ens == "esmc":
        kw["g0"] = g0
    res = run_replicas(model.e, model.St, model.phi, model.H, model.N, on_unsteady="return",
                       progress=bool(progress), enskog=ens,
                       replicas=int(d.get("replicas") or 1), scheduler=d.get("scheduler"),
                       **kw)
    parameters = dict(case.parameters(), model=model.as_dict(), dsmc=case.dsmc)
    w = RunWriter(out, parameters, FIELDS, res.y)
    try:
        Tm = res.diagnostics["mean_T_star"]
        u2 = units.shear_unit(_GAMMA)
        for b, tb in zip(res.blocks, res.block_t):
            Tb = float(np.sum(b[3] + b[4] + b[5]) / (3.0 * np.sum(b[0]))) / u2
            w.append(float(tb), b, abs(Tb / Tm - 1.0))
        U = np.array([res.fields[k] for k in FIELDS])
        w.append(float(res.t[-1]), U, res.diagnostics["mean_T_star_err"] / Tm)
        g = w.f.create_group("errors")
        for k in FIELDS:
            g.create_dataset(k, data=res.errors[k])
        g.create_dataset("T_star", data=res.errors["T_star"])
        if res.params["enskog"]:
            gc = w.f.create_group("collisional_stress")
            ge = w.f.create_group("collisional_stress_errors")
            for k in ENSKOG_FIELDS:
                gc.create_dataset(k, data=res.fields[k])
                ge.create_dataset(k, data=res.errors[k])
        w.set_attr("method", "dsmc")
        w.set_attr("dsmc", _finite(dict(params=res.params, diagnostics=res.diagnostics,
                                        wall=res.wall, steady=res.steady)))
    except BaseException as exc:
        w.close(f"interrupted: {type(exc).__name__}: {exc}", status="failed")
        raise
    reason = (f"DSMC averaged over {res.params['t_average']:g}/gamma_dot after a transient of "
              f"{res.params['t_transient']:g}; {res.diagnostics['n_blocks']} blocks; "
              + (("" if res.diagnostics["target_met"] else "target_error NOT reached "
                  f"(relative standard error of the centre T* "
                  f"{res.diagnostics['chunks'][-1]['standard_error']:.3g} > "
                  f"{res.params['target_error']:g}); ")
                 if "target_met" in res.diagnostics else "")
              + ("steady" if res.steady else
                 f"NOT steady (trend t = {res.diagnostics['drift_t']:+.1f})"))
    w.close(reason, status="finished" if res.steady else "unsteady")
    if not res.steady:
        raise NoSteadyStateError(f"{out}: {reason}; increase dsmc.t_transient")
    return res
