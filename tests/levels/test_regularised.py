"""R14's regularised moments (docs/regularised.md) against independent references.

* the Grad residuals of the m_<ijk> and w_<ij> balance laws: 3-D tensor forms in numpy with
  the moments of Grad's distribution (12) by Gauss-Hermite quadrature (no sympy), on smooth
  random profiles with 6th-order differences;
* the elastic linear limit: Struchtrup & Torrilhon's R13 coefficients (m = -2 mu/p theta
  d_<i sigma_jk>, R = -24/5 mu/p theta d_<i q_j> with the Maxwell-molecule rates 3/2 and 7/6
  of p/mu; the residuals are collision-model independent);
* the linear production rates nu_m, nu_R of the exact integrator: a Monte-Carlo evaluation of
  the collision integral;
* homogeneous states: the corrections vanish and R14's rates equal G14's; at q = 0 (every
  homogeneous state) R14's kernel is its first version's, so the linearisation about
  uniform shear is unchanged.
"""

from __future__ import annotations

import math
from itertools import permutations

import numpy as np
import pytest

from granhydro.kinetics.quadrature import grad_phi
from granhydro.levels import _regularised_generated as RG
from tests.references import d6, smooth_profiles

SQPI = math.sqrt(math.pi)
_x, _w = np.polynomial.hermite.hermgauss(8)
_C = np.sqrt(2.0) * np.stack(np.meshgrid(_x, _x, _x, indexing="ij"), -1).reshape(-1, 3)
_W = np.einsum("i,j,k->ijk", _w, _w, _w).ravel() / math.pi**1.5


def _state(u):
    rho = u[0]
    P = np.array([[u[3], u[6], 0], [u[6], u[4], 0], [0, 0, u[5]]])
    T = np.trace(P) / (3 * rho)
    Pi = P - rho * T * np.eye(3)
    q = np.array([u[7], u[8], 0.0])
    return rho, T, P, Pi, q, u[9]


def _moments(u):
    """rho <C_a C_b C_c C_d>, rho <C^2 C_a C_b C_c>, rho <C_a C_b C_c>, rho <C_a C_b C^2>
    of distribution (12) by 8^3-point Gauss-Hermite quadrature (exact for these degrees)."""
    rho, T, P, Pi, q, a2 = _state(u)
    w = rho * _W * grad_phi(_C, Pi / (rho * T), q / (rho * T**1.5), a2)
    C = math.sqrt(T) * _C
    C2 = np.einsum("ni,ni->n", C, C)
    M4 = np.einsum("n,na,nb,nc,nd->abcd", w, C, C, C, C)
    M5 = np.einsum("n,n,na,nb,nc->abc", w, C2, C, C, C)
    M3 = np.einsum("n,na,nb,nc->abc", w, C, C, C)
    W4 = np.einsum("n,n,na,nb->ab", w, C2, C, C)
    return M4, M5, M3, W4


def _st3(A):
    """Symmetric traceless part of a rank-3 tensor."""
    S = sum(np.transpose(A, p) for p in permutations(range(3))) / 6
    a = np.einsum("iik->k", S)
    d = np.eye(3)
    return S - (np.einsum("ij,k->ijk", d, a) + np.einsum("ik,j->ijk", d, a)
                + np.einsum("jk,i->ijk", d, a)) / 5


def _st2(A):
    S = (A + A.T) / 2
    return S - np.trace(S) / 3 * np.eye(3)


