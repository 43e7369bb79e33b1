"""The generated 1-D Couette system equals the 3-D balance laws (7)-(11) (Saha & Alam).

The reference is an independent numpy implementation of (7)-(11) with 3-D tensors and the
closures of docs/theory.md §2.2, evaluated on smooth random profiles U(y); the generated
conservative system is evaluated through its numba kernels (W, F, S) and converted to
dU/dt = (dW/dU)^-1 (-dF/dy + S).  Derivatives in y are 6th-order central differences.
"""

from __future__ import annotations

import numpy as np
import pytest

from granhydro.levels import _generated as G
from granhydro.levels import get_level, level_names
from tests.references import balance_law_rate, d6, smooth_profiles

def _generated_rate(U, level, y0, e, inv_tau, gamma, second):
    code = get_level(level).tag
    nf = get_level(level).nf

    def W(y):
        w = np.empty(nf)
        G.cons(code, U(y), w)
        return w

    def F(y):
        f = np.empty(nf)
        G.flux(code, U(y), f)
        return f

    S = np.empty(nf)
    G.source(code, U(y0), gamma * y0, inv_tau, e, 1.0, 1.0, 1.0, second, np.empty(10), S)
    dWdt = -d6(F, y0) + S
    u0 = U(y0)
    J = np.empty((nf, nf))
    for k in range(nf):
        du = np.zeros(nf)
        du[k] = 1e-6 * max(1.0, abs(u0[k]))
        wp, wm = np.empty(nf), np.empty(nf)
        G.cons(code, u0 + du, wp)
        G.cons(code, u0 - du, wm)
        J[:, k] = (wp - wm) / (2 * du[k])
    return np.linalg.solve(J, dWdt)


@pytest.mark.parametrize("level", ["G10", "G13", "G14"])
@pytest.mark.parametrize("second", [False, True])
def test_generated_1d_system_equals_3d_balance_laws(level, second, rng):
    for _ in range(3):
        U = smooth_profiles(rng, level)
        y0 = rng.uniform(-1, 1)
        args = (level, y0, 0.8, 0.3, 0.7, second)
        ref = balance_law_rate(U, *args)
        gen = _generated_rate(U, *args)
        assert np.allclose(gen, ref, rtol=1e-7, atol=1e-8), (gen - ref)


@pytest.mark.parametrize("level", level_names())
def test_primitive_conserved_round_trip(level, rng):
    code = get_level(level).tag
    U = np.stack([smooth_profiles(rng, level)(y) for y in np.linspace(-1, 1, 7)], axis=1)
    W = np.empty_like(U)
    back = np.empty_like(U)
    for i in range(U.shape[1]):
        G.cons(code, np.ascontiguousarray(U[:, i]), W[:, i])
        G.prim(code, np.ascontiguousarray(W[:, i]), back[:, i])
    assert np.allclose(back, U, rtol=1e-12, atol=1e-13)
