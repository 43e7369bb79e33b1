"""The anisotropic-Gaussian level A14 in the 1-D solvers (docs/anisotropic.md §8).

References, independent of the 1-D code: the uniform-shear state of
:mod:`granhydro.homogeneous.anisotropic` (its own balance laws, Newton with exact
Jacobians, no spatial scheme); the convergence rate of the second-order scheme; the
conservation laws with Maxwell walls (no mass flux, and without drag a shear stress that is
the same across the channel).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from granhydro import units
from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.couette.model import CouetteModel
from granhydro.errors import ParameterError
from granhydro.inspection import local_rheology
from granhydro.homogeneous.anisotropic import steady_shear_anisotropic

ROOT = Path(__file__).resolve().parents[2]


def _rheology(U: np.ndarray, i: int) -> dict:
    p = {k: U[j] for j, k in enumerate(("rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy"))}
    return local_rheology(p, i)


@pytest.mark.parametrize("e,St", [(0.9, 10.0), (0.7, math.inf), (0.5, 20.0)])
def test_lees_edwards_steady_state_is_the_uniform_shear_state(e, St):
    """The steady 1-D solver (coarse pseudo-transient Newton + Newton) in a Lees–Edwards
    cell, started from the default T* = 1, lands on homogeneous.anisotropic's state."""
    phi = 0.01
    lam = units.mean_free_path(units.number_density(phi))
    m = CouetteModel(level="A14", e=e, St=St, phi=phi, geometry="uniform_shear", H=8 * lam,
                     N=8)
    s = steady_state(m, T_star=50.0)
    ref = steady_shear_anisotropic(e, St, phi, level="A14")
    U = s.state
    assert np.ptp(U[0]) < 1e-10 * U[0, 0]
    for i in range(m.N):
        got = _rheology(U, i)
        for k in ("T_star", "mu_star", "N1", "N2"):
            assert got[k] == pytest.approx(getattr(ref, k), rel=1e-8, abs=1e-10), k
    assert np.allclose(U[9], ref.a2, rtol=1e-8, atol=1e-10)
    assert np.max(np.abs(U[7:9])) < 1e-8 * U[4, 0] ** 1.5 / U[0, 0] ** 0.5


def test_steady_couette_converges_at_second_order():
    """Main case (specular walls, St = 10, H = 20 lambda): the differences of successive
    grids (fine pairs averaged onto the coarse cells) fall 4x per refinement from N = 50 to
    100 to 200. u_y is left out: its cell value is the discretisation error that balances
    the Rusanov density diffusion of a zero face mass flux (measured rate 1.7 for A14 and
    2.1 for G14 on the same grids; both stall from N = 200 to 400, docs/anisotropic.md §8)."""
    case = load_case(ROOT / "cases/couette_a14.toml")
    Ns = (50, 100, 200)
    sol = {N: np.delete(steady_state(dataclasses.replace(case.model, N=N),
                                     T_star=case.T_star).state, 2, axis=0) for N in Ns}
    scale = np.max(np.abs(sol[200]), axis=1)[:, None]
    err = [np.max(np.abs(0.5 * (sol[b][:, 0::2] + sol[b][:, 1::2]) - sol[a]) / scale)
           for a, b in zip(Ns[:-1], Ns[1:])]
    rate = math.log2(err[0] / err[1])
    print(f"A14 main case, grid differences {err[0]:.3g}, {err[1]:.3g}: observed order {rate:.2f}")
    assert abs(rate - 2.2) < 0.4, (err, rate)   # second order: observed rate in (1.8, 2.6)


def test_maxwell_walls_conserve_mass_and_momentum():
    """Dry flow between thermal Maxwell walls (the A14 half-range wall conditions): at steady
    state no mass crosses any face and, without drag, the face shear-stress flux is the same
    everywhere. The face fluxes carry the scheme's Rusanov density diffusion, so the cell
    values rho u_y and P_xy satisfy this to the discretisation error (as for G14, whose cell
    values on this case measure 3.9e-4 c and 8e-4 |P_xy| at N = 50; A14: 4.2e-4, 1.5e-3).
    A10 has no heat flux, hence no density gradient to diffuse: there both hold to round-off."""
    for level, tol_u, tol_p in (("A14", 2e-3, 5e-3), ("A10", 1e-10, 1e-9)):
        case = load_case(ROOT / "cases/couette_dry_thermal.toml").with_overrides(level=level,
                                                                                 N=50)
        m = case.model
        assert m.walls == "maxwell" and math.isinf(m.St)
        U = steady_state(m, T_star=case.T_star).state
        rho, uy, pxy = U[0], U[2], U[6]
        c = math.sqrt(np.max(U[4] / rho))
        assert np.max(np.abs(rho * uy)) < tol_u * np.max(rho) * c, level
        assert np.ptp(pxy) < tol_p * abs(np.mean(pxy)), level
        assert np.mean(pxy) < 0  # the walls drag the fluid: a real shear stress
        assert rho.mean() == pytest.approx(m.rho, rel=1e-12)


