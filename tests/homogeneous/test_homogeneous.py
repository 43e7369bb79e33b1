"""Homogeneous shear and cooling (docs/homogeneous.md).

References are independent of the solver's own output: closed forms derived by hand
(G13/linear uniform shear, St_c = 2 sqrt(6) at e = 1, van Noije & Ernst), a second method
(ODE relaxation vs Newton, fixed-eps continuation vs fixed-St Newton), the balance laws
re-evaluated with the public production API in other units, and scaling laws (phi
independence, square-root approach to the saddle-node, Haff's law).
"""

from __future__ import annotations

import json
import math
import re
import warnings

import numpy as np
import pytest

from granhydro import units
from granhydro.cli import main
from granhydro.errors import GranhydroError, NoSteadyStateError, ParameterError
from granhydro.homogeneous import (DiluteWarning, UnbalancedHeatingError, critical_stokes,
                                   homogeneous_cooling, integrate_homogeneous, relax_shear,
                                   shear_residual, steady_shear)
from granhydro.kinetics import production
from tests.references import a0, a1, vne

LEVELS = [("G13", "linear"), ("G13", "second"), ("G14", "linear"), ("G14", "second")]
SQPI = math.sqrt(math.pi)


def cubic_eps_roots(e, St):
    """Positive real roots of (3/2)(eps a0 - s)(eps a1 - s)^2 - eps (a1 - a0) (G13/linear)."""
    A, B, s = a0(e), a1(e), 0.0 if math.isinf(St) else 2 / St
    coef = [1.5 * A * B * B, -1.5 * (2 * A * B + B * B) * s, 1.5 * (A + 2 * B) * s * s - (B - A),
            -1.5 * s**3]
    r = np.roots(coef)
    return np.sort(r[(np.abs(r.imag) < 1e-10 * np.abs(r).max()) & (r.real > 0)].real)


# ------------------------------------------------------------------ closed forms (G13/linear)

@pytest.mark.parametrize("e", [0.2, 0.5, 0.8, 0.9, 0.99])
def test_g13_linear_dry_closed_form(e):
    """St = inf: N1 = 5(1-e)/(3-e), N2 = 0, T* phi^2 = 5 pi (e+2)/(108 (1-e)(1+e)^2 (3-e)^2)."""
    phi = 0.01
    st = steady_shear(e, math.inf, phi, model="G13", sources="linear")
    T_phi2 = 5 * math.pi * (e + 2) / (108 * (1 - e) * (1 + e) ** 2 * (3 - e) ** 2)
    eps = 3 * math.sqrt(T_phi2) / math.pi
    mu_phi = -T_phi2 * 1.5 * a0(e) * eps          # mu* phi = -phi^2 T* pi_xy, pi_xy = 3 a0 eps/2
    assert st.N1 == pytest.approx(5 * (1 - e) / (3 - e), rel=1e-13)
    assert st.N2 == 0.0
    assert st.T_star * phi**2 == pytest.approx(T_phi2, rel=1e-13)
    assert st.mu_star * phi == pytest.approx(mu_phi, rel=1e-13)
    assert st.alpha2 == 0.0
    # gamma_dot/nu0 with nu0 = (16/5) sqrt(pi) n sigma^2 sqrt(T): = 1/((16/5) sqrt(pi) eps)
    assert st.gamma_dot_over_nu0 == pytest.approx(1 / (3.2 * SQPI * eps), rel=1e-13)


@pytest.mark.parametrize("e, St", [(0.9, 10.0), (0.9, 6.0), (0.5, 20.0), (0.3, 9.0), (1.0, 8.0)])
def test_g13_linear_finite_St_is_largest_cubic_root(e, St):
    st = steady_shear(e, St, 0.02, model="G13", sources="linear")
    eps = cubic_eps_roots(e, St)[-1]
    s = 2 / St
    y = (s - eps * a0(e)) / (eps * a1(e) - s)
    assert st.T_star * 0.02**2 == pytest.approx((math.pi * eps / 3) ** 2, rel=1e-12)
    assert st.N1 == pytest.approx(-3 * y, rel=1e-12)
    assert st.mu_star * 0.02 == pytest.approx(-(math.pi * eps / 3) ** 2 * 1.5 * (eps * a0(e) - s),
                                              rel=1e-12)


