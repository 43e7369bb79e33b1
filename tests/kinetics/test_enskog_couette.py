"""Plane-Couette and 3-D Enskog kernels: consistency with uniform shear, frames, symmetry.

The uniform-shear series comes from a different expansion (the all-order Hermite shift of
the homogeneous f in the particle frame); the Couette kernel from the generic second-order
Taylor expansion of Grad's f in all fields, split into a source (E2) and a flux (E3).
"""

from __future__ import annotations

import numpy as np
import pytest

from granhydro.kinetics import _enskog_generated as gen
from granhydro.kinetics.enskog import CELL_BLOCK
from granhydro.kinetics.enskog_sources import (UniformShearSeries, couette_coefficients,
                                               couette_reduced, general_reduced)

CP = gen.COUETTE_PARAMS
GP = gen.GENERAL_PARAMS


def _couette(vals: dict, e: float, order: int = 2, second: bool = True):
    return couette_reduced([vals.get(p, 0.0) for p in CP], e, order, second, second)


def _fields(rng):
    return dict(pxx=rng.uniform(-.3, .3), pxy=rng.uniform(-.3, .3), pyy=rng.uniform(-.3, .3),
                a2=rng.uniform(-.2, .2))


def test_velocity_gradient_alone_is_uniform_shear(rng):
    """d_ux = s only: chi equals the contact-point production of uniform shear to s^2 and
    theta_y[C_x], theta_y[C_y] the collisional stress P^c_xy, P^c_yy to s^1."""
    e = 0.7
    ser = UniformShearSeries(e)
    for _ in range(3):
        f = _fields(rng)
        s = rng.uniform(0.05, 0.6)
        chi, th = _couette(dict(f, d_ux=s), e)
        Pi = np.array([[f["pxx"], f["pxy"], 0], [f["pxy"], f["pyy"], 0],
                       [0, 0, -f["pxx"] - f["pyy"]]])
        cp = ser.evaluate(Pi, (0, 0, 0), f["a2"], s=s, order="second")["cp"]
        np.testing.assert_allclose(chi, cp[[0, 1, 3, 5, 6, 7, 9]], rtol=1e-11, atol=1e-12)
        Pc = ser.evaluate(Pi, (0, 0, 0), f["a2"], s=s, order="first")["Pc"]
        np.testing.assert_allclose(th[:2], [Pc[0, 1], Pc[1, 1]], rtol=1e-11, atol=1e-12)


def test_lab_frame_split_gives_the_particle_frame_production(rng):
    """Uniform shear in the conservative (lab-frame) form: the kinetic balance of a peculiar
    moment gets chi - d_y theta_y[psi(u(y) + C)], i.e. (E1) with u = s y e_x:
    pf_xx = chi_xx - 2 s th[C_x], pf_xy = chi_xy - s th[C_y], pf_yy = chi_yy,
    pf_zz = chi_zz, pf_4 = chi_4 - 4 s th[C^2 C_x] (exact to s^2).  The particle-frame
    production comes from the uniform-shear series (own frames, centred expansion)."""
    e = 0.85
    ser = UniformShearSeries(e)
    for _ in range(3):
        f = _fields(rng)
        s = rng.uniform(0.05, 0.8)
        chi, th = _couette(dict(f, d_ux=s), e)
        Pi = np.array([[f["pxx"], f["pxy"], 0], [f["pxy"], f["pyy"], 0],
                       [0, 0, -f["pxx"] - f["pyy"]]])
        pf = ser.evaluate(Pi, (0, 0, 0), f["a2"], s=s, order="second")["pf"]
        lab = np.array([chi[0] - 2 * s * th[0], chi[1] - s * th[1], chi[2], chi[3],
                        chi[6] - 4 * s * th[6]])
        np.testing.assert_allclose(lab, pf[[0, 1, 3, 5, 9]], rtol=1e-11, atol=1e-12)