def _reference_residuals(U, y0):
    """Res[C_<iC_jC_k>] and Res[C^2 C_<iC_j>] (docs/regularised.md eqs. (R2), (R7), (R8)):
    gradient part, without velocity gradients, in 3-D tensor form."""
    u = U(y0)
    rho, T, P, Pi, q, a2 = _state(u)
    dM4 = d6(lambda y: _moments(U(y))[0], y0)
    dM5 = d6(lambda y: _moments(U(y))[1], y0)
    dM3 = d6(lambda y: _moments(U(y))[2], y0)
    dP = d6(lambda y: _state(U(y))[2], y0)
    _, _, M3, _ = _moments(u)
    divP = dP[:, 1]                       # d_b P_ab = d_y P_ay
    # m: d_l rho<C_l C_i C_j C_k> - <d psi/dC_a> d_b P_ab  (no time derivative: m_G = 0)
    res_m = _st3(dM4[1]) - 3 * _st3(np.einsum("jk,i->ijk", P, divP)) / rho
    # w: d_t (7 T Pi) from G14's transport (grad u = 0): d_t P_ab = -d_y Q_yab, d_t rho = 0
    dtP = -dM3[1]
    dtT = np.trace(dtP) / (3 * rho)
    dtPi = dtP - rho * dtT * np.eye(3)
    dt_w = 7 * (dtT * Pi + T * dtPi)
    # <d(C^2 C_i C_j)/dC_a> = (2 rho<C_a C_i C_j> + rho<C^2 C_j> d_ia + rho<C^2 C_i> d_ja)/rho
    q2 = np.einsum("abb->a", M3)          # rho <C^2 C_a> = 2 q_a
    G = 2 * M3 + np.einsum("ia,j->aij", np.eye(3), q2) + np.einsum("ja,i->aij", np.eye(3), q2)
    res_w = _st2(dt_w) + _st2(dM5[1]) - _st2(np.einsum("aij,a->ij", G, divP)) / rho
    return res_m, res_w


def _kernel(u, du, e=0.8):
    out = np.empty(6)
    RG.regularised_flux(u, du, e, 1.0, 1.0, 1.0, out)
    rho, T = u[0], (u[3] + u[4] + u[5]) / (3 * u[0])
    km, kR = RG.rates(e)
    base = rho * math.sqrt(T)
    return out, km * base, kR * base


def _fixed_rho_T(U0):
    """A profile with the shape of U0 but uniform rho and tr P (d rho = d T = 0), where the
    full first-order residual is the part R14 keeps (eq. (R3))."""
    def U(y):
        u = U0(y).copy()
        u[0] = 1.1
        u[5] = 3.3 - u[3] - u[4]
        return u
    return U


def test_grad_residuals_equal_the_tensor_forms(rng):
    for _ in range(4):
        U = _fixed_rho_T(smooth_profiles(rng, "G14"))
        y0 = rng.uniform(-1, 1)
        u = U(y0)
        du = d6(U, y0)
        out, nu_m, nu_R = _kernel(u, du)
        res_m, res_w = _reference_residuals(U, y0)
        # kernel: m = -Res_m/nu_m, R = -Res_w/nu_R (eq. (R4))
        x, y, z = 0, 1, 2
        ref = np.array([res_m[y, x, x], res_m[y, y, y], res_m[y, z, z], res_m[y, x, y],
                        res_w[x, y], res_w[y, y]])
        got = -out * np.array([nu_m] * 4 + [nu_R] * 2)
        assert np.allclose(got, ref, rtol=1e-7, atol=1e-9), (got, ref)


def _grad_values(u):
    """rho <C^4 C_a> (3), rho <C^4 C_y C_b> (3), rho <C^2 C_y C_b> (3), rho <C^4> and
    rho <C_y C_a C_b> (3x3) of distribution (12)."""
    rho, T, P, Pi, q, a2 = _state(u)
    w = rho * _W * grad_phi(_C, Pi / (rho * T), q / (rho * T**1.5), a2)
    C = math.sqrt(T) * _C
    C2 = np.einsum("ni,ni->n", C, C)
    return (np.einsum("n,n,na->a", w, C2 * C2, C), np.einsum("n,n,n,nb->b", w, C2 * C2, C[:, 1], C),
            np.einsum("n,n,n,nb->b", w, C2, C[:, 1], C), np.sum(w * C2 * C2),
            np.einsum("n,n,na,nb->ab", w, C[:, 1], C, C))