@pytest.mark.parametrize("e", [0.3, 0.9])
def test_g13_linear_critical_St_from_cubic_discriminant(e):
    """St_c: the largest 2/s at which the cubic loses its positive roots (bisection)."""
    lo, hi = 1.0, 50.0     # St: no roots at lo, two roots at hi
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if cubic_eps_roots(e, mid).size else (mid, hi)
    assert critical_stokes(e, model="G13", sources="linear").St_c == pytest.approx(hi, rel=1e-9)


def test_elastic_critical_St_is_2_sqrt6():
    """e = 1, linear sources: s (x + s)^2 = 2x/3 (x = eps |a1|) has its fold at s = 1/sqrt(6)."""
    for model in ("G13", "G14"):   # a2(e=1) = 0: alpha2 does not feed back at linear order
        assert critical_stokes(1.0, model=model, sources="linear").St_c == \
            pytest.approx(2 * math.sqrt(6), rel=1e-12)


# ------------------------------------------------------------------ structure of the states

@pytest.mark.parametrize("model, sources", LEVELS)
@pytest.mark.parametrize("St", [math.inf, 10.0])
def test_N2_zero_for_linear_negative_for_second(model, sources, St):
    for e in (0.1, 0.5, 0.9, 0.97):
        st = steady_shear(e, St, 0.01, model=model, sources=sources)
        if sources == "linear":
            assert st.N2 == 0.0 or abs(st.N2) < 1e-14
        else:
            assert st.N2 < -1e-4
        assert st.N1 > 0 and st.mu_star > 0
        assert np.linalg.eigvalsh(st.P_star).min() > 0


