"""Checks of the homogeneous DSMC solver (docs/theory.md §1, §4, docs/homogeneous.md; issue 5).

Every check compares against an independent reference: exact conservation laws, closed
forms (collision rule, Maxwellian collision rate, Haff's law with the measured alpha2,
the microcanonical kurtosis of a finite elastic gas, the exact streaming ODE) or the
first-Sonine theory with an honest band.  Small particle numbers and fixed seeds keep
the whole file at a few tens of seconds after numba compilation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granhydro import units
from granhydro.dsmc import (elastic_collision_rate, haff_zeta_over_nu0, run_homogeneous_cooling,
                            run_homogeneous_shear, van_noije_ernst_alpha2)
from granhydro.dsmc import kernels
from granhydro.dsmc.statistics import block_average, integrated_autocorrelation_time, jackknife
from granhydro.errors import NoSteadyStateError, ParameterError


def _random_contact(rng):
    """Random velocities and a unit k with g.k > 0."""
    while True:
        v1, v2 = rng.standard_normal(3), rng.standard_normal(3)
        k = rng.standard_normal(3)
        k /= np.linalg.norm(k)
        if np.dot(v1 - v2, k) > 0:
            return v1, v2, k


@pytest.mark.parametrize("e", [1.0, 0.9, 0.5, 0.1])
def test_binary_collision_exact(e):
    """docs/theory.md §1: momentum conserved, energy loss (1-e^2)/4 (g.k)^2, g'.k = -e g.k."""
    rng = np.random.default_rng(11)
    for _ in range(50):
        v1, v2, k = _random_contact(rng)
        p0 = v1 + v2
        e0 = 0.5 * (v1 @ v1 + v2 @ v2)
        gk = np.dot(v1 - v2, k)
        a, b = v1.copy(), v2.copy()
        ret = kernels.binary_collision(a, b, k, e)
        assert ret == pytest.approx(gk, rel=1e-14)
        np.testing.assert_allclose(a + b, p0, rtol=0, atol=1e-14)
        e1 = 0.5 * (a @ a + b @ b)
        assert e1 - e0 == pytest.approx(-(1 - e * e) / 4 * gk**2, rel=1e-12, abs=1e-14)
        assert np.dot(a - b, k) == pytest.approx(-e * gk, rel=1e-12, abs=1e-14)
        # tangential relative velocity unchanged (smooth spheres)
        t0 = (v1 - v2) - gk * k
        t1 = (a - b) - np.dot(a - b, k) * k
        np.testing.assert_allclose(t1, t0, atol=1e-13)


def test_shifted_collision_energy_and_momentum():
    """Enskog shift: g = C1 - C2 - s k_y e_x; dE = -(1-e^2)/4 (g.k)^2 - (1+e)/2 (g.k) s k_x k_y."""
    rng = np.random.default_rng(5)
    e, s = 0.8, 0.7
    n_done = 0
    while n_done < 50:
        v1, v2 = rng.standard_normal(3), rng.standard_normal(3)
        k = rng.standard_normal(3)
        k /= np.linalg.norm(k)
        g = v1 - v2 - np.array([s * k[1], 0.0, 0.0])
        gk = g @ k
        if gk <= 0:
            continue
        a, b = v1.copy(), v2.copy()
        de = kernels.shifted_collision(a, b, k, e, s)
        np.testing.assert_allclose(a + b, v1 + v2, atol=1e-14)
        expected = -(1 - e * e) / 4 * gk**2 - (1 + e) / 2 * gk * s * k[0] * k[1]
        assert de == pytest.approx(expected, rel=1e-12, abs=1e-13)
        assert 0.5 * (a @ a + b @ b - v1 @ v1 - v2 @ v2) == pytest.approx(expected, rel=1e-12,
                                                                          abs=1e-13)
        n_done += 1


@pytest.mark.parametrize("shift,uniform_k", [(0.0, False), (0.0, True), (0.5, True)])
def test_collide_cell_conservation(shift, uniform_k):
    """Many collisions: total momentum exact; reported energy change equals the real one."""
    rng = np.random.default_rng(2)
    N = 400
    v = rng.standard_normal((N, 3)) + np.array([3.0, -1.0, 0.5])  # non-zero mean on purpose
    p0 = v.sum(axis=0)
    E0 = 0.5 * (v * v).sum()
    members = np.arange(N)
    nc, nd, de = kernels.collide_cell(v, members, N, 5.0, 1.0 / (N - 1), 1.0, 0.7, shift,
                                      uniform_k, rng)
    assert nc > 500 and nd >= nc
    np.testing.assert_allclose(v.sum(axis=0), p0, rtol=0, atol=1e-10)
    assert 0.5 * (v * v).sum() - E0 == pytest.approx(de, rel=1e-10)
    # elastic and unshifted: energy exactly conserved
    if shift == 0.0:
        E1 = 0.5 * (v * v).sum()
        kernels.collide_cell(v, members, N, 5.0, 1.0 / (N - 1), 1.0, 1.0, 0.0, uniform_k, rng)
        assert 0.5 * (v * v).sum() == pytest.approx(E1, rel=1e-12)