def _kurtosis_residual(U, y0, a=1):
    """Res[C^4 C_a] of eq. (R1) over (12) with grad u = 0 (eq. (R10) for a = y): the time
    derivative of the Grad value of rho <C^4 C_a> by the chain rule over the fields
    (central differences of the quadrature), the fields' rates from their own balance laws
    (R1) over (12), the flux d_y rho<C^4 C_y C_a> and <d(C^4 C_a)/dC_b> d_y P_by with
    <d(C^4 C_a)/dC_b> = (4 rho<C^2 C_b C_a> + rho<C^4> d_ba)/rho."""
    u = U(y0)
    rho, T, P, Pi, q, a2 = _state(u)
    d = lambda k: d6(lambda y: _grad_values(U(y))[k], y0)  # noqa: E731
    dP = d6(lambda y: _state(U(y))[2], y0)[:, 1]          # d_y P_ay
    dt = np.zeros(10)                                       # primitive rates, G14 layout
    dtP = -d(4)                                             # d_t P_ab = -d_y rho<C_y C_a C_b>
    dt[3], dt[4], dt[5], dt[6] = dtP[0, 0], dtP[1, 1], dtP[2, 2], dtP[0, 1]
    # d_t rho<C^2 C_a> = -d_y rho<C^2 C_y C_a> + (2 P_ab + tr P d_ab)/rho d_y P_by; q = half
    dtq2 = -d(2) + (2 * P + np.trace(P) * np.eye(3)) @ dP / rho
    dt[7], dt[8] = dtq2[0] / 2, dtq2[1] / 2
    # d_t rho<C^4> = -d_y rho<C^4 C_y> + 4 rho<C^2 C_b>/rho d_y P_by, alpha2 = rho<C^4>/(15 rho T^2) - 1
    dtc4 = -d(0)[1] + 8 * q @ dP / rho
    dtT = (dt[3] + dt[4] + dt[5]) / (3 * rho)
    dt[9] = dtc4 / (15 * rho * T * T) - 2 * (1 + a2) * dtT / T
    h = 1e-5
    grad_g = np.zeros(10)
    for k in range(10):
        up, um = u.copy(), u.copy()
        sc = h * max(1.0, abs(u[k]))
        up[k] += sc
        um[k] -= sc
        grad_g[k] = (_grad_values(up)[0][a] - _grad_values(um)[0][a]) / (2 * sc)
    W4 = _moments(u)[3]                    # rho <C_a C_b C^2>
    dpsi = (4 * W4[:, a] + _grad_values(u)[3] * np.eye(3)[a]) / rho
    return grad_g @ dt + d(1)[a] - dpsi @ dP


def test_kurtosis_flux_equals_the_balance_law_residual(rng):
    """R14's Y_y (eq. (R10), rho and T gradients kept) is -Res[C^4 C_y]/nu_Y with the
    residual of eq. (R1) formed independently (Gauss-Hermite moments of (12), the fields'
    own balance laws, numerical chain rule), on profiles with every field varying; the
    analysis kernel without the rho, T gradients agrees at uniform rho and tr P."""
    for fixed in (False, True):
        for _ in range(3):
            U = smooth_profiles(rng, "G14")
            if fixed:
                U = _fixed_rho_T(U)
            y0 = rng.uniform(-1, 1)
            u = U(y0)
            du = d6(U, y0)
            rho, T = u[0], (u[3] + u[4] + u[5]) / (3 * u[0])
            nu_Y = RG.kurtosis_rate(0.8) * rho * math.sqrt(T)
            ref = _kurtosis_residual(U, y0)
            got = -RG.kurtosis_flux(u, du, 0.8, 1.0, 1.0, 1.0) * nu_Y
            assert got == pytest.approx(ref, rel=1e-6, abs=1e-8 * rho * T**2.5), (got, ref)
            if fixed:
                got0 = -RG.kurtosis_flux_nonequilibrium(u, du, 0.8, 1.0, 1.0, 1.0) * nu_Y
                assert got0 == pytest.approx(ref, rel=1e-6, abs=1e-8 * rho * T**2.5)


