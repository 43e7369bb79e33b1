"""The fully linearly implicit ROS2 solver (:mod:`granhydro.couette.implicit`).

References: the IMEX solver (explicit transport, a different method) with its small
diffusion-limited steps, for the order of convergence and for the decay beyond the explicit
step limit; the steady state of the semi-discrete rate (undamped Newton) as a fixed point;
the finest-stable-grid refusal, which does not depend on the time stepper.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from granhydro.cli import main as cli
from granhydro.couette import stability as S
from granhydro.couette.drivers import time_march
from granhydro.couette.implicit import ImplicitROS2Solver, WMatrix
from granhydro.couette.imex import diffusion_dt
from granhydro.couette.model import CouetteModel
from granhydro.couette.newton import newton_steady
from granhydro.couette.pde import CouettePDE
from tests.references import perturb_stress_heat


def _channel(level: str = "R14", N: int = 40) -> CouetteModel:
    lam_h = 8.0
    from granhydro import units

    lam = units.mean_free_path(units.number_density(0.01))
    return CouetteModel(level=level, e=0.9, St=10.0, phi=0.01, H=lam_h * lam, N=N,
                        walls="specular", limiter="central")


def _perturbed(model: CouetteModel, amp: float = 1e-3, seed: int = 3,
               noise: bool = True) -> np.ndarray:
    """The undamped steady state with a smooth and (``noise``) a cell-noise perturbation of
    P and q."""
    from granhydro.couette.drivers import steady_state

    Ud = steady_state(model, T_star=100.0).state
    U = newton_steady(model, Ud, tolerance=1e-11, dtau0=1e8, damping=(0.0, 0.0)).state
    y = CouettePDE(model).y
    r = np.random.default_rng(seed)

    def smooth(k):
        return np.sin(2 * math.pi * y / model.H + k)

    if noise:
        return U, perturb_stress_heat(U, amp, r, smooth)
    U0 = U.copy()
    for k in range(3, 9):
        sc = np.max(np.abs(U[k])) if k >= 6 else U[k]
        U0[k] = U[k] + amp * sc * smooth(k)
    return U, U0


def _march(model, U0, solver, t_end, **kw):
    from pde import Controller

    pde = CouettePDE(model)
    state = pde.state_from_primitive(U0)
    if solver == "implicit":
        solv = ImplicitROS2Solver(pde, **kw)
    else:
        from granhydro.couette.imex import IMEXSolver

        solv = IMEXSolver(pde, **kw)
    G = model.gamma_dot
    out = Controller(solv, t_range=(0.0, t_end / G), tracker=None).run(state, dt=1e-3)
    return pde.primitive(out.data), solv.info


def _scaled(a, b, ref):
    return max(np.max(np.abs(a[k] - b[k])) / np.max(np.abs(ref[k]))
               for k in range(ref.shape[0]) if np.max(np.abs(ref[k])) > 0)


def test_second_order_in_time_and_the_imex_limit():
    """R14 in a channel of 8 lambda, N = 40, smoothly perturbed steady state marched for 0.3
    strain with constant steps of 8, 4 and 2 times IMEX's diffusion-limited step: the differences
    to a run with a quarter of that step fall by about 4 per halving (order 2), and the
    limit is the IMEX march's (explicit transport, a different method) to well below the
    largest step's error."""
    m = _channel()
    _, U0 = _perturbed(m, noise=False)     # cell noise: stiff transients reduce the order
    ref_imex, _ = _march(m, U0, "imex", 0.3)
    pde = CouettePDE(m)
    h_diff = diffusion_dt(pde.scheme.hybrid(U0), m.dy, m.e, 1.0, 1.0, m.g0)
    fine, _ = _march(m, U0, "implicit", 0.3, fixed_dt=0.25 * h_diff)
    errs = []
    for f in (8.0, 4.0, 2.0):
        U, _ = _march(m, U0, "implicit", 0.3, fixed_dt=f * h_diff)
        errs.append(_scaled(U, fine, fine))
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert min(rates) > 1.7 and max(rates) < 2.3, (errs, rates)
    assert _scaled(fine, ref_imex, fine) < 0.05 * errs[0]


def test_the_steady_state_of_the_rate_is_a_fixed_point():
    """From the undamped Newton solution of the same semi-discrete rate, one strain of
    implicit steps (the W-matrix refreshed and kept) leaves the state unchanged to the
    Newton tolerance: k1 = W^-1 F(V*) = 0."""
    m = _channel(N=30)
    U, _ = _perturbed(m)
    V, info = _march(m, U, "implicit", 1.0, cfl=0.8)
    assert info["steps"] > 10 and info["factorisations"] >= 2
    assert _scaled(V, U, U) < 1e-8


