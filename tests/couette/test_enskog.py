"""Enskog terms in the 1-D moment scheme (granhydro.couette.enskog, docs/enskog.md §6).

Independent references: the homogeneous Enskog steady state of uniform shear
(:func:`granhydro.homogeneous.steady_shear`, ``enskog="second"``: a different solver of the
particle-frame productions, which the Couette terms must reproduce through the contact-point
source, the flux and the frame terms (E4)); the steady momentum balance (uniform total shear
stress ``P_xy + P^c_xy`` between walls without drag); the exact discrete energy identity of an
elastic Lees–Edwards cell (``chi_aa = 0`` at e = 1: the Enskog terms only move energy and do
the work of the collisional stress at the periodic images); the Boltzmann scheme itself.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from granhydro import units
from granhydro.case import case_from_dict, load_case
from granhydro.couette.drivers import run_case, steady_state
from granhydro.couette.enskog import add_enskog_rate, cell_terms
from granhydro.couette.kernels import fill_ghosts, rhs
from granhydro.couette.model import CouetteModel
from granhydro.couette.newton import jacobian_blocks, newton_steady
from granhydro.couette.scheme import CouetteScheme
from granhydro.errors import CaseFileError
from granhydro.homogeneous import steady_shear
from granhydro.kinetics.enskog_sources import PC, UniformShearSeries, couette_coefficients

CASES = Path(__file__).resolve().parents[2] / "cases"


def _uniform(scheme, st):
    """Uniform primitive state of a homogeneous ShearState on the Lees–Edwards cell."""
    m = scheme.model
    rho = m.rho
    P = st.P_star_kinetic * rho   # reduced units: velocity unit 1, so P = rho P*
    u = np.array([rho, 0.0, 0.0, P[0, 0], P[1, 1], P[2, 2], P[0, 1], 0.0, 0.0, st.alpha2])
    U = np.repeat(u[: len(m.fields), None], m.N, axis=1)
    U[1] = m.gamma_dot * scheme.y
    return U


def _padded(model, U):
    """A primitive state (nf, N) with the scheme's two ghost cells on each side."""
    nf, N = U.shape
    Up = np.empty((nf, N + 4))
    Up[:, 2:-2] = U
    lo, hi = model.wall_data()
    fill_ghosts(Up, model.tag, model.bc[0], model.bc[1], model.shear_shift, lo, hi)
    return Up


def _terms(model, U):
    """Cell values of chi (gradient part) and theta_y of a primitive state (nf, N)."""
    N = U.shape[1]
    Up = _padded(model, U)
    chi = np.zeros((7, N + 4))
    th = np.zeros((9, N + 4))
    cell_terms(Up, model.dy, couette_coefficients(model.e), model.g0, True, chi, th)
    return chi[:, 2:-2], th[:, 2:-2]


@pytest.mark.parametrize("level, phi, e, St, g0", [
    ("G14", 0.05, 0.9, 10.0, 1.0),
    ("G14", 0.01, 0.7, math.inf, 1.0),
    ("G14", 0.05, 0.7, 10.0, 1.3),
    ("G13", 0.03, 0.8, 20.0, 1.0),
    ("R14", 0.05, 0.9, 10.0, 1.0),
    ("R14", 0.05, 0.7, 10.0, 1.3),
])
def test_lees_edwards_state_is_the_homogeneous_enskog_state(level, phi, e, St, g0):
    """Newton on the full scheme (Lees–Edwards cell) from the Boltzmann state converges to
    the homogeneous Enskog state with the productions to s^2 (the Couette kernel's order).
    R14 equals G14 in uniform states, so its reference is G14's homogeneous state."""
    m = CouetteModel(level=level, geometry="uniform_shear", H=20.0, N=16, e=e, St=St, phi=phi,
                     g0=g0, enskog=True, limiter="central")
    s = CouetteScheme(m)
    hom = "G14" if level == "R14" else level
    boltz = steady_shear(e, St, phi, model=hom, g0=g0)
    res = newton_steady(m, _uniform(s, boltz), tolerance=1e-11, dtau0=1e8)
    U = res.state
    ref = steady_shear(e, St, phi, model=hom, g0=g0, enskog="second")
    p = U[3:6].sum(axis=0) / 3
    T_star = (p / U[0]) / units.shear_unit(units.GAMMA_DOT_REDUCED)
    assert np.ptp(T_star) < 1e-12 * T_star[0]
    assert T_star[0] == pytest.approx(ref.T_star, rel=1e-10)
    assert abs(T_star[0] / boltz.T_star - 1) > 1e-3    # the Enskog terms did something
    np.testing.assert_allclose(U[3:7, 0] / p[0],
                               np.array([ref.P_star_kinetic[0, 0], ref.P_star_kinetic[1, 1],
                                         ref.P_star_kinetic[2, 2], ref.P_star_kinetic[0, 1]])
                               / ref.T_star, rtol=1e-10, atol=1e-12)
    if hom == "G14":
        assert U[9, 0] == pytest.approx(ref.alpha2, rel=1e-9)
    # the scheme's collisional stress is the uniform-shear series cut at s (flux order 1)
    _, th = _terms(m, U)
    rho, T = U[0, 0], p[0] / U[0, 0]
    Pi = np.array([[U[3, 0], U[6, 0], 0.0], [U[6, 0], U[4, 0], 0.0], [0.0, 0.0, U[5, 0]]]) / p[0]
    Fn = UniformShearSeries(e).coefficients(Pi - np.eye(3), (0.0, 0.0, 0.0),
                                            U[9, 0] if hom == "G14" else 0.0)
    sh = m.gamma_dot / math.sqrt(T)
    Pc = rho * (g0 * rho) * T * (Fn[0, PC] + sh * Fn[1, PC])   # K sigma T, K = g0 n rho
    np.testing.assert_allclose(th[:2, 0], Pc[[1, 3]], rtol=1e-10)
    assert abs(Pc[1] / (ref.P_star_collisional[0, 1] * rho) - 1) < 1e-9   # odd in s


