"""DSMC of the homogeneous problems: uniform shear with Stokes drag and homogeneous cooling.

Kinetic problem: docs/theory.md §1 (dilute inelastic Boltzmann equation, ``g0 = 1``, Stokes drag),
uniform shear flow of docs/homogeneous.md, the homogeneous cooling state of docs/theory.md §4.2.
Reduced quantities of Saha & Alam's eq. (15) via :func:`granhydro.units.reduced_quantities`.
Method, checks and reference data: docs/dsmc.md.

Units inside the simulation: ``sigma = 1``, ``m = 1`` and the reduced shear rate
``gamma_dot = units.GAMMA_DOT_REDUCED = 2`` (velocity unit ``gamma_dot sigma/2``), so the
simulated temperature *is* ``T*``.  User-facing times (``dt``, ``t_transient``,
``t_average``) of the shear problem are in units of ``1/gamma_dot`` (i.e. ``gamma_dot t``);
those of the cooling problem in mean collision times at the current temperature
(``1/nu_c``, ``nu_c = 4 n sigma^2 sqrt(pi T)``).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import units
from ..errors import NoSteadyStateError, ParameterError, check_range
from . import kernels
from .statistics import (block_average, block_means, choose_n_blocks, trend_t,
                         integrated_autocorrelation_time, jackknife)

#: smallest particle number accepted (below it finite-N correlations dominate)
MIN_PARTICLES = 100
#: steps per call of the compiled stepping kernels (progress bar granularity)
_CHUNK = 2000
_GAMMA = units.GAMMA_DOT_REDUCED
_SIGMA = 1.0
_SHEAR_KEYS = ("T_star", "mu_star", "N1", "N2", "alpha2")


def van_noije_ernst_alpha2(e: float) -> float:
    """First-Sonine kurtosis of the homogeneous cooling state (docs/theory.md §4, van Noije & Ernst 1998)."""
    return 16.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e))


def haff_zeta_over_nu0(e: float, alpha2: float) -> float:
    """Cooling rate ``zeta/nu0 = (5/12)(1-e^2)(1 + 3 alpha2/16)`` (docs/theory.md §4, linear in alpha2)."""
    return 5.0 / 12.0 * (1.0 - e * e) * (1.0 + 3.0 * alpha2 / 16.0)


def elastic_collision_rate(n: float, T: float, sigma: float = 1.0) -> float:
    """Equilibrium (Maxwellian) collision rate per particle ``4 n sigma^2 sqrt(pi T)``."""
    return 4.0 * n * sigma**2 * math.sqrt(math.pi * T)


def _validate(e: float, phi: float, n_particles: int, dt: float, t_transient: float | None,
              t_average: float) -> tuple[float, float, int, float]:
    e = check_range("e", e, 0.0, 1.0, lo_open=True, hi_open=False)
    phi = check_range("phi", phi, 0.0, 0.5)
    if isinstance(n_particles, bool) or not isinstance(n_particles, (int, np.integer)):
        raise ParameterError(f"n_particles must be an integer >= {MIN_PARTICLES}, got {n_particles!r}")
    if n_particles < MIN_PARTICLES:
        raise ParameterError(f"n_particles = {n_particles} is outside the allowed range "
                             f"[{MIN_PARTICLES}, inf)")
    dt = check_range("dt", dt, 0.0, None)
    if t_transient is not None:
        check_range("t_transient", t_transient, 0.0, None, lo_open=False)
    t_average = check_range("t_average", t_average, 0.0, None)
    if t_average < 20 * dt:
        raise ParameterError(f"t_average = {t_average:g} must be at least 20 dt = {20 * dt:g} "
                             "(block errors need many samples)")
    return e, phi, int(n_particles), dt


def _progress(total: int, enabled: bool, desc: str):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="step")


def _maxwellian(rng: np.random.Generator, n: int, T: float) -> np.ndarray:
    v = rng.standard_normal((n, 3)) * math.sqrt(T)
    v -= v.mean(axis=0)  # zero mean peculiar velocity (momentum is conserved after that)
    return np.ascontiguousarray(v)


def grad_linear_estimate(e: float, St: float, phi: float) -> tuple[float, float] | None:
    """Starting guess ``(T*, zeta/gamma_dot)`` from linear G10 theory (docs/theory.md §4, docs/homogeneous.md).

    Only an initial condition for the DSMC (a good start shortens the transient); the
    DSMC result does not depend on it.  Solves the trace of (14) with
    ``aleph_ab = -p zeta delta_ab - (1+e)(3-e)/4 nu0 Pi_ab``:
    ``2 g^2 (b nu0 - zeta)/(b nu0 + d)^2 = 3 zeta + 3 d``, ``d = 2 g/St``.
    Returns the largest (ignited) root or ``None`` if linear theory has none.
    """
    g = _GAMMA
    n = units.number_density(phi, _SIGMA)
    a = 16.0 / 5.0 * math.sqrt(math.pi) * n * _SIGMA**2
    b = 5.0 / 12.0 * (1.0 - e * e) * a
    beta = (1.0 + e) * (3.0 - e) / 4.0
    d = 0.0 if math.isinf(St) else 2.0 * g / St
    if b == 0.0:
        return None
    s_inf = math.sqrt(2.0 * g * g * (beta * a - b) / (3.0 * b * beta**2 * a**2))
    if d == 0.0:
        return s_inf**2 / units.shear_unit(g, _SIGMA), b * s_inf / g

    def F(s: float) -> float:
        return 2 * g * g * (beta * a - b) * s / (beta * a * s + d) ** 2 - 3 * b * s - 3 * d

    s = np.linspace(s_inf, 1e-6 * s_inf, 4001)
    f = np.array([F(x) for x in s])
    idx = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
    if idx.size == 0:
        return None
    lo, hi = s[idx[0] + 1], s[idx[0]]
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if np.sign(F(mid)) == np.sign(F(hi)):
            hi = mid
        else:
            lo = mid
    r = 0.5 * (lo + hi)
    return r * r / units.shear_unit(g, _SIGMA), b * r / g


@dataclass
class HomogeneousShearResult:
    """Time-averaged DSMC state of uniform shear (docs/homogeneous.md).

    Attributes
    ----------
    params : dict
        Inputs (``e, St, phi, n_particles, dt, t_transient, t_average, seed, enskog_shift``);
        times in units of ``1/gamma_dot``.
    values, errors : dict
        ``T_star, mu_star, N1, N2, alpha2`` and their block-jackknife standard errors.
        ``mu_star`` uses the material density ``rho_p = 6m/(pi sigma^3)`` (docs/homogeneous.md).
    P_star, P_star_err : ndarray, shape (3, 3)
        ``P/(rho (gamma_dot sigma/2)^2)`` and errors.
    steady : bool
        Whether the averaging window shows no significant trend of ``T*``: the t-statistic
        ``drift_t`` of a linear trend of log block means (4-10 blocks of >= 5 autocorrelation
        times) has ``|drift_t| < 5`` or the fitted change of ``T*`` across the window
        (``drift_change``, in ``log T*``) is below 1 %.
    state : str
        ``"steady"``, ``"quenched"`` (T* decays through the window) or ``"drifting"``.
    diagnostics : dict
        ``drift_t``, ``n_blocks``, ``tau_int`` (units ``1/gamma_dot``), ``n_collisions``,
        ``collision_rate_per_particle`` (per ``1/gamma_dot``), ``acceptance``, ``wall_time``,
        ``collisional_power`` (+ ``_err``): collisional change of ``<C^2>/2`` per unit time,
        in units of ``gamma_dot (gamma_dot sigma/2)^2`` (negative: dissipation); in the
        steady state ``-P*_xy = 3 T*/St - collisional_power`` (energy balance).
    t, T_star_series : ndarray
        Sampled history (transient included), ``gamma_dot t`` and instantaneous ``T*``.
    """

    params: dict[str, Any]
    values: dict[str, float]
    errors: dict[str, float]
    P_star: np.ndarray
    P_star_err: np.ndarray
    steady: bool
    state: str
    diagnostics: dict[str, float] = field(default_factory=dict)
    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    T_star_series: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def row(self) -> dict[str, Any]:
        """Flat record ``{param..., X, X_err...}`` for CSV output."""
        r: dict[str, Any] = dict(self.params)
        for k in _SHEAR_KEYS:
            r[k] = self.values[k]
            r[k + "_err"] = self.errors[k]
        return r


def _shear_observables(mean: np.ndarray, phi: float) -> np.ndarray:
    """Reduced outputs from mean moments ``[<CxCx>,<CyCy>,<CzCz>,<CxCy>,<CxCz>,<CyCz>,<C^4>]``."""
    n = units.number_density(phi, _SIGMA)
    rho = n  # m = 1
    xx, yy, zz, xy, xz, yz, c4 = mean
    P = rho * np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    red = units.reduced_quantities(P, rho, phi, _GAMMA, _SIGMA)
    T = (xx + yy + zz) / 3.0
    a2 = c4 / (15.0 * T * T) - 1.0
    return np.concatenate(([red["T_star"], red["mu_star"], red["N1"], red["N2"], a2],
                           red["P_star"].ravel()))


def run_homogeneous_shear(e: float, St: float, phi: float, *, n_particles: int = 2000,
                          dt: float = 0.02, t_transient: float | None = None,
                          t_average: float = 1000.0, seed: int = 0,
                          enskog_shift: bool = False, T0_star: float | None = None,
                          on_unsteady: str = "raise", progress: bool = False,
                          g0: float = 1.0) -> HomogeneousShearResult:
    """DSMC of uniform shear of an inelastic hard-sphere suspension (docs/theory.md §1, docs/homogeneous.md).

    Peculiar velocities ``C`` stream exactly under shear and Stokes drag
    (``dC/dt = -gamma_dot C_y e_x - C/tau_v``, :func:`kernels.stream_shear`) and collide by
    exact Poisson thinning (:func:`kernels.collide_cell`), Strang split with step ``dt``.
    A single homogeneous cell: the dilute rate depends only on ``n sigma^2``, so
    ``n_particles`` only samples ``f`` (finite-N bias ``O(1/N)``).

    Parameters
    ----------
    e : float
        Restitution coefficient, in (0, 1].
    St : float
        Stokes number ``gamma_dot tau_v`` > 0; ``math.inf`` for no drag.
    phi : float
        Volume fraction in (0, 0.5); ``n = 6 phi/(pi sigma^3)``.
    n_particles : int
        Simulated particles (>= ``MIN_PARTICLES``).
    dt : float
        Time step in units of ``1/gamma_dot`` (Strang splitting error ``O(dt^2)``).
    t_transient : float, optional
        Discarded time (``1/gamma_dot``); default ``max(50, 20/(zeta + 2/tau_v))`` from the
        linear-theory estimate.
    t_average : float
        Averaging time (``1/gamma_dot``).
    seed : int
        Seed of the ``numpy.random.Generator`` (PCG64) driving the whole run.
    enskog_shift : bool
        Use the dilute-Enskog contact shift ``g = C1 - C2 - gamma_dot sigma k_y e_x``.
    g0 : float
        Pair correlation at contact, in (0, inf): the Enskog collision rate is ``g0`` times the
        dilute one (Chapman & Cowling, ch. 16), and in a homogeneous state, where the density
        and so ``g0`` are uniform, that is all ``g0`` changes; with ``enskog_shift`` the run is
        the uniform-shear Enskog equation (docs/enskog.md §4.3).  Default 1: the dilute DSMC,
        bit for bit.  The stresses reported are the kinetic ones.
    T0_star : float, optional
        Initial Maxwellian temperature ``T*``; default the linear G10 estimate.
    on_unsteady : {"raise", "return"}
        If the averaging window is not steady: raise :class:`NoSteadyStateError`
        (default; the message says whether the state quenched) or return the result
        with ``steady = False``.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    HomogeneousShearResult

    Raises
    ------
    ParameterError
        An input is outside its range.
    NoSteadyStateError
        ``T*`` still trends in the averaging window (e.g. quenching below ignition,
        Tsao & Koch 1995) and ``on_unsteady == "raise"``.
    """
    e, phi, N, dt = _validate(e, phi, n_particles, dt, t_transient, t_average)
    St = check_range("St", St, 0.0, None)  # St = inf (no drag) is allowed
    if isinstance(g0, (bool, np.bool_)):
        raise ParameterError(f"g0 must be a number in (0, inf), got {g0!r}")
    g0 = check_range("g0", g0, 0.0, math.inf)
    if on_unsteady not in ("raise", "return"):
        raise ParameterError(f"on_unsteady must be 'raise' or 'return', got {on_unsteady!r}")
    est = grad_linear_estimate(e, St, phi)
    est_inf = grad_linear_estimate(e, math.inf, phi)
    if T0_star is None:
        T0_star = (est or est_inf or (1.0 / phi**2, 0.0))[0] if e < 1 else 1.0 / phi**2
    T0_star = check_range("T0_star", T0_star, 0.0, None)
    inv_tau = 0.0 if math.isinf(St) else _GAMMA / St  # 1/tau_v, tau_v = St/gamma_dot
    if t_transient is None:
        rate = (est or est_inf or (0.0, 0.0))[1] + 2.0 * inv_tau / _GAMMA
        t_transient = max(50.0, 20.0 / rate) if rate > 0 else 200.0
    t_transient = float(t_transient)

    rng = np.random.default_rng(seed)
    u2 = units.shear_unit(_GAMMA, _SIGMA)
    v = _maxwellian(rng, N, T0_star * u2)
    n = units.number_density(phi, _SIGMA)
    pair_factor = n * g0 / (N - 1)     # the Enskog rate: g0 times the dilute one
    h = dt / _GAMMA  # internal time step
    n_tr = int(round(t_transient / dt))
    n_av = int(round(t_average / dt))
    samples = np.empty((n_tr + n_av, 12))
    counts = np.zeros(2, dtype=np.int64)
    bar = _progress(n_tr + n_av, progress, f"DSMC shear e={e:g} St={St:g}")
    t0 = time.perf_counter()
    done = 0
    counts_tr = 0
    while done < n_tr + n_av:
        m = min(_CHUNK, n_tr + n_av - done)
        if done < n_tr:
            m = min(m, n_tr - done)  # chunk boundary at the end of the transient
        kernels.run_shear_steps(v, m, h, _GAMMA, inv_tau, pair_factor, _SIGMA, e,
                                _GAMMA * _SIGMA if enskog_shift else 0.0, False, rng,
                                samples[done:done + m], counts)
        done += m
        if done == n_tr:
            counts_tr = int(counts[0])
        if bar is not None:
            bar.update(m)
    wall = time.perf_counter() - t0
    if bar is not None:
        bar.close()

    T_series = samples[:, 3:6].sum(axis=1) / 3.0 / u2
    av = samples[n_tr:]
    prim = np.column_stack([av[:, 3], av[:, 4], av[:, 5], av[:, 6], av[:, 7], av[:, 8], av[:, 9]])
    tau = max(integrated_autocorrelation_time(T_series[n_tr:]),
              integrated_autocorrelation_time(av[:, 6]))
    nb = choose_n_blocks(n_av, tau)
    val, err = jackknife(block_means(prim, nb), lambda mm: _shear_observables(mm, phi))
    # collisional power per unit mass in units of u2 * gamma_dot (negative = dissipation)
    pw, pw_err = block_average(av[:, 11] / (N * h) / (u2 * _GAMMA), nb)
    # trend test on blocks of >= 5 autocorrelation times (shorter blocks are correlated
    # and inflate t); 4 blocks still expose a quench (log T is then linear in t)
    z, change = trend_t(T_series[n_tr:], max(4, min(10, nb)), return_change=True)
    # significant AND relevant: a fitted change of T* across the window above 1 %
    steady = not (abs(z) >= 5.0 and abs(change) > 0.01)
    T_end = T_series[-max(1, n_av // 10):].mean()
    if steady:
        state = "steady"
    elif z < 0 and T_end < 0.5 * T_series[n_tr]:
        state = "quenched"
    else:
        state = "drifting"
    if steady and nb < 8:
        warnings.warn(f"DSMC: only {nb} blocks of >= 5 autocorrelation times "
                      f"({tau * dt:.3g}/gamma_dot) in t_average = {t_average:g}; standard errors "
                      "are unreliable, increase t_average", RuntimeWarning, stacklevel=2)
    params = dict(e=e, St=St, phi=phi, n_particles=N, dt=dt, t_transient=t_transient,
                  t_average=t_average, seed=seed, enskog_shift=bool(enskog_shift), g0=g0)
    n_coll_av = int(counts[0]) - counts_tr
    diag = dict(drift_t=z, drift_change=change, n_blocks=nb, tau_int=tau * dt, n_collisions=int(counts[0]),
                collision_rate_per_particle=2.0 * n_coll_av / (N * t_average),
                acceptance=float(counts[0]) / max(1, int(counts[1])), wall_time=wall,
                T0_star=T0_star, collisional_power=pw, collisional_power_err=pw_err)
    res = HomogeneousShearResult(
        params=params, values=dict(zip(_SHEAR_KEYS, map(float, val[:5]))),
        errors=dict(zip(_SHEAR_KEYS, map(float, err[:5]))),
        P_star=val[5:].reshape(3, 3), P_star_err=err[5:].reshape(3, 3),
        steady=steady, state=state, diagnostics=diag,
        t=np.arange(1, n_tr + n_av + 1) * dt, T_star_series=T_series)
    if not steady and on_unsteady == "raise":
        what = ("T* decays through the averaging window: the suspension quenches, no ignited "
                "steady state at these parameters (Tsao & Koch 1995)" if state == "quenched"
                else "T* still drifts; increase t_transient")
        raise NoSteadyStateError(
            f"DSMC uniform shear e={e:g}, St={St:g}, phi={phi:g}: {what} "
            f"(T* from {T_series[n_tr]:.4g} to {T_end:.4g}; trend t-statistic {z:+.1f})")
    return res


@dataclass
class HomogeneousCoolingResult:
    """DSMC of the homogeneous cooling (scaling) state (docs/theory.md §4).

    Attributes
    ----------
    params : dict
        Inputs; times in mean collision times ``1/nu_c``, ``nu_c = 4 n sigma^2 sqrt(pi T)``.
    values, errors : dict
        ``alpha2``; ``zeta_over_nu0`` = ``zeta/nu0`` with ``dT/dt = -zeta T``,
        ``nu0 = (16/5) sqrt(pi) n sigma^2 sqrt(T)``; ``collision_rate_ratio`` = measured
        collisions per particle and time over ``4 n sigma^2 sqrt(pi T)``.
    diagnostics : dict
        ``n_blocks``, ``tau_int``, ``n_collisions``, ``acceptance``, ``wall_time``.
    """

    params: dict[str, Any]
    values: dict[str, float]
    errors: dict[str, float]
    diagnostics: dict[str, float] = field(default_factory=dict)

    def row(self) -> dict[str, Any]:
        """Flat record for CSV output."""
        r: dict[str, Any] = dict(self.params)
        for k in self.values:
            r[k] = self.values[k]
            r[k + "_err"] = self.errors[k]
        return r


def run_homogeneous_cooling(e: float, *, phi: float = 0.01, n_particles: int = 2000,
                            dt: float = 0.1, t_transient: float = 30.0,
                            t_average: float = 500.0, seed: int = 0,
                            uniform_k: bool = False, progress: bool = False
                            ) -> HomogeneousCoolingResult:
    """DSMC of the freely cooling homogeneous granular gas (docs/theory.md §4, Haff's law).

    Velocities are rescaled to ``T = 1`` before every step (the scaling state's shape is
    invariant under rescaling), so the run samples the scaling state at fixed ``T``.
    Without streaming the collision process is simulated exactly (Poisson thinning), so
    ``dt`` is only the sampling interval; the cooling rate per step uses Haff's exact
    solution ``sqrt(T0/T(dt)) = 1 + zeta0 dt/2``.

    Parameters
    ----------
    e : float
        Restitution coefficient in (0, 1].
    phi : float
        Volume fraction (sets ``n``; the reduced results do not depend on it).
    n_particles : int
        Particles (>= ``MIN_PARTICLES``); finite-N bias of ``alpha2`` is ``O(1/N)``.
    dt : float
        Step in mean collision times at ``T = 1``.
    t_transient, t_average : float
        Discarded and averaged time in mean collision times.
    seed : int
        Seed of the generator.
    uniform_k : bool
        Use the uniform-``k`` sampler (the one of the Enskog-shift option) instead of the
        ``(g.k)``-weighted one; both sample the same process.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    HomogeneousCoolingResult
    """
    e, phi, N, dt = _validate(e, phi, n_particles, dt, t_transient, t_average)
    rng = np.random.default_rng(seed)
    n = units.number_density(phi, _SIGMA)
    nu_c1 = elastic_collision_rate(n, 1.0, _SIGMA)
    h = dt / nu_c1
    v = _maxwellian(rng, N, 1.0)
    pair_factor = n / (N - 1)
    n_tr = int(round(t_transient / dt))
    n_av = int(round(t_average / dt))
    samples = np.empty((n_tr + n_av, 3))
    counts = np.zeros(2, dtype=np.int64)
    bar = _progress(n_tr + n_av, progress, f"DSMC cooling e={e:g}")
    t0 = time.perf_counter()
    done = 0
    while done < n_tr + n_av:
        m = min(_CHUNK, n_tr + n_av - done)
        kernels.run_cooling_steps(v, m, h, pair_factor, _SIGMA, e, bool(uniform_k), rng,
                                  samples[done:done + m], counts)
        done += m
        if bar is not None:
            bar.update(m)
    wall = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    av = samples[n_tr:]
    tau = max(integrated_autocorrelation_time(av[:, 1]), integrated_autocorrelation_time(av[:, 0]))
    nb = choose_n_blocks(n_av, tau)
    nu0_1 = float(units.nu0(n, 1.0, _SIGMA))

    def obs(mm: np.ndarray) -> np.ndarray:
        Ta, a2, nc = mm
        zeta = 2.0 * (1.0 / math.sqrt(Ta) - 1.0) / h  # Haff: sqrt(T0/T) = 1 + zeta0 t/2
        rate = 2.0 * nc / (N * h)
        return np.array([a2, zeta / nu0_1, rate / nu_c1])

    val, err = jackknife(block_means(av, nb), obs)
    keys = ("alpha2", "zeta_over_nu0", "collision_rate_ratio")
    params = dict(e=e, phi=phi, n_particles=N, dt=dt, t_transient=t_transient,
                  t_average=t_average, seed=seed, uniform_k=bool(uniform_k))
    diag = dict(n_blocks=nb, tau_int=tau * dt, n_collisions=int(counts[0]),
                acceptance=float(counts[0]) / max(1, int(counts[1])), wall_time=wall)
    return HomogeneousCoolingResult(params=params, values=dict(zip(keys, map(float, val))),
                                    errors=dict(zip(keys, map(float, err))), diagnostics=diag)
