"""R14 in the Couette and homogeneous solvers (docs/regularised.md).

References: G14 (homogeneous states and uniform-shear rates must be G14's to round-off), the
regularised divergence -d_y m, -(1/2) d_y R of the generated kernel (the discrete R14 - G14
rate difference converges to it at second order), the continuous dispersion relation
(bounded growth), the eigenvalues of the diffusion matrix (step bound), time marching on a
fine grid (decay for R14, growth for G14), the time-marching scheme's own rate (undamped
Newton), and plumbing through the case file and the CLI.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granhydro.couette import stability as S
from granhydro.couette.model import CouetteModel
from granhydro.couette.pde import CouettePDE
from granhydro.homogeneous import steady_shear
from tests.references import perturb_stress_heat

INF = math.inf


@pytest.mark.parametrize("e,St", [(0.9, INF), (0.7, 10.0), (0.5, 20.0)])
def test_homogeneous_states_equal_g14(e, St):
    a = steady_shear(e, St, 0.01, model="G14")
    b = steady_shear(e, St, 0.01, model="R14")
    assert b.alpha2 == pytest.approx(a.alpha2, rel=1e-13, abs=1e-15)
    assert np.allclose(b.P(1.0, 2.0), a.P(1.0, 2.0), rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("St", [INF, 10.0])
def test_uniform_shear_rates_equal_g14(St, rng):
    """Lees-Edwards cell: at the uniform state and at perturbed states with uniform
    non-velocity fields (only u varies) R14's discrete rates are G14's exactly."""
    out = {}
    for level in ("G14", "R14"):
        m = S.lees_edwards_model(level, "second", 0.9, St, 0.01, "mc", 0.1, N=16)
        pde = CouettePDE(m)
        U0 = S.discrete_steady_state(m)
        U = U0.copy()
        U[1] += 0.01 * np.sin(2 * math.pi * pde.y / m.H)
        U[2] += 0.01 * np.cos(2 * math.pi * pde.y / m.H)
        out[level] = [pde.rate_data(np.array(pde.state_from_primitive(V).data))
                      for V in (U0, U)]
    for a, b in zip(out["G14"], out["R14"]):
        assert np.array_equal(a, b)


def test_r14_rates_differ_from_g14_by_the_regularised_divergence(rng):
    """Smooth periodic perturbation of P, q and alpha2: R14 - G14 = -d_y m_yab (P rows),
    -(1/2) d_y R_ya (q rows) and -d_y Y_y / (15 rho T^2) (alpha2 row), evaluated here from
    the generated moments on the exact profile with centred differences (second-order
    agreement in dy)."""
    from granhydro.levels._regularised_generated import kurtosis_flux, regularised_flux

    errs = []
    for N in (32, 64):
        rates = {}
        for level in ("G14", "R14"):
            m = S.lees_edwards_model(level, "second", 0.9, INF, 0.01, "central", 4.0 / N, N=N)
            pde = CouettePDE(m)
            U0 = S.discrete_steady_state(m)
            y = pde.y
            kk = 2 * math.pi / m.H
            U = U0.copy()
            U[3] *= 1 + 0.02 * np.sin(kk * y)
            U[6] *= 1 + 0.03 * np.cos(kk * y)
            U[7] = 0.01 * U0[4] ** 1.5 / U0[0] ** 0.5 * np.sin(kk * y + 0.3)
            U[8] = 0.01 * U0[4] ** 1.5 / U0[0] ** 0.5 * np.cos(kk * y)
            U[9] = U0[9] * (1 + 0.05 * np.sin(kk * y - 0.4))
            rates[level] = pde.rate_data(np.array(pde.state_from_primitive(U).data))
        diff = rates["R14"] - rates["G14"]

        def smooth(yv):
            # exact profile of the perturbation above and its derivative
            u = U0[:, 0].copy()
            du = np.zeros_like(u)
            u[3] *= 1 + 0.02 * np.sin(kk * yv)
            du[3] = U0[3, 0] * 0.02 * kk * np.cos(kk * yv)
            u[6] *= 1 + 0.03 * np.cos(kk * yv)
            du[6] = -U0[6, 0] * 0.03 * kk * np.sin(kk * yv)
            a = 0.01 * U0[4, 0] ** 1.5 / U0[0, 0] ** 0.5
            u[7], du[7] = a * np.sin(kk * yv + 0.3), a * kk * np.cos(kk * yv + 0.3)
            u[8], du[8] = a * np.cos(kk * yv), -a * kk * np.sin(kk * yv)
            u[9] = U0[9, 0] * (1 + 0.05 * np.sin(kk * yv - 0.4))
            du[9] = U0[9, 0] * 0.05 * kk * np.cos(kk * yv - 0.4)
            u[1] = 2.0 * yv
            du[1] = 2.0
            return u, du

        def phi(yv):
            u, du = smooth(yv)
            o = np.empty(7)
            regularised_flux(u, du, 0.9, 1.0, 1.0, 1.0, o[:6])
            o[6] = kurtosis_flux(u, du, 0.9, 1.0, 1.0, 1.0)
            return o

        h = 1e-4 * m.H
        dphi = np.array([(phi(yv + h) - phi(yv - h)) / (2 * h) for yv in y]).T
        ref = np.zeros_like(diff)
        ref[3:7] = -dphi[0:4]
        ref[7] = -0.5 * dphi[4]
        ref[8] = -0.5 * dphi[5]
        states = np.array([smooth(yv)[0] for yv in y]).T
        T = (states[3] + states[4] + states[5]) / (3 * states[0])
        ref[9] = -dphi[6] / (15 * states[0] * T * T)
        scale = np.max(np.abs(ref[3:10]), axis=1)
        errs.append(np.max(np.abs(diff[3:10] - ref[3:10]) / scale[:, None]))
        assert np.max(np.abs(diff[:3])) == 0.0
    order = math.log2(errs[0] / errs[1])
    print("errors", errs, "order", order)
    assert errs[1] < 0.01 and order > 1.9


@pytest.mark.parametrize("e,St", [(0.9, INF), (0.9, 10.0)])
def test_dispersion_growth_bounded_and_negative(e, St):
    """docs/regularised.md §4: G14 grows like k |Im c|; R14's growth saturates (k lambda
    1e3 and 1e4 agree) and is negative for the main case's e = 0.9."""
    g14 = S.max_growth(CouetteModel(level="G14", e=e, St=St), [1e3, 1e4])
    r14 = S.max_growth(CouetteModel(level="R14", e=e, St=St), [1.0, 10.0, 1e3, 1e4])
    assert g14[1] > 9 * g14[0] > 0
    assert abs(r14[3] - r14[2]) < 1e-3 * abs(r14[3])
    assert np.all(r14 < 0)