def test_elastic_energy_identity_and_momentum_conservation():
    """Lees–Edwards cell, e = 1, a smooth random perturbation of every field: the Enskog terms
    conserve mass and momentum exactly and change the energy only by the work of the
    collisional shear stress at the images, -Delta (P^c_xy,0 + P^c_xy,N-1)/2 per unit area."""
    m = CouetteModel(level="G14", geometry="uniform_shear", H=30.0, N=24, e=1.0, St=10.0,
                     phi=0.05, g0=1.2, enskog=True)
    s = CouetteScheme(m)
    U = _uniform(s, steady_shear(1.0, 10.0, 0.05, g0=1.2))
    rng = np.random.default_rng(7)
    k = 2 * np.pi / m.H
    for f in range(U.shape[0]):
        amp = 0.05 * (abs(U[f]).max() if f not in (2, 7, 8) else abs(U[4]).max() ** 1.5 / U[0, 0])
        a, b = rng.normal(size=2)
        U[f] = U[f] + amp * (a * np.sin(k * s.y) + b * np.cos(2 * k * s.y))
    V = s.hybrid(U)
    E = s.add_enskog(V, np.zeros_like(V))
    assert np.all(E[0] == 0.0)
    scale = np.abs(E).max(axis=1)
    assert abs(E[1].sum()) < 1e-12 * scale[1] * m.N and abs(E[2].sum()) < 1e-12 * scale[2] * m.N
    dE = (U[1] * E[1] + U[2] * E[2] + 0.5 * (E[3] + E[4] + E[5])).sum() * m.dy
    _, th = _terms(m, U)
    work = -m.shear_shift * 0.5 * (th[0, 0] + th[0, -1])
    assert dE == pytest.approx(work, rel=1e-10)
    assert abs(work) > 1e-3 * np.abs(U[1] * E[1]).sum() * m.dy   # not a trivial identity


@pytest.mark.parametrize("level", ["G14", "R14"])
def test_total_shear_stress_is_uniform_between_maxwell_walls(level):
    """Dry flow (St = inf) between Maxwell walls: steady momentum makes P_xy + P^c_xy uniform;
    the kinetic part alone is not (collisional share 10 % at phi = 0.05)."""
    c = load_case(CASES / "couette_dry_thermal.toml")   # H = 10 lambda, N = 100, e = 0.9
    phi = 0.05
    m = dataclasses.replace(c.model, level=level, enskog=True, g0=1.0, phi=phi,
                            H=c.model.H * 0.01 / phi, T_w_star=1000.0 * (0.01 / phi) ** 2)
    r = steady_state(m, T_star=40.0)
    _, th = _terms(m, r.state)
    Pk = r.state[6]
    tot = Pk + th[0]
    assert 0.08 < np.mean(th[0] / Pk) < 0.12
    assert np.ptp(tot) / abs(tot.mean()) < 1e-3 < 0.01 < np.ptp(Pk) / abs(Pk.mean())