def test_stable_far_beyond_the_explicit_diffusion_limit_in_the_periodic_cell():
    """Lees-Edwards cell at dy = 0.04 lambda (the sparse-LU path): steps 40x the explicit
    diffusion limit keep a random perturbation of the uniform R14 state decaying, as the IMEX
    march with its own steps does, and land on the same state (to the time-stepping error)."""
    m = S.lees_edwards_model("R14", "second", 0.9, 10.0, 0.01, "mc", 0.04, N=48)
    U0 = S.discrete_steady_state(m)
    U = perturb_stress_heat(U0, 1e-4, np.random.default_rng(5))
    pde = CouettePDE(m)
    h = 40.0 * diffusion_dt(pde.scheme.hybrid(U), m.dy, m.e, 1.0, 1.0, m.g0)
    Vi, info = _march(m, U, "implicit", 0.5, fixed_dt=h)
    Ve, _ = _march(m, U, "imex", 0.5)
    d0, di, de = (_scaled(X, U0, U0) for X in (U, Vi, Ve))
    assert di < 0.9 * d0 and de < 0.9 * d0
    assert _scaled(Vi, Ve, U0) < 0.1 * d0


def test_w_matrix_solves_with_the_jacobian_it_was_built_from():
    """W^-1 (W x) = x for a random x, W = I - g h J with J the banded Jacobian assembled as
    a sparse matrix (a second assembly of the same blocks), between walls."""
    from granhydro.couette.imex import _GAMMA
    from granhydro.couette.newton import blocks_to_sparse, jacobian_blocks
    from granhydro.couette.state import field_scales

    m = _channel(N=20)
    U, _ = _perturbed(m)
    pde = CouettePDE(m)
    V = pde.scheme.hybrid(U)
    sc = np.maximum(field_scales(U, m.fields), 1e-300)
    h = 0.01
    W = WMatrix(pde.scheme, V, h, sc)
    J = blocks_to_sparse(jacobian_blocks(pde.scheme, V, sc, order=1), False)
    x = np.random.default_rng(1).standard_normal(V.shape)
    b = x.ravel() - _GAMMA * h * (J @ x.ravel())
    assert np.max(np.abs(W.solve(b.reshape(V.shape)) - x)) < 1e-9


def test_implicit_march_of_g14_below_its_finest_stable_grid_is_refused(tmp_path, capsys):
    """The refusal is the semi-discrete system's, whatever the time stepper."""
    case = tmp_path / "fine.toml"
    case.write_text('[model]\nlevel = "G14"\nSt = 10.0\n[geometry]\nH_lambda = 20.0\nN = 200\n'
                    '[run]\nsolver = "implicit"\n')
    assert cli(["run", str(case)]) == 2
    assert "finer than the finest stable grid" in capsys.readouterr().err


def test_bad_solver_parameters_are_named():
    pde = CouettePDE(_channel(N=10))
    with pytest.raises(ValueError, match="cfl"):
        ImplicitROS2Solver(pde, cfl=0.0)
    with pytest.raises(ValueError, match="refresh"):
        ImplicitROS2Solver(pde, refresh=0)


def test_a_fast_transient_refactors_w_and_keeps_the_imex_accuracy():
    """G10's start-up from the uniform state (main case, N = 40, 5 strains at CFL 0.4): the
    state moves by more than STATE_CHANGE per step, so W is refactored every step, and the
    error against an IMEX march at CFL 0.0125 is no larger than IMEX's own at CFL 0.4 (a W
    kept for 10 steps regardless of the state gave 17 % here)."""
    from granhydro.case import load_case
    from granhydro.couette.drivers import initial_primitive
    from pathlib import Path

    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
    m = dataclasses.replace(case.model, level="G10", N=40)
    U0 = initial_primitive(m, case.T_star)
    ref, _ = _march(m, U0, "imex", 5.0, cfl=0.0125)
    ex, _ = _march(m, U0, "imex", 5.0, cfl=0.4)
    im, info = _march(m, U0, "implicit", 5.0, cfl=0.4)
    assert info["factorisations"] >= info["steps"]
    keep = [k for k in range(ref.shape[0]) if k != 2]     # u_y: no scale of its own
    assert _scaled(im[keep], ref[keep], ref[keep]) <= _scaled(ex[keep], ref[keep], ref[keep])