def test_general_kernel_with_y_gradients_is_the_couette_kernel(rng):
    """The 3-D first-order kernel restricted to d/dy equals the Couette kernel at order 1."""
    e = 0.6
    vals = dict(pxx=.1, pxy=-.2, pyy=.05, qx=.07, qy=-.04, a2=.12)
    for v in ("r", "T", "ux", "uy", "pxx", "pxy", "pyy", "qx", "qy", "a2"):
        vals["d_" + v] = rng.uniform(-.3, .3)
    chi, th = _couette(vals, e, order=1)
    g = {k: v for k, v in vals.items() if not k.startswith("d_")}
    for v in ("r", "T", "ux", "uy", "pxx", "pxy", "pyy", "qx", "qy", "a2"):
        g["dy_" + v] = vals["d_" + v]
    c3, t3 = general_reduced([g.get(p, 0.0) for p in GP], e, 1)
    t3 = t3.ravel()
    np.testing.assert_allclose(chi, c3[[0, 1, 3, 5, 6, 7, 9]], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(c3[[2, 4, 8]], 0.0, atol=1e-13)  # xz, yz, zbb vanish
    # the local fluxes theta_y (row j = 1 of the 3 x 13 block)
    ty = t3[13:26]
    chi0, th0 = _couette(vals, e, order=0)
    np.testing.assert_allclose(th0, ty[[0, 1, 3, 4, 6, 8, 9, 10, 12]], rtol=1e-12, atol=1e-13)


def test_elastic_source_conserves_energy_and_reflection_symmetry(rng):
    """e = 1: the contact-point source has no trace for any gradients.  y -> -y maps the
    Couette state onto itself with sign changes of the y-odd quantities; the kernel obeys it."""
    vals = {p: rng.uniform(-.25, .25) for p in CP}
    chi, th = _couette(vals, 1.0)
    assert abs(chi[0] + chi[2] + chi[3]) < 1e-13
    # reflection y -> -y: u_y, pi_xy, q_y and every y-derivative are odd, second derivatives
    # even; a quantity X carries the parity of X, d_X the opposite, dd_X the same
    odd = {"pxy", "qy", "uy"}
    ref = {}
    for p in CP:
        base = p.split("_", 1)[1] if "_" in p else p
        par = -1 if base in odd else 1
        if p.startswith("d_"):
            par = -par
        ref[p] = par * vals[p]
    chi2, th2 = _couette(ref, 1.0)
    # chi: xx, yy, zz, C^4, C^2 C_x even; xy, C^2 C_y odd.  theta_y carries one more y.
    np.testing.assert_allclose(chi2, chi * np.array([1, -1, 1, 1, 1, -1, 1]), atol=1e-13)
    np.testing.assert_allclose(th2, th * -np.array([1, -1, 1, -1, 1, 1, 1, -1, 1]), atol=1e-13)


X0 = dict(r=0.0, T=0.0, ux=0.0, uy=0.0, pxx=0.1, pxy=-0.15, pyy=0.05, qx=0.06, qy=-0.04, a2=0.08)
X1 = dict(r=0.4, T=-0.5, ux=0.6, uy=0.1, pxx=0.2, pxy=0.3, pyy=-0.2, qx=0.15, qy=0.2, a2=-0.3)
X2 = dict(r=-0.3, T=0.4, ux=0.2, uy=-0.3, pxx=-0.3, pxy=0.2, pyy=0.1, qx=-0.2, qy=0.1, a2=0.2)


def _kernel_at(lam, e):
    v = {k: X0[k] for k in ("pxx", "pxy", "pyy", "qx", "qy", "a2")}
    for k in X0:
        v["d_" + k] = lam * X1[k]
        v["dd_" + k] = lam**2 * X2[k]
    return _couette(v, e)


@pytest.mark.slow
def test_gradient_expansion_against_two_point_quadrature():
    """Every Couette gradient (rho, T, u_x, u_y, pi, q, alpha2; first and second derivatives)
    against the direct quadrature of the collision integral between the two Grad
    distributions at the centres, for quadratic profiles: the source error falls as lam^3
    (expansion to second order), the flux error as lam^2 (flux to first order; the balance
    law takes one more derivative).  Measured slopes 3.0 and 2.0 (docs/enskog.md)."""
    from granhydro.kinetics.enskog_quadrature import two_point_couette

    def prof(y):
        return {k: X0[k] + X1[k] * y + 0.5 * X2[k] * y * y for k in X0}

    e = 0.8
    lams = np.array([0.05, 0.1, 0.2])
    es, et = [], []
    for lam in lams:
        chi, th = two_point_couette(prof, lam, e, nodes=(6, 7, 24, 6, 12), flux_mu_nodes=3)
        kc, kt = _kernel_at(lam, e)
        es.append(np.abs(chi - kc).max())
        et.append(np.abs(th - kt).max())
    ps = np.polyfit(np.log(lams), np.log(es), 1)[0]
    pt = np.polyfit(np.log(lams), np.log(et), 1)[0]
    assert abs(ps - 3.0) < 0.15 and abs(pt - 2.0) < 0.15, (ps, pt)


@pytest.mark.parametrize("order, second, grad_second", [(0, True, False), (1, False, False),
                                                        (1, True, True), (2, True, False),
                                                        (2, True, True)])
def test_cell_vectorised_kernel_is_the_per_cell_kernel(rng, order, second, grad_second):
    """``couette_kernel_cells`` (blocks of cells in SIMD lanes) evaluates the per-cell
    kernel's expressions in the same order: the same values bit for bit, on a cell count
    that is not a multiple of the block (a partial last block); ``local_source=False`` is
    the kernel minus its order-0 part, to rounding."""
    n = 2 * CELL_BLOCK + 5
    X = rng.uniform(-0.3, 0.3, (26, n))
    c = couette_coefficients(0.8)
    out = np.empty((16, n))
    gen.couette_kernel_cells(X, c, order, second, grad_second, True, out)
    ref = np.empty((16, n))
    chi, th = np.empty(7), np.empty(9)
    for i in range(n):
        gen.couette_kernel(*X[:, i], c, order, second, grad_second, chi, th)
        ref[:7, i], ref[7:, i] = chi, th
    assert np.array_equal(out, ref)
    grad = np.empty((16, n))
    gen.couette_kernel_cells(X, c, order, second, grad_second, False, grad)
    loc = np.empty((16, n))
    gen.couette_kernel_cells(X, c, 0, second, False, True, loc)
    assert np.array_equal(grad[7:], out[7:])
    np.testing.assert_allclose(grad[:7], out[:7] - loc[:7], rtol=0,
                               atol=1e-14 * np.abs(out[:7]).max())
    if order == 0:
        assert np.all(grad[:7] == 0.0)


def test_couette_terms_are_the_scaled_reduced_kernel(rng):
    """``couette_terms`` (chunks of cells through the cell kernel) against the per-cell
    reduced kernel times its units (docs/enskog.md §6: ``K T^((d+1)/2)`` for the sources,
    ``K sigma T^((d+1)/2)`` for the fluxes, ``K = g0 sigma^2 n rho``), on a cell count that
    is not a multiple of the chunk."""
    from granhydro.kinetics.enskog_sources import couette_terms

    n = 150
    rho, T = rng.uniform(0.5, 2.0, n), rng.uniform(0.5, 2.0, n)
    red = rng.uniform(-0.2, 0.2, (n, 26))
    sigma, m, g0, e = 1.3, 0.7, 1.4, 0.85
    chi, th = couette_terms(rho, T, red, e, sigma, m, g0, order=2)
    deg_chi = np.array([2, 2, 2, 2, 3, 3, 4])
    deg_th = np.array([1, 1, 2, 2, 2, 2, 3, 3, 4])
    for i in range(n):
        c_red, t_red = couette_reduced(red[i], e, 2, True, True)
        K = g0 * sigma**2 * (rho[i] / m) * rho[i]
        np.testing.assert_allclose(chi[i], c_red * K * T[i] ** ((deg_chi + 1) / 2),
                                   rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(th[i], t_red * K * sigma * T[i] ** ((deg_th + 1) / 2),
                                   rtol=1e-13, atol=1e-15)


def test_gradient_of_g0_enters_the_flux_as_half_a_density_gradient():
    """(E3) by direct quadrature with g0 at the pair's midpoint, uniform Grad fields and
    g0 = 1 + a y: the flux changes by the kernel's first-order density-gradient term at
    d ln rho = (1/2) d ln g0 (the rule of the local g0, docs/enskog.md §6.2), the momentum
    flux P^c by nothing, and the source (g0 at the contact point) by nothing."""
    from granhydro.kinetics.enskog_quadrature import two_point_couette

    def prof(y):
        return dict(X0)

    lam, a, e = 0.1, 0.6, 0.8
    # the quadrature is linear in g0: g0 = a y alone gives the change from g0 = 1 to 1 + a y
    chi, th = two_point_couette(prof, lam, e, g0_profile=lambda y: a * y,
                                nodes=(6, 7, 24, 6, 12), flux_mu_nodes=3)
    v = {k: X0[k] for k in ("pxx", "pxy", "pyy", "qx", "qy", "a2")}
    _, kt0 = _couette(v, e)
    _, kt1 = _couette(dict(v, d_r=0.5 * a * lam), e)
    d_ref = kt1 - kt0
    assert np.abs(d_ref[2:]).max() > 1e-3 * np.abs(kt0[2:]).max()   # a visible change
    np.testing.assert_allclose(th, d_ref, rtol=0, atol=1e-8 * np.abs(kt0).max())
    assert np.abs(th[:2]).max() < 1e-12 * np.abs(kt0[:2]).max()
    assert np.all(chi == 0.0)