def test_enskog_off_is_the_boltzmann_scheme_bit_for_bit():
    """enskog = false: the scheme's rate and Jacobian are those of the Boltzmann kernel, and
    enskog = true adds exactly the Enskog terms."""
    kw = dict(level="G14", geometry="couette", walls="maxwell", H=40.0, N=20, e=0.8, St=10.0,
              phi=0.03, T_w_star=50.0, limiter="central")
    off = CouetteScheme(CouetteModel(**kw))
    on = CouetteScheme(CouetteModel(**kw, enskog=True))
    assert off.enskog_args is None
    U = _uniform(off, steady_shear(0.8, 10.0, 0.03))
    U[3] *= 1 + 0.1 * np.cos(np.pi * off.y / 40.0)
    V = off.hybrid(U)
    raw = np.empty_like(V)
    rhs(V, off.y, *off.kernel_args, raw)
    assert np.array_equal(off.rate_data(V), raw)
    E = on.add_enskog(V, np.zeros_like(V))
    np.testing.assert_allclose(on.rate_data(V), raw + E, rtol=0, atol=1e-13 * np.abs(raw).max())
    sc = np.abs(V).max(axis=1)
    sc[sc == 0] = sc[4]        # u_y, q vanish here: a stress scale
    J_on = jacobian_blocks(on, V, sc)
    J_off = jacobian_blocks(off, V, sc)
    # the Enskog Jacobian: by differences of the Enskog rate alone, one column
    h = 1e-6 * sc[4]
    Vp = V.copy()
    Vp[4, 7] += h
    Vm = V.copy()
    Vm[4, 7] -= h
    dE = (on.add_enskog(Vp, np.zeros_like(V)) - on.add_enskog(Vm, np.zeros_like(V))) / (2 * h)
    for d in range(-2, 3):
        np.testing.assert_allclose(J_on[7 - d, 2 + d, :, 4] - J_off[7 - d, 2 + d, :, 4],
                                   dE[:, 7 - d], rtol=1e-5, atol=1e-7 * np.abs(dE).max())


def test_case_key_and_errors(tmp_path):
    base = {"model": {"level": "G14", "e": 0.9, "St": 10.0, "phi": 0.02, "enskog": True},
            "geometry": {"kind": "uniform_shear", "H_lambda": 4.0, "N": 16},
            "initial": {"T_star": 300.0}, "run": {"solver": "steady", "tolerance": 1e-10}}
    c = case_from_dict(base)
    assert c.model.enskog and c.model.g0 == pytest.approx(0.99 / 0.98**3, rel=1e-14)
    assert case_from_dict({**base, "model": {**base["model"], "enskog": False}}).model.g0 == 1.0
    assert case_from_dict({**base, "model": {**base["model"], "g0": 1.5}}).model.g0 == 1.5
    s = run_case(c, tmp_path / "r.h5")
    ref = steady_shear(0.9, 10.0, 0.02, enskog="second")   # Carnahan-Starling g0
    U = s.state
    T_star = U[3:6, 0].sum() / 3 / U[0, 0] / units.shear_unit(units.GAMMA_DOT_REDUCED)
    assert T_star == pytest.approx(ref.T_star, rel=1e-9)
    # G10 picks IMEX time marching (hyperbolic in shear), which carries the Enskog terms
    g10 = {**base, "model": {**base["model"], "level": "G10"},
           "run": {"solver": "auto", "tolerance": 1e-10, "t_end": 400.0, "interval": 20.0}}
    s = run_case(case_from_dict(g10), tmp_path / "g10.h5")
    assert s.stop_reason.startswith("steady")
    U = s.state
    T_star = U[3:6, 0].sum() / 3 / U[0, 0] / units.shear_unit(units.GAMMA_DOT_REDUCED)
    ref = steady_shear(0.9, 10.0, 0.02, model="G10", enskog="second")
    assert T_star == pytest.approx(ref.T_star, rel=1e-8)
    # R14 (G14's Enskog terms, docs/enskog.md §6) runs from the case file: in uniform shear
    # it is G14's homogeneous Enskog state
    r14 = {**base, "model": {**base["model"], "level": "R14"}}
    U = run_case(case_from_dict(r14), tmp_path / "r14.h5").state
    T_star = U[3:6, 0].sum() / 3 / U[0, 0] / units.shear_unit(units.GAMMA_DOT_REDUCED)
    assert T_star == pytest.approx(steady_shear(0.9, 10.0, 0.02, enskog="second").T_star,
                                   rel=1e-9)
    a10 = {**base, "model": {**base["model"], "level": "A10"}}
    with pytest.raises(CaseFileError, match="Grad level"):
        run_case(case_from_dict(a10), tmp_path / "a10.h5")


