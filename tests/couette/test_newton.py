"""The steady Newton solver's parts against independent references: the compiled coloured
Jacobian against column-by-column differences of the rate, the banded LU against numpy's
dense solve, the bordered (Woodbury) treatment of the invariants against the dense
constraint rows, pseudo-transient continuation from the initial state against time
relaxation, and the grid-scale damping of the steady discretisation against the discrete
linearisation that motivates it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from granhydro.couette import newton as nw
from granhydro.couette.drivers import steady_state, time_march
from granhydro.couette.kernels import stencil_radius
from granhydro.couette.model import LIMITERS, CouetteModel
from granhydro.couette.scheme import CouetteScheme
from granhydro.couette.stability import lees_edwards_model, linearise_scheme
from granhydro.couette.state import field_scales, initial_primitive

LAM = CouetteModel().mean_free_path


def _perturbed_state(m, rng):
    """A non-uniform physical state (random smooth-ish perturbation of the initial one)."""
    U = initial_primitive(m, 300.0)
    U[0] *= 1 + 0.1 * rng.uniform(-1, 1, m.N)
    U[4] *= 1 + 0.1 * rng.uniform(-1, 1, m.N)
    U[6] = -0.2 * U[3] * (1 + 0.1 * rng.uniform(-1, 1, m.N))
    U[2] = 0.05 * np.sqrt(U[4] / U[0]) * rng.uniform(-1, 1, m.N)  # |u_y| away from its kink
    for k in range(7, len(m.fields)):
        U[k] = 0.05 * (U[3] * np.sqrt(U[3] / U[0]) if k < 9 else 1.0) * rng.uniform(-1, 1, m.N)
    return U


def _dense_jacobian(scheme, V, scale):
    """Reference: one central difference of the whole rate per unknown (no colouring)."""
    nf, N = V.shape
    J = np.zeros((nf * N, nf * N))
    for k in range(nf):
        h = 1e-5 * scale[k]
        for j in range(N):
            Vp, Vm = V.copy(), V.copy()
            Vp[k, j] += h
            Vm[k, j] -= h
            J[:, k * N + j] = ((scheme.rate_data(Vp) - scheme.rate_data(Vm)) / (2 * h)).ravel()
    return J


@pytest.mark.parametrize("level,geometry,walls", [("G14", "couette", "specular"),
                                                  ("G13", "couette", "maxwell"),
                                                  ("G10", "uniform_shear", "specular"),
                                                  ("G14", "uniform_shear", "specular"),
                                                  ("R14", "couette", "maxwell"),
                                                  ("A14", "couette", "specular")])
def test_coloured_jacobian_equals_column_differences(level, geometry, walls, rng):
    """The compiled Jacobian (coloured differences of the transport plus the cells' own
    source Jacobians; orders 1, 2 and 4) equals the Jacobian from perturbing one unknown at a
    time in the whole rate, and the dense one has no entry outside the stencil the scheme
    declares (kernels.stencil_radius: cells i-2..i+2; wrapped in the periodic cell)."""
    sources = "exact" if level.startswith("A") else "second"
    m = CouetteModel(level=level, geometry=geometry, walls=walls, H=3 * LAM, N=11, e=0.8,
                     St=10.0, limiter="central", T_w_star=200.0, sources=sources)
    scheme = CouetteScheme(m, steady=True)
    U = _perturbed_state(m, rng)
    V = scheme.hybrid(U)
    sc = field_scales(U, m.fields)
    Jref = _dense_jacobian(scheme, V, sc)
    ref_scale = np.max(np.abs(Jref))
    for order, tol in ((1, 1e-5), (2, 1e-6), (4, 1e-6)):
        J = nw.jacobian(scheme, V, sc).toarray() if order == 2 else nw.blocks_to_sparse(
            nw.jacobian_blocks(scheme, V, sc, order=order), m.periodic).toarray()
        assert np.max(np.abs(J - Jref)) < tol * ref_scale
    r = stencil_radius(m.code, LIMITERS["central"])
    nf, N = V.shape
    cell = np.tile(np.arange(N), nf)
    dist = np.abs(cell[:, None] - cell[None, :])
    if m.periodic:
        dist = np.minimum(dist, N - dist)
    assert np.max(np.abs(Jref[dist > r])) < 1e-9 * ref_scale
    assert np.max(np.abs(Jref[dist == r])) > 1e-6 * ref_scale  # the stencil is not narrower


def test_band_lu_equals_dense_solve(rng):
    """Banded LU with partial pivoting (a zero main diagonal forces row exchanges) against
    numpy's dense solve."""
    n, kl, ku = 40, 3, 2
    A = np.zeros((n, n))
    for d in range(-kl, ku + 1):
        A += np.diag(rng.normal(size=n - abs(d)), d)
    A[np.arange(n), np.arange(n)] = 0.0
    b = rng.normal(size=n)
    AB = np.zeros((n, 2 * kl + ku + 1))
    for i in range(n):
        for j in range(max(0, i - kl), min(n, i + ku + 1)):
            AB[j, kl + ku + i - j] = A[i, j]
    ipiv = np.empty(n, dtype=np.int64)
    assert nw.band_lu(AB, kl, ku, ipiv) == 0
    x = b.copy()
    nw.band_solve(AB, kl, ku, ipiv, x)
    assert np.allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("walls,St", [("specular", math.inf), ("maxwell", 10.0)])
