"""Numerics of the Couette solver: consistency order, time-stepping order, stiff sources,
steady solver versus relaxation, wide-channel trend, Maxwell walls."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granhydro.couette.model import CouetteModel
from granhydro.couette.pde import CouettePDE
from granhydro.couette.scheme import CouetteScheme
from granhydro.couette.drivers import steady_state as steady_run
from granhydro.couette.drivers import time_march as run
from granhydro.couette.newton import newton_steady as solve_steady
from granhydro.couette.state import field_scales, initial_primitive
from granhydro.errors import ValidityError
from granhydro.homogeneous import steady_shear

from tests.references import balance_law_rate as _reference_rate

LAM = CouetteModel().mean_free_path


def _scipy_reference(pde, U0, strain, method, rtol):
    """Primitive state after ``strain`` (units 1/gamma_dot) by scipy's ``method`` on the same
    semi-discrete system (py-pde's reduced time is strain / gamma_dot)."""
    V0 = pde.state_from_primitive(U0).data
    sol = solve_ivp(lambda t, v: pde.rate_data(v.reshape(V0.shape)).ravel(),
                    (0, strain / pde.model.gamma_dot), V0.ravel(), method=method, rtol=rtol,
                    atol=1e-14)
    return pde.primitive(sol.y[:, -1].reshape(V0.shape))


def _smooth_periodic_state(y, H, level):
    """Smooth profile compatible with the Lees–Edwards cell (u_x = gamma_dot y + periodic)."""
    k = 2 * np.pi / H
    s, c = np.sin(k * y), np.cos(k * y)
    rho0 = 6 * 0.01 / np.pi
    U = [rho0 * (1 + 0.1 * s), 2.0 * y + 3.0 * c, 2.0 * s, rho0 * 900 * (1 + 0.1 * c),
         rho0 * 800 * (1 + 0.1 * s), rho0 * 850 * (1 - 0.05 * c), rho0 * 200 * (-1 + 0.2 * s)]
    if level != "G10":
        U += [rho0 * 2000 * s, rho0 * 1500 * c]
    if level == "G14":
        U += [0.05 + 0.02 * s]
    return np.array(U)


def _truncation_error(level, H, N, steady=False):
    """max |R_h(U) - R(U)| / max |R(U)| on the smooth Lees–Edwards profile (central scheme;
    ``steady``: with the steady discretisation's grid-scale damping)."""
    m = CouetteModel(level=level, geometry="uniform_shear", H=H, N=N, e=0.9, limiter="central")
    pde = CouetteScheme(m, steady=steady)
    U = _smooth_periodic_state(pde.y, H, level)
    R = pde.rate_data(pde.hybrid(U))
    ref = np.empty_like(R)
    for i, yi in enumerate(pde.y):
        prof = lambda y: _smooth_periodic_state(np.array([y]), H, level)[:, 0]  # noqa: E731
        dU = _reference_rate(prof, level, yi, 0.9, 0.0, 2.0, True)
        ref[:, i] = dU
        ref[1, i] = U[1, i] * dU[0] + U[0, i] * dU[1]  # hybrid rows: rho u_x, rho u_y
        ref[2, i] = U[2, i] * dU[0] + U[0, i] * dU[2]
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    return np.max(np.abs(R - ref) / scale), R


@pytest.mark.parametrize("level", ["G10", "G14"])
def test_spatial_discretisation_is_second_order(level):
    """Truncation error of the semi-discrete operator on a smooth Lees–Edwards profile
    against the exact rate of the 3-D balance laws (independent numpy implementation):
    the observed order of ||R_h(U) - R(U)|| is 2 (unlimited central reconstruction; the
    steady solver's grid-scale damping, which starts at dy < lambda/8, is measured below)."""
    H = 4 * LAM
    errs = [_truncation_error(level, H, N)[0] for N in (32, 64, 128)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(level, "truncation errors", errs, "orders", orders)
    assert np.all(orders > 1.8)


def test_central_scheme_damping_vanishes_at_second_order():
    """The grid-scale damping of the steady solver's central scheme (kernels.CENTRAL_DAMPING:
    Rusanov speed + C (lambda/dy - K) c) changes the rate of a smooth profile by O(dy^2):
    measured order of ||R_damped - R_undamped|| > 1.9 once lambda/dy >> K (with the scheme's
    own second order above, the damped scheme is second order), and it vanishes (to
    rounding) on the uniform-shear state."""
    H = 4 * LAM
    diffs = []
    for N in (512, 1024, 2048):
        m = CouetteModel(level="G14", geometry="uniform_shear", H=H, N=N, e=0.9,
                         limiter="central")
        damped, plain = CouetteScheme(m, steady=True), CouetteScheme(m)
        V = plain.hybrid(_smooth_periodic_state(plain.y, H, "G14"))
        R_u = plain.rate_data(V)
        scale = np.max(np.abs(R_u), axis=1, keepdims=True)
        diffs.append(np.max(np.abs(damped.rate_data(V) - R_u) / scale))
        if N == 512:
            U0 = _smooth_periodic_state(plain.y, H, "G14")
            U0[3:] = U0[3:, :1]          # uniform P, q, alpha2 ...
            U0[0] = U0[0, 0]
            U0[1] = m.gamma_dot * plain.y  # ... in uniform shear
            U0[2] = 0.0
            V0 = plain.hybrid(U0)
            d0 = np.abs(damped.rate_data(V0) - plain.rate_data(V0)) / scale
            assert d0.max() < 1e-8   # rounding of the vanishing jumps of the linear u_x
    order = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    print("damping term", diffs, "orders", order)
    assert np.all(order > 1.9)


def test_ros2_is_second_order_in_time():
    """The IMEX (ROS2-W) solver converges at order 2 to a tight scipy reference."""
    m = CouetteModel(level="G14", geometry="uniform_shear", H=4 * LAM, N=8, e=0.7)
    pde = CouettePDE(m)
    U0 = initial_primitive(m, 1500.0)
    U0[4] *= 0.6
    U0[6] = -0.3 * U0[3]
    T = 1.0  # strain
    Uref = _scipy_reference(pde, U0, T, "DOP853", 1e-12)
    errs = []
    for cfl in (0.4, 0.2, 0.1):
        s = run(m, t_end=T, interval=T, tolerance=1e-30, U0=U0, solver="imex", cfl=cfl)
        errs.append(np.max(np.abs(s.state - Uref) / field_scales(Uref)[:, None]))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print("ROS2 errors", errs, "orders", orders)
    assert np.all(orders > 1.8)


@pytest.fixture(scope="module")
def stiff_model():
    # cells of 100 mean free paths: collisional relaxation ~100x faster than the CFL rate
    return CouetteModel(level="G14", geometry="couette", H=1000 * LAM, N=10, e=0.9, St=10.0)


def test_stiff_sources_imex_agrees_with_bdf(stiff_model):
    """Stiff local sources (cells of 100 lambda, CFL step ~17 relaxation times): the
    linearly implicit solver stays stable at any step and converges to scipy's BDF
    reference at second order as its step (capped by the storage interval) shrinks."""
    m = stiff_model
    pde = CouettePDE(m)
    U0 = initial_primitive(m, 100.0)
    T = 10.0  # strain
    Uref = _scipy_reference(pde, U0, T, "BDF", 1e-10)
    errs = []
    for cap in (0.2, 0.1, 0.05):
        s = run(m, t_end=T, interval=cap, tolerance=1e-30, U0=U0, solver="imex")
        errs.append(np.max(np.abs(s.state - Uref)[3:] / field_scales(Uref)[3:, None]))
    print("stiff IMEX vs BDF errors", errs)
    assert errs[-1] < 5e-3
    assert np.log2(errs[1] / errs[2]) > 1.5


def test_explicit_solver_failure_is_detected(stiff_model):
    with pytest.raises(ValidityError, match=r"(not finite|<= 0|not positive definite) at y = "):
        run(stiff_model, t_end=5.0, interval=0.5, tolerance=1e-30, T_star=100.0, solver="rk4")


def test_steady_newton_equals_relaxation_where_both_exist():
    """On a grid where the time-dependent G14 problem is well posed, Newton on the steady
    equations and time relaxation reach the same discrete state."""
    m = CouetteModel(level="G14", geometry="couette", H=10 * LAM, N=12, e=0.9, St=10.0,
                     limiter="central")
    s = run(m, t_end=2000, interval=10.0, tolerance=1e-11, T_star=100.0, solver="imex")
    assert "steady" in s.stop_reason
    start = initial_primitive(m, 300.0)
    start[0] = s.state[0]  # same mass (the invariant the steady solver keeps)
    r = solve_steady(m, 0.5 * (s.state + start), tolerance=1e-11)
    scale = np.max(np.abs(s.state), axis=1, keepdims=True) + 1e-300
    assert np.max(np.abs(r.state - s.state)[:7] / scale[:7]) < 1e-7


def test_wide_specular_channel_approaches_homogeneous_shear():
    """Centre-line T* of the suspension between specular walls approaches the
    homogeneous-shear T* (same e, St) as H/lambda grows (trend over three widths)."""
    hom = steady_shear(0.9, 10.0, 0.01, model="G14", sources="second").T_star
    gaps = []
    for Hl in (5, 10, 20):
        m = CouetteModel(level="G14", geometry="couette", H=Hl * LAM, N=4 * Hl, e=0.9, St=10.0)
        s = steady_run(m, T_star=100.0, t_relax=600.0)
        U = s.state
        n = U.shape[1]
        T = (U[3] + U[4] + U[5]) / (3 * U[0])
        gaps.append(abs(T[n // 2 - 1: n // 2 + 1].mean() - hom) / hom)
    print("relative gap of centre T* to homogeneous", gaps)
    assert gaps[0] > gaps[1] > gaps[2]


def test_maxwell_walls_dry_couette():
    """Thermal walls: steady P_xy uniform (momentum balance with exact wall flux), parity,
    wall slip of the sign of the wall motion, smaller slip for larger accommodation."""
    slips = []
    for chi in (0.2, 1.0):
        m = CouetteModel(level="G14", geometry="couette", H=5 * LAM, N=20, e=0.9,
                         walls="maxwell", chi=chi, T_w_star=1000.0)
        s = steady_run(m, T_star=1000.0, t_relax=600.0)
        U = s.state
        assert np.ptp(U[6]) < 1e-3 * np.max(np.abs(U[6]))
        assert np.allclose(U[1], -U[1][::-1], atol=1e-8 * np.max(np.abs(U[1])))
        assert np.allclose(U[0], U[0][::-1], rtol=1e-8)
        slips.append(m.wall_velocity - (1.5 * U[1, -1] - 0.5 * U[1, -2]))
    assert slips[0] > slips[1] > 0


@pytest.mark.parametrize("level", ["G13", "G14"])
def test_maxwell_wall_condition_sees_the_face_state(level):
    """The kinetic wall condition is applied on the wall face: for even fields linear in y
    the odd fields' face values (mean of wall cell and ghost) equal the generated wall
    function evaluated directly on the exact face state (the linear profiles at the wall),
    to rounding -- not on the wall cell's state half a cell inside (a first-order error
    that made every level converge at first order between thermal walls)."""
    from granhydro.couette.kernels import fill_ghosts
    from granhydro.kinetics._walls_generated import maxwell_wall

    m = CouetteModel(level=level, geometry="couette", H=5 * LAM, N=8, e=0.9,
                     walls="maxwell", chi=0.7, T_w_star=900.0)
    nf, N, dy = len(m.fields), m.N, m.dy
    yc = (np.arange(N) + 0.5) * dy - m.H / 2
    f = {k: i for i, k in enumerate(m.fields)}
    lin = {"rho": (1.0, 0.02), "u_x": (0.0, 9.0), "P_xx": (1100.0, 15.0),
           "P_yy": (950.0, -8.0), "P_zz": (980.0, 4.0), "q_x": (30.0, 2.0),
           "alpha2": (0.05, 0.001)}
    U = np.zeros((nf, N + 4))
    for k, (a, b) in lin.items():
        if k in f:
            U[f[k], 2:-2] = a + b * yc
    lo, hi = m.wall_data()
    fill_ghosts(U, m.tag, m.bc[0], m.bc[1], m.shear_shift, lo, hi)
    code = 13 if level == "G13" else 14
    for side, yw, (inner, ghost), wall in ((-1, -m.H / 2, (2, 1), lo),
                                           (1, m.H / 2, (N + 1, N + 2), hi)):
        face = {k: a + b * yw for k, (a, b) in lin.items()}
        want = maxwell_wall(code, side, face["rho"], face["u_x"], face["P_xx"], face["P_yy"],
                            face["P_zz"], face["q_x"] if "q_x" in f else 0.0,
                            face["alpha2"] if "alpha2" in f else 0.0, *wall)
        for k, w in zip(("u_y", "P_xy", "q_y"), want):
            got = 0.5 * (U[f[k], inner] + U[f[k], ghost])
            assert got == pytest.approx(w, rel=1e-12, abs=1e-12 * abs(want[1])), (side, k)


def test_numerical_dissipation_does_not_swamp_physical_stress_at_small_knudsen():
    """Kn = 0.02 (H = 50 lambda), thermal walls: the Rusanov momentum dissipation of the
    steady solution (central reconstruction: face jump = -Delta^3 u_x / 4, so the numerical
    stress is s rho |Delta^3 u_x| / 8) stays below 1 % of the physical shear stress P_xy and
    falls at second order when the grid is refined."""
    from granhydro.levels._generated import SPEED_FACTOR

    ratios = []
    for N in (100, 200):
        m = CouetteModel(level="G14", geometry="couette", H=50 * LAM, N=N, e=0.9,
                         walls="maxwell", chi=1.0, T_w_star=1000.0)
        U = steady_run(m, T_star=1000.0, t_relax=600.0).state
        rho = U[0]
        T = (U[3] + U[4] + U[5]) / (3 * rho)
        s = np.abs(U[2]) + SPEED_FACTOR[2] * np.sqrt(np.maximum(U[4] / rho, T))
        d3 = U[1, 3:] - 3 * U[1, 2:-1] + 3 * U[1, 1:-2] - U[1, :-3]
        num = 0.5 * s[1:-2] * rho[1:-2] * 0.25 * np.abs(d3)
        ratios.append(num.max() / np.abs(U[6]).max())
    print("numerical / physical shear stress", ratios)
    assert ratios[0] < 1e-2 and ratios[1] < ratios[0] / 3


def _dry_thermal_slips(level, grids, walls="grad"):
    """Upper-wall slip ``u_w - u_x(wall)`` (u_x extrapolated linearly from the two wall
    cells) of the steady dry thermal-wall case (cases/couette_dry_thermal.toml, H = 10 lambda)
    on each grid of ``grids``, by Newton from the interpolated previous grid's solution."""
    from pathlib import Path

    from granhydro.case import load_case
    from granhydro.couette.drivers import interpolate

    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_dry_thermal.toml")
    m = dataclasses.replace(case.model, level=level, N=grids[0], wall_regularised=walls)
    U = steady_run(m, T_star=case.T_star, refinement_check=False).state
    slips = []
    for N in grids:
        mN = dataclasses.replace(m, N=N, limiter="central")
        U = solve_steady(mN, interpolate(U, N, False), tolerance=1e-10, dtau0=1e8).state
        slips.append(mN.wall_velocity - (1.5 * U[1, -1] - 0.5 * U[1, -2]))
    return np.array(slips)


def test_wall_slip_between_thermal_walls_converges_at_second_order():
    """R14 between Maxwell walls (the well-posed level: Newton reaches every grid): the
    observed order of the wall slip on N = 384, 768, 1536 (dy = lambda/38 ... lambda/154),
    ``log2(|s_384 - s_768| / |s_768 - s_1536|)``, is at least 1.4 (measured 1.67). Before the
    damping faded out at Maxwell walls and R14's odd regularised moments had a wall condition
    (kernels.WALL_DAMPING_FADE, kernels.regularised_faces) it was 0.1-0.7 (docs/stability.md
    §6)."""
    s = _dry_thermal_slips("R14", (384, 768, 1536))
    order = np.log2(abs(s[0] - s[1]) / abs(s[1] - s[2]))
    print("slips", s, "observed order", order)
    assert order > 1.4
    # and the last change is below 2e-4 relative (Richardson: the error of s_1536 is about
    # half of it)
    assert abs(s[2] - s[1]) < 2e-4 * s[2]


@pytest.mark.slow
def test_wall_slip_with_kinetic_wall_conditions_converges():
    """R14 with the kinetic (R13-type) wall conditions of its regularised moments
    (``walls.regularised = "kinetic"``, docs/regularised.md §3) between thermal walls: the
    observed order of the wall slip on N = 384, 768, 1536 is at least 1.4 (measured 1.69;
    1.83 onto N = 3072) and the last change is below 2e-4 relative; its limit lies below the
    Grad-type condition's (14.263 against 14.434, the DSMC twin 13.37)."""
    s = _dry_thermal_slips("R14", (384, 768, 1536), walls="kinetic")
    order = np.log2(abs(s[0] - s[1]) / abs(s[1] - s[2]))
    print("slips", s, "observed order", order)
    assert order > 1.4
    assert abs(s[2] - s[1]) < 2e-4 * s[2]
    grad = _dry_thermal_slips("R14", (1536,))
    assert s[2] < grad[0] - 0.1