def _lab_frame_errors(N):
    """Relative differences between the Enskog rates of the lab moments rho <c^2 c_x> and
    rho <c^4>, (a) from the scheme's peculiar-frame rates (E5) by the chain rule, and (b) from
    the kernel's chi and theta_y of the lab monomials expanded about u(y), in conservative
    form (``chi_lab - d_y theta_lab``, central differences); a smooth perturbation of every
    field on a Lees–Edwards cell.  (a) = (b) in the continuum, so they differ by O(dy^2)."""
    m = CouetteModel(level="G14", geometry="uniform_shear", H=30.0, N=N, e=0.8, St=10.0,
                     phi=0.05, g0=1.2, enskog=True)
    s = CouetteScheme(m)
    U = _uniform(s, steady_shear(0.8, 10.0, 0.05, g0=1.2))
    P = U[4, 0]
    k = 2 * np.pi / m.H
    amps = [0.1 * U[0, 0], 0.3, 0.2, 0.1 * U[3, 0], 0.1 * P, 0.1 * U[5, 0], 0.1 * abs(U[6, 0]),
            0.05 * P**1.5 / U[0, 0] ** 0.5, 0.05 * P**1.5 / U[0, 0] ** 0.5, 0.05]
    for f, (a, ph) in enumerate(zip(amps, (0.3, 1.1, 2.0, 0.7, 1.9, 2.5, 0.1, 1.4, 2.8, 0.9))):
        U[f] = U[f] + a * np.sin(k * s.y + ph)
    E = s.add_enskog(s.hybrid(U), np.zeros_like(U))
    Up = np.empty((10, N + 4))
    Up[:, 2:-2] = U
    lo, hi = m.wall_data()
    fill_ghosts(Up, m.tag, m.bc[0], m.bc[1], m.shear_shift, lo, hi)
    chi = np.zeros((7, N + 4))
    th = np.zeros((9, N + 4))
    cell_terms(Up, m.dy, couette_coefficients(m.e), m.g0, True, chi, th)
    # (b): lab monomials about u(y) of each padded cell
    ux, uy = Up[1], Up[2]
    u2 = ux**2 + uy**2
    tC2, cC2 = th[2] + th[4] + th[5], chi[0] + chi[2] + chi[3]
    uth = ux * th[0] + uy * th[1]
    th3 = th[6] + 2 * (ux * th[2] + uy * th[3]) + ux * tC2 + u2 * th[0] + 2 * ux * uth
    ch3 = chi[4] + 2 * (ux * chi[0] + uy * chi[1]) + ux * cC2
    th4 = (th[8] + 4 * (ux**2 * th[2] + 2 * ux * uy * th[3] + uy**2 * th[4]) + 2 * u2 * tC2
           + 4 * (ux * th[6] + uy * th[7]) + 4 * u2 * uth)
    ch4 = (chi[6] + 4 * (ux**2 * chi[0] + 2 * ux * uy * chi[1] + uy**2 * chi[2]) + 2 * u2 * cC2
           + 4 * (ux * chi[4] + uy * chi[5]))
    i = np.arange(2, N + 2)
    lab3 = ch3[i] - (th3[i + 1] - th3[i - 1]) / (2 * m.dy)
    lab4 = ch4[i] - (th4[i + 1] - th4[i - 1]) / (2 * m.dy)
    # (a): chain rule of rho <c^2 c_x> = 2 q_x + 2 P_xk u_k + u_x tr P + rho u^2 u_x and
    # rho <c^4> = rho u^4 + 4 u_a u_b P_ab + 2 u^2 tr P + 8 u.q + 15 p^2 (1 + alpha2)/rho
    rho, ux, uy = U[0], U[1], U[2]
    Pxx, Pyy, Pxy, qx, qy, a2 = U[3], U[4], U[6], U[7], U[8], U[9]
    trP = U[3] + U[4] + U[5]
    dux, duy, dtr = E[1] / rho, E[2] / rho, E[3] + E[4] + E[5]
    u2 = ux**2 + uy**2
    udu = ux * dux + uy * duy
    G3 = (2 * E[7] + 2 * (E[3] * ux + E[6] * uy) + 2 * (Pxx * dux + Pxy * duy) + ux * dtr
          + dux * trP + rho * (2 * udu * ux + u2 * dux))
    p = trP / 3
    G4 = (4 * (ux**2 * E[3] + 2 * ux * uy * E[6] + uy**2 * E[4])
          + 8 * (dux * (ux * Pxx + uy * Pxy) + duy * (ux * Pxy + uy * Pyy)) + 4 * udu * trP
          + 2 * u2 * dtr + 8 * (dux * qx + duy * qy) + 8 * (ux * E[7] + uy * E[8])
          + 4 * rho * u2 * udu + 15 * (2 * p * (dtr / 3) * (1 + a2) + p**2 * E[9]) / rho)
    return (np.max(np.abs(G3 - lab3)) / np.max(np.abs(2 * E[7])),
            np.max(np.abs(G4 - lab4)) / np.max(np.abs(15 * p**2 * E[9] / rho)))