def _pair_rate_quadrature(g, s, m=1200):
    """sigma = 1: integral over the unit sphere of (g(k).k)_+, g(k) = g - s k_y e_x."""
    mu = (np.arange(m) + 0.5) / m * 2 - 1  # cos(theta), midpoint rule
    ph = (np.arange(2 * m) + 0.5) / (2 * m) * 2 * np.pi
    MU, PH = np.meshgrid(mu, ph, indexing="ij")
    st = np.sqrt(1 - MU**2)
    kx, ky, kz = st * np.cos(PH), st * np.sin(PH), MU
    gk = g[0] * kx + g[1] * ky + g[2] * kz - s * kx * ky
    return np.maximum(gk, 0).sum() * (2.0 / m) * (2 * np.pi / (2 * m))


@pytest.mark.parametrize("shift,uniform_k", [(0.0, False), (0.0, True), (1.5, False),
                                             (1.5, True)])
def test_pair_collision_rate_exact(shift, uniform_k):
    """Two particles: the first-collision time is exponential with the exact rate
    pair_factor * sigma^2 * integral (g(k).k)_+ dk (quadrature; pi |g| without shift), so
    P(no collision in dt) = exp(-rate dt) for every sampler, with and without the shift."""
    g = np.array([0.8, -0.3, 0.4])
    lam = _pair_rate_quadrature(g, shift)
    if shift == 0.0:
        assert lam == pytest.approx(np.pi * np.linalg.norm(g), rel=1e-4)
    dt = 1.0 / lam
    rng = np.random.default_rng(12)
    members = np.arange(2)
    trials, none = 20000, 0
    for _ in range(trials):
        v = np.array([0.5 * g, -0.5 * g]) + np.array([0.1, 0.2, -0.3])
        nc, _, _ = kernels.collide_cell(v, members, 2, dt, 1.0, 1.0, 0.9, shift, uniform_k, rng)
        none += nc == 0
    p = none / trials
    err = math.sqrt(p * (1 - p) / trials)
    assert abs(p - math.exp(-1.0)) < 4 * err


