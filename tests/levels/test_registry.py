"""Core checks every registered level must pass: registering a level is testing it.

Parametrised over ``granhydro.levels.all_levels()`` (as Dedalus parametrises over its
timestepper registry).  The references are properties a correct level has whatever its
closure: conservation, Galilean covariance, mirror symmetry, the equilibrium, agreement of
its two independently generated systems (1-D total-velocity moments and homogeneous 3-D
peculiar moments), and the homogeneous steady state as a discrete steady state of the 1-D
scheme.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granhydro import units
from granhydro.couette.model import CouetteModel
from granhydro.couette.pde import CouettePDE
from granhydro.levels import COMMON_FIELDS, all_levels, field_info, get_level
from granhydro.levels import _generated as G

LEVELS = all_levels()
IDS = [lv.name for lv in LEVELS]
CASES = [(lv, s) for lv in LEVELS for s in lv.sources]
CASE_IDS = [f"{lv.name}-{s}" for lv, s in CASES]


def _state(spec, rng, amp=0.2):
    """A random admissible 1-D primitive state of the level."""
    u = np.zeros(spec.nf)
    rho, T = rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0)
    u[0], u[1], u[2] = rho, rng.normal(), 0.1 * rng.normal()
    P = rho * T * (1 + amp * rng.uniform(-1, 1, 3))
    u[3:6] = P
    u[6] = amp * rho * T * rng.uniform(-1, 1)
    for k, f in enumerate(spec.fields[7:], start=7):
        if f.startswith("q_"):
            u[k] = amp * rho * T**1.5 * rng.normal()
        elif f in ("alpha2", "a2"):
            u[k] = amp * rng.uniform(-1, 1)
    return u


@pytest.mark.parametrize("spec", LEVELS, ids=IDS)
def test_spec_is_consistent(spec):
    assert spec.fields[:7] == COMMON_FIELDS
    assert get_level(spec.name) is spec and spec.code == G.LEVEL_CODES[spec.name]
    assert G.FIELDS[spec.name] == spec.fields and int(G.NFIELDS[spec.code]) == spec.nf
    odd = [i for i in G.ODD_INDEX[spec.code] if i >= 0]
    assert tuple(odd) == spec.odd_fields == tuple(
        i for i, f in enumerate(spec.fields) if field_info(f).odd_y)
    assert set(spec.sources) <= {"linear", "second"} or spec.sources == ("exact",)
    if not spec.homogeneous_fields:  # uniform shear is solved by the level's own module
        for which in ("homogeneous", "critical"):
            mod, fun = getattr(spec, f"{which}_solver").split(":")
            assert callable(getattr(__import__(mod, fromlist=[fun]), fun))
            assert spec.own_solver(which) is getattr(__import__(mod, fromlist=[fun]), fun)


@pytest.mark.parametrize("spec", LEVELS, ids=IDS)
def test_conserved_primitive_round_trip(spec, rng):
    for _ in range(5):
        u = _state(spec, rng)
        w, back = np.empty(spec.nf), np.empty(spec.nf)
        G.cons(spec.tag, u, w)
        G.prim(spec.tag, w, back)
        np.testing.assert_allclose(back, u, rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("spec,sources", CASES, ids=CASE_IDS)
def test_collisions_conserve_mass_and_momentum_and_energy_when_elastic(spec, sources, rng):
    """Sources of rho, rho u vanish without drag; at e = 1 the energy source (trace of the
    stress rows) vanishes too."""
    for _ in range(3):
        u = _state(spec, rng)
        s = np.empty(spec.nf)
        G.source(spec.tag, u, u[1], 0.0, 1.0, 1.0, 1.0, 1.0, sources == "second",
                 np.empty(10), s)
        scale = u[0] * (u[3] + u[4] + u[5]) / (3 * u[0]) ** 0.5
        assert np.max(np.abs(s[:3])) < 1e-13 * scale
        assert abs(s[3] + s[4] + s[5]) < 1e-12 * np.max(np.abs(s[3:7]) + scale)


HOM_CASES = [(lv, s) for lv, s in CASES if lv.homogeneous_fields]


@pytest.mark.parametrize("spec,sources", HOM_CASES,
                         ids=[f"{lv.name}-{s}" for lv, s in HOM_CASES])
def test_homogeneous_kernel_equals_the_1d_system_in_uniform_shear(spec, sources, rng):
    """Two generated systems from different moment sets (total-velocity 1-D, peculiar 3-D
    homogeneous) agree on the Couette-symmetric uniform-shear subspace:
    homogeneous_rate = -A(U) gamma_dot e_(u_x) + S_U(U, v_x = u_x) for the P, q, alpha2 rows."""
    second = sources == "second"
    hf = spec.homogeneous_fields
    for _ in range(3):
        u = _state(spec, rng)
        u[2] = 0.0
        gd, inv_tau, e = 1.7, 0.3, 0.8
        du = np.zeros(spec.nf)
        du[1] = gd
        tr, src = np.empty(spec.nf), np.empty(spec.nf)
        G.transport(spec.tag, u, du, tr)
        G.hybrid_source(spec.tag, u, u[1], inv_tau, e, 1.0, 1.0, 1.0, second, np.empty(10), src)
        y = np.array([u[spec.index(f)] if spec.has(f) else 0.0 for f in hf])
        dy = np.empty(len(hf))
        G.homogeneous_rate(spec.tag, y, u[0], gd, inv_tau, e, 1.0, 1.0, 1.0, second,
                           np.empty(10), dy)
        for k in range(3, spec.nf):
            ref = -tr[k] + src[k]
            got = dy[hf.index(spec.fields[k])]
            assert got == pytest.approx(ref, rel=1e-10, abs=1e-12 * np.max(np.abs(dy))), \
                spec.fields[k]


def _rotation_sign(name: str) -> float:
    """Sign of a field under the rotation by pi about z (x -> -x, y -> -y): one factor -1
    per x or y subscript (P_xy is even, u_y and q_y are odd)."""
    sub = name.split("_")[1] if "_" in name else ""
    return (-1.0) ** sum(c in "xy" for c in sub)


@pytest.mark.parametrize("spec", LEVELS, ids=IDS)
def test_rotation_symmetry_of_the_scheme(spec, rng):
    """Plane Couette flow (walls, gas profile) maps to itself under the rotation by pi about
    z; so must the discrete rate: U(y) -> R U(-y) gives rate(y) -> R rate(-y), with walls
    and in the Lees–Edwards cell."""
    for geometry in ("couette", "uniform_shear"):
        m = CouetteModel(level=spec.name, e=0.8, St=10.0, geometry=geometry, H=20.0, N=16,
                         walls="maxwell", chi=0.7, T_w_star=30.0)
        pde = CouettePDE(m)
        U = np.stack([_state(spec, rng, 0.1) for _ in range(m.N)], axis=1)
        U[1] = m.gamma_dot * pde.y + 0.2 * np.sin(pde.y)
        R = np.array([_rotation_sign(f) for f in spec.fields])
        Ur = R[:, None] * U[:, ::-1]
        r = pde.rate_data(pde.state_from_primitive(U).data)
        rr = pde.rate_data(pde.state_from_primitive(Ur).data)
        np.testing.assert_allclose(rr, R[:, None] * r[:, ::-1], rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(r)))


@pytest.mark.parametrize("spec,sources", CASES, ids=CASE_IDS)
def test_lees_edwards_cell_keeps_the_homogeneous_state(spec, sources):
    """The homogeneous steady state (Newton on the homogeneous kernel) is a steady state of
    the discrete 1-D scheme in every cell of a Lees–Edwards cell (Galilean covariance)."""
    from granhydro.couette.stability import uniform_shear_primitive

    e, St, phi = 0.9, 10.0, 0.01
    u = uniform_shear_primitive(spec.name, sources, e, St, phi)
    m = CouetteModel(level=spec.name, sources=sources, e=e, St=St, phi=phi,
                     geometry="uniform_shear", H=8 * units.mean_free_path(units.number_density(phi)),
                     N=8)
    pde = CouettePDE(m)
    U = np.repeat(u[:, None], m.N, axis=1)
    U[1] = m.gamma_dot * pde.y
    V = pde.state_from_primitive(U).data
    r = pde.rate_data(V)
    scale = np.max(np.abs(V), axis=1)[:, None] * m.gamma_dot
    assert np.max(np.abs(r) / np.maximum(scale, 1e-300)) < 1e-9


@pytest.mark.parametrize("spec", LEVELS, ids=IDS)
def test_maxwellian_at_rest_is_an_equilibrium(spec):
    """e = 1, no shear, no drag, isotropic P and no higher moments: every rate vanishes."""
    u = np.zeros(spec.nf)
    u[0], u[3:6] = 1.3, 1.3 * 0.7
    for second in (False, True):
        s = np.empty(spec.nf)
        G.hybrid_source(spec.tag, u, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, second, np.empty(10), s)
        assert np.max(np.abs(s)) < 1e-14