@pytest.mark.parametrize("model, sources", LEVELS)
def test_phi_independence(model, sources):
    ref = steady_shear(0.8, 12.0, 0.001, model=model, sources=sources)
    for phi in (0.01, 0.05, 0.09):
        st = steady_shear(0.8, 12.0, phi, model=model, sources=sources)
        assert st.T_star * phi**2 == pytest.approx(ref.T_star * 0.001**2, rel=1e-12)
        assert st.mu_star * phi == pytest.approx(ref.mu_star * 0.001, rel=1e-12)
        for k in ("N1", "N2", "alpha2", "gamma_dot_over_nu0"):
            assert getattr(st, k) == pytest.approx(getattr(ref, k), rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("model, sources", LEVELS)
@pytest.mark.parametrize("St, branch", [(math.inf, "ignited"), (7.0, "ignited"),
                                        (7.0, "unstable")])
def test_balance_laws_in_other_units(model, sources, St, branch):
    """(14) and (11) re-evaluated with the public production() in sigma=0.7, m=1.3, gamma_dot=3.1."""
    e, phi, sigma, m, gd = 0.85, 0.03, 0.7, 1.3, 3.1
    st = steady_shear(e, St, phi, model=model, sources=sources, branch=branch)
    n = 6 * phi / (math.pi * sigma**3)
    rho = m * n
    u2 = (gd * sigma / 2) ** 2
    P = rho * u2 * st.P_star
    T = np.trace(P) / (3 * rho)
    assert T == pytest.approx(st.T_star * u2, rel=1e-14)
    Pi = P - rho * T * np.eye(3)
    pr = production(rho, T, Pi, np.zeros(3), st.alpha2, e=e, sigma=sigma, m=m,
                    order=sources)
    grad = np.zeros((3, 3))
    grad[0, 1] = gd                                  # u_{a,d}: grad[a, d]
    inv_tau = 0.0 if math.isinf(St) else gd / St
    transport = -(grad @ P + (grad @ P).T)           # -(P_db u_a,d + P_da u_b,d)
    res = transport - 2 * inv_tau * P + pr.aleph_ab
    scale = max(np.abs(transport).max(), np.abs(pr.aleph_ab).max())
    assert np.abs(res).max() < 1e-12 * scale
    if model == "G14":
        terms = [-8 * T * (1 - 2.5 * st.alpha2) * np.sum(Pi * grad.T), pr.aleph_aabb,
                 -10 * T * (1 + st.alpha2) * np.trace(pr.aleph_ab)]
        assert abs(sum(terms)) < 1e-12 * max(abs(t) for t in terms)
    assert np.abs(shear_residual(st)).max() < 1e-12


def test_scaled_residual_is_the_hand_written_balance_of_14_and_11():
    """The compiled residual (generated homogeneous kernel) equals (14) and (11) written out
    by hand in the scaled variables with the public production API."""
    from granhydro.homogeneous._core import _residual, _workspace
    from granhydro.levels import get_level

    for model in ("G13", "G14"):
        for second in (False, True):
            v = np.array([0.4, -0.2, -0.3, -0.1, 0.05 if model == "G14" else 0.0, 0.2])
            eps, pxx, pxy, pyy, a, s_ = v
            R = np.empty(5)
            _residual(get_level(model).tag, v, 0.8, second, _workspace(), R)
            Pi = np.array([[pxx, pxy, 0], [pxy, pyy, 0], [0, 0, -pxx - pyy]])
            pr = production(1.0, 1.0, Pi, np.zeros(3), a, e=0.8,
                            order="second" if second else "linear")
            F = pr.aleph_ab
            ref = [-2 * pxy - s_ * (1 + pxx) + eps * F[0, 0],
                   -(1 + pyy) - s_ * pxy + eps * F[0, 1],
                   -s_ * (1 + pyy) + eps * F[1, 1],
                   -s_ * (1 + Pi[2, 2]) + eps * F[2, 2],
                   (-8 * (1 - 2.5 * a) * pxy + eps * (pr.aleph_aabb - 10 * (1 + a) * np.trace(F)))
                   if model == "G14" else a]
            np.testing.assert_allclose(R, ref, rtol=1e-12, atol=1e-13)


# ------------------------------------------------------------------ ODE relaxation vs Newton

@pytest.mark.parametrize("model, sources, St", [("G14", "second", math.inf),
                                                ("G13", "linear", 10.0),
                                                ("G14", "linear", 20.0),
                                                ("G13", "second", math.inf)])
def test_ode_relaxation_reaches_newton_state(model, sources, St):
    e, phi = 0.9, 0.01
    st = steady_shear(e, St, phi, model=model, sources=sources)
    T = st.T_star
    starts = {
        "isotropic hot": (10 * T * np.eye(3), 0.0),
        "anisotropic": (T * np.array([[2.5, 0.5, 0.2], [0.5, 0.3, 0.0], [0.2, 0.0, 0.2]]), 0.1),
    }
    if math.isinf(St):  # with drag a cold start can quench (see the bistability test)
        starts["isotropic cold"] = (0.05 * T * np.eye(3), -0.05)
    for name, (P0, a0_) in starts.items():
        h = relax_shear(e, St, phi, P0_star=P0, alpha2_0=a0_ if model == "G14" else 0.0,
                        strain=500.0, model=model, sources=sources)
        np.testing.assert_allclose(h.P[-1], st.P_star, rtol=1e-8, atol=1e-8 * T, err_msg=name)
        assert h.alpha2[-1] == pytest.approx(st.alpha2, abs=1e-8)


def test_uniform_heat_flux_decays_under_shear():
    """q = 0 in uniform shear by symmetry: a uniform heat flux relaxes away (eq. (10))."""
    st = steady_shear(0.9, math.inf, 0.01)
    n = units.number_density(0.01)
    P0 = st.P_star * n
    q0 = np.array([0.3, -0.2, 0.1]) * n * st.T_star**1.5
    h = integrate_homogeneous(P0, q0, st.alpha2, t_end=200.0, rho=n, e=0.9, gamma_dot=2.0)
    assert np.abs(h.q[-1]).max() < 1e-9 * np.abs(q0).max()
    np.testing.assert_allclose(h.P[-1] / n, st.P_star, rtol=1e-8, atol=1e-8 * st.T_star)


def test_heat_flux_relaxation_closed_form():
    """e = 1, linear sources, no shear, drag: q = q0 exp(-3t/tau - (2/3) nu0(0) tau (1 - e^{-t/tau}))."""
    rho, T0, tau = 0.8, 1.7, 2.0
    q0 = np.array([0.05, 0.0, -0.02])
    t = np.linspace(0, 3, 7)
    h = integrate_homogeneous(rho * T0 * np.eye(3), q0, 0.0, t_end=3.0, rho=rho, e=1.0,
                              tau_v=tau, model="G13", sources="linear", t_eval=t, rtol=1e-12)
    nu00 = units.nu0(rho, T0)
    ref = np.exp(-3 * t / tau - 2 / 3 * nu00 * tau * (1 - np.exp(-t / tau)))
    np.testing.assert_allclose(h.q, ref[:, None] * q0[None, :], rtol=1e-8, atol=1e-11)
    np.testing.assert_allclose(h.T, T0 * np.exp(-2 * t / tau), rtol=1e-9)


def test_bistability_ignites_above_and_quenches_below_unstable_branch():
    """Tsao & Koch: at St_c < St the middle branch separates ignition from quenching."""
    e, St, phi = 0.9, 8.0, 0.01
    ign = steady_shear(e, St, phi)
    mid = steady_shear(e, St, phi, branch="unstable")
    assert mid.T_star < ign.T_star
    up = relax_shear(e, St, phi, P0_star=1.3 * mid.P_star, alpha2_0=mid.alpha2, strain=400.0)
    np.testing.assert_allclose(up.P[-1], ign.P_star, rtol=1e-7)
    # below it: no collisions to speak of, T ~ strain^2 exp(-2 strain/St) -> 0 (quenched)
    down = relax_shear(e, St, phi, P0_star=0.7 * mid.P_star, alpha2_0=mid.alpha2, strain=150.0)
    assert down.T[-1] < 1e-4 * mid.T_star


# ------------------------------------------------------------------ the ignited branch

@pytest.mark.parametrize("model, sources", LEVELS)
def test_saddle_node_square_root_scaling(model, sources):
    """Near St_c both branches merge like sqrt(St - St_c); below it no state is returned."""
    e, phi = 0.9, 0.01
    c = critical_stokes(e, model=model, sources=sources)
    gaps = []
    for d in (1e-4, 4e-4):
        St = c.St_c * (1 + d)
        ign = steady_shear(e, St, phi, model=model, sources=sources)
        mid = steady_shear(e, St, phi, model=model, sources=sources, branch="unstable")
        assert mid.T_star < c.T_star_phi2 / phi**2 < ign.T_star
        gaps.append(ign.T_star - mid.T_star)
    assert gaps[1] / gaps[0] == pytest.approx(2.0, rel=0.02)
    with pytest.raises(NoSteadyStateError) as exc:
        steady_shear(e, c.St_c * (1 - 1e-6), phi, model=model, sources=sources)
    got = float(re.search(r"St_c = ([0-9.eE+-]+)", str(exc.value)).group(1))
    assert got == pytest.approx(c.St_c, rel=1e-5)
    assert "does not exist" in str(exc.value)


@pytest.mark.parametrize("model, sources", LEVELS)
def test_T_and_mu_decrease_with_inverse_St(model, sources):
    c = critical_stokes(0.9, model=model, sources=sources)
    x = np.linspace(0.0, 0.999 / c.St_c, 40)
    sts = [steady_shear(0.9, math.inf if xi == 0 else 1 / xi, 0.01, model=model,
                        sources=sources) for xi in x]
    T = np.array([s.T_star for s in sts])
    mu = np.array([s.mu_star for s in sts])
    assert np.all(np.diff(T) < 0) and np.all(np.diff(mu) < 0)


# ------------------------------------------------------------------ homogeneous cooling

@pytest.mark.parametrize("e", [0.05, 0.3, 0.5, 1 / math.sqrt(2), 0.8, 0.9, 0.99, 1.0])
def test_cooling_linear_theory_is_van_noije_ernst(e):
    for sources in ("linear", "second"):
        c = homogeneous_cooling(e, sources=sources)
        assert c.alpha2_linear_theory == pytest.approx(vne(e), rel=1e-12, abs=1e-15)
    lin = homogeneous_cooling(e, sources="linear")
    # the balance law keeps (1 + alpha2) aleph_aa: its root differs from vNE at O(alpha2^2)
    assert abs(lin.alpha2 - vne(e)) < 2 * vne(e) ** 2 + 1e-15
    # linear sources: zeta/nu0 = (5/12)(1 - e^2)(1 + 3 alpha2/16) exactly
    assert lin.zeta_over_nu0 == pytest.approx(5 / 12 * (1 - e * e) * (1 + 3 * lin.alpha2 / 16),
                                              rel=1e-12, abs=1e-15)


def test_cooling_special_points_and_continuity():
    for e in (1.0, 1 / math.sqrt(2)):
        for sources in ("linear", "second"):
            assert abs(homogeneous_cooling(e, sources=sources).alpha2) < 1e-14
    es = np.linspace(1.0, 0.02, 99)
    a = np.array([homogeneous_cooling(e).alpha2 for e in es])
    assert np.abs(np.diff(a)).max() < 0.01      # a continuous branch, no root jumps
    assert np.all(np.abs(a - np.array([vne(e) for e in es])) < 0.05)


@pytest.mark.parametrize("sources", ["linear", "second"])
def test_cooling_ode_relaxes_to_hcs_and_follows_haff(sources):
    """ODE from alpha2 = 0 reaches the scaled HCS; then T(t) = T0/(1 + zeta0 t/2)^2."""
    e, rho = 0.6, 1.0
    c = homogeneous_cooling(e, sources=sources)
    h = integrate_homogeneous(np.eye(3), None, 0.0, t_end=4000.0, rho=rho, e=e,
                              sources=sources)
    assert h.alpha2[-1] == pytest.approx(c.alpha2, abs=1e-8)
    T0 = 2.0
    t = np.linspace(0, 50, 11)
    h = integrate_homogeneous(rho * T0 * np.eye(3), None, c.alpha2, t_end=50.0, rho=rho, e=e,
                              sources=sources, t_eval=t)
    np.testing.assert_allclose(h.alpha2, c.alpha2, atol=1e-10)
    zeta0 = c.zeta(rho, T0)
    np.testing.assert_allclose(h.T, T0 / (1 + zeta0 * t / 2) ** 2, rtol=1e-8)


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("kw", [dict(e=0.0), dict(e=1.2), dict(e=-0.5), dict(St=0.0),
                                dict(St=-3.0), dict(phi=0.0), dict(phi=0.5), dict(phi=0.7),
                                dict(model="G15"), dict(sources="cubic"), dict(e=float("nan"))])
def test_bad_input(kw):
    args = dict(e=0.9, St=10.0, phi=0.01)
    extra = {k: kw.pop(k) for k in ("model", "sources") if k in kw}
    args.update(kw)
    with pytest.raises(ParameterError):
        steady_shear(args["e"], args["St"], args["phi"], **extra)


def test_elastic_without_drag_has_no_steady_state():
    with pytest.raises(UnbalancedHeatingError, match="viscous heating") as exc:
        steady_shear(1.0, math.inf, 0.01)
    assert isinstance(exc.value, NoSteadyStateError) and isinstance(exc.value, ParameterError)
    assert steady_shear(1.0, 10.0, 0.01).T_star > 0   # drag alone balances the heating


def test_dilute_warning():
    with pytest.warns(DiluteWarning):
        steady_shear(0.9, 10.0, 0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        steady_shear(0.9, 10.0, 0.1)


# ------------------------------------------------------------------ CLI

def test_cli_json(capsys):
    # the Boltzmann level (the command's default adds the Enskog terms: tests/homogeneous/test_enskog.py)
    assert main(["shear", "--e", "0.9", "--St", "10", "--phi", "0.01", "--json",
                 "--no-enskog"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["enskog"] is False and d["g0"] == 1.0
    for k in ("T_star", "mu_star", "N1", "N2", "alpha2", "P_star", "model", "sources", "e",
              "St", "phi"):
        assert k in d
    st = steady_shear(0.9, 10.0, 0.01)
    assert d["T_star"] == st.T_star and d["model"] == "G14" and d["sources"] == "second"
    assert np.array(d["P_star"]).shape == (3, 3)
    assert main(["shear", "--e", "0.9", "--St", "inf", "--phi", "0.01", "--json",
                 "--model", "G13", "--sources", "linear", "--no-enskog"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert float(d["St"]) == math.inf and d["N1"] == pytest.approx(5 * 0.1 / 2.1, rel=1e-13)


def test_cli_errors_and_critical(capsys):
    St_c = critical_stokes(0.9).St_c
    assert main(["shear", "--e", "0.9", "--St", "4", "--phi", "0.01"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "St_c = 5.35247" in err
    assert main(["shear", "--e", "0.9", "--critical", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["St_c"] == St_c
    assert main(["shear", "--e", "1", "--St", "inf"]) == 2
    assert "viscous heating" in capsys.readouterr().err
    assert main(["shear", "--e", "0.9", "--cooling", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["alpha2_linear_theory"] == pytest.approx(vne(0.9))
    assert main(["shear", "--e", "0.9", "--St", "10", "--phi", "0.3", "--no-enskog"]) == 0
    assert "warning" in capsys.readouterr().err
    assert issubclass(UnbalancedHeatingError, GranhydroError)


@pytest.mark.parametrize("model, sources", LEVELS)
def test_existence_matches_St_c_over_extreme_parameters(model, sources):
    """Near-elastic / huge-T and nearly perfectly inelastic states: a state iff St > St_c."""
    for e in (0.001, 0.9999, 1.0):
        c = critical_stokes(e, model=model, sources=sources).St_c
        for St in (c * 1.000001, 1e4, 1e8):
            st = steady_shear(e, St, 0.01, model=model, sources=sources)
            assert st.residual < 1e-13 and np.linalg.eigvalsh(st.P_star).min() > 0
        with pytest.raises(NoSteadyStateError):
            steady_shear(e, c * 0.999999, 0.01, model=model, sources=sources)