def test_heat_flux_and_kurtosis_rows_are_the_lab_frame_balance():
    """The q and alpha2 rows (frame terms theta[d psi/dC] u' and the acceleration by
    P^c') against the conservative lab-frame form: second-order convergence, so the
    continuum expressions agree (a missing or wrong term would leave an O(1) difference)."""
    err = np.array([_lab_frame_errors(N) for N in (48, 96, 192)])
    slopes = np.log2(err[:-1] / err[1:])
    assert np.all((slopes > 1.9) & (slopes < 2.1)), slopes
    assert np.all(err[-1] < 0.03)


def test_time_marching_carries_the_enskog_terms():
    """rk45 (py-pde, through the scheme's rate) relaxes a Lees–Edwards cell from T* = 30 to the
    homogeneous Enskog state (IMEX: tests/couette/test_enskog_imex.py)."""
    from granhydro.couette.drivers import time_march

    m = CouetteModel(level="G14", geometry="uniform_shear", H=20.0, N=16, e=0.9, St=10.0,
                     phi=0.05, g0=1.0, enskog=True)
    r = time_march(m, t_end=200.0, interval=10.0, T_star=30.0, solver="rk45", tolerance=1e-9)
    T_star = r.state[3:6].sum(axis=0) / 3 / r.state[0] / units.shear_unit(units.GAMMA_DOT_REDUCED)
    ref = steady_shear(0.9, 10.0, 0.05, g0=1.0, enskog="second")
    np.testing.assert_allclose(T_star, ref.T_star, rtol=1e-8)


def _cs(phi):
    """Carnahan–Starling g0 (closed form)."""
    return (1 - phi / 2) / (1 - phi) ** 3


@pytest.mark.parametrize("level", ["G14", "R14"])
def test_local_g0_at_a_uniform_density_is_the_constant_g0_of_that_density(level):
    """model.g0 = "local" (docs/enskog.md §6.2): on a Lees–Edwards cell whose density is
    uniform at 1.3 times the mean, with every other field perturbed, the rate is that of the
    constant Carnahan–Starling g0 at phi = 1.3 phi_mean (the scheme with local g0 calls the
    Boltzmann kernel with the mean-phi g0 and corrects it; the reference takes the other g0
    throughout, regularised fluxes included), and not that of the mean-phi g0."""
    phi = 0.05
    kw = dict(level=level, geometry="uniform_shear", H=20.0, N=16, e=0.9, St=10.0, phi=phi,
              enskog=True, limiter="central")
    loc = CouetteScheme(CouetteModel(**kw, g0=_cs(phi), g0_local=True))
    U = _uniform(loc, steady_shear(0.9, 10.0, phi, model="G14"))
    U[0] *= 1.3
    U[3:7] *= 1.3
    k = 2 * np.pi / loc.model.H
    for f in range(1, U.shape[0]):
        amp = 0.05 * (abs(U[f]).max() if f not in (2, 7, 8) else abs(U[4]).max() ** 1.5 / U[0, 0])
        U[f] = U[f] + amp * (np.sin(k * loc.y + f) + 0.5 * np.cos(2 * k * loc.y - f))
    V = loc.hybrid(U)
    R = loc.rate_data(V)
    ref = CouetteScheme(CouetteModel(**kw, g0=_cs(1.3 * phi))).rate_data(V)
    mean = CouetteScheme(CouetteModel(**kw, g0=_cs(phi))).rate_data(V)
    scale = np.abs(ref).max(axis=1)[:, None]
    scale[0] = 1.0
    assert np.all(np.abs(R - ref) <= 1e-11 * scale)
    assert np.abs(mean - ref)[3:].max() > 1e-3 * scale[3:].min()


