"""Checks of the plane-Couette DSMC (docs/theory.md §1, docs/couette.md; issue 5).

References are independent of the code's output: the closed-form / ODE solution of the
drag flight, exact conservation (particle count, zero x-momentum exchange at specular
walls), equilibrium kinetic theory (a Maxwellian at rest between thermal walls; the
effusion flux ``n sqrt(T/(2 pi))`` onto a wall), the momentum balance of the steady channel
(the stresses the walls exert equal the interior ``P_xy`` and ``P_yy``), the homogeneous DSMC
for the Lees–Edwards twin, and direct moments of a sample for the moment algebra.  Small
particle numbers and fixed seeds: the file runs in well under a minute after compilation.
"""

from __future__ import annotations

import dataclasses
import json
import math

import h5py
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granhydro import units
from granhydro.cli import main as cli_main
from granhydro.couette.model import CouetteModel
from granhydro.dsmc import couette as dc
from granhydro.dsmc import couette_kernels as dk
from granhydro.dsmc import run_homogeneous_shear
from granhydro.errors import ParameterError

PHI = 0.01
N_DENS = units.number_density(PHI)
LAM = units.mean_free_path(N_DENS)
G = units.GAMMA_DOT_REDUCED


def _ode(t, s, inv_tau):
    y, cx, cy, cz = s
    return [cy, -(cx - G * y) * inv_tau, -cy * inv_tau, -cz * inv_tau]


@pytest.mark.parametrize("St", [0.7, 5.0, math.inf])
def test_flight_is_the_exact_drag_solution(St):
    """Free flight equals the ODE dc/dt = -(c - gamma_dot y e_x)/tau, dy/dt = c_y (solve_ivp,
    rtol 1e-11) -- the drag is integrated exactly, there is no splitting error to converge."""
    inv_tau = 0.0 if math.isinf(St) else G / St
    rng = np.random.default_rng(4)
    for _ in range(5):
        y0 = rng.uniform(-3, 3)
        c = rng.normal(size=3) * 2 + np.array([G * y0, 0, 0])
        t = rng.uniform(0.1, 3.0)
        ref = solve_ivp(_ode, (0, t), [y0, *c], args=(inv_tau,), rtol=1e-12, atol=1e-12).y[:, -1]
        cc = c.copy()
        y1 = dk.flight(y0, cc, t, G, inv_tau)
        np.testing.assert_allclose([y1, *cc], ref, rtol=1e-9, atol=1e-9)


def test_specular_wall_hit_with_drag_against_ode_with_event():
    """One particle with drag crossing the upper wall: the kernel's exact hit time and
    mirror reflection equal solve_ivp with a wall event, then c_y -> -c_y."""
    H, inv_tau = 10.0, G / 3.0
    y0, c0 = 3.5, np.array([1.0, 4.0, -0.5])
    t = 1.5

    def hit(t, s, inv_tau):
        return s[0] - H / 2
    hit.terminal = True
    a = solve_ivp(_ode, (0, t), [y0, *c0], args=(inv_tau,), events=hit, rtol=1e-12, atol=1e-12)
    assert a.status == 1  # the wall is reached
    th = a.t_events[0][0]
    s = a.y_events[0][0].copy()
    s[2] = -s[2]
    b = solve_ivp(_ode, (th, t), s, args=(inv_tau,), rtol=1e-12, atol=1e-12).y[:, -1]
    y = np.array([y0])
    v = c0[None, :].copy()
    acc = np.zeros((2, dk.N_WALL))
    lost = dk.move(y, v, t, H, G, inv_tau, dk.BC_SPECULAR, -H, H, 1.0, 1.0,
                   np.random.default_rng(0), acc)
    assert lost == 0
    np.testing.assert_allclose([y[0], *v[0]], b, rtol=1e-9, atol=1e-9)
    assert acc[1, 0] == 1 and acc[1, 1] == 0.0 and acc[0, 0] == 0


def test_central_moments_from_shifted_raw_moments():
    """Exact binomial shifts: moments about the sample mean from moments about any reference."""
    rng = np.random.default_rng(1)
    w = rng.gamma(2.0, 1.0, size=(5000, 3)) + np.array([3.0, -1.0, 0.5])
    m1 = w.mean(0)
    m2 = np.einsum("ia,ib->ab", w, w) / len(w)
    w2 = (w * w).sum(1)
    m3 = (w2[:, None] * w).mean(0)
    m4 = (w2 * w2).mean()
    C2, C3, C4 = dc.central_moments(m1, m2, m3, m4)
    C = w - m1
    c2 = (C * C).sum(1)
    np.testing.assert_allclose(C2, np.einsum("ia,ib->ab", C, C) / len(w), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(C3, (c2[:, None] * C).mean(0), rtol=1e-9, atol=1e-9)
    assert C4 == pytest.approx((c2 * c2).mean(), rel=1e-10)


def _run(**kw):
    base = dict(e=0.9, St=5.0, phi=PHI, H=4 * LAM, n_cells=8, n_particles=1000, dt=0.05,
                t_transient=20.0, t_average=200.0, seed=1, T0_star=200.0, on_unsteady="return")
    base.update(kw)
    with _quiet():
        return dc.run_couette(base.pop("e"), base.pop("St"), base.pop("phi"), base.pop("H"),
                              base.pop("n_cells"), **base)


class _quiet:
    """Ignore the few-blocks warning of deliberately short test runs."""

    def __enter__(self):
        import warnings
        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)

    def __exit__(self, *a):
        return self._w.__exit__(*a)