def test_stream_shear_matches_ode():
    """Exact streaming vs a numerical solution of dC/dt = -gamma C_y e_x - C/tau (docs/homogeneous.md)."""
    gamma, t = 2.0, 1.7
    c0 = np.array([[0.3, -1.2, 0.8], [1.0, 2.0, -0.5]])
    for tau in (3.0, math.inf):
        v = c0.copy()
        kernels.stream_shear(v, t, gamma, 1.0 / tau)

        def f(_t, c, tau=tau):
            return np.array([-gamma * c[1] - c[0] / tau, -c[1] / tau, -c[2] / tau])

        for i in range(2):
            sol = solve_ivp(f, (0, t), c0[i], rtol=1e-11, atol=1e-12)
            np.testing.assert_allclose(v[i], sol.y[:, -1], rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("uniform_k", [False, True])
def test_elastic_collision_rate(uniform_k):
    """Elastic equilibrium: collisions per particle and time = 4 n sigma^2 sqrt(pi T)."""
    r = run_homogeneous_cooling(1.0, n_particles=1000, t_average=400.0, seed=4,
                                uniform_k=uniform_k)
    ratio, err = r.values["collision_rate_ratio"], r.errors["collision_rate_ratio"]
    assert 0 < err < 0.004
    assert abs(ratio - 1.0) < 4 * err + 1e-3  # 1e-3: O(1/N) microcanonical correction bound
    assert r.values["zeta_over_nu0"] == 0.0  # e = 1: no energy loss at all
    # the helper the ratio refers to is the closed form
    assert elastic_collision_rate(2.0, 3.0) == pytest.approx(8 * math.sqrt(3 * math.pi))


def test_finite_n_elastic_kurtosis_is_microcanonical():
    """Elastic N-particle Kac gas with fixed energy and momentum samples the uniform measure
    on its shell: <C^4>/(15 T^2) - 1 = -2/(3N - 1) exactly (Beta marginal)."""
    N = 30
    n = units.number_density(0.01)
    rng = np.random.default_rng(8)
    v = rng.standard_normal((N, 3))
    v -= v.mean(axis=0)
    h = 0.5 / elastic_collision_rate(n, 1.0)
    steps = 40000
    samples = np.empty((steps, 3))
    kernels.run_cooling_steps(v, steps, h, n / (N - 1), 1.0, 1.0, False, rng, samples,
                              np.zeros(2, dtype=np.int64))
    a2 = samples[2000:, 1]
    m, err = block_average(a2, 40)
    exact = -2.0 / (3 * N - 1)
    assert err < 0.004  # resolves the finite-N value (-0.0225) from zero
    assert abs(m - exact) < 4 * err


@pytest.fixture(scope="module")
def hcs_05():
    return run_homogeneous_cooling(0.5, n_particles=1000, t_average=1500.0, seed=7)


@pytest.fixture(scope="module")
def hcs_09():
    return run_homogeneous_cooling(0.9, n_particles=1000, t_average=1500.0, seed=7)


@pytest.mark.parametrize("which,e", [("hcs_05", 0.5), ("hcs_09", 0.9)])
def test_hcs_alpha2_against_van_noije_ernst(which, e, request):
    """Scaling state kurtosis vs first Sonine (docs/theory.md §4).

    The first-Sonine value neglects a3 and alpha2^2 terms; published DSMC of the
    homogeneous cooling state lies ~5-15 % below it for 0.5 <= e <= 0.9.  The band is
    therefore 20 % of |alpha2_vNE| plus 4 standard errors; the sign (set by 1 - 2 e^2) and
    the magnitude must be right.
    """
    r = request.getfixturevalue(which)
    a2, err = r.values["alpha2"], r.errors["alpha2"]
    ref = van_noije_ernst_alpha2(e)
    assert err < 0.2 * abs(ref)
    assert np.sign(a2) == np.sign(ref)
    assert abs(a2 - ref) < 0.2 * abs(ref) + 4 * err


@pytest.mark.parametrize("which,e", [("hcs_05", 0.5), ("hcs_09", 0.9)])
def test_haff_cooling_rate_with_measured_alpha2(which, e, request):
    """dT/dt = -zeta T, zeta = (5/12)(1-e^2)(1+3 alpha2/16) nu0 with the measured alpha2.

    Tolerance: 4 combined standard errors plus 0.3 % for the neglected alpha2^2 and a3
    terms.  At e = 0.5 the alpha2 correction (~1 %) is resolved: zeta differs from the
    Maxwellian value by more than 4 standard errors.
    """
    r = request.getfixturevalue(which)
    z, zerr = r.values["zeta_over_nu0"], r.errors["zeta_over_nu0"]
    a2, aerr = r.values["alpha2"], r.errors["alpha2"]
    ref = haff_zeta_over_nu0(e, a2)
    ref_err = 5 / 12 * (1 - e * e) * 3 / 16 * aerr
    assert abs(z - ref) < 4 * math.hypot(zerr, ref_err) + 3e-3 * ref
    if e == 0.5:
        assert abs(z - haff_zeta_over_nu0(e, 0.0)) > 4 * zerr


def test_shear_energy_balance_and_reproducibility():
    """Steady uniform shear: shear work = drag loss + collisional dissipation (exact energy
    balance, up to the window's end-point energy difference); same seed, same numbers."""
    kw = dict(n_particles=300, dt=0.02, t_transient=30.0, t_average=150.0)
    r = run_homogeneous_shear(0.7, 20.0, 0.01, seed=3, **kw)
    assert r.steady and r.state == "steady"
    work = -r.P_star[0, 1]
    rhs = 3 * r.values["T_star"] / 20.0 - r.diagnostics["collisional_power"]
    assert work == pytest.approx(rhs, rel=1e-2)
    # drag matters at St = 20: the balance would fail by > 10 % without it
    assert 3 * r.values["T_star"] / 20.0 > 0.1 * work
    # mu* of eq. (15) with the material density: mu* = phi (-P*_xy)
    assert r.values["mu_star"] == pytest.approx(0.01 * work, rel=1e-12)
    for key in ("T_star", "mu_star", "N1", "N2", "alpha2"):
        assert np.isfinite(r.errors[key]) and r.errors[key] > 0
    r2 = run_homogeneous_shear(0.7, 20.0, 0.01, seed=3, **kw)
    assert r2.values == r.values and r2.errors == r.errors
    r3 = run_homogeneous_shear(0.7, 20.0, 0.01, seed=4, **kw)
    assert r3.values["T_star"] != r.values["T_star"]


@pytest.mark.parametrize("shift", [False, True])
def test_constant_g0_is_the_collision_rate_factor(shift):
    """In a homogeneous state the Enskog collision rate is ``g0`` times the dilute one at the
    same density (Chapman & Cowling, ch. 16), so ``(phi, g0 = 2)`` runs the trajectory of
    ``(2 phi, g0 = 1)`` (the contact shift does not depend on the density): the same T*
    series bit for bit (``n(0.1) = 2 n(0.05)`` exactly in floating point); ``g0 = 1`` is the
    default, bit for bit."""
    kw = dict(n_particles=300, dt=0.02, t_transient=10.0, t_average=40.0, seed=7,
              T0_star=300.0, enskog_shift=shift, on_unsteady="return")
    a = run_homogeneous_shear(0.9, 10.0, 0.05, g0=2.0, **kw)
    b = run_homogeneous_shear(0.9, 10.0, 0.1, **kw)
    np.testing.assert_array_equal(a.T_star_series, b.T_star_series)
    assert a.values["T_star"] == b.values["T_star"] and a.params["g0"] == 2.0
    c = run_homogeneous_shear(0.9, 10.0, 0.05, **kw)
    d = run_homogeneous_shear(0.9, 10.0, 0.05, g0=1.0, **kw)
    np.testing.assert_array_equal(c.T_star_series, d.T_star_series)


def test_quenched_state_is_reported_not_hidden():
    """Strong drag (St = 2, e = 0.5): no ignited state; T* decays (collisions die out as
    sqrt(T), drag empties the distribution), so the solver must refuse a steady value."""
    kw = dict(n_particles=200, dt=0.05, t_transient=5.0, t_average=40.0, seed=1, T0_star=200.0)
    with pytest.raises(NoSteadyStateError, match="quench"):
        run_homogeneous_shear(0.5, 2.0, 0.01, **kw)
    r = run_homogeneous_shear(0.5, 2.0, 0.01, on_unsteady="return", **kw)
    assert not r.steady and r.state == "quenched"
    # without collisions C_y ~ exp(-t/tau) and C_x ~ t exp(-t/tau): T collapses by
    # orders of magnitude within a few tau_v = 1/gamma_dot
    assert r.T_star_series[-1] < 1e-2 * 200.0


@pytest.mark.parametrize("kwargs,name", [
    (dict(e=0.0), "e"), (dict(e=1.2), "e"), (dict(St=0.0), "St"), (dict(St=-3.0), "St"),
    (dict(phi=0.0), "phi"), (dict(phi=0.6), "phi"), (dict(n_particles=10), "n_particles"),
    (dict(n_particles=100.5), "n_particles"), (dict(dt=0.0), "dt"), (dict(dt=-1.0), "dt"),
    (dict(t_average=0.0), "t_average"), (dict(on_unsteady="ignore"), "on_unsteady"),
    (dict(e=float("nan")), "e"), (dict(g0=0.0), "g0"), (dict(g0=-1.0), "g0"),
    (dict(g0=float("nan")), "g0"), (dict(g0=float("inf")), "g0"), (dict(g0=True), "g0"),
])
def test_bad_input(kwargs, name):
    args = dict(e=0.9, St=10.0, phi=0.01)
    args.update({k: kwargs.pop(k) for k in list(kwargs) if k in args})
    with pytest.raises(ParameterError, match=name):
        run_homogeneous_shear(args["e"], args["St"], args["phi"], **kwargs)


def test_bad_input_cooling():
    with pytest.raises(ParameterError, match="e"):
        run_homogeneous_cooling(1.5)
    with pytest.raises(ParameterError, match="n_particles"):
        run_homogeneous_cooling(0.9, n_particles=5)


def test_statistics_on_known_process():
    """Block error and autocorrelation time of an AR(1) process with known values."""
    rng = np.random.default_rng(0)
    a, n = 0.9, 200000
    x = np.empty(n)
    x[0] = 0.0
    noise = rng.standard_normal(n)
    for i in range(1, n):
        x[i] = a * x[i - 1] + noise[i]
    tau_exact = 0.5 * (1 + a) / (1 - a)  # 9.5 samples
    assert integrated_autocorrelation_time(x) == pytest.approx(tau_exact, rel=0.15)
    var = 1.0 / (1 - a * a)
    err_exact = math.sqrt(2 * tau_exact * var / n)
    m, err = block_average(x, 40)
    assert err == pytest.approx(err_exact, rel=0.35)
    # jackknife of a linear function reproduces the block error
    b = x[: n // 40 * 40].reshape(40, -1).mean(axis=1)[:, None]
    val, jerr = jackknife(b, lambda mm: 2.0 * mm)
    assert jerr[0] == pytest.approx(2 * err, rel=1e-10)