@pytest.mark.parametrize("level", ["G14", "R14"])
def test_local_g0_keeps_the_total_stresses_uniform_between_maxwell_walls(level):
    """Dry flow between Maxwell walls with the local g0: steady momentum makes the total
    shear and normal stresses P_xy + P^c_xy, P_yy + P^c_yy uniform while g0 varies across the
    channel (denser, cooler walls), and the state differs from the constant-g0 one."""
    from granhydro.couette.enskog import g0_local

    c = load_case(CASES / "couette_dry_thermal.toml")   # H = 10 lambda, N = 100, e = 0.9
    phi = 0.05
    kw = dict(level=level, enskog=True, g0=_cs(phi), phi=phi, H=c.model.H * 0.01 / phi,
              T_w_star=1000.0 * (0.01 / phi) ** 2)
    m = dataclasses.replace(c.model, **kw, g0_local=True)
    U = steady_state(m, T_star=40.0).state
    Uc = steady_state(dataclasses.replace(c.model, **kw), T_star=40.0).state
    G = np.array([g0_local(phi * r / m.rho) for r in U[0]])
    assert np.ptp(G) > 0.01
    _, th = _terms_g0(m, U)
    for kin, col in ((U[6], th[0]), (U[4], th[1])):
        tot = kin + col
        assert np.ptp(tot) / abs(tot.mean()) < 1e-3
    assert np.ptp(U[6] + th[0]) / abs(U[6].mean()) < 1e-3 < np.ptp(U[6]) / abs(U[6].mean())
    assert np.abs(U[4] / Uc[4] - 1).max() > 1e-3   # the local g0 did something


def _terms_g0(model, U):
    """:func:`_terms` with the model's local g0 per padded cell."""
    from granhydro.couette.enskog import cell_terms_g0, g0_local

    N = U.shape[1]
    Up = _padded(model, U)
    G = np.array([g0_local(model.phi / model.rho * r) for r in Up[0]])
    chi = np.zeros((7, N + 4))
    th = np.zeros((9, N + 4))
    cell_terms_g0(Up, model.dy, couette_coefficients(model.e), G, True, True, chi, th)
    return chi[:, 2:-2], th[:, 2:-2]


# --- the walls' collisional terms (model.enskog_walls; docs/enskog.md §6, "Walls") ----------

def _perturbed_wall_state(walls, e, mode, N=24, H=30.0):
    """A G14 state between walls with a smooth random perturbation of every field."""
    m = CouetteModel(level="G14", geometry="couette", walls=walls, H=H, N=N, e=e, St=math.inf,
                     phi=0.05, g0=1.2, enskog=True, enskog_walls=mode, T_w_star=50.0)
    s = CouetteScheme(m)
    U = _uniform(s, steady_shear(e, 10.0, 0.05, g0=1.2))
    rng = np.random.default_rng(11)
    k = 2 * np.pi / m.H
    for f in range(U.shape[0]):
        amp = 0.05 * (abs(U[f]).max() if f not in (2, 7, 8) else abs(U[4]).max() ** 1.5 / U[0, 0])
        a, b = rng.normal(size=2)
        U[f] = U[f] + amp * (a * np.sin(k * s.y) + b * np.cos(2 * k * s.y))
    return m, s, U


@pytest.mark.parametrize("walls", ["specular", "maxwell"])
@pytest.mark.parametrize("mode, H", [("contact", 30.0), ("contact", 4.0),
                                     ("contact_sources", 4.0)])