def test_wall_even_moments_equal_the_balance_law_residuals(rng):
    """``regularised_wall_even`` (R_xx, Y_x: the even regularised moments only the kinetic
    wall conditions use, docs/regularised.md §3) is -Res/nu with R14's rules: R_xx against
    the tensor form of Res[C^2 C_<i C_j>] (with its rho, T gradients, as R_yy), Y_x against
    the balance-law residual of C^4 C_x formed independently, on profiles with every field
    varying."""
    for _ in range(3):
        U = smooth_profiles(rng, "G14")
        y0 = rng.uniform(-1, 1)
        u = U(y0)
        du = d6(U, y0)
        rho, T = u[0], (u[3] + u[4] + u[5]) / (3 * u[0])
        out = np.empty(2)
        RG.regularised_wall_even(u, du, 0.8, 1.0, 1.0, 1.0, out)
        _, _, nu_R = _kernel(u, du)
        nu_Y = RG.kurtosis_rate(0.8) * rho * math.sqrt(T)
        res_w = _reference_residuals(U, y0)[1]
        assert -out[0] * nu_R == pytest.approx(res_w[0, 0], rel=1e-7, abs=1e-9)
        ref = _kurtosis_residual(U, y0, a=0)
        assert -out[1] * nu_Y == pytest.approx(ref, rel=1e-6, abs=1e-8 * rho * T**2.5)


def test_elastic_linear_limit_is_r13():
    """About rest (P = p I, q = 0, uniform rho, T): Res_m = 3 theta d_<i sigma_jk> and
    Res_R = 28/5 theta d_<i q_j>; with R13's Maxwell rates nu_m = 3/2 p/mu and
    nu_R = 7/6 p/mu these are R13's m = -2 mu/p theta d_<i sigma_jk> and
    R = -24/5 mu/p theta d_<i q_j> (Struchtrup & Torrilhon 2003)."""
    rho, T = 1.3, 0.7
    p = rho * T
    u = np.array([rho, 0.0, 0.0, p, p, p, 0.0, 0.0, 0.0, 0.0])
    out, nu_m, nu_R = _kernel(u, np.zeros(10))
    assert np.all(out == 0.0)
    rng = np.random.default_rng(3)
    du = np.zeros(10)
    du[3:9] = rng.normal(size=6)          # d P_xx .. d q_y; d rho = d u = d alpha2 = 0
    du[5] = -du[3] - du[4]                # d T = 0
    out, nu_m, nu_R = _kernel(u, du)
    dsig = np.array([[du[3], du[6], 0], [du[6], du[4], 0], [0, 0, du[5]]])
    grad_sig = np.einsum("i,jk->ijk", np.array([0, 1, 0]), dsig)
    dq = np.zeros((3, 3))
    dq[1, :2] = du[7:9]                   # d_i q_j, only i = y
    mu_over_p = 1.0                       # any rate scale: Maxwell rates in units of p/mu
    m_r13 = -2 * mu_over_p * T * _st3(grad_sig)
    R_r13 = -24 / 5 * mu_over_p * T * _st2(dq)
    nu_m_mm, nu_R_mm = 1.5 / mu_over_p, 7 / 6 / mu_over_p
    got_m = -out[:4] * nu_m / nu_m_mm     # the same residual with Maxwell's rate
    got_R = -out[4:] * nu_R / nu_R_mm
    assert np.allclose(got_m, -np.array([m_r13[1, 0, 0], m_r13[1, 1, 1], m_r13[1, 2, 2],
                                         m_r13[1, 0, 1]]), rtol=1e-12, atol=1e-14)
    assert np.allclose(got_R, -np.array([R_r13[0, 1], R_r13[1, 1]]), rtol=1e-12, atol=1e-14)


