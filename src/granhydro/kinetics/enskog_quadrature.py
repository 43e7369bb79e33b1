"""Reference quadrature of the uniform-shear Enskog collision integral, exact in the shift.

Independent of the symbolic derivation (:mod:`granhydro.kinetics.enskog`): plain numpy on
Grad's distribution (12) (:func:`granhydro.kinetics.quadrature.grad_phi`).  In uniform shear
``u = gamma_dot y e_x`` the partner of particle 1 sits at ``r + sigma k``, where the mean
velocity is larger by ``gamma_dot sigma k_y e_x``; in the own-frame peculiar velocities
``C1, C2`` (both distributed by the homogeneous ``f``) the relative velocity at contact is

    g_s = C1 - C2 - s k_y e_x,      s = sigma gamma_dot (in units of sqrt(T): s = sigma gamma_dot/sqrt(T)),

and a collision happens at rate ``sigma^2 (g_s.k)_+`` with ``C1' = C1 - (1+e)/2 (g_s.k) k``,
``C2' = C2 + (1+e)/2 (g_s.k) k`` (the rule of the DSMC's ``kernels.shifted_collision``).
The integrals evaluated here, at ``T = 1`` in units of ``K = g0 sigma^2 n rho`` (so that they
are the ``F`` of :mod:`granhydro.homogeneous`), are

- particle frame: ``F^pf[psi] = (1/2) ∫dk ∫∫ M1 M2 phi1 phi2 (g_s.k)_+ [psi(C1') + psi(C2') - psi(C1) - psi(C2)]``,
- contact-point frame: the same with ``psi`` of ``C1 - (s/2) k_y e_x`` and ``C2 + (s/2) k_y e_x``,
- collisional stress (flux of momentum, units ``K sigma T``):
  ``P^c_ab = ((1+e)/2)(1/2) ∫dk ∫∫ M1 M2 phi1 phi2 (g_s.k)_+^2 k_a k_b``.

Method: ``G = (C1 + C2)/2`` by a tensor Gauss-Hermite rule (exact: the integrand is a
polynomial of degree <= 11 in G); for each ``k`` of a product rule on the sphere
(Gauss-Legendre in ``k_z`` x trapezoid in azimuth, spectrally convergent since the
integrand is smooth in ``k``), ``g = v k + h`` with ``h`` in the plane normal to ``k`` by a
2-D Gauss-Hermite rule (exact) and ``v`` on ``[a, a + 14]``, ``a = s k_x k_y``, by
Gauss-Legendre (the Gaussian tail beyond is below 1e-21).
"""

from __future__ import annotations

from functools import lru_cache

import math

import numpy as np
from numba import njit
from numpy.polynomial.hermite import hermgauss
from numpy.polynomial.legendre import leggauss

from .quadrature import grad_phi

__all__ = ["shifted_moments"]

_V_SPAN = 14.0


@lru_cache(maxsize=8)
def _rules(nG: int, nh: int, nv: int, nth: int, nph: int):
    x, wx = hermgauss(nG)
    GX, GY, GZ = np.meshgrid(x, x, x, indexing="ij")
    G = np.stack([GX.ravel(), GY.ravel(), GZ.ravel()], axis=-1)
    wG = np.einsum("i,j,k->ijk", wx, wx, wx).ravel()          # ∫ e^{-G^2} dG
    y, wy = hermgauss(nh)
    H1, H2 = np.meshgrid(2 * y, 2 * y, indexing="ij")        # h = 2 y: ∫ e^{-h^2/4} d^2h
    hw = np.outer(4 * wy, wy).ravel()
    h12 = np.stack([H1.ravel(), H2.ravel()], axis=-1)
    t, wt = leggauss(nv)
    # k and -k give the same integrand after exchanging the partners: k_z > 0 only, twice
    ct, wct = leggauss(nth)
    ct, wct = 0.5 * (ct + 1.0), wct
    ph = 2 * np.pi * (np.arange(nph) + 0.5) / nph
    CT, PH = np.meshgrid(ct, ph, indexing="ij")
    ST = np.sqrt(1 - CT**2)
    k = np.stack([ST * np.cos(PH), ST * np.sin(PH), CT], axis=-1).reshape(-1, 3)
    wk = np.outer(wct, np.full(nph, 2 * np.pi / nph)).ravel()  # 2 x ∫ dk over k_z > 0
    return G, wG, h12, hw, t, wt, k, wk