@pytest.mark.parametrize("walls", ["specular", "maxwell", "periodic"])
def test_mass_conservation_exact(walls):
    """No particle is lost or created (count, positions inside the channel), and the
    time-averaged density integrates to n H to rounding (each sample holds every particle)."""
    r = _run(walls=walls, T_w_star=200.0, t_average=60.0)
    d = r.diagnostics
    assert d["particles_outside"] == 0 and d["n_particles_final"] == 1000
    assert d["mass_per_area"] == pytest.approx(N_DENS * 4 * LAM, rel=1e-12)
    assert r.wall["lower"]["hits"] > 100 and r.wall["upper"]["hits"] > 100


def test_specular_walls_transmit_no_shear_stress():
    """Specular walls exchange exactly zero x-momentum (the exact sum, not an average), so the
    wall shear stress is 0; and an undriven (St = inf), elastic channel started sheared relaxes
    to P_xy = 0 and uniform u_x equal to its (exactly conserved) initial mean velocity."""
    r = _run(St=5.0, walls="specular")
    for side in ("lower", "upper"):
        assert r.wall[side]["hits"] > 1000
        assert r.wall[side]["x_momentum_exchanged"] == 0.0
        assert r.wall[side]["shear_stress"] == 0.0
    r = _run(e=1.0, St=math.inf, walls="specular", T0_star=20.0, t_transient=100.0,
             t_average=300.0, seed=3)
    Pxy, err = r.fields["P_xy"], r.errors["P_xy"]
    p = (r.fields["P_xx"] + r.fields["P_yy"] + r.fields["P_zz"]) / 3
    assert np.all(np.abs(Pxy) < 4.5 * err + 1e-3 * p)
    assert abs(Pxy.mean()) < 3 * math.sqrt((err**2).mean() / Pxy.size) + 1e-3 * p.mean()
    # x-momentum is conserved exactly (no wall exchange, no drag, collisions conserve it) ...
    u0 = r.diagnostics["mean_velocity_initial"][0]
    assert r.diagnostics["mean_velocity_final"][0] == pytest.approx(u0, abs=1e-9)
    # ... and the initial shear u_x = gamma_dot y (|u| up to 2 LAM G ~ 47) has relaxed to it
    assert np.all(np.abs(r.fields["u_x"] - u0) < 4.5 * r.errors["u_x"] + 0.05)


@pytest.mark.parametrize("chi", [1.0, 0.5])
def test_maxwell_equilibrium_between_resting_thermal_walls(chi):
    """e = 1, resting walls at T_w, gas started as the wall Maxwellian: it stays there.  T* in
    every cell equals T_w within error bars, P_xy and u_x vanish, and the wall-hit rate is the
    effusion flux n sqrt(T_w/(2 pi)) of equilibrium kinetic theory."""
    Tw = 3.0
    r = _run(e=1.0, St=math.inf, walls="maxwell", chi=chi, T_w_star=Tw, wall_speed=0.0,
             initial_slope=0.0, T0_star=Tw, dt=0.2, t_transient=20.0, t_average=2000.0, seed=7)
    T, Te = r.fields["T_star"], r.errors["T_star"]
    assert np.all(np.abs(T - Tw) < 4.0 * Te)
    assert abs(r.diagnostics["mean_T_star"] - Tw) < 4.0 * r.diagnostics["mean_T_star_err"]
    assert r.diagnostics["mean_T_star_err"] < 0.01 * Tw
    assert np.all(np.abs(r.fields["P_xy"]) < 4.0 * r.errors["P_xy"])
    assert np.all(np.abs(r.fields["u_x"]) < 4.0 * r.errors["u_x"])
    flux = N_DENS * math.sqrt(Tw / (2 * math.pi))
    for side in ("lower", "upper"):
        w = r.wall[side]
        # effusion flux at the measured T (statistical error ~ 1/sqrt(hits) ~ 1 %)
        flux_T = N_DENS * math.sqrt(r.diagnostics["mean_T_star"] / (2 * math.pi))
        assert w["hit_rate"] == pytest.approx(flux_T, rel=4 / math.sqrt(w["hits"]))
        assert w["hit_rate"] == pytest.approx(flux, rel=0.03)
        assert w["emitted"] / w["hits"] == pytest.approx(chi, abs=4 * math.sqrt(chi * (1 - chi)
                                                                                / w["hits"]) + 1e-12)