def _mc_linear_production(psi, h, e, n=400_000, seed=5):
    """I[psi; 1, h] = ∫dc1 dc2 ∫_{g.k>0} dk (g.k) M1 M2 h(c2) Δpsi by Monte Carlo: mean and
    standard error (M the unit Maxwellian; the partner carries h)."""
    rng = np.random.default_rng(seed)
    c1 = rng.normal(size=(n, 3))
    c2 = rng.normal(size=(n, 3))
    k = rng.normal(size=(n, 3))
    k /= np.linalg.norm(k, axis=1)[:, None]
    gk = np.einsum("ni,ni->n", c1 - c2, k)
    k[gk < 0] *= -1
    gk = np.abs(gk)
    b = 0.5 * (1 + e) * gk
    c1p = c1 - b[:, None] * k
    c2p = c2 + b[:, None] * k
    d = psi(c1p) + psi(c2p) - psi(c1) - psi(c2)
    # the hemisphere g.k > 0 has measure 2 pi: sampling the full sphere and folding gives 2pi
    x = 2 * math.pi * gk * h(c2) * d
    return x.mean(), x.std() / math.sqrt(n)


@pytest.mark.parametrize("e", [1.0, 0.7])
def test_production_rates_against_monte_carlo(e):
    sq = lambda c: np.einsum("ni,ni->n", c, c)  # noqa: E731
    xyz = lambda c: c[:, 0] * c[:, 1] * c[:, 2]  # noqa: E731
    c2xy = lambda c: sq(c) * c[:, 0] * c[:, 1]  # noqa: E731
    hR = lambda c: c[:, 0] * c[:, 1] * (sq(c) - 7) / 14  # noqa: E731
    km, kR = RG.rates(e)
    # symmetrised: the linear term is 2 x (1/2) I[psi; 1, h]; by partner exchange either
    # particle may carry h, so average both placements to cut the variance
    for psi, h, ref in ((xyz, xyz, km), (c2xy, hR, kR)):
        m1, s1 = _mc_linear_production(psi, h, e)
        assert abs(-m1 - ref) < 5 * s1 + 1e-3 * abs(ref), (e, -m1, ref, s1)
    # the coupling of R into the stress production (docs/regularised.md eq. (R5), not used
    # by R14): aleph[C_x C_y] per unit R_xy/T = kappa_PR = -sqrt(pi)(1+e)(3-e)/35
    xy = lambda c: c[:, 0] * c[:, 1]  # noqa: E731
    kPR = -SQPI * (1 + e) * (3 - e) / 35
    m1, s1 = _mc_linear_production(xy, hR, e)
    assert abs(m1 - kPR) < 5 * s1 + 1e-3 * abs(kPR), (e, m1, kPR, s1)


def _mc_linear_production_wide(psi, h, e, n, seed, s2=2.0):
    """:func:`_mc_linear_production` with the velocities drawn from a Gaussian of variance
    ``s2`` and reweighted to the unit Maxwellians (importance sampling for high-degree
    integrands, whose tails a unit-Gaussian sample sees too rarely)."""
    rng = np.random.default_rng(seed)
    sd = math.sqrt(s2)
    c1 = sd * rng.normal(size=(n, 3))
    c2 = sd * rng.normal(size=(n, 3))
    w = s2**3 * np.exp(-0.5 * (1 - 1 / s2) * (np.einsum("ni,ni->n", c1, c1)
                                             + np.einsum("ni,ni->n", c2, c2)))
    k = rng.normal(size=(n, 3))
    k /= np.linalg.norm(k, axis=1)[:, None]
    gk = np.einsum("ni,ni->n", c1 - c2, k)
    k[gk < 0] *= -1
    gk = np.abs(gk)
    b = 0.5 * (1 + e) * gk
    d = psi(c1 - b[:, None] * k) + psi(c2 + b[:, None] * k) - psi(c1) - psi(c2)
    x = 2 * math.pi * gk * h(c2) * d * w
    return x.mean(), x.std() / math.sqrt(n)