def test_a_step_that_overshoots_a_hot_wall_start_is_halved_and_agrees_with_imex():
    """Dry R14 between Maxwell walls at T_w* = 1000 started at T* = 100 (N = 40): the first
    CFL-0.4 step of the linearised method overshoots to T <= 0 in the wall cell; halved, the
    march goes on, and after 5 strains it agrees with the IMEX march (diffusion-limited
    steps) to within its error control, at CFL 0.4 and 0.1."""
    from pathlib import Path

    from granhydro.case import load_case
    from granhydro.couette.drivers import initial_primitive

    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
    m = dataclasses.replace(case.model, level="R14", N=40, walls="maxwell", chi=1.0,
                            T_w_star=1000.0, St=math.inf)
    U0 = initial_primitive(m, case.T_star)
    ex, _ = _march(m, U0, "imex", 5.0)
    im, info = _march(m, U0, "implicit", 5.0, cfl=0.4)
    assert info["rejected"] >= 1
    im1, _ = _march(m, U0, "implicit", 5.0, cfl=0.1)
    keep = [k for k in range(ex.shape[0]) if k != 2]
    e4, e1 = (_scaled(x[keep], ex[keep], ex[keep]) for x in (im, im1))
    # measured 0.89 % and 0.31 % (without the error control 3.8 % at CFL 0.4; the IMEX
    # reference itself moves by 0.19 % from CFL 0.4 to 0.05)
    assert e4 < 0.015 and e1 < 0.01


def test_a_state_that_leaves_validity_is_reported_where_and_when(tmp_path, capsys):
    """cases/couette_grad_failure.toml (G13 driven out of Grad's validity) with the implicit
    solver: halving the step does not save it, and the run stops with a validity error naming
    position and time, within the stored interval in which the IMEX run finds it (t = 0.3)."""
    import re
    from pathlib import Path

    from granhydro.results import load_run

    case = Path(__file__).resolve().parents[2] / "cases" / "couette_grad_failure.toml"
    out = tmp_path / "fail.h5"
    assert cli(["run", str(case), "--out", str(out), "--solver", "implicit"]) == 2
    err = capsys.readouterr().err
    hit = re.search(r"(T <= 0|rho <= 0|not finite|not positive definite).* at y = [-\d.]+, "
                    r"t = ([\d.]+)", err)
    assert hit, err
    assert 0.25 < float(hit.group(2)) <= 0.3
    assert load_run(out).attrs["status"] == "failed"



def _failure_time(model, U0, solver, t_end, **kw) -> float | None:
    import re

    from granhydro.errors import ValidityError

    try:
        _march(model, U0, solver, t_end, **kw)
    except ValidityError as exc:
        return float(re.search(r"t = ([\d.]+)", str(exc)).group(1))
    return None


def test_the_error_control_follows_a_fast_runaway_at_the_cfl_step():
    """R14 from the uniform start on N = 300 (0.067 lambda): the wall cell's alpha2 runs away
    at t ~ 7.2 and the state leaves validity.  At CFL 0.4 the error-controlled march stops
    within 0.05 strain of the march at CFL 0.1 (without the error control the CFL-0.4 step
    damped the runaway: alpha2 saturated at ~18 and the march went on to t = 38)."""
    from pathlib import Path

    from granhydro.case import load_case
    from granhydro.couette.drivers import initial_primitive

    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
    m = dataclasses.replace(case.model, level="R14", N=300)
    U0 = initial_primitive(m, case.T_star)
    t_ref = _failure_time(m, U0, "implicit", 8.0, cfl=0.1)
    t_imp = _failure_time(m, U0, "implicit", 8.0, cfl=0.4)
    assert t_ref is not None and 7.0 < t_ref < 7.5
    assert t_imp is not None and abs(t_imp - t_ref) < 0.05


@pytest.mark.slow
def test_the_error_control_follows_a_fast_runaway_instead_of_damping_it():
    """R14 from the uniform start on N = 300 (0.067 lambda): the wall cell's alpha2 runs away
    at t ~ 7.2 and the state leaves validity, as the IMEX march (explicit transport, small
    steps) finds at t = 7.23-7.25.  Without the embedded error control the CFL-0.4 implicit
    step damped the runaway (alpha2 saturated at ~18, no failure); with it the march stops
    within 0.05 strain of IMEX's time (slow: IMEX needs 40 s here)."""
    from pathlib import Path

    from granhydro.case import load_case
    from granhydro.couette.drivers import initial_primitive

    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
    m = dataclasses.replace(case.model, level="R14", N=300)
    U0 = initial_primitive(m, case.T_star)
    t_imex = _failure_time(m, U0, "imex", 8.0)
    t_imp = _failure_time(m, U0, "implicit", 8.0, cfl=0.4)
    assert t_imex is not None and 7.0 < t_imex < 7.5
    assert t_imp is not None and abs(t_imp - t_imex) < 0.05
