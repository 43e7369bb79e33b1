"""Couette / Lees–Edwards runs: uniformity, convergence to the homogeneous state,
conservation, parity, validity errors, crash-safe storage, case-file errors."""

from __future__ import annotations

import re

import numpy as np
import pytest

from granhydro.case import case_from_dict, load_case
from granhydro.cli import main as cli
from granhydro.couette.model import CouetteModel
from granhydro.couette.pde import CouettePDE
from granhydro.couette.drivers import time_march as run
from granhydro.couette.state import check_validity, initial_primitive
from tests.references import CASES, perturb_stress_heat
from granhydro.errors import CaseFileError, ParameterError, ValidityError
from granhydro.homogeneous import steady_shear
from granhydro.results import load_run


def _shear_model(N, level="G14"):
    lam = CouetteModel().mean_free_path
    return CouetteModel(level=level, geometry="uniform_shear", H=4 * lam, N=N, e=0.9)


def test_uniform_shear_stays_uniform_and_reaches_the_homogeneous_state():
    """Periodic Lees–Edwards cell from uniform data: the hybrid scheme keeps the uniform
    state (A(U) and the sources are Galilean invariant, linear u_x is reconstructed
    exactly), and its steady state is the homogeneous Newton state of granhydro.homogeneous
    to 1e-8 relative (measured ~1e-14) at every grid and limiter."""
    ref = steady_shear(0.9, float("inf"), 0.01, model="G14", sources="second")
    for N, limiter in ((8, "mc"), (16, "none"), (8, "central")):
        lam = CouetteModel().mean_free_path
        m = CouetteModel(level="G14", geometry="uniform_shear", H=8 * lam, N=N, e=0.9,
                         limiter=limiter)
        s = run(m, t_end=300, interval=2.0, tolerance=1e-10, T_star=2500.0,
                adaptive_tolerance=1e-10)  # RK45 error control sets the noise floor
        U = s.state
        assert "steady" in s.stop_reason
        T = (U[3] + U[4] + U[5]) / (3 * U[0])
        c = np.sqrt(T.max())
        rho = U[0].max()
        scale = {0: rho, 2: c, 3: rho * c**2, 4: rho * c**2, 5: rho * c**2, 6: rho * c**2,
                 7: rho * c**3, 8: rho * c**3, 9: 1.0}  # natural size (u_y, q vanish)
        for k, sc in scale.items():
            assert np.ptp(U[k]) <= 1e-8 * sc
        for k in (0, 3, 4, 5, 6, 9):
            assert np.ptp(U[k]) <= 1e-12 * sc
        assert np.max(np.abs(U[7:9])) <= 1e-8 * rho * c**3
        P = np.array([[U[3, 0], U[6, 0], 0], [U[6, 0], U[4, 0], 0], [0, 0, U[5, 0]]])
        dev = np.max(np.abs(P / U[0, 0] - ref.P_star)) / np.max(np.abs(ref.P_star))
        print(f"N={N} {limiter}: |P*/P*_homogeneous - 1| = {dev:.2e}")
        assert np.allclose(P / U[0, 0], ref.P_star, rtol=1e-8)
        assert U[9, 0] == pytest.approx(ref.alpha2, rel=1e-8)


@pytest.fixture(scope="module")
def specular_run():
    lam = CouetteModel().mean_free_path
    m = CouetteModel(level="G10", geometry="couette", H=10 * lam, N=40, e=0.9, St=10.0)
    pde = CouettePDE(m)
    U0 = initial_primitive(m, 100.0)
    U0[0] *= 1 + 0.2 * np.cos(np.pi * pde.y / m.H)  # even perturbation of the density
    s = run(m, t_end=10.0, interval=1.0, tolerance=1e-14, U0=U0, T_star=100.0)
    return m, pde, U0, s


def test_mass_conserved_to_round_off_with_specular_walls(specular_run):
    m, pde, U0, s = specular_run
    assert np.sum(s.state[0]) == pytest.approx(np.sum(U0[0]), rel=1e-13)


def test_couette_parity(specular_run):
    """The symmetric set-up is invariant under the rotation (x, y) -> (-x, -y): u_x, u_y
    (and q_x, q_y) are odd about y = 0; rho, P_xx, P_yy, P_zz *and P_xy* are even (the shear
    stress keeps its sign: issue 4's "P_xy odd" is a slip, P_xy is uniform in dry steady
    Couette flow)."""
    m, pde, U0, s = specular_run
    U = s.state
    for k in (1, 2):
        assert np.allclose(U[k], -U[k][::-1], atol=1e-10 * np.max(np.abs(U[k])))
    for k in (0, 3, 4, 5, 6):
        assert np.allclose(U[k], U[k][::-1], rtol=1e-10)