@pytest.mark.parametrize("e", [1.0, 0.7])
def test_kurtosis_rate_against_monte_carlo(e):
    """nu_Y of the kurtosis flux's fifth moment (docs/regularised.md eq. (R5)):
    Phi_Y = Y_x c_x (c^4 - 14 c^2 + 35)/280 (Y_x = 1), 4 x 10^6 Monte-Carlo collisions
    drawn from a wider Gaussian (a tenth-degree integrand)."""
    sq = lambda c: np.einsum("ni,ni->n", c, c)  # noqa: E731
    c4x = lambda c: sq(c) ** 2 * c[:, 0]  # noqa: E731
    hY = lambda c: c[:, 0] * (sq(c) ** 2 - 14 * sq(c) + 35) / 280  # noqa: E731
    parts = [_mc_linear_production_wide(c4x, hY, e, 1_000_000, seed) for seed in range(4)]
    m1 = np.mean([p[0] for p in parts])
    s1 = math.sqrt(sum(p[1] ** 2 for p in parts)) / len(parts)
    kY = RG.kurtosis_rate(e)
    assert s1 < 0.02 * kY, (s1, kY)
    assert abs(-m1 - kY) < 4 * s1, (e, -m1, kY, s1)


@pytest.mark.parametrize("e", [1.0, 0.7])
def test_kurtosis_coupling_into_the_heat_flux_against_monte_carlo(e):
    """kappa_qY of docs/regularised.md §2 (used only by the analyses of §5, "Derived
    alternatives"): aleph[C^2 C_x] per unit Y_x/T, 2 x 10^6 Monte-Carlo collisions."""
    sq = lambda c: np.einsum("ni,ni->n", c, c)  # noqa: E731
    c2x = lambda c: sq(c) * c[:, 0]  # noqa: E731
    hY = lambda c: c[:, 0] * (sq(c) ** 2 - 14 * sq(c) + 35) / 280  # noqa: E731
    parts = [_mc_linear_production_wide(c2x, hY, e, 1_000_000, seed) for seed in range(2)]
    m1 = np.mean([p[0] for p in parts])
    s1 = math.sqrt(sum(p[1] ** 2 for p in parts)) / len(parts)
    kqY = SQPI * (1 + e) * (51 * e - 83) / 840
    assert s1 < 0.03 * abs(kqY), (s1, kqY)
    assert abs(m1 - kqY) < 4 * s1, (e, m1, kqY, s1)


def test_elastic_rates():
    """Elastic hard spheres: nu_m = 3/2 nu0 exactly (as for Maxwell molecules, where the
    ratio to the stress rate is also 3/2); nu_R = 247/168 nu0 (Maxwell: 7/6)."""
    nu0 = 16 / 5 * SQPI
    km, kR = RG.rates(1.0)
    assert km / nu0 == pytest.approx(1.5, rel=1e-14)
    assert kR / nu0 == pytest.approx(247 / 168, rel=1e-14)


def test_corrections_vanish_in_homogeneous_states(rng):
    """Uniform fields with any velocity gradients: m = R = 0 (eq. (R3))."""
    for _ in range(5):
        u = smooth_profiles(rng, "G14")(rng.uniform(-1, 1))
        du = np.zeros(10)
        du[1], du[2] = rng.normal(size=2)
        out, _, _ = _kernel(u, du)
        assert np.all(out == 0.0)