@pytest.mark.parametrize("ax,ay", [(0.0, 0.1), (0.1, 0.05), (0.3, -0.1)])
def test_growth_with_a_heat_flux_is_bounded_for_r14_not_for_its_first_version(ax, ay):
    """docs/regularised.md §4, frozen coefficients: uniform shear (e = 0.9, St = 10) with a
    heat flux q = (ax, ay) rho T^1.5 added, full L(k) of eq. (R9). R14's growth saturates
    (k lambda 1e3 and 1e5 agree); with the first version's kernel (no rho, T gradients in
    R, no kurtosis flux) it grows like sqrt(k) (tenfold over two decades)."""
    from granhydro import units
    from granhydro.couette.stability import dispersion as D
    from granhydro.couette.stability.speeds import transport_jacobian
    from granhydro.levels import _regularised_generated as RG

    e, St = 0.9, 10.0
    m = CouetteModel(level="R14", e=e, St=St, phi=0.01)
    u = D.uniform_shear_primitive("R14", "second", e, St, 0.01, 1.0, 0.0)
    rho, T = u[0], (u[3] + u[4] + u[5]) / (3 * u[0])
    u[7], u[8] = ax * rho * T**1.5, ay * rho * T**1.5
    J = D.source_jacobian("R14", u, 0.0, units.GAMMA_DOT_REDUCED / St, e, True, 1.0)
    A = transport_jacobian("R14", u)
    k = np.array([1e3, 1e5]) / m.mean_free_path
    growth = {}
    for name, kernels in (("R14", (RG.regularised_flux, RG.kurtosis_flux)),
                          ("first", (RG.regularised_flux_nonequilibrium, None))):
        B, _, N = D._regularisation("R14", u, e, 1.0, kernels=kernels)
        growth[name] = [np.linalg.eigvals(J - 1j * kk * A - kk * kk * (B @ N)).real.max()
                        / m.gamma_dot for kk in k]
    r, f = growth["R14"], growth["first"]
    assert abs(r[1] - r[0]) < 1e-2 * max(1.0, abs(r[1])), r
    assert f[1] > 5 * f[0] > 0, f