def test_hard_wall_contact_conserves_mass_momentum_and_energy(walls, mode, H):
    """No pair of centres straddles a wall face, so the collisional transfer moves no mass,
    momentum or energy through it: between walls the Enskog terms change the channel's
    momentum by nothing (to round-off), and in an elastic gas its energy by nothing; with
    e < 1 the energy changes by the gradient part of the collisional dissipation alone,
    (1/2) sum chi_aa dy.  The full rate then changes the momentum only through the walls'
    kinetic stresses (the face values of the wall conditions).  H = 30 has one cell per
    sigma or more (only the wall faces lose their pairs), H = 4 cells of sigma/6 (the faces
    within sigma of a wall lose part of theirs).  The continued fluxes do move momentum
    and energy through Maxwell walls (the ghost cells' collisional stress)."""
    for e in (1.0, 0.8):
        m, s, U = _perturbed_wall_state(walls, e, mode, H=H)
        V = s.hybrid(U)
        E = s.add_enskog(V, np.zeros_like(V))
        scale = np.abs(E).max(axis=1)
        assert np.all(E[0] == 0.0)
        assert abs(E[1].sum()) < 1e-12 * scale[1] * m.N
        assert abs(E[2].sum()) < 1e-12 * scale[2] * m.N
        dE = (U[1] * E[1] + U[2] * E[2] + 0.5 * (E[3] + E[4] + E[5])).sum() * m.dy
        ref = 0.0
        if e < 1.0:
            chi, _ = _terms(m, U)
            ref = 0.5 * (chi[0] + chi[2] + chi[3]).sum() * m.dy
            assert abs(ref) > 1e-6 * np.abs(U[1] * E[1]).sum() * m.dy
        if e == 1.0 or mode == "contact":   # (the production deficit dissipates too)
            assert abs(dE - ref) < 1e-11 * np.abs(U[1] * E[1]).sum() * m.dy
        # full rate: the momentum changes by the walls' kinetic stresses only (St = inf)
        R = s.rate_data(V)
        Up = np.empty((U.shape[0], m.N + 4))
        Up[:, 2:-2] = U
        lo, hi = m.wall_data()
        fill_ghosts(Up, m.tag, m.bc[0], m.bc[1], m.shear_shift, lo, hi)
        for row, k in ((1, 6), (2, 4)):
            f_lo = 0.5 * (Up[k, 1] + Up[k, 2])
            f_hi = 0.5 * (Up[k, -2] + Up[k, -3])
            tol = 1e-12 * (np.abs(R[row]).sum() * m.dy + abs(f_lo) + abs(f_hi))
            assert abs(R[row].sum() * m.dy - (f_lo - f_hi)) < tol
    m, s, U = _perturbed_wall_state("maxwell", 1.0, "continue", H=H)
    E = s.add_enskog(s.hybrid(U), np.zeros_like(U))
    assert abs(E[2].sum()) > 1e-3 * np.abs(E[2]).max()


def test_contact_weight_and_missing_pair_share():
    """The share of the pairs across a plane at distance d from a hard wall, against a
    Monte Carlo of the pairs (|k_y| with the density 3 k_y^2, the lower centre uniform on the
    segment), and the mean share of the pairs the wall cuts off per cell, against a
    quadrature of max(0, 1 - 2 d)."""
    from granhydro.couette.enskog import contact_weight, missing_pair_share

    rng = np.random.default_rng(5)
    ky = rng.random(400_000) ** (1.0 / 3.0)            # density 3 k^2 on [0, 1]
    a = rng.random(ky.size) * ky                       # lower centre's depth below the plane
    for d in (0.0, 0.1, 0.37, 0.8, 1.0, 2.0):
        mc = np.mean(a <= d)
        assert contact_weight(d) == pytest.approx(mc, abs=4e-3)
    x = np.linspace(0.0, 2.0, 200_001)
    for d0, d1 in ((0.0, 0.2), (0.1, 0.45), (0.3, 1.3), (0.0, 1.18), (0.6, 0.9)):
        sel = (x >= d0) & (x <= d1)
        ref = np.trapezoid(np.maximum(0.0, 1 - 2 * x[sel]), x[sel]) / (d1 - d0)
        assert missing_pair_share(d0, d1) == pytest.approx(ref, abs=1e-8)


@pytest.mark.parametrize("mode", ["contact", "contact_sources", "continue_sources"])
def test_wall_modes_leave_the_lees_edwards_cell_and_the_boltzmann_scheme_alone(mode):
    """The wall treatments act at walls only: on a Lees–Edwards cell the Enskog rate is the
    default's bit for bit, and without the Enskog terms the option changes nothing."""
    kw = dict(level="G14", geometry="uniform_shear", H=20.0, N=16, e=0.8, St=10.0, phi=0.05,
              g0=1.2, enskog=True)
    a = CouetteScheme(CouetteModel(**kw))
    b = CouetteScheme(CouetteModel(**kw, enskog_walls=mode))
    U = _uniform(a, steady_shear(0.8, 10.0, 0.05, g0=1.2))
    U[4] *= 1 + 0.1 * np.cos(2 * np.pi * a.y / 20.0)
    V = a.hybrid(U)
    assert np.array_equal(a.rate_data(V), b.rate_data(V))
    kw.update(enskog=False, geometry="couette", walls="maxwell", T_w_star=50.0)
    assert CouetteScheme(CouetteModel(**kw, enskog_walls=mode)).enskog_args is None