def test_maxwell_wall_fluxes_consistent_with_wall_model_and_momentum_balance():
    """Moving thermal walls (chi = 1), dry granular gas (St = inf): the emitted particles have
    mean x-velocity u_w, <(c_x - u_w)^2> = T_w and flux-weighted <c_y^2> = 2 T_w; the shear
    stress the walls exert (from the exchanged x-momentum) equals the interior P_xy, and the
    normal stress equals P_yy (steady momentum balance: both are uniform in y)."""
    Tw = 200.0
    # dy = H/40 = lambda/10: the in-cell collisional momentum transfer, which the kinetic
    # cell stress misses, is O((dy/lambda)^2) -- 2.3 % at dy = 0.4 lambda, 0.2 % here
    # (docs/dsmc.md, measured to scale like dy^2)
    r = _run(e=0.9, St=math.inf, walls="maxwell", chi=1.0, T_w_star=Tw, T0_star=Tw,
             n_particles=3000, n_cells=40, dt=0.02, t_transient=30.0, t_average=300.0, seed=11)
    assert r.steady
    interior = slice(10, -10)
    Pxy = r.fields["P_xy"][interior]
    Pyy = r.fields["P_yy"][interior]
    for side in ("lower", "upper"):
        w = r.wall[side]
        n_e = w["emitted"]
        assert n_e == w["hits"]
        assert abs(w["emitted_mean_slip"]) < 4.0 * w["emitted_mean_slip_err"]
        assert w["emitted_mean_slip_err"] == pytest.approx(math.sqrt(Tw / n_e), rel=0.05)
        assert w["emitted_Tx"] == pytest.approx(Tw, abs=4 * Tw * math.sqrt(2 / n_e))
        assert w["emitted_cy2"] == pytest.approx(2 * Tw, abs=4 * 2 * Tw * math.sqrt(1 / n_e))
        # momentum balance: wall stress = interior stress (within errors + 0.6 %)
        assert w["shear_stress"] < 0
        assert w["shear_stress"] == pytest.approx(Pxy.mean(), rel=0.006,
                                                  abs=4 * (w["shear_stress_err"]
                                                           + r.errors["P_xy"].max()))
        assert w["normal_stress"] == pytest.approx(Pyy.mean(), rel=0.006,
                                                   abs=4 * (w["normal_stress_err"]
                                                            + r.errors["P_yy"].max()))
    # the two walls pull with the same stress (antisymmetric channel)
    lo, hi = r.wall["lower"], r.wall["upper"]
    assert abs(lo["shear_stress"] - hi["shear_stress"]) < 4 * math.hypot(lo["shear_stress_err"],
                                                                         hi["shear_stress_err"])


def test_elastic_couette_viscosity_is_the_chapman_enskog_value():
    """Transport across cells: slow elastic Couette flow between thermal walls (e = 1,
    St = inf, H = 8 lambda, wall Mach ~ 0.3).  eta = -P_xy(wall)/(du_x/dy) (interior fit,
    Knudsen layers excluded) equals the Chapman–Enskog hard-sphere viscosity
    1.016 * (5/16) sqrt(T/pi) (sigma = m = 1) at the interior T within 4 sigma + 1 %
    (cell-size bias O((dy/lambda)^2) < 1 % at dy = lambda/5)."""
    r = _run(e=1.0, St=math.inf, walls="maxwell", chi=1.0, T_w_star=100.0, T0_star=100.0,
             wall_speed=4.0, initial_slope=0.0, H=8 * LAM, n_cells=40, n_particles=4000,
             dt=0.05, t_transient=100.0, t_average=1500.0, seed=31)
    sl = slice(8, -8)
    y, u, du = r.y[sl], r.fields["u_x"][sl], r.errors["u_x"][sl]
    A = np.vstack([y, np.ones_like(y)]).T / du[:, None]
    coef, *_ = np.linalg.lstsq(A, u / du, rcond=None)
    slope, slope_err = coef[0], math.sqrt(np.linalg.inv(A.T @ A)[0, 0])
    lo, hi = r.wall["lower"], r.wall["upper"]
    Pw = 0.5 * (lo["shear_stress"] + hi["shear_stress"])
    Pw_err = 0.5 * math.hypot(lo["shear_stress_err"], hi["shear_stress_err"])
    T = r.fields["T_star"][sl].mean()
    eta = -Pw / slope
    eta_err = abs(eta) * math.hypot(Pw_err / Pw, slope_err / slope)
    eta_ce = 1.016034 * 5.0 / 16.0 * math.sqrt(T / math.pi)
    assert eta_err < 0.02 * eta_ce
    assert abs(eta - eta_ce) < 4 * eta_err + 0.01 * eta_ce


def test_specular_normal_stress_equals_interior_P_yy_with_drag():
    """Specular walls with gas drag (St = 5): the y-momentum balance has no drag term
    (u_y = 0), so P_yy is uniform and equals the normal stress the walls exert."""
    r = _run(St=5.0, walls="specular", n_cells=10, t_average=300.0, seed=5)
    Pyy = r.fields["P_yy"][2:-2]
    for side in ("lower", "upper"):
        w = r.wall[side]
        assert w["normal_stress"] == pytest.approx(Pyy.mean(), rel=0.03,
                                                   abs=4 * (w["normal_stress_err"]
                                                            + r.errors["P_yy"].max()))