@njit(cache=True)
def _phi(x, y, z, P, q, a2):
    c2 = x * x + y * y + z * z
    return (1.0 + 0.5 * (P[0, 0] * x * x + P[1, 1] * y * y + P[2, 2] * z * z)
            + P[0, 1] * x * y + P[0, 2] * x * z + P[1, 2] * y * z
            + 0.2 * (c2 - 5.0) * (q[0] * x + q[1] * y + q[2] * z)
            + a2 * (1.875 - 1.25 * c2 + 0.125 * c2 * c2))


@njit(cache=True)
def _psi(x, y, z, out, sign, wgt):
    """out += sign * wgt * psi(C) for the 10 production components."""
    c2 = x * x + y * y + z * z
    f = sign * wgt
    out[0] += f * x * x
    out[1] += f * x * y
    out[2] += f * x * z
    out[3] += f * y * y
    out[4] += f * y * z
    out[5] += f * z * z
    out[6] += f * c2 * x
    out[7] += f * c2 * y
    out[8] += f * c2 * z
    out[9] += f * c2 * c2


@njit(cache=True)
def _kernel(s, beta, P, q, a2, G, wG, h12, hw, t, wt, kk, wk, span, pf, cp, Pc):
    nG = G.shape[0]
    nh = h12.shape[0]
    nv = t.shape[0]
    norm = (2.0 * np.pi) ** -3
    for ik in range(kk.shape[0]):
        k0, k1, k2 = kk[ik, 0], kk[ik, 1], kk[ik, 2]
        a = s * k0 * k1
        # orthonormal frame (e1, e2) normal to k
        if abs(k0) < 0.9:
            ax, ay, az = 1.0 - k0 * k0, -k0 * k1, -k0 * k2
        else:
            ax, ay, az = -k1 * k0, 1.0 - k1 * k1, -k1 * k2
        an = np.sqrt(ax * ax + ay * ay + az * az)
        ax, ay, az = ax / an, ay / an, az / an
        bx, by, bz = k1 * az - k2 * ay, k2 * ax - k0 * az, k0 * ay - k1 * ax
        sh = 0.5 * s * k1
        acc_pc = 0.0
        for iv in range(nv):
            v = a + 0.5 * span * (t[iv] + 1.0)
            wn = v - a
            wv = 0.5 * span * wt[iv] * np.exp(-v * v / 4.0) * wn * wk[ik] * norm
            d = beta * wn
            for ih in range(nh):
                gx = h12[ih, 0] * ax + h12[ih, 1] * bx + v * k0
                gy = h12[ih, 0] * ay + h12[ih, 1] * by + v * k1
                gz = h12[ih, 0] * az + h12[ih, 1] * bz + v * k2
                wgh = wv * hw[ih]
                for iG in range(nG):
                    x1 = G[iG, 0] + 0.5 * gx
                    y1 = G[iG, 1] + 0.5 * gy
                    z1 = G[iG, 2] + 0.5 * gz
                    x2 = G[iG, 0] - 0.5 * gx
                    y2 = G[iG, 1] - 0.5 * gy
                    z2 = G[iG, 2] - 0.5 * gz
                    W = wgh * wG[iG] * _phi(x1, y1, z1, P, q, a2) * _phi(x2, y2, z2, P, q, a2)
                    x1p, y1p, z1p = x1 - d * k0, y1 - d * k1, z1 - d * k2
                    x2p, y2p, z2p = x2 + d * k0, y2 + d * k1, z2 + d * k2
                    _psi(x1p, y1p, z1p, pf, 1.0, W)
                    _psi(x2p, y2p, z2p, pf, 1.0, W)
                    _psi(x1, y1, z1, pf, -1.0, W)
                    _psi(x2, y2, z2, pf, -1.0, W)
                    _psi(x1p - sh, y1p, z1p, cp, 1.0, W)
                    _psi(x2p + sh, y2p, z2p, cp, 1.0, W)
                    _psi(x1 - sh, y1, z1, cp, -1.0, W)
                    _psi(x2 + sh, y2, z2, cp, -1.0, W)
                    acc_pc += W * wn
        for i in range(3):
            for j in range(3):
                Pc[i, j] += acc_pc * kk[ik, i] * kk[ik, j]