@pytest.mark.parametrize("mode", ["contact", "contact_sources"])
def test_contact_wall_jacobian_is_the_difference_of_the_rate(mode):
    """Newton's Enskog Jacobian (coloured differences of the rate) in the wall cells, where
    the hard-wall face fluxes act, against central differences of the Enskog rate."""
    kw = dict(level="G14", geometry="couette", walls="maxwell", H=3.0, N=20, e=0.8, St=10.0,
              phi=0.03, T_w_star=50.0, limiter="central")
    off = CouetteScheme(CouetteModel(**kw))
    on = CouetteScheme(CouetteModel(**kw, enskog=True, enskog_walls=mode))
    U = _uniform(off, steady_shear(0.8, 10.0, 0.03))
    U[3] *= 1 + 0.1 * np.cos(np.pi * off.y / 3.0)
    V = off.hybrid(U)
    sc = np.abs(V).max(axis=1)
    sc[sc == 0] = sc[4]
    J_on = jacobian_blocks(on, V, sc)
    J_off = jacobian_blocks(off, V, sc)
    for col, k in ((1, 4), (0, 6), (18, 3)):
        h = 1e-6 * sc[k]
        Vp, Vm = V.copy(), V.copy()
        Vp[k, col] += h
        Vm[k, col] -= h
        dE = (on.add_enskog(Vp, np.zeros_like(V)) - on.add_enskog(Vm, np.zeros_like(V))) / (2 * h)
        for d in range(-2, 3):
            i = col - d
            if not 0 <= i < off.model.N:
                continue
            np.testing.assert_allclose(J_on[i, 2 + d, :, k] - J_off[i, 2 + d, :, k], dE[:, i],
                                       rtol=1e-5, atol=1e-7 * np.abs(dE).max())


def test_hard_wall_stress_is_the_bulk_total_stress_between_maxwell_walls():
    """Dry flow between Maxwell walls with the hard-wall contact: the wall takes only the
    kinetic stress (no pair straddles its face), so the kinetic normal and shear stresses on
    the wall faces (the wall conditions' face values) equal the total stresses
    P + P^c of the bulk (channel centre), and the kinetic normal stress rises towards the
    wall by the collisional share (the excluded-volume effect).  With the continued fluxes
    the wall's stress instead includes the ghost cells' collisional part."""
    c = load_case(CASES / "couette_dry_thermal.toml")   # H = 10 lambda, N = 100, e = 0.9
    phi = 0.05
    res = {}
    for mode in ("contact", "continue"):
        m = dataclasses.replace(c.model, level="G14", enskog=True, g0=1.0, phi=phi,
                                enskog_walls=mode, H=c.model.H * 0.01 / phi,
                                T_w_star=1000.0 * (0.01 / phi) ** 2)
        U = steady_state(m, T_star=40.0).state
        _, th = _terms(m, U)
        Up = np.empty((U.shape[0], m.N + 4))
        Up[:, 2:-2] = U
        lo, hi = m.wall_data()
        fill_ghosts(Up, m.tag, m.bc[0], m.bc[1], m.shear_shift, lo, hi)
        c2 = [m.N // 2 - 1, m.N // 2]
        res[mode] = {k: (0.5 * (Up[k, 1] + Up[k, 2]), 0.5 * (Up[k, -2] + Up[k, -3]),
                         np.mean(U[k, c2] + th[j, c2]), np.mean(U[k, c2]))
                     for k, j in ((6, 0), (4, 1))}
    for k in (6, 4):
        lo_w, hi_w, tot, kin = res["contact"][k]
        assert lo_w == pytest.approx(tot, rel=2e-4) and hi_w == pytest.approx(tot, rel=2e-4)
        assert abs(tot / kin - 1) > 0.05
        lo_w, _, tot, _ = res["continue"][k]
        assert abs(lo_w / tot - 1) > 0.05


def test_enskog_walls_case_key():
    base = {"model": {"level": "G14", "phi": 0.02, "enskog": True},
            "geometry": {"kind": "couette", "H_lambda": 4.0, "N": 16}}
    assert case_from_dict(base).model.enskog_walls == "continue"
    for mode in ("contact", "contact_sources", "continue_sources"):
        c = case_from_dict({**base, "model": {**base["model"], "enskog_walls": mode}})
        assert c.model.enskog_walls == mode
    with pytest.raises(CaseFileError, match="model.enskog_walls"):
        case_from_dict({**base, "model": {**base["model"], "enskog_walls": "mirror"}})
    with pytest.raises(CaseFileError, match="model.enskog_walls"):
        case_from_dict({**base, "model": {**base["model"], "enskog": False,
                                          "enskog_walls": "contact"}})
    with pytest.raises(CaseFileError, match="model.enskog_walls"):
        case_from_dict({**base, "model": {**base["model"], "enskog": "esmc",
                                          "enskog_walls": "contact"},
                        "solver": {"method": "dsmc"}})