def test_finest_stable_grid_of_r14_is_below_the_scan():
    """No discrete mode grows down to dy = 1e-3 lambda (MC, e = 0.9, St = 10)."""
    assert S.finest_stable_grid("R14", "second", 0.9, 10.0, scheme="mc") == 0.0


def test_diffusion_step_bound_covers_the_diffusion_matrix(rng):
    """imex.DIFFUSION_BOUND T/nu_min bounds the eigenvalues of R14's diffusion matrix."""
    from granhydro.couette.imex import DIFFUSION_BOUND
    from granhydro.couette.stability.dispersion import _regularisation
    from granhydro.levels._regularised_generated import kurtosis_rate, rates

    worst = 0.0
    for _ in range(300):
        rho, T, a = rng.uniform(0.5, 2), rng.uniform(0.5, 2), rng.uniform(0, 0.9)
        p = np.exp(a * rng.normal(size=3))
        pxy = rng.uniform(-0.95, 0.95) * math.sqrt(p[0] * p[1])
        p, pxy = p * 3 * rho * T / p.sum(), pxy * 3 * rho * T / p.sum()
        q = rng.normal(size=2) * a * rho * T**1.5 * 0.3
        U = np.array([rho, 0, 0, p[0], p[1], p[2], pxy, q[0], q[1], rng.uniform(-0.2, 0.8)])
        e = rng.uniform(0.5, 1.0)
        B, _, N = _regularisation("R14", U, e, 1.0)
        km, kR = rates(e)
        nu = min(km, kR, kurtosis_rate(e)) * rho * math.sqrt(T)
        worst = max(worst, np.abs(np.linalg.eigvals(B @ N)).max() / (T / nu))
    assert worst < DIFFUSION_BOUND


@pytest.mark.slow
def test_time_marching_on_a_fine_grid_decays_for_r14_and_grows_for_g14():
    """Lees-Edwards cell at dy = 0.04 lambda (e = 0.9, St = 10): a random 1e-4 perturbation
    of P and q decays under IMEX marching for R14 and grows for G14 (docs/regularised.md §5)."""
    from granhydro.couette.drivers import time_march

    out = {}
    for level in ("G14", "R14"):
        m = S.lees_edwards_model(level, "second", 0.9, 10.0, 0.01, "mc", 0.04, N=64)
        U0 = S.discrete_steady_state(m)
        U = perturb_stress_heat(U0, 1e-4, np.random.default_rng(11))
        d0 = max(np.max(np.abs(U[k] - U0[k])) for k in range(3, 9))
        res = time_march(m, t_end=1.0, U0=U, solver="imex", interval=1.0, tolerance=1e-15)
        out[level] = max(np.max(np.abs(res.state[k] - U0[k])) for k in range(3, 9)) / d0
    assert out["R14"] < 0.95 and out["G14"] > 10.0