@pytest.mark.parametrize("St,n_cells,T0,t_av", [(math.inf, 8, 760.0, 400.0), (10.0, 16, 220.0, 800.0)])
def test_lees_edwards_twin_reproduces_homogeneous_shear(St, n_cells, T0, t_av):
    """Periodic Lees–Edwards cell (walls = "periodic"): the 1-D DSMC reproduces the homogeneous
    DSMC of uniform shear (e = 0.7; St = inf and, with the lab-frame drag flight, St = 10)
    within errors plus the cell-size bias.  In-cell pairs see the extra mean relative velocity
    gamma_dot (y_i - y_j), a heating bias ~ (gamma_dot dy)^2/T: measured +1.4 % (St = inf,
    dy = lambda/4) and +3 % / +0.6 % (St = 10, dy = lambda/4 / lambda/8); 1.5 % allowed."""
    r = _run(e=0.7, St=St, walls="periodic", H=2 * LAM, n_cells=n_cells, n_particles=2000,
             T0_star=T0, dt=0.02, t_transient=30.0, t_average=t_av, seed=21)
    with _quiet():
        h = run_homogeneous_shear(0.7, St, PHI, n_particles=2000, dt=0.02, t_transient=30.0,
                                  t_average=t_av, seed=22, on_unsteady="return")
    T = r.diagnostics["mean_T_star"]
    tol = 4 * math.hypot(r.diagnostics["mean_T_star_err"], h.errors["T_star"]) + 0.015 * T
    assert abs(T - h.values["T_star"]) < tol
    # uniform profile: u_x = gamma_dot y within errors
    assert np.all(np.abs(r.fields["u_x"] - G * r.y) < 4.5 * r.errors["u_x"] + 0.01 * G * LAM)


def test_seed_reproducibility():
    """The same seed gives bit-identical profiles; another seed does not."""
    a = _run(t_average=40.0, seed=9)
    b = _run(t_average=40.0, seed=9)
    c = _run(t_average=40.0, seed=10)
    for k in dc.FIELDS:
        np.testing.assert_array_equal(a.fields[k], b.fields[k])
    assert not np.array_equal(a.fields["P_xx"], c.fields["P_xx"])


def test_bad_input_names_the_parameter():
    for kw, name in ((dict(e=1.5), "e"), (dict(walls="sticky"), "walls"), (dict(chi=0.0), "chi"),
                     (dict(n_particles=10), "n_particles"), (dict(n_cells=0), "n_cells"),
                     (dict(t_average=0.5), "t_average")):
        with pytest.raises(ParameterError, match=name):
            _run(**kw)


# ---- case file and CLI faces -------------------------------------------------------------
_CASE = """
[model]
e = 0.9
St = 10.0
phi = 0.01
[geometry]
kind = "couette"
H_lambda = 3.0
N = 6
[walls]
kind = "specular"
[initial]
T_star = 300.0
[solver]
method = "dsmc"
[dsmc]
n_particles = 400
dt = 0.05
t_transient = 20.0
t_average = 100.0
seed = 3
[output]
file = "tiny.h5"
"""