def shifted_moments(s: float, e: float, Pi_hat=None, q_hat=None, alpha2: float = 0.0, *,
                    nodes: tuple[int, int, int, int, int] = (6, 7, 32, 8, 32)) -> dict:
    """Uniform-shear Enskog moments at ``T = 1``, exact in the shift ``s``, by quadrature.

    Parameters
    ----------
    s : float
        ``sigma gamma_dot / sqrt(T)``.
    e : float
        Restitution.
    Pi_hat, q_hat, alpha2
        Fields of (12) in reduced form (``Pi/p``, ``q/(rho T^1.5)``, ``alpha2``).
    nodes : tuple
        ``(G, h, v, k_theta, k_phi)`` node counts.

    Returns
    -------
    dict
        ``"pf"``, ``"cp"``: arrays (10,) in units of ``K T^((d+1)/2)``;
        ``"Pc"``: 3x3 array in units of ``K sigma T``.
    """
    Pi_hat = np.zeros((3, 3)) if Pi_hat is None else np.ascontiguousarray(Pi_hat, dtype=float)
    q_hat = np.zeros(3) if q_hat is None else np.ascontiguousarray(q_hat, dtype=float)
    G, wG, h12, hw, t, wt, kk, wk = _rules(*nodes)
    pf = np.zeros(10)
    cp = np.zeros(10)
    Pc = np.zeros((3, 3))
    beta = 0.5 * (1.0 + e)
    _kernel(float(s), beta, Pi_hat, q_hat, float(alpha2), G, wG, h12, hw, t, wt, kk, wk,
            _V_SPAN, pf, cp, Pc)
    return {"pf": 0.5 * pf, "cp": 0.5 * cp, "Pc": 0.5 * beta * Pc}


@njit(cache=True)
def _pair_stress(v, shift, n_samples, seed, out, out2):
    np.random.seed(seed)
    N = v.shape[0]
    for _ in range(n_samples):
        i = np.random.randint(N)
        j = np.random.randint(N - 1)
        if j >= i:
            j += 1
        ct = 2.0 * np.random.random() - 1.0
        ph = 2.0 * np.pi * np.random.random()
        st = np.sqrt(1.0 - ct * ct)
        k0, k1, k2 = st * np.cos(ph), st * np.sin(ph), ct
        gk = (v[i, 0] - v[j, 0] - shift * k1) * k0 + (v[i, 1] - v[j, 1]) * k1 \
            + (v[i, 2] - v[j, 2]) * k2
        if gk <= 0.0:
            continue
        g2 = gk * gk
        kk = (k0 * k0, k0 * k1, k0 * k2, k1 * k1, k1 * k2, k2 * k2)
        for a in range(6):
            x = g2 * kk[a]
            out[a] += x
            out2[a] += x * x


