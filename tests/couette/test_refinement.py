"""The steady pipeline's refinement check (granhydro.couette.refinement): the change between
grid levels measured against exact interpolation, the well-posed level converging at its
order, and the ill-posed G14 refused where its steady solution stops converging."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from granhydro.case import load_case
from granhydro.couette import refinement
from granhydro.couette.drivers import steady_state
from granhydro.errors import CaseFileError

CASES = Path(__file__).resolve().parents[2] / "cases"
FIELDS = ("rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy", "q_x", "q_y", "alpha2")


def _profiles(N: int) -> np.ndarray:
    """Cubic profiles in y at the cell centres (what 4-point Lagrange interpolation
    reproduces exactly), with rho and the momenta uniform so that the interpolation's
    cell-mean corrections are zero."""
    y = (np.arange(N) + 0.5) / N - 0.5
    U = np.empty((len(FIELDS), N))
    U[0] = 1.0
    U[1] = 0.0
    U[2] = 0.0
    for k in range(3, len(FIELDS)):
        U[k] = 2.0 + 0.3 * k * y + 0.5 * y**2 - 0.7 * y**3
    return U


def test_change_of_an_exactly_interpolated_profile_is_rounding():
    """A cubic profile sampled at N/2 and N: the coarse one interpolated is the fine one."""
    ch, _ = refinement.refinement_change(_profiles(50), _profiles(100), FIELDS, False)
    assert ch < 1e-13


def test_change_measures_a_perturbation_of_known_size_in_the_interior():
    """A bump of known size in the central half is found, with its field; one inside a wall
    layer (outside the central half) is not counted."""
    fine = _profiles(100)
    scale = refinement.field_scales(fine, FIELDS)
    bumped = fine.copy()
    bumped[FIELDS.index("q_x"), 50] += 0.01 * scale[FIELDS.index("q_x")]
    ch, field = refinement.refinement_change(_profiles(50), bumped, FIELDS, False)
    assert field == "q_x" and ch == pytest.approx(0.01, rel=1e-9)
    walled = fine.copy()
    walled[FIELDS.index("q_x"), 3] += 0.5 * scale[FIELDS.index("q_x")]
    assert refinement.refinement_change(_profiles(50), walled, FIELDS, False)[0] < 1e-13
    # periodic: every cell is interior
    assert refinement.refinement_change(_profiles(50), walled, FIELDS, True)[0] > 0.4


def test_diverging_rule():
    assert not refinement.diverging([0.1])
    assert not refinement.diverging([0.1, 0.025, 0.03])           # pre-asymptotic wobble
    assert refinement.diverging([0.03, 0.028, 0.064])             # growth by 2.3
    assert not refinement.diverging([1e-5, 1e-4])                 # below the floor
    # one accidentally small change (a non-monotone quantity crossing its limit) is no
    # reference: growth must exceed both changes before it
    assert not refinement.diverging([0.33, 0.091, 0.002, 0.048])
    assert refinement.diverging([0.33, 0.091, 0.002, 0.2])
    # between walls the transverse velocity (zero in the continuum) must grow as well: a
    # growing change with a shrinking u_y is slow convergence
    assert refinement.diverging([0.03, 0.028, 0.064], [1e-4, 8e-5, 2e-4])
    assert not refinement.diverging([0.03, 0.028, 0.064], [1e-4, 8e-5, 4e-5])


def test_unresolved_rule():
    """Two successive large changes on grids that resolve the mean free path; a large
    change on a coarse level, or one large change followed by a small one, is not."""
    assert refinement.unresolved([3.0, 4.9], [0.078, 0.039])           # 5 lambda, growing
    assert refinement.unresolved([2.1, 1.5], [0.078, 0.039])           # shrinking, still large
    assert not refinement.unresolved([4.9, 1.2], [0.42, 0.21])         # coarse levels
    assert not refinement.unresolved([1.2, 0.9], [0.21, 0.10])         # one coarse level
    assert not refinement.unresolved([0.74, 0.09], [0.05, 0.04])       # converging
    assert not refinement.unresolved([0.9], [0.05])


def test_transverse_velocity_is_relative_to_the_thermal_speed():
    U = _profiles(100)
    U[2, 60] = 0.03                           # interior
    U[2, 2] = 5.0                             # wall layer: not counted
    c = np.sqrt(np.max((U[3] + U[4] + U[5]) / (3 * U[0])))
    assert refinement.transverse_velocity(U, FIELDS, False) == pytest.approx(0.03 / c)


def _suspension(level: str, N: int):
    case = load_case(CASES / "couette_suspension.toml")
    return case, dataclasses.replace(case.model, level=level, N=N)


def test_well_posed_level_converges_and_passes():
    """R14 (well posed) on the suspension case: the changes between levels shrink from
    N = 200 on, towards its second order (ratio 1/4; the wall layers are not compared)."""
    case, m = _suspension("R14", 800)
    import granhydro.couette.newton as nw

    changes = {}
    orig = nw.newton_steady
    prev = {}

    def rec(model, U0, **kw):
        res = orig(model, U0, **kw)
        if "U" in prev and prev["N"] < model.N:
            changes[model.N] = refinement.refinement_change(prev["U"], res.state, m.fields,
                                                            False)[0]
        prev.update(N=model.N, U=res.state)
        return res

    nw.newton_steady = rec
    try:
        steady_state(m, T_star=case.T_star)          # raises if the check fires
    finally:
        nw.newton_steady = orig
    assert changes[800] < 0.5 * changes[400]
    assert changes[200] < 0.5 * changes[100]


def test_ill_posed_G14_refused_where_it_stops_converging(tmp_path):
    """G14 on the suspension case: the change onto N = 800 (dy = lambda/40) is larger than
    onto N = 400, so the pipeline stops there with an error naming the grid and the remedy,
    and the run file keeps the failed run; refinement_check = False keeps the solution."""
    case, m = _suspension("G14", 800)
    out = tmp_path / "g14.h5"
    with pytest.raises(refinement.NotGridConvergedError,
                       match=r"N = 800 \(dy = 0.025 lambda\).*Use N <= 400 or the well-posed "
                             r"level R14.*refinement_check = false"):
        steady_state(m, T_star=case.T_star, out=out)
    from granhydro.results import load_run

    part = out.with_name(out.name + ".part")
    stored = load_run(part if part.exists() else out)
    assert stored.attrs.get("status") == "failed"
    res = steady_state(m, T_star=case.T_star, refinement_check=False)
    assert res.state.shape == (len(m.fields), 800)


def test_case_key_type_is_checked(tmp_path):
    text = (CASES / "couette_suspension.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("[run]", '[run]\nrefinement_check = "no"'))
    with pytest.raises(CaseFileError, match="refinement_check"):
        load_case(bad)
    ok = tmp_path / "ok.toml"
    ok.write_text(text.replace("[run]", "[run]\nrefinement_check = false"))
    assert load_case(ok).refinement_check is False


def test_run_file_and_inspect_carry_the_last_change(tmp_path):
    """The change of each level is stored with the run; ``inspect --json`` reports the last
    one with the grids it compares (the main case's sequence 25, 50, 100, 200)."""
    import json

    from granhydro.inspection import summary
    from granhydro.results import load_run

    case, m = _suspension("G14", 200)
    out = tmp_path / "main.h5"
    steady_state(m, T_star=case.T_star, out=out)
    run = load_run(out)
    seq = json.loads(run.attrs["steady_solver"])["newton"]
    g = summary(run)["grid_convergence"]
    assert [e["N"] for e in seq][-2:] == [100, 200]
    assert (g["N_from"], g["N"]) == (100, 200)
    assert g["change"] == seq[-1]["change"] > 0 and g["field"] == seq[-1]["change_field"]


def test_interpolation_keeps_a_smooth_extremum_at_fourth_order():
    """Grid-sequencing interpolation of a profile with an interior maximum (cos, like T at
    the channel centre): the error against the exact function falls at fourth order, also
    at the extremum, where clipping to the four points' range would leave an O(dy^2)
    kink; a density with a steep front near zero stays positive."""
    from granhydro.couette.state import interpolate

    def sample(n):
        y = (np.arange(n) + 0.5) / n
        U = np.ones((7, n))
        U[3] = 2.0 + np.cos(np.pi * (2.0 * y - 1.0))     # P_xx: maximum at the centre
        return U

    errs = []
    for n in (20, 40, 80):
        fine = interpolate(sample(n), 2 * n, False)
        errs.append(np.abs(fine[3] - sample(2 * n)[3]).max())
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > 3.7), (errs, rates)
    # steep front: rho from 1e-3 to 1 over two cells keeps rho > 0
    n = 16
    U = np.ones((7, n))
    U[0] = np.where(np.arange(n) < 8, 1e-3, 1.0)
    assert interpolate(U, 32, False)[0].min() > 0.0


def test_narrow_channel_refused_when_it_does_not_converge(tmp_path):
    """The suspension in a 5 lambda channel at St = 20: G14's velocity profile changes by
    several thermal speeds onto N = 64 and again onto 128 (without growing u_y, so not the
    standing waves); the pipeline stops at N = 128 naming both changes and the remedies, the
    run file keeps the failed run, and the coarser N = 64 (one change on a grid coarser than
    lambda/8 before it) is returned."""
    case = load_case(CASES / "couette_suspension.toml")
    m = dataclasses.replace(case.model, St=20.0, H=5.0 * case.model.mean_free_path, N=128)
    out = tmp_path / "narrow.h5"
    with pytest.raises(refinement.NotGridConvergedError,
                       match=r"does not converge under grid refinement in the 5 lambda "
                             r"channel.*N = 32 to 64 to 128.*solver.method = \"dsmc\".*"
                             r"refinement_check = false"):
        steady_state(m, T_star=case.T_star, out=out)
    from granhydro.results import load_run

    part = out.with_name(out.name + ".part")
    assert load_run(part if part.exists() else out).attrs.get("status") == "failed"
    res = steady_state(dataclasses.replace(m, N=64), T_star=case.T_star)
    assert res.state.shape[1] == 64