def test_bordered_step_equals_dense_constraint_rows(walls, St, rng):
    """The Woodbury treatment of the invariant rows (banded B with identity rows) gives the
    step of the system whose rows are the dense cell-sum constraints (sparse LU); with
    specular walls and no drag both mass and x-momentum are invariant."""
    m = CouetteModel(level="G14", geometry="couette", walls=walls, H=5 * LAM, N=16, e=0.9,
                     St=St, limiter="central", T_w_star=300.0)
    scheme = CouetteScheme(m, steady=True)
    U = _perturbed_state(m, rng)
    V = scheme.hybrid(U)
    sc = field_scales(U, m.fields)
    R = scheme.rate_data(V)
    Jb = nw.jacobian_blocks(scheme, V, sc)
    inv = nw._invariants(m)
    assert len(inv) == (2 if walls == "specular" else 1)
    g = rng.normal(size=len(inv)) * sc[inv] * 1e-3
    for diag in (0.0, 1e-2):
        a = nw._step_banded(Jb, diag, sc, R, inv, g)
        b = nw._step_sparse(Jb, diag, sc, R, inv, g, False)
        assert np.max(np.abs(a - b) / sc[:, None]) < 1e-8 * np.max(np.abs(b) / sc[:, None])
        for c, k in enumerate(inv):
            assert a[k].sum() == pytest.approx(g[c], rel=1e-9, abs=1e-12 * sc[k])


def test_pseudo_transient_start_equals_time_relaxation():
    """Pseudo-transient Newton from the uniform initial state reaches the state that time
    relaxation (IMEX, same central scheme, no damping at this spacing) reaches, to 1e-7."""
    m = CouetteModel(level="G14", geometry="couette", H=6 * LAM, N=10, e=0.9, St=10.0,
                     limiter="central")
    rel = time_march(m, t_end=3000, interval=10.0, tolerance=1e-11, T_star=100.0,
                     solver="imex")
    assert "steady" in rel.stop_reason
    ptc = nw.pseudo_transient(m, initial_primitive(m, 100.0), tolerance=1e-11)
    scale = np.max(np.abs(rel.state), axis=1, keepdims=True)
    assert np.max(np.abs(ptc.state - rel.state)[:7] / scale[:7]) < 1e-7


def test_steady_pipeline_keeps_mass_and_converges_to_tolerance():
    """The pipeline (pseudo-transient start, conservative cubic prolongation, Newton per
    level) keeps the mean density exactly and reaches the residual tolerance."""
    m = CouetteModel(level="G14", geometry="couette", H=10 * LAM, N=100, e=0.9, St=10.0)
    s = steady_state(m, T_star=100.0)
    assert s.residual < 1e-10
    assert s.state[0].mean() == pytest.approx(m.rho, rel=1e-12)


def test_steady_damping_closes_the_growing_band():
    """Why the steady discretisation is damped (kernels.scheme_damping): at dy = lambda/10
    the undamped central scheme has growing discrete modes at k lambda > 1 (their zero
    crossings are neutral standing waves of the steady equations), the damped one none."""
    m = lees_edwards_model("G14", "second", 0.9, 10.0, 0.01, "central", 0.1, N=16)
    k = np.linspace(1.0, math.pi / 0.1, 200)
    undamped = linearise_scheme(m, "block").rates(k)[1][:, 0].real
    damped = linearise_scheme(m, "block", steady=True).rates(k)[1][:, 0].real
    print("max growth k lambda > 1: undamped", undamped.max(), "damped", damped.max())
    assert undamped.max() > 0.1 and damped.max() < 0.0


def test_main_case_has_no_grid_scale_wiggles():
    """The shipped main case at N = 200: the centre half's grid-scale content of N1,
    max |D2 N1|/4 over |y| <= H/4, is below 2e-4 (measured 6e-5; the undamped central scheme
    gave 1.7e-3), and the centre T* stays within 0.2 % of the N = 400 solution."""
    from granhydro.case import load_case
    from tests.references import CASES

    case = load_case(CASES / "couette_suspension.toml")
    out = {}
    for N in (200, 400):
        U = steady_state(dataclasses.replace(case.model, N=N), T_star=case.T_star).state
        y = (np.arange(N) + 0.5) / N - 0.5
        tr = U[3] + U[4] + U[5]
        N1 = 3 * (U[3] - U[4]) / tr
        d2 = np.abs(np.diff(N1, 2)) / 4
        c = slice(N // 2 - 1, N // 2 + 1)
        out[N] = (d2[np.abs(y[1:-1]) <= 0.25].max(), (tr / (3 * U[0]))[c].mean())
    print(out)
    assert out[200][0] < 2e-4
    assert out[200][1] == pytest.approx(out[400][1], rel=2e-3)


def test_coloured_jacobian_with_r14_kinetic_walls(rng):
    """R14 with the kinetic (R13-type) Maxwell wall conditions: the wall values solve a
    small fixed point of the three wall cells, which the coloured differences must still
    capture within the stencil (against the dense column differences)."""
    m = CouetteModel(level="R14", geometry="couette", walls="maxwell", H=3 * LAM, N=11,
                     e=0.8, St=10.0, limiter="central", T_w_star=200.0,
                     wall_regularised="kinetic")
    scheme = CouetteScheme(m, steady=True)
    U = _perturbed_state(m, rng)
    V = scheme.hybrid(U)
    sc = field_scales(U, m.fields)
    Jref = _dense_jacobian(scheme, V, sc)
    J = nw.jacobian(scheme, V, sc).toarray()
    assert np.max(np.abs(J - Jref)) < 1e-6 * np.max(np.abs(Jref))