def test_case_file_route_writes_a_file_inspect_reads(tmp_path, capsys):
    """``granhydro run`` on a DSMC case writes the moment solver's layout plus errors/<field>;
    ``granhydro inspect --json`` reads it."""
    case = tmp_path / "tiny.toml"
    case.write_text(_CASE)
    with _quiet():
        assert cli_main(["run", str(case), "--no-plot"]) == 0
    out = tmp_path / "tiny.h5"
    capsys.readouterr()
    assert cli_main(["inspect", str(out), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["parameters"]["dsmc"]["n_particles"] == 400
    assert js["parameters"]["model"]["N"] == 6
    assert js["status"] == "finished" and js["centre"]["T_star"] > 0
    assert len(js["profiles"]["rho"]) == 6
    with h5py.File(out, "r") as f:
        assert f.attrs["method"] == "dsmc"
        for k in dc.FIELDS:
            assert f["errors"][k].shape == (6,)
            assert f["fields"][k].shape[1] == 6
        assert np.all(f["errors"]["P_xx"][()] > 0)
        # mass per area n H exactly, in the stored final average
        dy = 3.0 * LAM / 6
        assert f["fields"]["rho"][-1].sum() * dy == pytest.approx(N_DENS * 3 * LAM, rel=1e-12)


def test_run_case_maxwell_walls(tmp_path):
    """run_case also runs thermal walls and stores the wall fluxes."""
    from granhydro.case import case_from_dict
    import tomllib

    case = case_from_dict(tomllib.loads(_CASE))
    model = CouetteModel(walls="maxwell", e=0.9, St=math.inf, phi=PHI, H=3 * LAM, N=6, chi=1.0,
                         T_w_star=300.0)
    case = dataclasses.replace(case, model=model)
    with _quiet():
        res = dc.run_case(case, model, tmp_path / "m.h5")
    assert res.params["walls"] == "maxwell"
    assert res.wall["upper"]["emitted"] == res.wall["upper"]["hits"] > 0
    with h5py.File(tmp_path / "m.h5", "r") as f:
        js = json.loads(f.attrs["dsmc"])
        assert js["wall"]["lower"]["shear_stress"] < 0
        assert json.loads(f.attrs["parameters"])["model"]["walls"] == "maxwell"


def test_cli_shear_dsmc_json(capsys):
    """``granhydro shear --method dsmc --json``: the moment solver's keys plus <key>_err."""
    with _quiet():
        rc = cli_main(["shear", "--e", "0.9", "--St", "10", "--method", "dsmc", "--particles",
                       "300", "--t-average", "100", "--seed", "2", "--json"])
    assert rc == 0
    js = json.loads(capsys.readouterr().out)
    capsys.readouterr()
    cli_main(["shear", "--e", "0.9", "--St", "10", "--json"])
    moments = json.loads(capsys.readouterr().out)
    assert set(moments) <= set(js)
    for k in ("T_star", "mu_star", "N1", "N2", "alpha2"):
        assert js[k + "_err"] > 0
    assert js["method"] == "dsmc" and js["dsmc"]["seed"] == 2
    # the particle and the moment answers agree roughly (few-% level, tiny run)
    assert js["T_star"] == pytest.approx(moments["T_star"], rel=0.1)


def test_cli_shear_dsmc_quench_exits_2(capsys):
    with _quiet():
        # the Boltzmann-level DSMC: with the Enskog shift (the default) the shear offset of
        # the colliding centres keeps a cold state (tests/homogeneous/test_enskog.py)
        rc = cli_main(["shear", "--e", "0.5", "--St", "2", "--method", "dsmc", "--particles",
                       "200", "--t-average", "100", "--no-enskog"])
    assert rc == 2
    assert "quenches" in capsys.readouterr().err


# ---- warm start from a moment profile (issue 12) -------------------------------------------
def _profile(H, M=12):
    """A smooth, sheared, anisotropic profile on M cell centres."""
    y = -0.5 * H + (np.arange(M) + 0.5) * H / M
    s = y / (0.5 * H)
    rho = 1.0 + 0.6 * s ** 2
    T = 150.0 - 80.0 * s ** 2
    return dc.InitialProfile(y=y, rho=rho, u_x=G * y + 3.0 * s ** 3,
                             P_xx=rho * 1.3 * T, P_yy=rho * 0.8 * T, P_zz=rho * 0.9 * T,
                             P_xy=-rho * 0.3 * T)


def test_warm_start_sampler_reproduces_the_requested_moments():
    """Positions follow rho(y) (bin counts against the quadrature of the interpolated rho,
    within 5 binomial sigma), and in each of 8 bins the sample mean velocity and the sample
    covariance equal the requested u_x e_x and P/rho averaged over the bin's particles within
    5 standard errors computed from the bin's count."""
    from scipy.integrate import quad

    H = 4 * LAM
    p = _profile(H)
    N = 200_000
    y, v = dc.sample_profile(p, H, N, np.random.default_rng(5))
    assert y.shape == (N,) and v.shape == (N, 3)
    assert np.all(np.abs(y) <= H / 2)
    edges = np.linspace(-H / 2, H / 2, 9)
    f = lambda x: np.interp(x, p.y, p.rho)
    total = quad(f, -H / 2, H / 2, points=p.y, limit=200)[0]
    counts = np.histogram(y, edges)[0]
    for k in range(8):
        pk = quad(f, edges[k], edges[k + 1], points=p.y, limit=200)[0] / total
        assert abs(counts[k] - N * pk) < 5 * math.sqrt(N * pk * (1 - pk)) + 1
        sel = (y >= edges[k]) & (y < edges[k + 1])
        nb, yb, vb = sel.sum(), y[sel], v[sel]
        T = {c: np.interp(yb, p.y, getattr(p, f"P_{c}") / p.rho) for c in ("xx", "yy", "zz", "xy")}
        want_mean = np.array([np.interp(yb, p.y, p.u_x).mean(), 0.0, 0.0])
        C = vb - np.stack([np.interp(yb, p.y, p.u_x), 0 * yb, 0 * yb], 1)
        for a in range(3):
            se = math.sqrt(np.mean(T[("xx", "yy", "zz")[a]]) / nb)
            assert abs(vb[:, a].mean() - want_mean[a]) < 5 * se
        cov = C.T @ C / nb
        Tm = np.array([[T["xx"].mean(), T["xy"].mean(), 0], [T["xy"].mean(), T["yy"].mean(), 0],
                       [0, 0, T["zz"].mean()]])
        d = np.diag(Tm)
        se = np.sqrt((np.outer(d, d) + Tm ** 2) / nb)
        assert np.all(np.abs(cov - Tm) < 5 * se)
    # no mean c_y or c_z at all (removed, as for the uniform start)
    assert abs(v[:, 1].mean()) < 1e-9 and abs(v[:, 2].mean()) < 1e-9


def test_warm_start_bad_profile_names_the_problem():
    H = 4 * LAM
    p = _profile(H)
    with pytest.raises(ParameterError, match="positive definite"):
        _run(initial_profile=dataclasses.replace(p, P_xy=10 * p.P_xx))
    with pytest.raises(ParameterError, match="rho"):
        _run(initial_profile=dataclasses.replace(p, rho=-p.rho))
    with pytest.raises(ParameterError, match="misses .*P_zz"):
        _run(initial_profile={k: getattr(p, k) for k in ("y", "rho", "u_x", "P_xx", "P_yy",
                                                         "P_xy")})


def test_warm_start_from_a_steady_dsmc_state_stays_there():
    """Started from the time-averaged profiles of a converged run, a second run with a
    transient of the default warm_transient (at least a few collision times) averages to the
    same channel temperature within errors (+1 %), and keeps the mass n H exactly."""
    base = dict(t_average=150.0, n_particles=1500)
    ref = _run(t_transient=60.0, seed=2, **base)
    prof = {k: ref.fields[k] for k in dc.PROFILE_KEYS} | {"y": ref.y}
    t_w = dc.warm_transient(dc.InitialProfile.from_mapping(prof), PHI, 4 * LAM)
    assert t_w >= dc.WARM_MIN_COLLISION_TIMES * 1.0
    warm = _run(initial_profile=prof, t_transient=None, seed=3, **base)
    assert warm.params["t_transient"] == pytest.approx(t_w) and warm.params["start"] == "profile"
    T, Te = warm.diagnostics["mean_T_star"], warm.diagnostics["mean_T_star_err"]
    Tr, Tre = ref.diagnostics["mean_T_star"], ref.diagnostics["mean_T_star_err"]
    assert abs(T - Tr) < 4 * math.hypot(Te, Tre) + 0.01 * Tr
    assert warm.diagnostics["mass_per_area"] == pytest.approx(N_DENS * 4 * LAM, rel=1e-12)


# ---- incremental averaging to a requested standard error (issue 12) ------------------------
#: a dry channel between thermal walls: short autocorrelation time (~1.4/gamma_dot), so 100/
#: gamma_dot give >= 8 blocks
_THERMAL = dict(St=math.inf, walls="maxwell", T_w_star=200.0, T0_star=200.0, dt=0.1)

def _centre_rel_err(r):
    c = dc.centre_cells(r.y.size)
    return float(np.mean(r.errors["T_star"][c]) / np.mean(r.fields["T_star"][c]))


def test_target_met_by_the_first_chunk_is_the_plain_run_bit_for_bit():
    """A target the first chunk already meets stops there: the profiles and errors equal those
    of the run without target_error bit-for-bit, and the recorded chunk error is the stored
    relative error of the centre T*."""
    a = _run(t_average=100.0, seed=4, **_THERMAL)
    b = _run(t_average=100.0, seed=4, target_error=0.5, **_THERMAL)
    for k in list(dc.FIELDS) + ["T_star"]:
        np.testing.assert_array_equal(a.fields[k], b.fields[k])
        np.testing.assert_array_equal(a.errors[k], b.errors[k])
    ch = b.diagnostics["chunks"]
    assert len(ch) == 1 and b.diagnostics["target_met"]
    assert ch[0]["standard_error"] == pytest.approx(_centre_rel_err(a), rel=1e-12)


def test_target_error_stops_at_the_inverse_square_root_time():
    """Halving the error of a 100/gamma_dot average needs about 4x the time (error ~ t^-1/2):
    the run with target_error = err0/2 (same seed, so the same first chunk) stops with the
    stored error <= target after about t0 (err0/target)^2 = 4 t0 (chunks at most double the
    time, so between 2 t0 and twice the 1.1-margin prediction); err sqrt(t) is constant within
    the scatter of block error estimates (factor 1.6 for >= 8 blocks).  The sub-block merges keep the mass n H exact."""
    t0 = 100.0
    a = _run(t_average=t0, seed=6, **_THERMAL)
    e0 = _centre_rel_err(a)
    assert a.diagnostics["n_blocks"] >= 8
    target = e0 / 2
    b = _run(t_average=t0, seed=6, target_error=target, t_average_max=40 * t0, **_THERMAL)
    e1, t1 = _centre_rel_err(b), b.params["t_average"]
    assert b.diagnostics["target_met"] and e1 <= target
    assert b.diagnostics["chunks"][-1]["standard_error"] == pytest.approx(e1, rel=1e-12)
    assert b.diagnostics["chunks"][0]["standard_error"] == pytest.approx(e0, rel=1e-12)
    assert 2.0 * t0 <= t1 <= 2 * 1.1 * 4 * t0
    # the standard error falls as t^-1/2: e sqrt(t) is the same within a factor 1.6
    law = (e1 * math.sqrt(t1)) / (e0 * math.sqrt(t0))
    assert abs(math.log(law)) < math.log(1.6), law
    assert b.diagnostics["mass_per_area"] == pytest.approx(N_DENS * 4 * LAM, rel=1e-12)
    assert b.T_series.size == round((b.params["t_transient"] + t1) / 0.1)


def test_target_on_all_quantities_meets_each_and_agrees_with_the_stored_errors():
    """``target_on`` all four: the run stops only when the largest of the four relative
    errors is below the target (so it averages longer than for T* alone, whose error is the
    smallest); the recorded mu* error is the stored relative error of the centre P_xy (the
    jackknife of the same blocks, computed independently by the final statistics)."""
    t0 = 100.0
    a = _run(t_average=t0, seed=6, **_THERMAL)
    target = 2.0 * _centre_rel_err(a)        # T* alone: met by the first chunk
    b = _run(t_average=t0, seed=6, target_error=target, t_average_max=40 * t0,
             target_on=dc.TARGET_QUANTITIES, **_THERMAL)
    last = b.diagnostics["chunks"][-1]
    assert set(last["errors"]) == set(dc.TARGET_QUANTITIES)
    assert b.diagnostics["target_met"] and max(last["errors"].values()) <= target
    assert last["standard_error"] == max(last["errors"].values())
    assert b.params["t_average"] > t0 and b.params["target_on"] == list(dc.TARGET_QUANTITIES)
    c = dc.centre_cells(b.y.size)
    mu_err = float(np.mean(b.errors["P_xy"][c]) / abs(np.mean(b.fields["P_xy"][c])))
    assert last["errors"]["mu_star"] == pytest.approx(mu_err, rel=1e-9)
    assert last["errors"]["T_star"] == pytest.approx(_centre_rel_err(b), rel=1e-9)
    with pytest.raises(ParameterError, match="target_on"):
        _run(target_error=0.1, target_on=("N2",))


def test_target_error_cap_warns_and_says_so():
    """An unreachable target stops at t_average_max (rounded up to a whole sub-block) with a
    RuntimeWarning naming the target, and diagnostics say it was not met."""
    import warnings

    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        r = dc.run_couette(0.9, 5.0, PHI, 4 * LAM, 8, n_particles=1000, dt=0.05,
                           t_transient=20.0, t_average=50.0, seed=1, T0_star=200.0,
                           on_unsteady="return", target_error=1e-4, t_average_max=120.0)
    assert any("target_error = 0.0001 not reached" in str(w.message) for w in rec)
    assert not r.diagnostics["target_met"]
    assert 120.0 - 1e-9 <= r.params["t_average"] <= 1.05 * 120.0
    with pytest.raises(ParameterError, match="target_error"):
        _run(target_error=1.5)
    with pytest.raises(ParameterError, match="t_average_max"):
        _run(target_error=0.1, t_average_max=10.0)
    with pytest.raises(ParameterError, match="needs target_error"):
        _run(t_average_max=1000.0)


@pytest.mark.parametrize("key,val,msg", [
    ("target_error", 0.0, r"'dsmc\.target_error' = 0\.0 must be .* open range \(0, 1\)"),
    ("target_error", 1.0, r"'dsmc\.target_error' = 1\.0 must be .* open range \(0, 1\)"),
    ("target_error", "x", r"'dsmc\.target_error' must be of type"),
    ("t_average_max", 50.0, r"'dsmc\.t_average_max' = 50\.0 must be .* range \[dsmc\.t_average"),
    ("replicas", 0, r"'dsmc\.replicas' = 0 must be an integer in the range \[1, 64\]"),
    ("replicas", 65, r"'dsmc\.replicas' = 65 must be an integer in the range \[1, 64\]"),
    ("replicas", 2.0, r"'dsmc\.replicas' must be of type int"),
    ("target_on", ["T_star", "N2"], r"'dsmc\.target_on' = \['T_star', 'N2'\] must be a "
                                    r"non-empty list of"),
    ("target_on", [], r"'dsmc\.target_on' = \[\] must be a non-empty list"),
])
def test_case_file_checks_the_new_dsmc_keys(key, val, msg):
    import tomllib

    from granhydro.case import case_from_dict
    from granhydro.errors import CaseFileError

    raw = tomllib.loads(_CASE)
    raw["dsmc"][key] = val
    if key in ("t_average_max", "target_on"):
        raw["dsmc"]["target_error"] = 0.05
    with pytest.raises(CaseFileError, match=msg):
        case_from_dict(raw)
    raw = tomllib.loads(_CASE)
    raw["dsmc"]["t_average_max"] = 500.0
    with pytest.raises(CaseFileError, match=r"'dsmc\.t_average_max' .* needs 'dsmc\.target_error'"):
        case_from_dict(raw)


# ---- independent replicas in parallel processes (issue 12) ---------------------------------
def _replicas(k, **kw):
    base = dict(e=0.9, phi=PHI, H=4 * LAM, n_cells=8, n_particles=1000, t_transient=20.0,
                t_average=100.0, seed=1, on_unsteady="return", **_THERMAL)
    base.update(kw)
    with _quiet():
        return dc.run_replicas(base.pop("e"), base.pop("St"), base.pop("phi"), base.pop("H"),
                               base.pop("n_cells"), replicas=k, **base)


def test_one_replica_is_the_plain_run_bit_for_bit():
    a = _run(t_average=100.0, seed=8, **_THERMAL)
    b = _replicas(1, seed=8)
    for k in list(dc.FIELDS) + ["T_star"]:
        np.testing.assert_array_equal(a.fields[k], b.fields[k])
        np.testing.assert_array_equal(a.errors[k], b.errors[k])


def test_replica_error_matches_the_spread_of_independent_runs():
    """k = 4 replicas in processes: replica i is the plain run with seed + i (bit-for-bit in
    its centre T*), the combined profiles are the replica means, the mass stays n H; and the
    combined standard error of the centre T* matches the scatter of independent 4-run means,
    estimated from 16 further plain runs (std/sqrt(4); its own relative uncertainty is
    ~18 %, so a factor 2 is allowed)."""
    k = 4
    r = _replicas(k, seed=40)
    d = r.diagnostics
    assert d["replicas"] == k and d["replica_seeds"] == [40, 41, 42, 43]
    assert r.params["replicas"] == k
    c = dc.centre_cells(8)
    one = _run(t_average=100.0, seed=41, **_THERMAL)
    assert d["replica_centre_T_star"][1] == np.mean(one.fields["T_star"][c])
    reps = [_run(t_average=100.0, seed=40 + i, **_THERMAL) for i in (0, 2, 3)]
    reps.insert(1, one)
    for key in ("rho", "P_xx", "P_xy", "q_y"):
        np.testing.assert_allclose(r.fields[key], np.mean([x.fields[key] for x in reps], 0),
                                   rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(r.fields["T_star"], (r.fields["P_xx"] + r.fields["P_yy"]
                                                    + r.fields["P_zz"]) / (3 * r.fields["rho"]),
                               rtol=1e-12)
    assert np.mean(r.fields["T_star"][c]) == pytest.approx(np.mean(d["replica_centre_T_star"]),
                                                           rel=1e-2)
    assert d["mass_per_area"] == pytest.approx(N_DENS * 4 * LAM, rel=1e-12)
    indep = [np.mean(_run(t_average=100.0, seed=100 + i, **_THERMAL).fields["T_star"][c])
             for i in range(16)]
    ref = np.std(indep, ddof=1) / math.sqrt(k)
    err = float(np.mean(r.errors["T_star"][c]))
    assert 0.5 < err / ref < 2.0
    # both ingredients are recorded, and each alone is also near the reference
    for key in ("centre_T_star_err_blocks", "centre_T_star_err_spread"):
        assert 0.33 < d[key] / ref < 3.0


def test_lockstep_replicas_that_reach_t_average_max_stop_there():
    """Lock-step replicas whose combined error misses the target by t_average_max stop
    there together (no further replicas: the seeds are the k requested), say so (warning,
    target_met false), every chunk of the history is above the target, and the combined
    error is about 1/sqrt(k) of the replicas' own errors (independent means)."""
    with pytest.warns(RuntimeWarning, match="target_error = 0.004 not reached"):
        r = dc.run_replicas(0.9, math.inf, PHI, 4 * LAM, 8, replicas=2, seed=60,
                            n_particles=1000, dt=0.1, t_transient=20.0, t_average=50.0,
                            T0_star=200.0, walls="maxwell", T_w_star=200.0,
                            on_unsteady="return", target_error=0.004, t_average_max=100.0)
    d = r.diagnostics
    assert d["replicas"] == 2 and d["replica_seeds"] == [60, 61]
    # the cap, rounded up to a whole sub-block (here 3 steps of 0.1), the same for both
    t_end = r.params["t_average"]
    assert d["replica_t_average"] == [t_end] * 2 and 100.0 <= t_end < 100.3
    assert not d["target_met"]
    assert d["chunks"][-1]["t_average"] == t_end
    assert all(c["standard_error"] > 0.004 for c in d["chunks"])
    own = [ch[-1]["standard_error"] for ch in d["replica_chunks"]]
    assert d["chunks"][-1]["standard_error"] < 1.5 * np.sqrt(np.mean(np.square(own)) / 2)
    assert d["chunks"][-1]["standard_error"] == pytest.approx(_centre_rel_err(r), rel=1e-12)


def test_replicas_with_target_error_meet_it_combined(tmp_path):
    """With target_error the replicas advance in lock step until their combined relative
    error of the centre T* meets the target (the diagnostics say whether it did), and
    run_case stores the replica count and per-replica centre T* in the file."""
    import tomllib

    from granhydro.case import case_from_dict

    raw = tomllib.loads(_CASE)
    raw["dsmc"].update(replicas=2, target_error=0.03, t_average_max=1000.0)
    case = case_from_dict(raw)
    with _quiet():
        res = dc.run_case(case, case.model, tmp_path / "rep.h5")
    d = res.diagnostics
    # two lock-step replicas, stopped at the first chunk whose combined error met the target
    assert d["replicas"] == 2 and len(d["replica_centre_T_star"]) == 2
    assert d["replica_seeds"] == [d["replica_seeds"][0], d["replica_seeds"][0] + 1]
    assert len(set(d["replica_t_average"])) == 1
    for ch in d["chunks"][:-1]:
        assert ch["standard_error"] > 0.03 or ch["n_blocks"] < dc.MIN_BLOCKS
    assert d["chunks"][-1]["standard_error"] <= 0.03 or d["chunks"][-1]["t_average"] >= 1000.0
    assert d["chunks"][-1]["standard_error"] == pytest.approx(_centre_rel_err(res), rel=1e-12)
    assert d["target_met"] == (d["chunks"][-1]["standard_error"] <= 0.03)
    with h5py.File(tmp_path / "rep.h5", "r") as f:
        js = json.loads(f.attrs["dsmc"])
        k = d["replicas"]
        assert js["diagnostics"]["replicas"] == k and js["params"]["replicas"] == k
        assert len(js["diagnostics"]["replica_centre_T_star"]) == k
        np.testing.assert_allclose(f["errors"]["T_star"][()], res.errors["T_star"], rtol=1e-15)