def test_case_file_and_overrides_select_the_exact_productions():
    case = load_case(ROOT / "cases/couette_a14.toml")
    assert (case.model.level, case.model.sources) == ("A14", "exact")
    g = load_case(ROOT / "cases/couette_suspension.toml")
    assert g.with_overrides(level="A14").model.sources == "exact"
    assert g.with_overrides(level="A14").with_overrides(level="G14").model.sources == "second"
    with pytest.raises(ParameterError, match="exact"):
        CouetteModel(level="A14", sources="second")


@pytest.mark.slow  # three bisections of A14's discrete growth (no table entries): ~1 min
def test_time_marching_refuses_a_grid_finer_than_the_stable_one():
    """A14 is not hyperbolic in shear with heat flux: its time-dependent runs go through the
    finest-stable-grid check, which names N and its limit (docs/stability.md)."""
    from granhydro.couette.stability import check_grid, finest_stable_grid

    dmin = finest_stable_grid("A14", "exact", 0.9, 10.0, 0.01, "mc")
    assert 0.0 < dmin < 0.05
    lam = units.mean_free_path(units.number_density(0.01))
    H = 20 * lam
    ok = CouetteModel(level="A14", e=0.9, St=10.0, H=H, N=int(H / (3 * dmin * lam)))
    check_grid(ok)
    bad = dataclasses.replace(ok, N=int(H / (1.5 * dmin * lam)))
    with pytest.raises(ParameterError, match="finer than the finest stable grid"):
        check_grid(bad)


def test_shear_command_and_homogeneous_api_reach_the_level_solver(capsys):
    """``granhydro shear --model A14`` and ``homogeneous.steady_shear(model="A14")`` are
    homogeneous.anisotropic's state (the LevelSpec.homogeneous_solver); the A-levels are
    Boltzmann-level theories, so Enskog terms and --sources are refused with a message."""
    import json

    from granhydro.cli import main as cli
    from granhydro.homogeneous import steady_shear

    ref = steady_shear_anisotropic(0.7, 20.0, 0.01, level="A14")
    api = steady_shear(0.7, 20.0, 0.01, model="A14", sources="exact")
    assert (api.T_star, api.N2, api.a2) == (ref.T_star, ref.N2, ref.a2)
    assert cli(["shear", "--model", "A14", "--e", "0.7", "--St", "20", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["T_star"] == ref.T_star and js["sources"] == "exact" and js["enskog"] is False
    with pytest.raises(ParameterError, match="Enskog"):
        steady_shear(0.7, 20.0, 0.01, model="A14", sources="exact", enskog=True)
    with pytest.raises(ParameterError, match="sources"):
        steady_shear(0.7, 20.0, 0.01, model="A10", sources="second")
    assert cli(["shear", "--model", "A10", "--e", "0.7", "--enskog"]) == 2
    assert "Enskog" in capsys.readouterr().err
    assert cli(["shear", "--model", "A10", "--e", "0.7", "--sources", "linear"]) == 2
    assert "exact productions" in capsys.readouterr().err
    # the fold through LevelSpec.critical_solver
    from granhydro.homogeneous import critical_stokes
    from granhydro.homogeneous.anisotropic import critical_stokes_anisotropic

    c = critical_stokes_anisotropic(0.9, level="A10")
    assert critical_stokes(0.9, model="A10", sources="exact").St_c == c.St_c
    assert cli(["shear", "--model", "A10", "--e", "0.9", "--critical", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["St_c"] == c.St_c


def test_couette_enskog_refuses_the_anisotropic_levels():
    """A10 has G10's fields but not its productions: the Couette Enskog terms refuse it."""
    from granhydro.couette.enskog import check_enskog_level
    from granhydro.errors import CaseFileError

    for level in ("A10", "A14"):
        with pytest.raises(CaseFileError, match="Grad level"):
            check_enskog_level(CouetteModel(level=level).fields, level)