def test_validity_error_names_field_position_and_time():
    m = CouetteModel(level="G10", H=10.0, N=8)
    y = np.linspace(-4.375, 4.375, 8)
    U = initial_primitive(m, 1.0)
    U[4, 3] = -1e-3  # trace stays positive: only positive definiteness fails
    with pytest.raises(ValidityError, match=r"P is not positive definite at y = -0\.625, t = 2\.5"):
        check_validity(U, m.fields, y, 2.5)
    U = initial_primitive(m, 1.0)
    U[0, 5] = np.nan
    with pytest.raises(ValidityError, match=r"rho is not finite at y = 1\.875"):
        check_validity(U, m.fields, y, 0.0)


def test_interrupted_run_file_is_readable_and_resumable(tmp_path, monkeypatch):
    from granhydro.couette import trackers as S

    m = _shear_model(8, level="G10")
    calls = {"n": 0}
    orig = S.RunTracker.handle

    def dying(self, field, t):
        orig(self, field, t)
        calls["n"] += 1
        if calls["n"] == 3:
            raise RuntimeError("simulated crash")

    monkeypatch.setattr(S.RunTracker, "handle", dying)
    out = tmp_path / "r.h5"
    with pytest.raises(RuntimeError, match="simulated crash"):
        run(m, t_end=100, out=out, interval=1.0, T_star=2500.0)
    r = load_run(out)
    assert r.t.size == 3 and r.attrs["status"] == "failed"
    assert "simulated crash" in r.attrs["stop_reason"]
    monkeypatch.setattr(S.RunTracker, "handle", orig)
    U0 = np.array([r.data[k][-1] for k in r.fields])
    run(m, t_end=2.0, out=out, interval=1.0, U0=U0, t_start=float(r.t[-1]), resume=True,
        T_star=2500.0)
    r2 = load_run(out)
    assert r2.t.size > 3 and np.all(np.diff(r2.t) > 0) and r2.attrs["status"] == "finished"


@pytest.mark.parametrize("raw, match", [
    ({"model": {"e": 0.9, "colour": "red"}}, "unknown key 'model.colour'"),
    ({"modle": {}}, r"unknown section \[modle\]"),
    ({"model": {"e": "high"}}, "'model.e' must be of type"),
    ({"model": {"e": 1.5}}, r"e = 1.5 is outside the allowed range \(0, 1\]"),
    ({"model": {"St": -1.0}}, "St = -1 is outside"),
    ({"model": {"St": "big"}}, "'model.St' must be a number > 0 or"),
    ({"model": {"phi": 0.7}}, "phi"),
    ({"geometry": {"H_sigma": 10.0, "H_lambda": 2.0}}, "not both"),
    ({"geometry": {"N": 2}}, "N = 2"),
    ({"run": {"t_end": -1.0}}, "'run.t_end'"),
])
def test_bad_case_files(raw, match):
    with pytest.raises((CaseFileError, ParameterError), match=match):
        case_from_dict(raw)