def collisional_stress_of_samples(v: np.ndarray, *, shift: float, e: float, n: float,
                                  sigma: float = 1.0, m: float = 1.0, g0: float = 1.0,
                                  n_samples: int = 1_000_000, seed: int = 0
                                  ) -> tuple[np.ndarray, np.ndarray]:
    """Enskog collisional stress of an empirical velocity distribution (uniform shear).

    ``P^c_ab = g0 m sigma^3 n^2 (1+e)/4 ∫dk <(g_s.k)_+^2 k_a k_b>_pairs`` with
    ``g_s = C_i - C_j - shift k_y e_x`` (``shift = gamma_dot sigma``), estimated by Monte
    Carlo over random pairs of the sample ``v`` (peculiar velocities, shape (N, 3)) and
    uniform ``k``: the collisional momentum transfer the shifted collision rule of a DSMC
    makes, on average, with that velocity distribution (molecular chaos).

    Returns
    -------
    (P, err) : (3, 3) arrays
        Estimate and its Monte Carlo standard error.
    """
    v = np.ascontiguousarray(v, dtype=float)
    out = np.zeros(6)
    out2 = np.zeros(6)
    _pair_stress(v, float(shift), int(n_samples), int(seed), out, out2)
    mean = out / n_samples
    err = np.sqrt(np.maximum(out2 / n_samples - mean**2, 0.0) / n_samples)
    pref = g0 * m * sigma**3 * n * n * (1.0 + e) / 4.0 * 4.0 * np.pi
    P = np.empty((3, 3))
    E = np.empty((3, 3))
    for (a, b), x, dx in zip(((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), mean, err):
        P[a, b] = P[b, a] = pref * x
        E[a, b] = E[b, a] = pref * dx
    return P, E


# ----------------------------------------------------------------------------------------
# Two different Grad distributions (the fields at the two centres): direct quadrature
# ----------------------------------------------------------------------------------------
@njit(cache=True)
def _pair_kernel(k, n1, u1, T1, P1, q1, a21, n2, u2, T2, P2, q2, a22, beta, mode,
                 xG, wG, xh, wh, tv, wv, out):
    """out += ∫∫ (g.k)_+ f1(c1) f2(c2) Delta psi (10 components) for one unit vector k.

    ``mode`` 0: symmetric change (E2); 1: change of particle 1 (E3); 2: out[0] += the
    moment of (g.k) (the momentum transfer of (E3) is ``-beta (g.k) k``).

    With V = T1 + T2: g = c1 - c2 ~ N(u1 - u2, V) and G' = (T2 c1 + T1 c2)/V ~
    N((T2 u1 + T1 u2)/V, T1 T2/V) are independent; G' and the part of g normal to k by
    Gauss-Hermite (exact for the polynomial factors), v = g.k > 0 by Gauss-Legendre over
    +-10 standard deviations of its Gaussian.
    """
    V = T1 + T2
    VG = T1 * T2 / V
    a = T1 / V
    b = T2 / V
    mG = (T2 * u1 + T1 * u2) / V
    mg = u1 - u2
    mk = mg[0] * k[0] + mg[1] * k[1] + mg[2] * k[2]
    mperp = mg - mk * k
    if abs(k[0]) < 0.9:
        e1 = np.array([1.0 - k[0] * k[0], -k[0] * k[1], -k[0] * k[2]])
    else:
        e1 = np.array([-k[1] * k[0], 1.0 - k[1] * k[1], -k[1] * k[2]])
    e1 /= np.sqrt(e1[0] ** 2 + e1[1] ** 2 + e1[2] ** 2)
    e2 = np.array([k[1] * e1[2] - k[2] * e1[1], k[2] * e1[0] - k[0] * e1[2],
                   k[0] * e1[1] - k[1] * e1[0]])
    sG = np.sqrt(2.0 * VG)
    sg = np.sqrt(2.0 * V)
    sd = np.sqrt(V)
    lo = max(0.0, mk - 10.0 * sd)
    hi = max(lo, mk + 10.0 * sd)
    half = 0.5 * (hi - lo)
    s1 = 1.0 / np.sqrt(T1)
    s2 = 1.0 / np.sqrt(T2)
    norm = n1 * n2 * np.pi ** -1.5 / np.pi / np.sqrt(2.0 * np.pi * V)
    nG = xG.shape[0]
    c1 = np.empty(3)
    c2 = np.empty(3)
    for iv in range(tv.shape[0]):
        v = lo + half * (tv[iv] + 1.0)
        wvv = half * wv[iv] * np.exp(-(v - mk) ** 2 / (2.0 * V)) * v * norm
        d = beta * v
        for ih in range(xh.shape[0]):
            h1 = mperp[0] + sg * (xh[ih, 0] * e1[0] + xh[ih, 1] * e2[0])
            h2 = mperp[1] + sg * (xh[ih, 0] * e1[1] + xh[ih, 1] * e2[1])
            h3 = mperp[2] + sg * (xh[ih, 0] * e1[2] + xh[ih, 1] * e2[2])
            # only the part normal to k of mperp + ...: e1, e2 are normal to k
            g0 = v * k[0] + h1
            g1 = v * k[1] + h2
            g2 = v * k[2] + h3
            wgh = wvv * wh[ih]
            for i0 in range(nG):
                for i1 in range(nG):
                    for i2 in range(nG):
                        G0 = mG[0] + sG * xG[i0]
                        G1 = mG[1] + sG * xG[i1]
                        G2 = mG[2] + sG * xG[i2]
                        W = wgh * wG[i0] * wG[i1] * wG[i2]
                        c1[0] = G0 + a * g0
                        c1[1] = G1 + a * g1
                        c1[2] = G2 + a * g2
                        c2[0] = G0 - b * g0
                        c2[1] = G1 - b * g1
                        c2[2] = G2 - b * g2
                        W *= _phi((c1[0] - u1[0]) * s1, (c1[1] - u1[1]) * s1,
                                  (c1[2] - u1[2]) * s1, P1, q1, a21)
                        W *= _phi((c2[0] - u2[0]) * s2, (c2[1] - u2[1]) * s2,
                                  (c2[2] - u2[2]) * s2, P2, q2, a22)
                        if mode == 2:
                            out[0] += W * v
                            continue
                        _psi(c1[0] - d * k[0], c1[1] - d * k[1], c1[2] - d * k[2], out, 1.0, W)
                        _psi(c1[0], c1[1], c1[2], out, -1.0, W)
                        if mode == 0:
                            _psi(c2[0] + d * k[0], c2[1] + d * k[1], c2[2] + d * k[2], out,
                                 1.0, W)
                            _psi(c2[0], c2[1], c2[2], out, -1.0, W)


def _grad_state(fields: dict) -> tuple:
    """(n, u, T, Pi_hat, q_hat, alpha2) of a dict with keys r, T, ux, uy, pxx, pxy, pyy, qx, qy, a2."""
    P = np.array([[fields["pxx"], fields["pxy"], 0.0],
                  [fields["pxy"], fields["pyy"], 0.0],
                  [0.0, 0.0, -fields["pxx"] - fields["pyy"]]])
    return (1.0 + fields["r"], np.array([fields["ux"], fields["uy"], 0.0]),
            1.0 + fields["T"], P, np.array([fields["qx"], fields["qy"], 0.0]), fields["a2"])


def two_point_couette(profile, lam: float, e: float, *, nodes=(6, 7, 28, 8, 16),
                      flux_mu_nodes: int = 4, g0_profile=None) -> tuple[np.ndarray, np.ndarray]:
    """Couette source (E2) and y-flux (E3) by direct quadrature between two Grad distributions.

    Parameters
    ----------
    profile : callable
        ``profile(y)`` -> dict of the quantities of :data:`granhydro.kinetics.enskog.COUETTE_VARYING`
        at ``y`` (in units of the gradient length): ``r = rho/rho(0) - 1``, ``T = T/T(0) - 1``,
        ``ux, uy`` (over sqrt(T(0))) and the reduced fields ``pxx, pxy, pyy, qx, qy, a2``.
    lam : float
        ``sigma`` over the gradient length: the centres sit at ``y = -+ lam k_y/2`` (source)
        and ``(mu -+ 1/2) lam k_y`` (flux).
    e : float
        Restitution.
    nodes : tuple
        ``(G, h, v, k_theta, k_phi)``.
    g0_profile : callable, optional
        ``g0(y)/g0(0)``, the pair correlation at the pair's midpoint (the contact point: ``0``
        for the source, ``mu lam k_y`` for the flux); default 1 everywhere.

    Returns
    -------
    chi : ndarray (7,)
        xx, xy, yy, zz, xbb, ybb, aabb (units of the generated ``couette_kernel``).
    theta : ndarray (9,)
        theta_y of C_x, C_y, xx, xy, yy, zz, xbb, ybb, aabb.
    """
    nG, nh, nv, nth, nph = nodes
    xG, wG = hermgauss(nG)
    y, wy = hermgauss(nh)
    Y1, Y2 = np.meshgrid(y, y, indexing="ij")
    xh = np.ascontiguousarray(np.stack([Y1.ravel(), Y2.ravel()], axis=-1))
    wh = np.outer(wy, wy).ravel()
    tv, wv = leggauss(nv)
    beta = 0.5 * (1.0 + e)
    ct, wct = leggauss(nth)
    ph = 2 * np.pi * (np.arange(nph) + 0.5) / nph
    chi = np.zeros(10)
    th = np.zeros(10)
    thC = np.zeros(2)
    tm, wm = leggauss(flux_mu_nodes)
    mus = 0.25 * (tm + 1.0)
    wms = 0.25 * wm
    for c, wc in zip(ct, wct):
        st = math.sqrt(1 - c * c)
        for p in ph:
            k = np.array([st * math.cos(p), st * math.sin(p), c])
            wk = wc * 2 * np.pi / nph
            # source: centres at -+ lam k/2 (full sphere; k and -k both included)
            s1 = _grad_state(profile(-0.5 * lam * k[1]))
            s2 = _grad_state(profile(0.5 * lam * k[1]))
            acc = np.zeros(10)
            _pair_kernel(k, *s1, *s2, beta, 0, xG, wG, xh, wh, tv, wv, acc)
            chi += 0.5 * wk * acc * (1.0 if g0_profile is None else g0_profile(0.0))
            # flux: -∫dk k_y ∫_0^1/2 dmu, one-sided change of particle 1
            for mu, w_mu in zip(mus, wms):
                s1 = _grad_state(profile((mu - 0.5) * lam * k[1]))
                s2 = _grad_state(profile((mu + 0.5) * lam * k[1]))
                acc = np.zeros(10)
                _pair_kernel(k, *s1, *s2, beta, 1, xG, wG, xh, wh, tv, wv, acc)
                gm = 1.0 if g0_profile is None else g0_profile(mu * lam * k[1])
                th -= gm * wk * w_mu * k[1] * acc
                thC -= gm * wk * w_mu * k[1] * _momentum_one_sided(k, s1, s2, beta, xG, wG, xh,
                                                                   wh, tv, wv)
    sel = [0, 1, 3, 5, 6, 7, 9]
    return chi[sel], np.concatenate([thC, th[sel]])


def _momentum_one_sided(k, s1, s2, beta, xG, wG, xh, wh, tv, wv):
    """(psi1' - psi1) for psi = C_x, C_y: -beta (g.k) k_a, from the C_xx, C_xy moments' rule."""
    acc = np.zeros(10)
    _pair_kernel(k, *s1, *s2, beta, 2, xG, wG, xh, wh, tv, wv, acc)
    return -beta * acc[0] * np.array([k[0], k[1]])