def test_hydrodynamic_gradients_are_dropped_in_m_only(rng):
    """eq. (R3): m does not see d rho, d T (at fixed Pi); no output sees d u_x, d u_y; the
    first version (gradients of Pi, q, alpha2 only) sees d rho, d T nowhere."""
    for _ in range(5):
        u = smooth_profiles(rng, "G14")(rng.uniform(-1, 1))
        du = rng.normal(size=10)
        ref, _, _ = _kernel(u, du)
        ref0 = np.empty(6)
        RG.regularised_flux_nonequilibrium(u, du, 0.8, 1.0, 1.0, 1.0, ref0)
        dv = du.copy()
        dv[1:3] += rng.normal(size=2)       # d u_x, d u_y
        got, _, _ = _kernel(u, dv)
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-14)
        dv[0] += rng.normal()               # d rho
        dv[3:6] += rng.normal()             # d tr P at fixed d Pi
        got, _, _ = _kernel(u, dv)
        assert np.allclose(got[:4], ref[:4], rtol=1e-12, atol=1e-14)
        assert not np.allclose(got[4:], ref[4:], rtol=1e-6)
        got0 = np.empty(6)
        RG.regularised_flux_nonequilibrium(u, dv, 0.8, 1.0, 1.0, 1.0, got0)
        assert np.allclose(got0, ref0, rtol=1e-12, atol=1e-14)


def test_full_residual_keeps_the_density_gradient(rng):
    """On profiles with every field varying, against the tensor forms: the analysis kernel
    with the rho and T gradients (docs/regularised.md §4) in all six moments, and R14's
    kernel in R (eq. (R8) with its rho, T gradients); R14's m is the tensor form at
    fixed rho and T."""
    for _ in range(3):
        U = smooth_profiles(rng, "G14")
        y0 = rng.uniform(-1, 1)
        u = U(y0)
        out = np.empty(6)
        RG.regularised_flux_full(u, d6(U, y0), 0.8, 1.0, 1.0, 1.0, out)
        r14, nu_m, nu_R = _kernel(u, d6(U, y0))
        res_m, res_w = _reference_residuals(U, y0)
        ref = np.array([res_m[1, 0, 0], res_m[1, 1, 1], res_m[1, 2, 2], res_m[1, 0, 1],
                        res_w[0, 1], res_w[1, 1]])
        scale = np.array([nu_m] * 4 + [nu_R] * 2)
        assert np.allclose(-out * scale, ref, rtol=1e-7, atol=1e-9), (-out * scale, ref)
        assert np.allclose(-r14[4:] * nu_R, ref[4:], rtol=1e-7, atol=1e-9)
        assert not np.allclose(-r14[:4] * nu_m, ref[:4], rtol=1e-4)


def test_linearisation_about_homogeneous_states_is_the_first_versions(rng):
    """The rho, T gradient terms of R are products with q (eq. (R8)): at any state with
    q = 0 (every homogeneous state) R14's kernel, linear in the gradients, equals the
    first version's for every gradient, so the dispersion about uniform shear (§4) is
    unchanged."""
    for _ in range(5):
        u = smooth_profiles(rng, "G14")(rng.uniform(-1, 1))
        u[7:9] = 0.0
        du = rng.normal(size=10)
        a, _, _ = _kernel(u, du)
        b = np.empty(6)
        RG.regularised_flux_nonequilibrium(u, du, 0.8, 1.0, 1.0, 1.0, b)
        assert np.allclose(a, b, rtol=1e-13, atol=1e-15)