def test_missing_case_file_and_cli_error(tmp_path, capsys):
    with pytest.raises(FileNotFoundError):
        load_case(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[model]\ne = 2.0\n")
    assert cli(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "e = 2 is outside the allowed range (0, 1]" in err and "\n" == err[-1]


def test_cli_run_and_inspect_json(tmp_path, capsys):
    import json

    case = tmp_path / "c.toml"
    case.write_text('[model]\nlevel = "G10"\nSt = "inf"\n[geometry]\nkind = "uniform_shear"\n'
                    'H_lambda = 2.0\nN = 8\n[initial]\nT_star = 2500.0\n[run]\nt_end = 4.0\n'
                    'interval = 1.0\n[output]\nfile = "out/c.h5"\n')
    assert cli(["run", str(case)]) == 0
    assert (tmp_path / "out" / "c.png").exists()
    capsys.readouterr()
    assert cli(["inspect", str(tmp_path / "out" / "c.h5"), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    for key in ("parameters", "time", "residual", "stop_reason", "wall_slip", "centre", "profiles"):
        assert key in js
    assert set(js["centre"]) >= {"T_star", "mu_star", "N1", "N2"}
    assert set(js["profiles"]) >= {"y", "rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy",
                                   "q_x", "q_y", "alpha2", "T_star"}
    assert js["time"] == pytest.approx(4.0)


def test_imaginary_speed_diagnostic_matches_symbolic_speeds():
    """The run diagnostic (finite differences of the generated kernels) equals the exact
    characteristic speeds of the symbolic system (granhydro.couette.stability)."""
    from granhydro.couette.stability import imaginary_speed_profile
    from granhydro.couette.stability import characteristic_speeds, uniform_shear_primitive

    for level in ("G10", "G13", "G14"):
        U = uniform_shear_primitive(level, "second", 0.9, float("inf"), 0.01)
        T = (U[3] + U[4] + U[5]) / (3 * U[0])
        exact = np.max(np.abs(np.imag(characteristic_speeds(level, U)))) / np.sqrt(T)
        fd = imaginary_speed_profile(level, U.reshape(-1, 1))[0]
        assert fd == pytest.approx(exact, rel=1e-6, abs=1e-9)
        assert (exact == 0) == (level == "G10")


def test_time_marching_finer_than_the_finest_stable_grid_is_refused(tmp_path, capsys):
    case = tmp_path / "fine.toml"
    case.write_text('[model]\nlevel = "G14"\nSt = 10.0\n[geometry]\nH_lambda = 20.0\nN = 200\n'
                    '[run]\nsolver = "imex"\n')
    assert cli(["run", str(case)]) == 2
    err = capsys.readouterr().err
    assert "finer than the finest stable grid" in err and "lambda of G14/second" in err


def test_inspect_alignment_of_a_couette_result(tmp_path, capsys):
    """`inspect --alignment Q=...` reports the local order parameter and angle of elongated
    grains from the stored shear-rate profile (granhydro.alignment, issue 6)."""
    import json

    from granhydro.alignment import minimise_dissipation

    m = CouetteModel(level="G10", geometry="couette", H=5 * CouetteModel().mean_free_path,
                     N=10, e=0.9, St=10.0)
    out = tmp_path / "a.h5"
    run(m, t_end=2.0, out=out, interval=1.0, T_star=100.0, solver="imex")
    assert cli(["inspect", str(out), "--json", "--alignment", "Q=3.5"]) == 0
    a = json.loads(capsys.readouterr().out)["alignment"]
    ref = minimise_dissipation(3.5)
    assert len(a["S"]) == 10 and all(s == pytest.approx(ref.S) for s in a["S"])
    # positive shear rate everywhere (u_x increases with y): angle of the minimiser, > 0
    assert all(v == pytest.approx(ref.angle_deg) for v in a["angle_deg"])
    assert cli(["inspect", str(out), "--alignment", "R=2"]) == 2


def test_shipped_grad_failure_case_stops_with_a_named_validity_error(tmp_path, capsys):
    """cases/couette_grad_failure.toml leaves Grad's validity: the run stops with an error
    naming field, position and time, and the file written so far stays readable."""
    from pathlib import Path

    case = CASES / "couette_grad_failure.toml"
    out = tmp_path / "fail.h5"
    assert cli(["run", str(case), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"(T <= 0|rho <= 0|not finite|not positive definite).* at y = [-\d.]+, "
                     r"t = [\d.]+", err), err
    r = load_run(out)
    assert r.attrs["status"] == "failed" and r.attrs["stop_reason"].startswith("validity:")
    assert r.t.size >= 1


def test_grid_scale_instability_is_detected():
    """A growing checkerboard in a field stops the run with a named error (threshold and
    growth criterion of solve.GRID_SCALE_THRESHOLD / GRID_SCALE_CHECKS)."""
    from granhydro.couette.trackers import (GRID_SCALE_CHECKS, GRID_SCALE_THRESHOLD, RunTracker,
                                         checkerboard_amplitude)

    m = _shear_model(8, level="G10")
    pde = CouettePDE(m)
    U = initial_primitive(m, 2500.0)
    tr = RunTracker(pde, None, 1.0, 1e-30)
    sign = (-1.0) ** np.arange(m.N)
    with pytest.raises(ValidityError, match=r"grid-scale instability in P_xy at t = "):
        for n in range(GRID_SCALE_CHECKS + 2):
            V = U.copy()
            V[6] = U[3] * (0.5 * GRID_SCALE_THRESHOLD * 2.0**n) * sign
            assert checkerboard_amplitude(V)[6] > 0
            tr.handle(pde.state_from_primitive(V), float(n))
    # a large but decaying checkerboard is no instability
    tr = RunTracker(pde, None, 1.0, 1e-30)
    for n in range(GRID_SCALE_CHECKS + 2):
        V = U.copy()
        V[6] = U[3] * 0.05 * 0.5**n * sign
        tr.handle(pde.state_from_primitive(V), float(n))


def test_cli_resume_continues_a_stored_run(tmp_path, capsys):
    case = tmp_path / "c.toml"
    case.write_text('[model]\nlevel = "G10"\nSt = 10.0\n[geometry]\nH_lambda = 5.0\nN = 20\n'
                    '[run]\nsolver = "imex"\nt_end = 10.0\ninterval = 5.0\n'
                    '[output]\nfile = "r.h5"\n')
    assert cli(["run", str(case), "--no-plot"]) == 0
    first = load_run(tmp_path / "r.h5")
    # --t-end is the final time, as in the case: a finished run continues only to a later one
    assert cli(["run", "--resume", str(tmp_path / "r.h5"), "--no-plot"]) == 2
    assert "already finished at t = 10" in capsys.readouterr().err
    assert cli(["run", "--resume", str(tmp_path / "r.h5"), "--t-end", "20", "--no-plot"]) == 0
    second = load_run(tmp_path / "r.h5")
    assert second.t[-1] == pytest.approx(20.0)
    assert np.all(np.diff(second.t) > 0) and second.t.size == first.t.size + 2


def test_readme_main_case(tmp_path, capsys):
    """The quick start's main job: the shipped suspension case reaches steady state; the
    steady solution has zero mass flux and hence a uniform P_yy (y-momentum balance: uniform
    face fluxes, so the cell values to the discretisation error, measured 4.5e-4), keeps
    the mean density, has the Couette parity, and its centre lies within 10 % of the
    homogeneous-shear state at the same (e, St) (H = 20 lambda: measured 5 %)."""
    from pathlib import Path

    case = CASES / "couette_suspension.toml"
    out = tmp_path / "main.h5"
    assert cli(["run", str(case), "--out", str(out), "--no-plot"]) == 0
    r = load_run(out)
    assert r.attrs["status"] == "finished" and r.residual[-1] < 1e-10
    U = {k: v[-1] for k, v in r.data.items()}
    assert np.ptp(U["P_yy"]) < 1e-3 * U["P_yy"].mean()
    # the face mass flux (with its Rusanov density diffusion) vanishes exactly; the cell
    # u_y that balances that diffusion is a discretisation error (measured 1e-3 of c)
    assert np.max(np.abs(U["u_y"])) < 5e-3 * np.sqrt(U["P_yy"].mean() / U["rho"].mean())
    assert U["rho"].mean() == pytest.approx(CouetteModel(phi=0.01).rho, rel=1e-12)
    assert np.allclose(U["u_x"], -U["u_x"][::-1], atol=1e-8 * np.abs(U["u_x"]).max())
    hom = steady_shear(0.9, 10.0, 0.01, model="G14", sources="second")
    n = r.y.size
    T = (U["P_xx"] + U["P_yy"] + U["P_zz"]) / (3 * U["rho"])
    assert abs(T[n // 2 - 1: n // 2 + 1].mean() / hom.T_star - 1) < 0.10


def test_residual_departure_rule():
    """Falling to the floor, then up tenfold: a departure at the first such time; a start-up
    rise before the floor is reached, and a fall alone, are not."""
    from granhydro.couette.trackers import residual_departure

    fall_rise = [(0, 1.0), (1, 1e-2), (2, 1e-4), (3, 5e-4), (4, 1.1e-3), (5, 1e-1)]
    assert residual_departure(fall_rise) == (2, 1e-4, 4, 1.1e-3)
    assert residual_departure([(0, 1e-1), (1, 5.0), (2, 1e-2), (3, 1e-5)]) is None
    assert residual_departure([(0, 1.0), (1, 1e-2), (2, 5e-2)]) is None   # above the floor


def test_a_march_that_leaves_its_steady_state_says_so():
    """G14 in a Lees-Edwards cell of 0.04 lambda (ill posed, docs/stability.md) from its
    discrete steady state with a 1e-7 perturbation: the residual first falls (to 3.4e-7 at
    t = 0.55), then grows with the ill-posed modes, and the march warns and says so in its
    stop reason."""
    from granhydro.couette import stability as S
    from granhydro.couette.drivers import time_march

    m = S.lees_edwards_model("G14", "second", 0.9, 10.0, 0.01, "mc", 0.04, N=64)
    U0 = S.discrete_steady_state(m)
    U = perturb_stress_heat(U0, 1e-7, np.random.default_rng(2))
    with pytest.warns(RuntimeWarning, match="leaves the steady state"):
        res = time_march(m, t_end=2.5, U0=U, solver="imex", interval=0.05, tolerance=1e-15)
    assert "leaves the steady state" in res.stop_reason
