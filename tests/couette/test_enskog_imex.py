"""IMEX time marching with the Enskog terms (granhydro.couette.imex, docs/enskog.md §6.1).

Independent references: Newton's steady solution of the same discrete equations (the IMEX
relaxation and Newton solve the same ``R(V) = 0``: they agree to the relaxation's residual);
the homogeneous Enskog steady state of uniform shear (:func:`granhydro.homogeneous.steady_shear`
with ``enskog="second"``, a different solver of the particle-frame productions); the explicit
step limit, measured as the growth of a perturbed uniform-shear state at and beyond it.
"""

from __future__ import annotations

import numpy as np
import pytest

from granhydro import units
from granhydro.couette.drivers import time_march
from granhydro.couette.imex import ENSKOG_SPEED_BOUND, cfl_dt, enskog_dt, imex_advance
from granhydro.couette.model import CouetteModel
from granhydro.couette.newton import newton_steady
from granhydro.couette.scheme import CouetteScheme
from granhydro.couette.state import field_dimensions, initial_primitive
from granhydro.homogeneous import DiluteWarning, steady_shear


def _uniform(scheme, st):
    """Uniform primitive state of a homogeneous ShearState on the Lees–Edwards cell."""
    m = scheme.model
    P = st.P_star_kinetic * m.rho   # reduced units: P = rho P*
    u = np.array([m.rho, 0.0, 0.0, P[0, 0], P[1, 1], P[2, 2], P[0, 1], 0.0, 0.0, st.alpha2])
    U = np.repeat(u[: len(m.fields), None], m.N, axis=1)
    U[1] = m.gamma_dot * scheme.y
    return U


@pytest.mark.parametrize("g0_local", [False, True])
def test_imex_relaxation_is_the_steady_newton_solution(g0_local):
    """Maxwell walls (a non-uniform flow: every gradient term acts), G14, phi = 0.05: the IMEX
    relaxation and Newton (same N, central reconstruction, no grid-scale damping: the same
    discrete equations) agree to 1e-7; the Enskog terms move the state by far more.  Also
    with the local g0 (docs/enskog.md §6.2), whose correction of the Boltzmann rate the IMEX
    carries in its explicit rate."""
    kw = dict(level="G14", geometry="couette", walls="maxwell", H=40.0, N=16, e=0.8, St=10.0,
              phi=0.05, g0=1.2, T_w_star=50.0, limiter="central")
    m = CouetteModel(**kw, enskog=True, g0_local=g0_local)
    r = time_march(m, t_end=400.0, interval=10.0, T_star=50.0, solver="imex", tolerance=1e-10)
    assert r.stop_reason.startswith("steady")
    newton = newton_steady(m, initial_primitive(m, 50.0), tolerance=1e-12, dtau0=0.1,
                           damping=(0.0, 0.0))
    boltz = newton_steady(CouetteModel(**kw), initial_primitive(m, 50.0), tolerance=1e-12,
                          dtau0=0.1, damping=(0.0, 0.0))
    scale = np.abs(newton.state).max(axis=1)
    scale[2] = scale[4] ** 0.5        # u_y vanishes at steady state: a thermal speed scale
    diff = np.abs(r.state - newton.state).max(axis=1) / scale
    assert diff.max() < 1e-7, diff
    assert np.all(np.abs(boltz.state - newton.state).max(axis=1)[[0, 3, 4, 6]]
                  > 0.05 * scale[[0, 3, 4, 6]])


@pytest.mark.parametrize("level, phi, e, St, g0", [
    ("G14", 0.05, 0.9, 10.0, 1.0),
    pytest.param("G13", 0.03, 0.8, 20.0, 1.3, marks=pytest.mark.slow),  # its own compile, 15 s
    ("G10", 0.05, 0.9, 10.0, 1.2),
])
def test_imex_lees_edwards_cell_relaxes_to_the_homogeneous_enskog_state(level, phi, e, St, g0):
    """From T* = 30 the IMEX with the Enskog terms relaxes a Lees–Edwards cell to the
    homogeneous Enskog state with the productions to s^2 (the Couette kernel's order); the
    Boltzmann state differs by > 1e-3."""
    m = CouetteModel(level=level, geometry="uniform_shear", H=20.0, N=16, e=e, St=St,
                     phi=phi, g0=g0, enskog=True)
    r = time_march(m, t_end=300.0, interval=10.0, T_star=30.0, solver="imex", tolerance=1e-10)
    assert r.stop_reason.startswith("steady")
    U = r.state
    p = U[3:6].sum(axis=0) / 3
    T_star = p / U[0] / units.shear_unit(units.GAMMA_DOT_REDUCED)
    ref = steady_shear(e, St, phi, model=level, g0=g0, enskog="second")
    np.testing.assert_allclose(T_star, ref.T_star, rtol=1e-8)
    Pk = ref.P_star_kinetic / ref.T_star
    np.testing.assert_allclose(U[[3, 4, 5, 6]] / p,
                               np.array([Pk[0, 0], Pk[1, 1], Pk[2, 2], Pk[0, 1]])[:, None]
                               * np.ones(m.N), rtol=1e-8, atol=1e-10)
    boltz = steady_shear(e, St, phi, model=level, g0=g0)
    assert abs(ref.T_star / boltz.T_star - 1) > 1e-3


def _grows(m, cfl, steps=300):
    """Whether a 1e-6 perturbation of the steady uniform state grows past 1e-3 in ``steps``
    IMEX steps of the scheme's own step at Courant number ``cfl``."""
    s = CouetteScheme(m)
    st = steady_shear(m.e, m.St, m.phi, model=m.level, g0=m.g0,
                      enskog="second" if m.enskog else False)
    U = _uniform(s, st)
    rng = np.random.default_rng(1)
    U[3:7] *= 1 + 1e-6 * rng.normal(size=U[3:7].shape)
    V = s.hybrid(U)
    V0 = V.copy()
    h = cfl_dt(V, m.dy, m.tag, cfl)
    if m.enskog:
        h = enskog_dt(V, m.dy, m.g0, h)
    dims = np.array(field_dimensions(m.fields), dtype=np.int64)
    W = np.empty_like(V)
    _, _, status, _ = imex_advance(V, s.y, *s.kernel_args, dims, cfl, 0.0,
                                   steps * h * (1 + 1e-9), W, s.enskog_args)
    return status != 0 or not np.abs(V - V0)[3:7].max() < 1e-3 * np.abs(V0[3:7]).max()


def test_enskog_step_limit_binds_in_a_dense_cell():
    """G10, phi = 0.3 (g0 = 2.9), dy = 2.5 sigma: the collisional fluxes lower the stable step
    (measured critical Courant number 0.55 of the Boltzmann step dy/max speed, 0.79 without
    them); with the speed factor 1 + ENSKOG_SPEED_BOUND g0 rho (1.41 here) the step at
    Courant number 0.7 is stable, as the Boltzmann scheme's is; the Boltzmann CFL step
    alone (0.7 times the factor) is not."""
    kw = dict(level="G10", geometry="uniform_shear", H=80.0, N=32, e=0.9, St=10.0, phi=0.3,
              g0=2.9)
    m = CouetteModel(**kw, enskog=True)
    factor = 1.0 + ENSKOG_SPEED_BOUND * 2.9 * m.rho
    assert factor > 1.4
    with pytest.warns(DiluteWarning):
        assert not _grows(CouetteModel(**kw), 0.7)
        assert not _grows(m, 0.7)
        assert _grows(m, 0.7 * factor)