def test_cli_runs_the_shipped_r14_case_end_to_end(tmp_path, capsys):
    """`granhydro run cases/couette_suspension_r14.toml` then `inspect --json`: the stored
    run is R14's (the level passes through the case file), steady, and equals the steady
    solver called directly on the same model; `inspect` names R14's regularisation."""
    import dataclasses
    import json
    from pathlib import Path

    from granhydro.case import load_case
    from granhydro.cli import main as cli
    from granhydro.couette.drivers import steady_state
    from granhydro.results import load_run

    case = Path(__file__).resolve().parents[2] / "cases" / "couette_suspension_r14.toml"
    out = tmp_path / "r14.h5"
    assert cli(["run", str(case), "--out", str(out), "--N", "50", "--no-plot", "--quiet"]) == 0
    capsys.readouterr()
    assert cli(["inspect", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["parameters"]["model"]["level"] == "R14" and s["residual"] < 1e-10
    assert cli(["inspect", str(out)]) == 0
    assert "R14's first-order part" in capsys.readouterr().out
    c = load_case(case)
    ref = steady_state(dataclasses.replace(c.model, N=50), T_star=c.T_star).state
    run = load_run(out)
    got = np.array([run.last()[f] for f in c.model.fields])
    assert np.allclose(got, ref, rtol=1e-9, atol=0.0)
    g14 = steady_state(dataclasses.replace(c.model, level="G14", N=50), T_star=c.T_star).state
    assert np.max(np.abs(g14[3] / ref[3] - 1)) > 1e-2      # the regularisation acts


def test_undamped_newton_gives_the_steady_state_of_the_marching_scheme():
    """newton_steady(..., damping=(0, 0)) (the reference of docs/regularised.md §5): its state
    has zero rate under the time-marching scheme (CouetteScheme without steady damping), and
    the steady solver's damped state does not."""
    import dataclasses
    from pathlib import Path

    from granhydro.case import load_case
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.newton import newton_steady
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.couette.state import steady_residual

    c = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension_r14.toml")
    m = dataclasses.replace(c.model, N=100, limiter="central")
    Ud = steady_state(m, T_star=c.T_star).state
    Us = newton_steady(m, Ud, tolerance=1e-10, dtau0=1e8, damping=(0.0, 0.0)).state
    march = CouetteScheme(m)
    assert march.damping == (0.0, 0.0)
    assert steady_residual(march, march.hybrid(Us)) < 1e-9
    assert steady_residual(march, march.hybrid(Ud)) > 1e-6


def test_r14_takes_the_enskog_terms_of_g14():
    """model.enskog = true with R14 (docs/enskog.md §6): the Enskog terms are evaluated with
    Grad's distribution of the 14 fields, so on the same non-uniform state between walls
    R14's Enskog rate is G14's exactly, and the full rate differs from R14's Boltzmann rate by
    exactly that."""
    from granhydro.couette.scheme import CouetteScheme

    kw = dict(geometry="couette", walls="maxwell", H=40.0, N=20, e=0.8, St=10.0, phi=0.03,
              T_w_star=50.0, limiter="central", enskog=True, g0=1.2)
    g14 = CouetteScheme(CouetteModel(level="G14", **kw))
    r14 = CouetteScheme(CouetteModel(level="R14", **kw))
    st = steady_shear(0.8, 10.0, 0.03, model="G14")
    P = st.P(1.0, 1.0)
    y = g14.y / 40.0
    U = np.array([1 + 0.2 * np.cos(np.pi * y), 0.5 * y, 0.0 * y, P[0, 0] * (1 + 0.1 * y),
                  P[1, 1] * (1 - 0.05 * y**2), P[2, 2] * (1 + 0.03 * y), P[0, 1] + 0.0 * y,
                  0.1 * np.sin(np.pi * y), 0.05 * y, 0.1 + 0.05 * y**2])
    V = g14.hybrid(U)
    E = g14.add_enskog(V, np.zeros_like(V))
    assert np.abs(E).max() > 0
    assert np.array_equal(r14.add_enskog(V, np.zeros_like(V)), E)
    boltz = CouetteScheme(CouetteModel(level="R14", **{**kw, "enskog": False}))
    np.testing.assert_allclose(r14.rate_data(V), boltz.rate_data(V) + E, rtol=0,
                               atol=1e-13 * np.abs(boltz.rate_data(V)).max())


def _dry_thermal_state(walls, N=32, chi=0.7):
    """A smooth non-equilibrium state of R14 between Maxwell walls (every field varying) and
    its model with the given wall condition of the regularised moments."""
    m = CouetteModel(level="R14", sources="second", e=0.9, St=INF, phi=0.01, H=80.0, N=N,
                     walls="maxwell", chi=chi, T_w_star=1000.0, limiter="central",
                     wall_regularised=walls)
    y = (np.arange(N) + 0.5) * m.H / N - m.H / 2
    s = 2 * y / m.H
    p = 1000.0 * (1 + 0.1 * s**2)
    U = np.zeros((10, N))
    U[0] = 1.0 + 0.2 * s**2
    U[1] = 0.9 * m.wall_velocity * s
    U[3], U[4], U[5] = p * (1.1 + 0.05 * s), p * (0.9 - 0.03 * s**2), p * (1.0 + 0.02 * s)
    U[6] = -0.25 * p * (1 + 0.1 * s**2)
    U[7] = 0.05 * p**1.5 * s / U[0] ** 0.5
    U[8] = 0.04 * p**1.5 * (s + 0.3 * s**3) / U[0] ** 0.5
    U[9] = 0.05 + 0.1 * s**2
    return m, U


def test_kinetic_wall_values_solve_the_kinetic_conditions_on_the_wall_faces():
    """``walls.regularised = "kinetic"`` (docs/regularised.md §3): on each Maxwell wall face
    the wall values (P_xy, q_y) about which the odd ghosts are reflected and the odd
    regularised moments are the kinetic conditions (``maxwell_kinetic_wall``) evaluated with
    the face's even regularised moments, which are recomputed here from those ghosts (face
    average of the central reconstruction, one-sided gradients): a fixed point to 1e-10.
    The rates change only in the two cells next to each wall (the stencil radius 2 holds),
    and the default (Grad-type) condition leaves the wall data as before."""
    from granhydro.couette import kernels as K
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.kinetics._walls_generated import maxwell_kinetic_wall
    from granhydro.levels._regularised_generated import regularised_flux, regularised_wall_even

    m, U = _dry_thermal_state("kinetic")
    N = m.N
    lo, hi = m.wall_data()
    grad = m.__class__(**dict(m.as_dict(), wall_regularised="grad"))
    assert lo.shape == (4,) and lo[3] == 1.0 and grad.wall_data()[0].shape == (3,)
    Ug = np.zeros((10, N + 4))
    Ug[:, 2:-2] = U
    K.fill_ghosts(Ug, m.tag, m.bc[0], m.bc[1], m.shear_shift, lo, hi)
    for side, wall in ((-1, lo), (1, hi)):
        a, inner, g_adj, i1, i2, i3, sg = ((1, 2, 1, 2, 3, 4, 1.0) if side == -1 else
                                           (N + 1, N + 1, N + 2, N + 1, N, N - 1, -1.0))
        grad_type = 0.5 * (Ug[[6, 8], inner] + Ug[[6, 8], g_adj])   # G14's wall values
        kin = np.zeros(7)
        K.kinetic_wall(Ug, m.tag, side, m.dy, 3, wall, m.e, 1.0, 1.0, m.g0, kin)
        # the face's even regularised moments move P_xy and q_y off G14's values
        assert np.all(np.abs(kin[:2] / grad_type - 1) > 1e-4), (kin[:2], grad_type)
        # face average of the central reconstruction, from the reflected ghosts
        sl = 0.5 * (Ug[:, a + 1] - Ug[:, a - 1])
        sr = 0.5 * (Ug[:, a + 2] - Ug[:, a])
        ub = 0.5 * (Ug[:, a] + 0.5 * sl + Ug[:, a + 1] - 0.5 * sr)
        assert ub[6] == pytest.approx(kin[0], rel=1e-12) and ub[8] == pytest.approx(kin[1],
                                                                                   rel=1e-12)
        grad = sg * (-2.0 * Ug[:, i1] + 3.0 * Ug[:, i2] - Ug[:, i3]) / m.dy
        for k in (2, 6, 8):
            grad[k] = sg * (-8.0 * ub[k] + 9.0 * Ug[k, i1] - Ug[k, i2]) / (3.0 * m.dy)
        val, ev = np.empty(6), np.empty(2)
        regularised_flux(ub, grad, m.e, 1.0, 1.0, m.g0, val)
        regularised_wall_even(ub, grad, m.e, 1.0, 1.0, m.g0, ev)
        w = 0.5 * (Ug[:, inner] + Ug[:, g_adj])
        want = maxwell_kinetic_wall(side, w[0], w[1], w[3], w[4], w[5], w[7], w[9], wall[0],
                                    wall[1], wall[2], val[3], ev[0], val[5], 0.0)
        assert np.allclose(kin, want, rtol=1e-10, atol=0), (kin, want)
    # locality and the default
    rates = {}
    for walls in ("grad", "kinetic"):
        mm = m.__class__(**dict(m.as_dict(), wall_regularised=walls))
        sch = CouetteScheme(mm, steady=True)
        rates[walls] = sch.rate_data(sch.hybrid(U))
    diff = np.abs(rates["kinetic"] - rates["grad"]).max(axis=0)
    assert diff[0] > 0 and diff[1] > 0 and diff[-1] > 0 and diff[-2] > 0
    assert np.all(diff[2:-2] == 0.0)