def test_closed_forms_of_docs(rng):
    """docs/regularised.md eqs. (R7), (R8), any gradients:
    Res_m = 3 [theta d_<i Pi_jk> - Pi_<ij d_l Pi_k>l / rho] (d rho, d T dropped) and
    Res_w = 28/5 [theta d_<i q_j> + q_<i d_j> theta - theta q_<i d_j> ln rho
    - q_<i d_l Pi_j>l / rho] - 14/(3 rho) Pi_ij d_k q_k."""
    for _ in range(4):
        u = smooth_profiles(rng, "G14")(rng.uniform(-1, 1))
        du = rng.normal(size=10)
        out, nu_m, nu_R = _kernel(u, du)
        rho, T, P, Pi, q, _ = _state(u)
        ey = np.array([0.0, 1.0, 0.0])
        dtr = (du[3] + du[4] + du[5]) / 3
        dPi = np.array([[du[3] - dtr, du[6], 0], [du[6], du[4] - dtr, 0], [0, 0, du[5] - dtr]])
        dq = np.array([du[7], du[8], 0.0])
        divPi = dPi[:, 1]
        R7 = 3 * (T * _st3(np.einsum("i,jk->ijk", ey, dPi))
                  - _st3(np.einsum("ij,k->ijk", Pi, divPi)) / rho)
        dT = (dtr - T * du[0]) / rho       # d theta from d rho and d tr P / 3
        R8 = (28 / 5 * (T * _st2(np.outer(ey, dq)) - _st2(np.outer(q, divPi)) / rho
                        + (dT - T * du[0] / rho) * _st2(np.outer(q, ey)))
              - 14 / (3 * rho) * Pi * dq[1])
        ref = np.array([R7[1, 0, 0], R7[1, 1, 1], R7[1, 2, 2], R7[1, 0, 1], R8[0, 1], R8[1, 1]])
        got = -out * np.array([nu_m] * 4 + [nu_R] * 2)
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-13 * np.max(np.abs(ref)))


def test_kurtosis_flux_closed_form_of_docs(rng):
    """docs/regularised.md eq. (R10), any gradients (1-D, grad u dropped):
    Res[C^4 C_y] = 35 p theta^2 d alpha2 - 35 theta^2 alpha2 d Pi_yy - (56/3) q_y d q_y / rho
    + 28 theta (Pi_yy + 5 p alpha2) d theta; no density gradient; the analysis kernel
    without the rho, T gradients drops the last term."""
    for _ in range(4):
        u = smooth_profiles(rng, "G14")(rng.uniform(-1, 1))
        du = rng.normal(size=10)
        rho, T, P, Pi, q, a2 = _state(u)
        p = rho * T
        dp = (du[3] + du[4] + du[5]) / 3
        dT = (dp - T * du[0]) / rho
        dPiyy = du[4] - dp
        base = (35 * p * T * T * du[9] - 35 * T * T * a2 * dPiyy - 56 / 3 * q[1] * du[8] / rho)
        full = base + 28 * T * (Pi[1, 1] + 5 * p * a2) * dT
        nu_Y = RG.kurtosis_rate(0.8) * rho * math.sqrt(T)
        got = -RG.kurtosis_flux(u, du, 0.8, 1.0, 1.0, 1.0) * nu_Y
        got0 = -RG.kurtosis_flux_nonequilibrium(u, du, 0.8, 1.0, 1.0, 1.0) * nu_Y
        assert got == pytest.approx(full, rel=1e-12, abs=1e-13 * abs(base))
        assert got0 == pytest.approx(base, rel=1e-12, abs=1e-13 * abs(base))
        # analysis kernels (docs/regularised.md §5): one part of the d theta term dropped
        no_a2 = -RG.kurtosis_flux_no_alpha2_dT(u, du, 0.8, 1.0, 1.0, 1.0) * nu_Y
        no_pi = -RG.kurtosis_flux_no_Pi_dT(u, du, 0.8, 1.0, 1.0, 1.0) * nu_Y
        assert no_a2 == pytest.approx(base + 28 * T * Pi[1, 1] * dT, rel=1e-12,
                                      abs=1e-13 * abs(base))
        assert no_pi == pytest.approx(base + 140 * T * p * a2 * dT, rel=1e-12,
                                      abs=1e-13 * abs(base))


@pytest.mark.slow
def test_kurtosis_flux_gradient_parts_sum_back_to_the_flux():
    """Symbolically: Y_y = Y_y without rho, T gradients + a_rho d rho + a_T d T, exactly,
    with a_rho = 0 (docs/regularised.md §5)."""
    import sympy as sp
    from granhydro.levels.regularised import kurtosis_flux, kurtosis_flux_gradient_parts
    parts = kurtosis_flux_gradient_parts()
    assert parts["rho"] == 0
    assert sp.simplify(kurtosis_flux(False) + sum(parts.values()) - kurtosis_flux(True)) == 0
