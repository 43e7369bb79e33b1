"""Steady uniform shear with Enskog terms: limits and balances with independent references.

References: :func:`granhydro.homogeneous.steady_shear` (Boltzmann level), the Chapman–Cowling
(first-Sonine) Enskog viscosity of elastic spheres, the collisional pressure of a Maxwellian
``p_c = 2 (1 + e) phi g0 p`` (closed form), the total-energy balance through the
contact-point production (not used by the solver), Carnahan–Starling, the truncation order of
the shift series (docs/enskog.md §4).  The command line ``granhydro shear --enskog`` at the end.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granhydro.cli import main
from granhydro.errors import NoSteadyStateError, ParameterError
from granhydro.homogeneous import shear_residual, steady_shear
from granhydro.homogeneous.enskog import steady_shear_enskog
from granhydro.kinetics.enskog_sources import UniformShearSeries


@pytest.mark.parametrize("e, St, phi, model, sources, g0", [
    (0.9, 10.0, 0.01, "G14", "second", 1.0),
    (0.7, math.inf, 0.05, "G14", "linear", 1.0),
    (0.5, 20.0, 0.02, "G13", "second", 1.3),
    (0.9, math.inf, 0.1, "G13", "linear", None),
])
def test_off_reproduces_the_boltzmann_solver(e, St, phi, model, sources, g0):
    r = steady_shear_enskog(e, St, phi, g0=g0, model=model, sources=sources, enskog="off")
    ref = steady_shear(e, St, phi, model=model, sources=sources, g0=r.g0)
    for k in ("T_star", "mu_star", "N1", "N2", "alpha2"):
        assert getattr(r, k) == pytest.approx(getattr(ref, k), rel=1e-12, abs=1e-14), k
    assert r.mu_star_collisional == 0.0


def test_default_g0_is_carnahan_starling():
    r = steady_shear_enskog(0.9, math.inf, 0.2, enskog="first")
    assert r.g0 == pytest.approx((1 - 0.1) / 0.8**3, rel=1e-15)


@pytest.mark.parametrize("phi, g0", [(0.05, 1.0), (0.1, 1.7), (0.2, None)])
def test_elastic_viscosity_is_chapman_cowling_enskog(phi, g0):
    """e = 1, weak shear (St = 1e4, so gamma_dot/nu ~ 1e-4): the total viscosity is Enskog's
    first-Sonine value eta/eta0 = 1/g0 + (16/5) phi + (64/25)(1 + 12/pi) phi^2 g0
    (Chapman & Cowling), eta0 = (5/16) sqrt(m T/pi)/sigma^2; corrections O(St^-2)."""
    r = steady_shear_enskog(1.0, 1e4, phi, g0=g0, enskog="first")
    eta = r.mu_star * (6 / math.pi) / 2  # P_xy = -eta gamma_dot, rho_p = 6/pi, gamma_dot = 2
    eta0 = 5 / 16 * math.sqrt(r.T_star / math.pi)
    G = r.g0
    cc = 1 / G + 16 / 5 * phi + 64 / 25 * (1 + 12 / math.pi) * phi**2 * G
    assert eta / eta0 == pytest.approx(cc, rel=1e-6)
    # kinetic part alone: (1/g0)(1 + 8 phi g0/5)
    assert r.mu_star_kinetic * (6 / math.pi) / 2 / eta0 == pytest.approx(
        (1 + 8 * phi * G / 5) / G, rel=1e-6)


@pytest.mark.parametrize("enskog", ["first", "second", "exact"])
def test_total_energy_balance(enskog):
    """Work of the *total* stress = drag + inelastic dissipation, with the dissipation from the
    contact-point production -chi^cp_aa/2, which the solver never uses (it solves the kinetic
    balance with the particle-frame production).  With the productions cut at s^N the work
    they contain is that of P^c cut at s^(N-1) (by (E4) order by order)."""
    e, St, phi = 0.8, 15.0, 0.05
    r = steady_shear_enskog(e, St, phi, g0=1.0, enskog=enskog)
    N = {"first": 1, "second": 2, "exact": 10}[enskog]
    T = r.T_star  # sigma = m = 1, velocity unit 1 (gamma_dot = 2)
    Pk = r.P_star_kinetic / T
    Pi = Pk - np.eye(3)
    ser = UniformShearSeries(e)
    Fn = ser.coefficients(Pi, (0, 0, 0), r.alpha2)[: N + 1]
    pw = r.s ** np.arange(N + 1)
    cp = pw @ Fn[:, 10:20]
    n = 6 * phi / math.pi
    K = n * n  # g0 sigma^2 n rho
    dissipation = -0.5 * (cp[0] + cp[3] + cp[5]) * K * T**1.5   # per volume
    drag = (2.0 / (St / 2.0)) * 1.5 * n * T                     # (2/tau_v) (3/2) p
    Pc_xy = (pw[:N] @ Fn[:N, 20 + 1]) * n * n * T                # P^c_xy, cut at s^(N-1)
    work = -(Pk[0, 1] * n * T + Pc_xy) * 2.0                     # -P_xy gamma_dot
    assert work == pytest.approx(drag + dissipation, rel=1e-9)


def test_stress_split_and_bad_input():
    r = steady_shear_enskog(0.9, 10.0, 0.05, g0=1.0)
    assert r.mu_star == pytest.approx(r.mu_star_kinetic + r.mu_star_collisional, rel=1e-14)
    assert 0.08 < r.mu_star_collisional / r.mu_star_kinetic < 0.12
    with pytest.raises(ParameterError, match="enskog order"):
        steady_shear_enskog(0.9, 10.0, 0.05, enskog="third")
    with pytest.raises(ParameterError, match="g0"):
        steady_shear_enskog(0.9, 10.0, 0.05, g0=-1.0)
    with pytest.raises(ParameterError, match="phi"):
        steady_shear_enskog(0.9, 10.0, 0.7)


@pytest.mark.parametrize("phi, g0", [(0.05, 1.0), (0.1, 1.7), (0.2, None)])
def test_collisional_pressure_of_a_maxwellian(phi, g0):
    """e = 1, weak shear (St = 1e4, s ~ 1e-4): the state is Maxwellian to O(gamma_dot/nu) and
    the collisional pressure is the closed form p_c = 2 (1 + e) phi g0 p of the kinetic
    pressure p (Enskog); the trace of the shift terms is even in s, so the error is O(s^2)."""
    r = steady_shear_enskog(1.0, 1e4, phi, g0=g0, enskog="exact")
    assert r.s < 5e-4
    p = np.trace(r.P_star_kinetic) / 3
    pc = np.trace(r.P_star_collisional) / 3
    assert pc == pytest.approx(2 * (1 + 1.0) * phi * r.g0 * p, rel=1e-7)


def test_truncated_shift_converges_to_the_exact_shift():
    """Steady states with the productions cut at s and at s^2 against the exact shift: the
    errors of T* and mu* fall as s^2 and s^3 (s = sigma gamma_dot/sqrt(T) ~ phi here, the
    Boltzmann-level T* phi^2 being phi-free); the exact shift itself is checked against the
    independent quadrature in tests/kinetics/test_enskog_shift.py."""
    s, d1, d2, dm = [], [], [], []
    for phi in (0.01, 0.02, 0.04):
        st = {k: steady_shear_enskog(0.9, 10.0, phi, g0=1.0, enskog=k)
              for k in ("first", "second", "exact")}
        ex = st["exact"]
        s.append(ex.s)
        d1.append(abs(st["first"].T_star / ex.T_star - 1))
        d2.append(abs(st["second"].T_star / ex.T_star - 1))
        dm.append(abs(st["second"].mu_star / ex.mu_star - 1))
    ls = np.log(s)
    for d, lo, hi in ((d1, 1.9, 2.1), (d2, 2.85, 3.15), (dm, 2.85, 3.15)):
        slopes = np.diff(np.log(d)) / np.diff(ls)
        assert np.all((slopes > lo) & (slopes < hi)), slopes
    assert d2[-1] < 1e-3 < d1[-1]


@pytest.mark.parametrize("model, sources", [("G14", "second"), ("G13", "linear")])
def test_steady_shear_face(model, sources):
    """``steady_shear(enskog=...)``: False is the Boltzmann solver bit for bit (also the
    default), True is :func:`steady_shear_enskog` with the exact shift and Carnahan–Starling
    g0; the state satisfies its own balances."""
    e, St, phi = 0.8, 12.0, 0.03
    base = steady_shear(e, St, phi, model=model, sources=sources)
    off = steady_shear(e, St, phi, model=model, sources=sources, enskog=False)
    for k in ("T_star", "mu_star", "N1", "N2", "alpha2", "P_star", "eps", "g0"):
        assert np.array_equal(getattr(off, k), getattr(base, k)), k
    assert off.enskog == "off" and off.g0 == 1.0 and off.mu_star_collisional == 0.0
    assert off.to_dict()["enskog"] is False
    on = steady_shear(e, St, phi, model=model, sources=sources, enskog=True)
    ref = steady_shear_enskog(e, St, phi, model=model, sources=sources)
    assert on.enskog == "exact" and on.to_dict()["enskog"] is True
    assert on.g0 == pytest.approx((1 - phi / 2) / (1 - phi) ** 3, rel=1e-15)
    for k in ("T_star", "mu_star", "mu_star_kinetic", "mu_star_collisional", "N1", "N2",
              "N1_kinetic", "N2_kinetic", "alpha2", "s"):
        assert getattr(on, k) == pytest.approx(getattr(ref, k), rel=1e-12, abs=1e-15), k
    np.testing.assert_allclose(on.P_star, on.P_star_kinetic + on.P_star_collisional, rtol=1e-14)
    assert np.max(np.abs(shear_residual(on))) < 1e-11
    # the phi g0 dependence is real: T* phi^2 is no longer phi-free
    on2 = steady_shear(e, St, 2 * phi, model=model, sources=sources, enskog=True)
    assert abs(on2.T_star_phi2 / on.T_star_phi2 - 1) > 0.01
    with pytest.raises(ParameterError, match="branch"):
        steady_shear(e, St, phi, branch="unstable", enskog=True)
    with pytest.raises(ParameterError, match="enskog must be"):
        steady_shear(e, St, phi, enskog="third")


def test_below_the_fold_the_message_names_the_boltzmann_fold():
    with pytest.raises(NoSteadyStateError, match=r"St_c = 5\.35.*Enskog terms"):
        steady_shear(0.9, 4.0, 0.01, enskog=True)


# ------------------------------------------------------------------ CLI

def _json(capsys, *argv):
    assert main(["shear", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_cli_enskog_flags(capsys):
    args = ("--e", "0.9", "--St", "10", "--phi", "0.05")
    d_default = _json(capsys, *args)
    d_on = _json(capsys, *args, "--enskog")
    d_off = _json(capsys, *args, "--no-enskog")
    # default on, Carnahan-Starling g0; off: exactly the Boltzmann-level steady_shear
    assert d_default == d_on and d_on["enskog"] is True and d_on["enskog_order"] == "exact"
    ref_on = steady_shear(0.9, 10.0, 0.05, enskog=True)
    assert d_on["T_star"] == ref_on.T_star and d_on["g0"] == ref_on.g0
    assert d_on["mu_star"] == pytest.approx(d_on["mu_star_kinetic"] + d_on["mu_star_collisional"],
                                            rel=1e-14)
    ref_off = steady_shear(0.9, 10.0, 0.05)
    assert d_off["enskog"] is False and d_off["g0"] == 1.0
    for k in ("T_star", "mu_star", "N1", "N2", "alpha2"):
        assert d_off[k] == getattr(ref_off, k), k
    assert d_off["P_star"] == ref_off.P_star.tolist() and d_off["mu_star_collisional"] == 0.0
    # an explicit g0 (here the dilute DSMC's g0 = 1)
    d1 = _json(capsys, *args, "--g0", "1")
    assert d1["g0"] == 1.0 and d1["T_star"] == steady_shear(0.9, 10.0, 0.05, g0=1.0,
                                                            enskog=True).T_star
    # text output names the level
    assert main(["shear", *args]) == 0
    out = capsys.readouterr().out
    assert "Enskog terms (exact shift)" in out and "collisional" in out
    assert main(["shear", *args, "--no-enskog"]) == 0
    assert "Boltzmann level" in capsys.readouterr().out
    # --critical / --cooling are Boltzmann-level results and say so in the JSON
    assert _json(capsys, "--e", "0.9", "--critical")["enskog"] is False
    assert _json(capsys, "--e", "0.9", "--cooling")["enskog"] is False


@pytest.mark.parametrize("argv, words", [
    (("--g0", "0"), ("g0", "0")),
    (("--g0", "-1", "--no-enskog"), ("g0",)),
    (("--enskog", "--critical"), ("--critical", "Boltzmann", "--no-enskog")),
    (("--enskog", "--cooling"), ("--cooling", "Boltzmann")),
    (("--enskog", "--branch", "unstable"), ("unstable", "Boltzmann")),
    (("--method", "dsmc", "--g0", "nan"), ("--g0", "finite number > 0")),
])
def test_cli_enskog_errors(capsys, argv, words):
    code = main(["shear", "--e", "0.9", "--St", "10", "--phi", "0.05", *argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)


def test_cli_dsmc_g0(capsys):
    """``--method dsmc --g0 G``: the homogeneous DSMC at the collision rate ``G`` times the
    dilute one (:func:`granhydro.dsmc.run_homogeneous_shear` ``g0``); the JSON reports it."""
    argv = ["shear", "--e", "0.9", "--St", "10", "--phi", "0.05", "--method", "dsmc",
            "--particles", "200", "--t-average", "40", "--g0", "1.2", "--json"]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["g0"] == 1.2 and d["dsmc"]["g0"] == 1.2


def test_cli_dsmc_enskog_shift_default_and_cold_state(capsys):
    """The DSMC carries the same shift by default (key ``enskog``); below the Boltzmann-level
    ignition (e = 0.5, St = 2 quenches without it, tests/dsmc/test_couette.py) the shift keeps a
    cold state, s = 2/sqrt(T*) >> 1, which the command flags as outside the moment theory."""
    argv = ["shear", "--e", "0.5", "--St", "2", "--method", "dsmc", "--particles", "200",
            "--t-average", "100", "--json"]
    assert main(argv) == 0
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert d["enskog"] is True and d["dsmc"]["enskog_shift"] is True and d["g0"] == 1.0
    assert d["s"] == pytest.approx(2 / math.sqrt(d["T_star"]), rel=1e-14) and d["s"] > 1.2
    assert "shear offset" in cap.err and "--no-enskog" in cap.err
