"""Enskog (finite-size) collisional productions and fluxes of Grad's distribution (12).

Symbolic derivation (sympy; imported only by the regeneration command and the tests).
The runtime kernels are in :mod:`granhydro.kinetics._enskog_generated` (written by
:func:`generate_source`), wrapped by :mod:`granhydro.kinetics.enskog_sources`.

The Enskog collision term and its split into a source and a flux
-----------------------------------------------------------------
For a moment ``psi(c)`` of the lab velocity, with the pair correlation ``g0`` at contact and
``k`` the unit vector from centre 1 to centre 2 (particle 2 at ``r + sigma k``; a collision
needs ``g.k > 0``, ``g = c1 - c2``), the collisional change of ``n <psi>`` at ``r`` is exactly

    ∫ psi(c1) J_E dc1 = sigma^2 ∫dk B_k(r),
    B_k(x) = ∫∫ (g.k)_+ g0 f(x, c1) f(x + sigma k, c2) [psi(c1') - psi(c1)].

With ``D_k(x) = B_k(x - sigma k/2)`` (the pair centred on ``x``) and
``D_k(r + sigma k/2) - D_k(r) = div(sigma k ∫_0^{1/2} D_k(r + mu sigma k) dmu)`` this is

    ∫ psi J_E = chi[psi] - div theta[psi],                                             (E1)
    chi[psi]   = (sigma^2/2) ∫dk ∫∫ (g.k)_+ g0 f(r - sigma k/2, c1) f(r + sigma k/2, c2)
                 [psi(c1') + psi(c2') - psi(c1) - psi(c2)],                            (E2)
    theta_j[psi] = -sigma^3 ∫dk k_j ∫_0^{1/2} dmu ∫∫ (g.k)_+ g0
                 f(r + (mu - 1/2) sigma k, c1) f(r + (mu + 1/2) sigma k, c2) [psi(c1') - psi(c1)],  (E3)

an identity (no approximation) for every ``psi``; ``g0`` is taken at the pair's midpoint
(``r`` in (E2); in (E3) its midpoint variation is of second order in the balance laws and
dropped).  ``theta[m c]`` is the collisional stress ``P^c``.  The split into source and flux
is a convention for a non-conserved ``psi`` (another one moves a divergence between them);
only ``chi - div theta`` enters the balance laws, and it is convention-free.

Frames.  ``chi`` with ``psi(c - u(r))`` for *both* partners is the production in the frame of
the contact point ("contact-point frame", ``cp``); this is what the lab-frame (conservative)
moment equations need, ``chi[psi(c)] = chi_cp[psi(u(r) + C)]``.  The kinetic balance of a
peculiar moment of each particle about its *own* mean velocity ("particle frame", ``pf``)
needs ``∫ psi(c1 - u(r)) J_E dc1`` instead.  In uniform shear every flux is uniform, and
the two differ exactly by the work of the collisional stress,

    aleph^pf_ab = chi^cp_ab - (P^c_ak u_b,k + P^c_bk u_a,k),                           (E4)

so ``aleph^pf_aa = -2 (dissipation) - 2 P^c : grad u`` (the heating by the collisional
stress) while ``chi^cp_aa`` is the dissipation alone.

Gradient expansion
------------------
Each ``f(r + d)`` is Grad's distribution with the local fields at ``r + d``; its Taylor
expansion to second order in ``d`` is, in the reduced velocity ``c = (c_lab - u(r))/sqrt(T(r))``,
``f/(n T^-1.5 M(c)) = P_0 + P_1 + P_2``, polynomials in ``c`` whose coefficients are the fields
``pi = Pi/p``, ``qh = q/(rho T^1.5)``, ``alpha2`` at ``r`` and the dimensionless gradients
``sigma d rho/rho``, ``sigma d T/T``, ``sigma d u/sqrt(T)``, ``sigma d pi``, ``sigma d qh``,
``sigma d alpha2`` (and second derivatives).  The pair products are integrated exactly.

Exact integration (why it is fast)
----------------------------------
In the Hermite basis ``He_alpha(c)`` the centre-of-mass integral collapses axis by axis:
with ``c1 = G + g/2``, ``c2 = G - g/2``, ``G ~ N(0, I/2)``,

    E_G[He_a(G + x/2) He_b(G - x/2) G^n] = w_{a,b,n}(x)                               (E5)

is a 1-D polynomial (cached).  A collision moment of ``He_alpha(c1) He_beta(c2) k^kappa``
is then ``sum_J sum_mu prod_i w_{alpha_i beta_i J_i}[mu_i] T_J(mu)`` with
``Delta psi = sum_J G^J D_J(g, k, w)`` and ``T_J(mu)`` the (g, k, w) moment of ``g^mu D_J``,
evaluated with the steps 3-5 of :mod:`granhydro.kinetics.collision` (exact rational
arithmetic; ``sqrt(pi)`` carried separately).

Uniform shear
-------------
With ``u = gamma_dot y e_x`` the only gradient is ``s = sigma gamma_dot/sqrt(T)``; the
particle-frame production is exactly the Boltzmann integral with the relative velocity
``g = C1 - C2 - s sqrt(T) k_y e_x`` (the dilute-Enskog shift of the DSMC), both particles
keeping their own peculiar velocity.  Its Taylor coefficients in ``s`` come from the gradient
expansion (:func:`usf_one_particle`: the all-order Hermite shift), entire in ``s``; the
series to ``s^10`` is the exact shift for ``s <= 1`` (checked against the independent
quadrature of :mod:`granhydro.kinetics.enskog_quadrature`).
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache
from typing import Callable, Iterable

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import ring

from . import collision as col
from .collision import R, GR, GV, KV, w as W, e as E_SYM, BETA

# ----------------------------------------------------------------------------------------
# exact rational helpers
# ----------------------------------------------------------------------------------------
Q0 = QQ(0)
Q1 = QQ(1)


def _binom(n: int, k: int) -> int:
    return math.comb(n, k) if 0 <= k <= n else 0


@lru_cache(maxsize=None)
def _hermite_1d(n: int) -> tuple[tuple[int, QQ], ...]:
    """Probabilists' Hermite polynomial He_n(x) as ((power, coeff), ...)."""
    out = []
    for j in range(n // 2 + 1):
        c = (-1) ** j * math.factorial(n) // (math.factorial(j) * math.factorial(n - 2 * j) * 2**j)
        out.append((n - 2 * j, QQ(c)))
    return tuple(out)


@lru_cache(maxsize=None)
def _monomial_to_hermite_1d(n: int) -> tuple[tuple[int, QQ], ...]:
    """x^n = sum_j n!/(j! (n-2j)! 2^j) He_{n-2j}(x)."""
    out = []
    for j in range(n // 2 + 1):
        c = math.factorial(n) // (math.factorial(j) * math.factorial(n - 2 * j) * 2**j)
        out.append((n - 2 * j, QQ(c)))
    return tuple(out)


def _gauss_half(n: int) -> QQ:
    """E[G^n] for G ~ N(0, 1/2)."""
    return col._gauss_half(n)


@lru_cache(maxsize=None)
def _axis_w(a: int, b: int, n: int) -> tuple[tuple[int, QQ], ...]:
    """(E5): E_G[He_a(G + x/2) He_b(G - x/2) G^n] as ((power of x, coeff), ...)."""
    # polynomial in (G, x) as dict (pG, px) -> coeff
    poly: dict[tuple[int, int], QQ] = {}
    for pa, ca in _hermite_1d(a):
        for pb, cb in _hermite_1d(b):
            # (G + x/2)^pa (G - x/2)^pb G^n
            for i in range(pa + 1):
                ci = QQ(_binom(pa, i)) * QQ(1, 2 ** (pa - i))
                for j in range(pb + 1):
                    cj = QQ(_binom(pb, j)) * QQ((-1) ** (pb - j), 2 ** (pb - j))
                    key = (i + j + n, (pa - i) + (pb - j))
                    poly[key] = poly.get(key, Q0) + ca * cb * ci * cj
    out: dict[int, QQ] = {}
    for (pg, px), c in poly.items():
        if c == 0:
            continue
        m = _gauss_half(pg)
        if m == 0:
            continue
        out[px] = out.get(px, Q0) + c * m
    return tuple(sorted((p, c) for p, c in out.items() if c != 0))


# ----------------------------------------------------------------------------------------
# (g, k, w) moments: steps 3-5 of collision.integrate, cached per monomial
# ----------------------------------------------------------------------------------------
def _dfact(n: int) -> int:
    return col._dfact(n)


@lru_cache(maxsize=None)
def _m2(n: int) -> int:
    """E[X^n] for X ~ N(0, 2): n!/(n/2)! for even n, else 0."""
    return 0 if n % 2 else math.factorial(n) // math.factorial(n // 2)


@lru_cache(maxsize=None)
def _htilde(m: int) -> tuple[tuple[int, int], ...]:
    """d^m/dtau^m exp(tau v - tau^2) at 0 = m! sum_j (-1)^j v^(m-2j)/((m-2j)! j!)."""
    return tuple((m - 2 * j, (-1) ** j * math.factorial(m) // (math.factorial(m - 2 * j) * math.factorial(j)))
                 for j in range(m // 2 + 1))


@lru_cache(maxsize=None)
def _H(nu: tuple[int, int, int], kap: tuple[int, int, int], p: int) -> tuple[QQ, QQ]:
    """∫∫∫ (g.k)_+ M1 M2 g^nu k^kap (g.k)^p  =  2 sqrt(pi) (A + sqrt(pi) B); returns (A, B).

    For fixed ``k`` write ``g = v k + h``, ``h ~ N(0, 2 (I - k k))``; then
    ``E_h[g^nu] = d^nu/dl^nu [exp(l^2) exp(v (l.k) - (l.k)^2)]_(l=0)
    = sum_{nu'' <= nu} binom(nu, nu'') E[X^(nu - nu'')] k^nu'' htilde_|nu''|(v)``
    (``X ~ N(0, 2 I)``), followed by the sphere moments of ``k`` and the half-line moments
    of ``v`` (steps 4-5 of :mod:`granhydro.kinetics.collision`).
    """
    A = Q0
    B = Q0
    ranges = [range(0, nu[i] + 1, 2) for i in range(3)]
    for r0 in ranges[0]:
        for r1 in ranges[1]:
            for r2 in ranges[2]:
                # nu'' = nu - r (r even per axis)
                n0, n1, n2 = nu[0] - r0, nu[1] - r1, nu[2] - r2
                a, b, c = n0 + kap[0], n1 + kap[1], n2 + kap[2]
                if a % 2 or b % 2 or c % 2:
                    continue
                pref = (_binom(nu[0], r0) * _binom(nu[1], r1) * _binom(nu[2], r2)
                        * _m2(r0) * _m2(r1) * _m2(r2))
                s = QQ(pref * _dfact(a - 1) * _dfact(b - 1) * _dfact(c - 1), _dfact(a + b + c + 1))
                for vp, hc in _htilde(n0 + n1 + n2):
                    ra, rb = col._w_moment(vp + p)
                    if ra:
                        A += s * hc * ra
                    if rb:
                        B += s * hc * rb
    return A, B


@lru_cache(maxsize=None)
def _H_isserlis(nu, kap, p):
    """Reference form of :func:`_H` through collision._g_monomial (tests only)."""
    A = Q0
    B = Q0
    for (wp, a, b, c), hc in col._g_monomial(nu):
        s = col._sphere(a + kap[0], b + kap[1], c + kap[2])
        if s == 0:
            continue
        ra, rb = col._w_moment(wp + p)
        if ra:
            A += hc * s * ra
        if rb:
            B += hc * s * rb
    return A, B


def _split_G(poly) -> dict[tuple[int, int, int], list]:
    """Group the terms of a ring element of R by their G exponent.

    Returns ``{J: [(gexp, kexp, wpow, epow, coeff), ...]}``.
    """
    out: dict[tuple[int, int, int], list] = {}
    for mon, c in poly.terms():
        J = mon[0:3]
        out.setdefault(J, []).append((mon[3:6], mon[6:9], mon[9], mon[10], c))
    return out


#: common denominator of the (g, k, w) moments: every one is 2^a times an odd divisor of
#: (K + 1)!! for the total k-degree K (sphere moments; Gamma(j + 1/2) and Delta psi only add
#: powers of 2), so integer arithmetic scaled by _DEN is exact (checked when scaling)
_DEN = 2**96 * col._dfact(61)
#: dyadic per-axis coefficients are integers once scaled by 2^_WBITS
_WBITS = 48
_NE = 9  # powers of e kept (Delta psi of degree 4 carries beta^4; products stay below)


def _to_int(x: QQ, den: int) -> int:
    num = int(x.numerator) * den
    d = int(x.denominator)
    if num % d:
        raise ArithmeticError("scaling denominator too small for an exact integer")
    return num // d


@lru_cache(maxsize=None)
def _h_poly(nu: int) -> tuple[tuple[int, QQ], ...]:
    """h_nu(x) = d^nu/dtau^nu exp(tau x/2 - tau^2/4) at 0 = nu! sum_j (x/2)^(nu-2j) (-1/4)^j/((nu-2j)! j!)."""
    out = []
    for j in range(nu // 2 + 1):
        c = QQ(math.factorial(nu), math.factorial(nu - 2 * j) * math.factorial(j)) \
            * QQ(1, 2 ** (nu - 2 * j)) * QQ(-1, 4) ** j
        out.append((nu - 2 * j, c))
    return tuple(out)


@lru_cache(maxsize=None)
def _axis_h(a: int, b: int, n: int) -> tuple[tuple[int, QQ], ...]:
    """(E5) in the basis h_nu: ``E_G[He_a(G + x/2) He_b(G - x/2) G^n] = sum_nu C_nu h_nu(x)``.

    From the generating function ``E_G[exp(t c1 - t^2/2 + u c2 - u^2/2 + l G) | x]
    = exp((t-u) x/2 - (t-u)^2/4) exp(l (t+u)/2 + l^2/4)``: with ``m = n - 2j``,
    ``nu = a + b - m`` and ``C = a! b! n!/(j! m! 2^m 4^j) sum_i binom(m, i) (-1)^(b-m+i)
    / ((a-i)! (b-m+i)!)``.
    """
    out = []
    for j in range(n // 2 + 1):
        m = n - 2 * j
        nu = a + b - m
        if nu < 0:
            continue
        tot = Q0
        for i in range(m + 1):
            if i > a or b - m + i < 0:
                continue
            tot += QQ(_binom(m, i) * (-1) ** (b - m + i),
                      math.factorial(a - i) * math.factorial(b - m + i))
        if tot == 0:
            continue
        c = tot * QQ(math.factorial(a) * math.factorial(b) * math.factorial(n),
                     math.factorial(j) * math.factorial(m) * 2**m * 4**j)
        out.append((nu, c))
    return tuple(out)


@lru_cache(maxsize=None)
def _axis_h_int(a: int, b: int, n: int) -> tuple[tuple[int, int], ...]:
    return tuple((nu, _to_int(c, 2**_WBITS)) for nu, c in _axis_h(a, b, n))


@lru_cache(maxsize=None)
def _h_int(nu: int) -> tuple[tuple[int, int], ...]:
    return tuple((p, _to_int(c, 2**_WBITS)) for p, c in _h_poly(nu))


class CollisionFunctional:
    """Exact collision moments ``∫∫∫ (g.k)_+ M1 M2 He_alpha(c1) He_beta(c2) k^kappa Delta``.

    ``Delta`` is a fixed ring element of :data:`collision.R` (polynomial in G, g, k, w, e),
    e.g. ``psi(c1') + psi(c2') - psi(c1) - psi(c2)``.  Values are polynomials in e, returned
    as ``(A, B)`` dicts ``{e power: QQ}`` with the moment ``= 2 sqrt(pi) (A + sqrt(pi) B)``.

    Work: ``Delta = sum_J G^J D_J``; per axis the centre-of-mass average is a short sum of
    ``h_nu(g_i)`` (:func:`_axis_h`), so a moment is a sum of cached
    ``Th_J(nu) = <h_nu(g) D_J k^kappa>``; those are sums of ``T_J(mu) = <g^mu D_J k^kappa>``
    (:func:`_H`).  All inner sums are integers scaled by a common denominator (exact).
    """

    def __init__(self, delta) -> None:
        self.groups = _split_G(delta)
        self._T: dict = {}
        self._Th: dict = {}
        self._K: dict = {}

    def _Tmu(self, J, kap, mu):
        key = (J, kap, mu)
        v = self._T.get(key)
        if v is not None:
            return v
        acc = [0] * (2 * _NE)
        for gexp, kexp, wp, ep, c in self.groups[J]:
            a, b = _H((gexp[0] + mu[0], gexp[1] + mu[1], gexp[2] + mu[2]),
                      (kexp[0] + kap[0], kexp[1] + kap[1], kexp[2] + kap[2]), wp)
            if a:
                acc[ep] += _to_int(c * a, _DEN)
            if b:
                acc[_NE + ep] += _to_int(c * b, _DEN)
        v = tuple(acc) if any(acc) else ()
        self._T[key] = v
        return v

    def _Thnu(self, J, kap, nu):
        key = (J, kap, nu)
        v = self._Th.get(key)
        if v is not None:
            return v
        acc = [0] * (2 * _NE)
        for p0, c0 in _h_int(nu[0]):
            for p1, c1 in _h_int(nu[1]):
                c01 = c0 * c1
                for p2, c2 in _h_int(nu[2]):
                    T = self._Tmu(J, kap, (p0, p1, p2))
                    if not T:
                        continue
                    cc = c01 * c2
                    for i in range(2 * _NE):
                        if T[i]:
                            acc[i] += cc * T[i]
        v = tuple(acc) if any(acc) else ()
        self._Th[key] = v
        return v

    def moment(self, alpha: tuple[int, int, int], beta: tuple[int, int, int],
               kap: tuple[int, int, int]) -> tuple[dict, dict]:
        """The collision moment of ``He_alpha(c1) He_beta(c2) k^kap``, as (A, B) in e."""
        key = (alpha, beta, kap)
        v = self._K.get(key)
        if v is not None:
            return v
        acc = [0] * (2 * _NE)
        for J in self.groups:
            h0 = _axis_h_int(alpha[0], beta[0], J[0])
            h1 = _axis_h_int(alpha[1], beta[1], J[1])
            h2 = _axis_h_int(alpha[2], beta[2], J[2])
            for n0, c0 in h0:
                for n1, c1 in h1:
                    c01 = c0 * c1
                    for n2, c2 in h2:
                        T = self._Thnu(J, kap, (n0, n1, n2))
                        if not T:
                            continue
                        cc = c01 * c2
                        for i in range(2 * _NE):
                            if T[i]:
                                acc[i] += cc * T[i]
        den = _DEN * 2 ** (6 * _WBITS)
        A = {i: QQ(x, den) for i, x in enumerate(acc[:_NE]) if x}
        B = {i: QQ(x, den) for i, x in enumerate(acc[_NE:]) if x}
        v = (A, B)
        self._K[key] = v
        return v


# ----------------------------------------------------------------------------------------
# Delta psi
# ----------------------------------------------------------------------------------------
# ----------------------------------------------------------------------------------------
# Single-particle expansion f(r + d) / (n T^-1.5 M(c)) to second order in d
# ----------------------------------------------------------------------------------------
#: names of the fields of (12) in reduced form (pi = Pi/p with pi_zz = -pi_xx - pi_yy,
#: qh = q/(rho T^1.5), alpha2)
FIELDS = ("pxx", "pxy", "pxz", "pyy", "pyz", "qx", "qy", "qz", "a2")
#: quantities whose variation along d enters f: rho, T (relative), u (over sqrt T), fields
VARYING = ("r", "T", "ux", "uy", "uz") + FIELDS

_E_NAMES = (["c1", "c2", "c3", "eps"] + list(FIELDS) + [v + "_1" for v in VARYING]
            + [v + "_2" for v in VARYING])
RX, *_RX_GENS = ring(",".join(_E_NAMES), QQ)
_RXG = dict(zip(_E_NAMES, _RX_GENS))
_EPS_INDEX = 3


def _trunc(p, order: int):
    """Drop the terms of ``p`` (ring RX) of order > ``order`` in eps."""
    return RX({m: c for m, c in p.terms() if m[_EPS_INDEX] <= order})


def _pi_matrix(get):
    xx, xy, xz, yy, yz = (get(n) for n in ("pxx", "pxy", "pxz", "pyy", "pyz"))
    return ((xx, xy, xz), (xy, yy, yz), (xz, yz, -xx - yy))


@lru_cache(maxsize=None)
def particle_expansion(order: int = 2) -> dict[int, dict]:
    """Taylor expansion of Grad's f along a displacement, per order in eps.

    Returns ``{n: {alpha: poly}}``: the coefficient of ``eps^n`` of
    ``f(r + eps d)/(n(r) T(r)^-1.5 M(c))`` in the Hermite basis ``He_alpha(c)``, where
    ``poly`` is an element of ring :data:`RX` in the fields at ``r`` and the symbols
    ``X_1`` (first-order change ``d.grad X``) and ``X_2`` (``(1/2) d d : grad grad X``) of the
    quantities :data:`VARYING` (``r``: rho/rho(r) - 1, ``T``: T/T(r) - 1, ``u``: (u - u(r))/sqrt(T(r))).
    """
    g = _RXG
    eps = g["eps"]
    c = (g["c1"], g["c2"], g["c3"])
    r1, r2 = g["r_1"], g["r_2"]
    t1, t2 = g["T_1"], g["T_2"]
    u1 = (g["ux_1"], g["uy_1"], g["uz_1"])
    u2 = (g["ux_2"], g["uy_2"], g["uz_2"])
    N = order
    # exponent E = ln rho~ - (3/2) ln T~ + c^2/2 - |c - u~|^2/(2 T~), order by order
    cu1 = sum(ci * ui for ci, ui in zip(c, u1))
    cu2 = sum(ci * ui for ci, ui in zip(c, u2))
    c2 = sum(ci * ci for ci in c)
    uu1 = sum(ui * ui for ui in u1)
    E1 = r1 - QQ(3, 2) * t1 + c2 * t1 / 2 + cu1
    E2 = (r2 - r1**2 / 2 - QQ(3, 2) * (t2 - t1**2 / 2)
          - c2 / 2 * (t1**2 - t2) + cu2 - uu1 / 2 - t1 * cu1)
    expE = RX.one + eps * E1
    if N >= 2:
        expE += eps**2 * (E2 + E1**2 / 2)
    # reduced argument of Phi: chat = (c - u~) T~^-1/2
    isq = RX.one - eps * t1 / 2 + eps**2 * (QQ(3, 8) * t1**2 - t2 / 2)
    ch = tuple(_trunc((ci - eps * a - eps**2 * b) * isq, N) for ci, a, b in zip(c, u1, u2))
    ch2 = _trunc(sum(x * x for x in ch), N)

    def fld(name):
        return g[name] + eps * g[name + "_1"] + eps**2 * g[name + "_2"]

    pim = _pi_matrix(fld)
    phi = RX.zero
    for i in range(3):
        for j in range(3):
            phi += _trunc(pim[i][j] * ch[i] * ch[j], N) / 2
    qv = (fld("qx"), fld("qy"), fld("qz"))
    for i in range(3):
        phi += _trunc(qv[i] * _trunc((ch2 - 5) * ch[i], N), N) / 5
    phi += _trunc(fld("a2") * (QQ(15, 8) - QQ(5, 4) * ch2 + _trunc(ch2 * ch2, N) / 8), N)
    P = _trunc(expE * _trunc(RX.one + phi, N), N)
    # split by eps order and convert velocity monomials to Hermite polynomials
    out: dict[int, dict] = {n: {} for n in range(N + 1)}
    for mon, coeff in P.terms():
        n = mon[_EPS_INDEX]
        rest = (0, 0, 0, 0) + mon[4:]
        cpoly = RX({rest: coeff})
        for h0, a0 in _monomial_to_hermite_1d(mon[0]):
            for h1, a1 in _monomial_to_hermite_1d(mon[1]):
                for h2, a2 in _monomial_to_hermite_1d(mon[2]):
                    key = (h0, h1, h2)
                    d = out[n]
                    d[key] = d.get(key, RX.zero) + cpoly * (a0 * a1 * a2)
    for n in out:
        out[n] = {k: v for k, v in out[n].items() if v}
    return out


# ----------------------------------------------------------------------------------------
# Geometries: which fields are present and which gradients act (all dimensionless, sigma = 1)
# ----------------------------------------------------------------------------------------
class Geometry:
    """Fields and gradients of one flow class, and the parameter ring they live in.

    Parameters
    ----------
    fields : sequence of str
        Names (from :data:`FIELDS`) of the fields kept; the others are zero.
    first : dict
        ``{quantity: [(direction, symbol), ...]}``: ``d_j quantity`` (times sigma, reduced) is
        the parameter ``symbol``; quantities from :data:`VARYING`.
    second : dict
        ``{quantity: [((j, l), symbol), ...]}`` with ``j <= l``: ``d_j d_l quantity`` (times
        sigma^2) is ``symbol``.
    """

    def __init__(self, name: str, fields: Iterable[str], first: dict, second: dict | None = None):
        self.name = name
        self.fields = tuple(fields)
        self.first = {k: list(v) for k, v in first.items()}
        self.second = {k: list(v) for k, v in (second or {}).items()}
        syms = list(self.fields)
        for v in VARYING:
            for _, s in self.first.get(v, []):
                syms.append(s)
        for v in VARYING:
            for _, s in self.second.get(v, []):
                syms.append(s)
        if len(set(syms)) != len(syms):
            raise ValueError("parameter names must be unique")
        self.params = tuple(syms)
        self.ring, *gens = ring(",".join(self.params), QQ)
        self.gen = dict(zip(self.params, gens))
        # images of the RX symbols: {kexp: poly}
        self._img: dict[str, dict] = {}
        zero3 = (0, 0, 0)
        for f in FIELDS:
            self._img[f] = {zero3: self.gen[f]} if f in self.gen else {}
        for v in VARYING:
            d1: dict = {}
            for j, s in self.first.get(v, []):
                kexp = tuple(1 if i == j else 0 for i in range(3))
                d1[kexp] = d1.get(kexp, self.ring.zero) + self.gen[s]
            self._img[v + "_1"] = d1
            d2: dict = {}
            for (j, l), s in self.second.get(v, []):
                kexp = tuple((1 if i == j else 0) + (1 if i == l else 0) for i in range(3))
                # (1/2) d_j d_l X summed over ordered pairs: off-diagonal pairs appear twice
                fac = QQ(1, 2) if j == l else Q1
                d2[kexp] = d2.get(kexp, self.ring.zero) + fac * self.gen[s]
            self._img[v + "_2"] = d2

    def image(self, poly) -> dict:
        """Map an RX coefficient polynomial (no c, no eps) to ``{kexp: ring poly}``."""
        out: dict = {}
        names = _E_NAMES
        for mon, coeff in poly.terms():
            acc = {(0, 0, 0): self.ring({(0,) * len(self.params): coeff}) if self.params
                   else coeff}
            for idx in range(4, len(names)):
                p = mon[idx]
                if not p:
                    continue
                img = self._img[names[idx]]
                for _ in range(p):
                    new: dict = {}
                    for ka, va in acc.items():
                        for kb, vb in img.items():
                            kk = (ka[0] + kb[0], ka[1] + kb[1], ka[2] + kb[2])
                            new[kk] = new.get(kk, self.ring.zero) + va * vb
                    acc = new
                if not acc:
                    break
            for k, v in acc.items():
                if v:
                    out[k] = out.get(k, self.ring.zero) + v
        return {k: v for k, v in out.items() if v}


def _one_particle(geom: Geometry, order: int) -> dict:
    """``{kexp: {alpha: ring poly}}`` of one particle for a unit displacement along k.

    The power of the displacement factor ``t`` (d = t k) equals ``|kexp|``.
    """
    P = particle_expansion(2)
    out: dict = {}
    for n in range(order + 1):
        for alpha, poly in P[n].items():
            for kexp, v in geom.image(poly).items():
                if sum(kexp) != n:  # a term of eps^n carries exactly n factors of k
                    raise AssertionError("displacement order mismatch")
                d = out.setdefault(kexp, {})
                d[alpha] = d.get(alpha, geom.ring.zero) + v
    return {k: {a: v for a, v in d.items() if v} for k, d in out.items()}


def _mu_weight(n1: int, n2: int) -> QQ:
    """∫_0^{1/2} (mu - 1/2)^n1 (mu + 1/2)^n2 dmu (the pair positions of the flux (E3))."""
    # expand in mu
    tot = Q0
    for i in range(n1 + 1):
        for j in range(n2 + 1):
            c = QQ(_binom(n1, i) * _binom(n2, j)) * QQ(-1, 2) ** (n1 - i) * QQ(1, 2) ** (n2 - j)
            p = i + j
            tot += c * QQ(1, (p + 1) * 2 ** (p + 1))
    return tot


def pair_weights(geom: Geometry, kind: str, order: int) -> dict:
    """``W[kexp][(alpha, beta)]``: the pair expansion ``f1 f2`` of (E2) or (E3).

    ``kind = "source"``: particle 1 at ``-k/2``, particle 2 at ``+k/2``;
    ``kind = "flux"``: positions ``(mu - 1/2) k`` and ``(mu + 1/2) k`` integrated over
    ``mu`` in [0, 1/2] (the flux direction factor ``k_j`` is added by the caller).
    Terms of total order <= ``order`` in the displacement are kept.
    """
    one = _one_particle(geom, order)
    W: dict = {}
    for k1, d1 in one.items():
        n1 = sum(k1)
        for k2, d2 in one.items():
            n2 = sum(k2)
            if n1 + n2 > order:
                continue
            if kind == "source":
                wt = QQ(-1, 2) ** n1 * QQ(1, 2) ** n2
            elif kind == "flux":
                wt = _mu_weight(n1, n2)
            else:
                raise ValueError(kind)
            kk = (k1[0] + k2[0], k1[1] + k2[1], k1[2] + k2[2])
            Wk = W.setdefault(kk, {})
            for a, va in d1.items():
                for b, vb in d2.items():
                    x = va * vb * wt
                    key = (a, b)
                    Wk[key] = Wk.get(key, geom.ring.zero) + x
    return {k: {ab: v for ab, v in d.items() if v} for k, d in W.items()}


def contract(W: dict, F: CollisionFunctional, extra_k: tuple[int, int, int] = (0, 0, 0),
             ring_=None) -> dict:
    """``sum W[kexp][(alpha, beta)] * F.moment(alpha, beta, kexp + extra_k)``.

    Returns ``{param monomial: (A, B)}`` with ``(A, B)`` dicts in powers of e (moment
    ``= 2 sqrt(pi) (A + sqrt(pi) B)``).
    """
    out: dict = {}
    for kexp, d in W.items():
        kap = (kexp[0] + extra_k[0], kexp[1] + extra_k[1], kexp[2] + extra_k[2])
        for (a, b), poly in d.items():
            A, B = F.moment(a, b, kap)
            if not A and not B:
                continue
            for mon, c in poly.terms():
                slot = out.get(mon)
                if slot is None:
                    slot = ({}, {})
                    out[mon] = slot
                for ep, x in A.items():
                    slot[0][ep] = slot[0].get(ep, Q0) + c * x
                for ep, x in B.items():
                    slot[1][ep] = slot[1].get(ep, Q0) + c * x
    clean = {}
    for mon, (A, B) in out.items():
        A = {k: v for k, v in A.items() if v != 0}
        B = {k: v for k, v in B.items() if v != 0}
        if A or B:
            clean[mon] = (A, B)
    return clean


# ----------------------------------------------------------------------------------------
# Delta psi with a shear shift: frames of uniform shear (ring with the extra variable s)
# ----------------------------------------------------------------------------------------
RS, *_RSG = ring("G1 G2 G3 g1 g2 g3 k1 k2 k3 w e s", QQ)
_S = _RSG[11]


def _velocities_rs():
    G = _RSG[0:3]
    g = _RSG[3:6]
    k = _RSG[6:9]
    w, e = _RSG[9], _RSG[10]
    beta = (1 + e) / 2
    c1 = tuple(Gi + gi / 2 for Gi, gi in zip(G, g))
    c2 = tuple(Gi - gi / 2 for Gi, gi in zip(G, g))
    c1p = tuple(ci - beta * w * ki for ci, ki in zip(c1, k))
    c2p = tuple(ci + beta * w * ki for ci, ki in zip(c2, k))
    return c1, c2, c1p, c2p, k


def _split_s(poly) -> dict[int, object]:
    """``{power of s: element of collision.R}`` of an element of :data:`RS`."""
    out: dict[int, dict] = {}
    for mon, c in poly.terms():
        out.setdefault(mon[11], {})[mon[:11]] = c
    return {n: R(d) for n, d in out.items()}


#: Delta psi variants (the moment changes that are integrated)
DELTAS = ("sym", "one", "pf", "cp")


def delta_variants(psi: Callable, kind: str) -> dict[int, object]:
    """Moment change of a collision as ``{power of s: ring element of collision.R}``.

    ``c1, c2`` are the velocities relative to the reference mean velocity (the rate factor
    and the shift live elsewhere), ``w`` is the contact speed ``g.k`` of the collision.

    - ``"sym"``: ``psi(c1') + psi(c2') - psi(c1) - psi(c2)`` (source (E2)); no ``s``.
    - ``"one"``: ``psi(c1') - psi(c1)`` (flux (E3)); no ``s``.
    - ``"pf"``: uniform shear, gradient expansion about the contact point: each particle in
      its own frame, ``C1 = c1 + (s/2) k_y e_x``, ``C2 = c2 - (s/2) k_y e_x``.
    - ``"cp"``: uniform shear, exact-shift variables: ``c1, c2`` are the *own-frame* peculiar
      velocities and the contact-point frame is ``c1 - (s/2) k_y e_x``, ``c2 + (s/2) k_y e_x``.
    """
    c1, c2, c1p, c2p, k = _velocities_rs()
    if kind == "sym":
        d = psi(c1p) + psi(c2p) - psi(c1) - psi(c2)
    elif kind == "one":
        d = psi(c1p) - psi(c1)
    elif kind in ("pf", "cp"):
        sgn = 1 if kind == "pf" else -1
        dx = sgn * _S * k[1] / 2
        sh1 = lambda c: (c[0] + dx, c[1], c[2])
        sh2 = lambda c: (c[0] - dx, c[1], c[2])
        d = psi(sh1(c1p)) - psi(sh1(c1)) + psi(sh2(c2p)) - psi(sh2(c2))
    else:
        raise ValueError(f"kind must be one of {DELTAS}, got {kind!r}")
    return _split_s(d)


# ----------------------------------------------------------------------------------------
# Moments: the production components and the flux components
# ----------------------------------------------------------------------------------------
def _psi_ab(a: int, b: int):
    return lambda c: c[a] * c[b]


def _psi_bb(a: int):
    return lambda c: (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) * c[a]


def _psi_4(c):
    c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
    return c2 * c2


def _psi_a(a: int):
    return lambda c: c[a]


#: the 10 production components, in the order of ``production_kernel``:
#: (name, psi, velocity degree)
PRODUCTIONS = (("xx", _psi_ab(0, 0), 2), ("xy", _psi_ab(0, 1), 2), ("xz", _psi_ab(0, 2), 2),
               ("yy", _psi_ab(1, 1), 2), ("yz", _psi_ab(1, 2), 2), ("zz", _psi_ab(2, 2), 2),
               ("xbb", _psi_bb(0), 3), ("ybb", _psi_bb(1), 3), ("zbb", _psi_bb(2), 3),
               ("aabb", _psi_4, 4))
#: flux moments psi (the collisional stress is theta[c_a]); (name, psi, degree)
FLUX_MOMENTS = (("x", _psi_a(0), 1), ("y", _psi_a(1), 1), ("z", _psi_a(2), 1)) + PRODUCTIONS


def _unit(j: int) -> tuple[int, int, int]:
    return tuple(1 if i == j else 0 for i in range(3))


def source_terms(geom: Geometry, psi: Callable, order: int, kind: str = "sym",
                 W: dict | None = None) -> dict:
    """Dimensionless source of one moment: ``{param monomial: (A, B)}``.

    The moment is ``(1/2) * 2 sqrt(pi) (A + sqrt(pi) B)`` in units of ``K T^((d+1)/2)``,
    ``K = g0 sigma^2 n rho``, for ``kind`` in ``("sym", "pf")`` ((E2) and its particle-frame
    version in uniform shear); terms of total order <= ``order`` in the gradients.
    """
    if W is None:
        W = pair_weights(geom, "source", order)
    parts = delta_variants(psi, kind)
    out: dict = {}
    for n, D in parts.items():
        if n > order:
            continue
        if n and "s" not in geom.gen:
            raise ValueError("an s-dependent Delta needs the parameter 's' (uniform shear)")
        Wn = {k: v for k, v in W.items() if sum(k) <= order - n}
        res = contract(Wn, CollisionFunctional(D))
        if n:
            si = geom.params.index("s")
            res = {tuple(m[i] + (n if i == si else 0) for i in range(len(m))): v
                   for m, v in res.items()}
        _accumulate(out, res)
    return out


def flux_terms(geom: Geometry, psi: Callable, direction: int, order: int,
               W: dict | None = None) -> dict:
    """Dimensionless flux (E3) ``theta_j[psi]`` in units of ``K sigma T^((d+1)/2)``:
    ``{param monomial: (A, B)}`` with the flux ``= -2 sqrt(pi) (A + sqrt(pi) B)``."""
    if W is None:
        W = pair_weights(geom, "flux", order)
    D = delta_variants(psi, "one")[0]
    return contract(W, CollisionFunctional(D), extra_k=_unit(direction))


def _accumulate(out: dict, res: dict) -> None:
    for mon, (A, B) in res.items():
        slot = out.setdefault(mon, ({}, {}))
        for ep, x in A.items():
            slot[0][ep] = slot[0].get(ep, Q0) + x
        for ep, x in B.items():
            slot[1][ep] = slot[1].get(ep, Q0) + x
    for mon in list(out):
        A, B = out[mon]
        A = {k: v for k, v in A.items() if v != 0}
        B = {k: v for k, v in B.items() if v != 0}
        if A or B:
            out[mon] = (A, B)
        else:
            del out[mon]


def to_expr(terms: dict, geom: Geometry, esym: sp.Symbol, scale=sp.Integer(1)) -> sp.Expr:
    """``scale * 2 sqrt(pi) (A + sqrt(pi) B)`` summed over the parameter monomials."""
    syms = [sp.Symbol(p) for p in geom.params]
    tot = sp.Integer(0)
    for mon, (A, B) in terms.items():
        a = sum((sp.Rational(int(v.numerator), int(v.denominator)) * esym**p for p, v in A.items()),
                sp.Integer(0))
        b = sum((sp.Rational(int(v.numerator), int(v.denominator)) * esym**p for p, v in B.items()),
                sp.Integer(0))
        m = sp.Integer(1)
        for s, p in zip(syms, mon):
            if p:
                m *= s**p
        tot += m * (a + sp.sqrt(sp.pi) * b)
    return sp.expand(scale * 2 * sp.sqrt(sp.pi) * tot)


USF = Geometry("uniform shear", FIELDS, {"ux": [(1, "s")]})
#: steady uniform shear: q = 0 and pi_xz = pi_yz = 0 by symmetry
USF_STEADY = Geometry("steady uniform shear", ("pxx", "pxy", "pyy", "a2"), {"ux": [(1, "s")]})


def usf_one_particle(order: int, geom: Geometry | None = None) -> dict:
    """One particle in uniform shear, to any order: ``f(r + t k) = f_hom(c - s t k_y e_x)``.

    ``f_hom(c - d e_x)/M(c) = sum_n d^n/n! sum_alpha a_alpha He_(alpha + n e_x)(c)``
    (``-d/dc_x (M He_m) = M He_(m+1)``); returns the structure of :func:`_one_particle`.
    ``geom``: a uniform-shear geometry (parameter ``s``), default :data:`USF`.
    """
    geom = geom or USF
    P0 = particle_expansion(2)[0]
    base = {a: v for a, v in ((a, geom.image(p).get((0, 0, 0))) for a, p in P0.items()) if v}
    s = geom.gen["s"]
    out: dict = {}
    for n in range(order + 1):
        fac = s**n * QQ(1, math.factorial(n))
        out[(0, n, 0)] = {(a[0] + n, a[1], a[2]): v * fac for a, v in base.items()}
    return out


def usf_pair_weights(kind: str, order: int, geom: Geometry | None = None) -> dict:
    """:func:`pair_weights` for uniform shear from the all-order one-particle series."""
    geom = geom or USF
    one = usf_one_particle(order, geom)
    W: dict = {}
    for k1, d1 in one.items():
        n1 = k1[1]
        for k2, d2 in one.items():
            n2 = k2[1]
            if n1 + n2 > order:
                continue
            wt = QQ(-1, 2) ** n1 * QQ(1, 2) ** n2 if kind == "source" else _mu_weight(n1, n2)
            kk = (0, n1 + n2, 0)
            Wk = W.setdefault(kk, {})
            for a, va in d1.items():
                for b, vb in d2.items():
                    Wk[(a, b)] = Wk.get((a, b), geom.ring.zero) + va * vb * wt
    return {k: {ab: v for ab, v in d.items() if v} for k, d in W.items()}


# ----------------------------------------------------------------------------------------
# Uniform shear: the series in s of every production and of the collisional stress
# ----------------------------------------------------------------------------------------
#: components of the steady uniform-shear tables (q = pi_xz = pi_yz = 0 by symmetry)
USF_COMPONENTS = (("pf", "xx"), ("pf", "xy"), ("pf", "yy"), ("pf", "zz"), ("pf", "aabb"),
                  ("cp", "xx"), ("cp", "xy"), ("cp", "yy"), ("cp", "zz"), ("cp", "aabb"),
                  ("Pc", "xx"), ("Pc", "xy"), ("Pc", "yy"), ("Pc", "zz"))
_PSI = {name: psi for name, psi, _ in PRODUCTIONS}
_PC_INDEX = {"xx": (0, 0), "xy": (0, 1), "yy": (1, 1), "zz": (2, 2), "xz": (0, 2), "yz": (1, 2)}


@lru_cache(maxsize=None)
def derive_usf_series(nmax: int, steady: bool = True) -> dict:
    """Uniform-shear productions and collisional stress as exact series in ``s`` to ``s^nmax``.

    Returns ``{(frame, component): terms}`` (see :func:`source_terms`; ``terms`` maps
    parameter monomials including the power of ``s`` to ``(A, B)``).  Normalisation:
    production ``F = aleph/(K T^((d+1)/2)) = (1/2) 2 sqrt(pi) (A + sqrt(pi) B)``;
    collisional stress ``P^c/(K sigma T) = -2 sqrt(pi) (A + sqrt(pi) B)``.
    ``steady``: fields (pi_xx, pi_xy, pi_yy, alpha2) only (:data:`USF_STEADY`), else all of
    (12) (:data:`USF`) and all 10 + 10 + 6 components.
    """
    geom = USF_STEADY if steady else USF
    Ws = usf_pair_weights("source", nmax, geom)
    Wf = usf_pair_weights("flux", nmax, geom)
    if steady:
        comps = USF_COMPONENTS
    else:
        comps = ([("pf", n) for n, _, _ in PRODUCTIONS] + [("cp", n) for n, _, _ in PRODUCTIONS]
                 + [("Pc", n) for n in ("xx", "xy", "xz", "yy", "yz", "zz")])
    out = {}
    for frame, name in comps:
        if frame == "Pc":
            j, a = _PC_INDEX[name]
            out[(frame, name)] = flux_terms(geom, _psi_a(a), j, nmax, Wf)
        else:
            out[(frame, name)] = source_terms(geom, _PSI[name], nmax,
                                              "pf" if frame == "pf" else "sym", Ws)
    return out


def field_monomials(fields: tuple[str, ...]) -> list[tuple[int, ...]]:
    """Exponent tuples of 1, the fields and their products (order <= 2), in a fixed order."""
    n = len(fields)
    mons = [tuple([0] * n)]
    for i in range(n):
        mons.append(tuple(1 if j == i else 0 for j in range(n)))
    for i in range(n):
        for j in range(i, n):
            m = [0] * n
            m[i] += 1
            m[j] += 1
            mons.append(tuple(m))
    return mons


def series_table(series: dict, geom: Geometry, comps) -> tuple[list, list]:
    """Flatten :func:`derive_usf_series` into rows ``(n, comp, mon, epow, A, B)``.

    ``A``, ``B`` are exact rationals of the *normalised* component (productions times 1/2,
    the collisional stress times -1): the component is ``sum e^epow s^n m_mon 2 sqrt(pi)
    (A + sqrt(pi) B)``.
    """
    nf = len(geom.params) - 1
    mons = field_monomials(geom.params[:-1])
    index = {m: i for i, m in enumerate(mons)}
    rows = []
    for ic, key in enumerate(comps):
        fac = QQ(-1) if key[0] == "Pc" else QQ(1, 2)
        for mon, (A, B) in series[key].items():
            n = mon[nf]
            im = index[mon[:nf]]
            for ep in sorted(set(A) | set(B)):
                rows.append((n, ic, im, ep, fac * A.get(ep, Q0), fac * B.get(ep, Q0)))
    return sorted(rows), mons


# ----------------------------------------------------------------------------------------
# Plane Couette: every field a function of y only
# ----------------------------------------------------------------------------------------
#: fields present in plane Couette flow (u_z = Pi_xz = Pi_yz = q_z = 0 by symmetry)
COUETTE_FIELDS = ("pxx", "pxy", "pyy", "qx", "qy", "a2")
#: varying quantities and their parameter names: d_X = sigma dX/dy (reduced), dd_X = sigma^2 d2X/dy2
COUETTE_VARYING = ("r", "T", "ux", "uy") + COUETTE_FIELDS
COUETTE = Geometry(
    "plane Couette", COUETTE_FIELDS,
    {v: [(1, "d_" + v)] for v in COUETTE_VARYING},
    {v: [((1, 1), "dd_" + v)] for v in COUETTE_VARYING})
COUETTE_SOURCES = ("xx", "xy", "yy", "zz", "xbb", "ybb", "aabb")
COUETTE_FLUXES = ("x", "y", "xx", "xy", "yy", "zz", "xbb", "ybb", "aabb")
_FLUX_PSI = {name: psi for name, psi, _ in FLUX_MOMENTS}


@lru_cache(maxsize=None)
def derive_couette(source_order: int = 2, flux_order: int = 1) -> dict:
    """Couette sources chi (E2) and y-fluxes theta_y (E3) as exact gradient expansions.

    Returns ``{("chi", name): terms, ("theta", name): terms}`` (see :func:`source_terms`,
    :func:`flux_terms`) in the parameters of :data:`COUETTE`.
    """
    Ws = pair_weights(COUETTE, "source", source_order)
    Wf = pair_weights(COUETTE, "flux", flux_order)
    out = {}
    for name in COUETTE_SOURCES:
        out[("chi", name)] = source_terms(COUETTE, _PSI[name], source_order, "sym", Ws)
    for name in COUETTE_FLUXES:
        out[("theta", name)] = flux_terms(COUETTE, _FLUX_PSI[name], 1, flux_order, Wf)
    return out


# ----------------------------------------------------------------------------------------
# General 3-D gradients
# ----------------------------------------------------------------------------------------
_AX = "xyz"
#: first-order 3-D geometry: d{j}_{X} = sigma d_j X (reduced) for every varying quantity
GENERAL_3D = Geometry("general 3-D, first order", FIELDS,
                      {v: [(j, f"d{_AX[j]}_{v}") for j in range(3)] for v in VARYING})
#: velocity gradients only (the second-order terms of Saha & Alam eq. (13)):
#: U{i}{j} = sigma d_j u_i / sqrt(T)
VELOCITY_3D = Geometry("general 3-D, velocity gradients", FIELDS,
                       {u: [(j, f"U{_AX[i]}{_AX[j]}") for j in range(3)]
                        for i, u in enumerate(("ux", "uy", "uz"))})


@lru_cache(maxsize=None)
def derive_general(order: int = 1, geom_name: str = "first") -> dict:
    """3-D sources chi (all 10 components) to ``order`` and fluxes theta_j (j = x, y, z) to
    ``order - 1``, for :data:`GENERAL_3D` (``geom_name="first"``) or :data:`VELOCITY_3D`
    (``"velocity"``)."""
    geom = GENERAL_3D if geom_name == "first" else VELOCITY_3D
    Ws = pair_weights(geom, "source", order)
    Wf = pair_weights(geom, "flux", order - 1)
    out = {}
    for name, psi, _ in PRODUCTIONS:
        out[("chi", name)] = source_terms(geom, psi, order, "sym", Ws)
    for name, psi, _ in FLUX_MOMENTS:
        for j in range(3):
            out[("theta" + _AX[j], name)] = flux_terms(geom, psi, j, order - 1, Wf)
    return out


# ----------------------------------------------------------------------------------------
# Code generation
# ----------------------------------------------------------------------------------------

#: order of the exact-shift series of uniform shear (error < 1e-10 for s < 1, see docs)
USF_NMAX = 10


def _field_order(mon: tuple[int, ...], geom: Geometry) -> int:
    """Order in the Grad fields: fields and their derivatives count 1, rho, T, u count 0."""
    o = 0
    for name, p in zip(geom.params, mon):
        if not p:
            continue
        base = name.split("_", 1)[1] if "_" in name else name
        if name in FIELDS or base in FIELDS:
            o += p
    return o


def _grad_order(mon: tuple[int, ...], geom: Geometry) -> int:
    o = 0
    for name, p in zip(geom.params, mon):
        if p and name not in FIELDS:
            o += p * (2 if name.startswith("dd_") else 1)
    return o


def _coefficient_value(A: dict, B: dict, scale, esym: sp.Symbol) -> sp.Expr:
    """``scale * 2 sqrt(pi) (A(e) + sqrt(pi) B(e))`` as a sympy polynomial in e."""
    a = sum((sp.Rational(int(v.numerator), int(v.denominator)) * esym**p for p, v in A.items()),
            sp.Integer(0))
    b = sum((sp.Rational(int(v.numerator), int(v.denominator)) * esym**p for p, v in B.items()),
            sp.Integer(0))
    return sp.expand(scale * 2 * sp.sqrt(sp.pi) * (a + sp.sqrt(sp.pi) * b))


#: cells per block of the cell-vectorised kernels (``<name>_cells``): the block's inputs and
#: outputs live in one fixed-size scratch array, so the compiler sees constant strides and
#: no aliasing and evaluates the block's cells in SIMD lanes (docs/enskog.md §7)
CELL_BLOCK = 32


def _monomial_kernel(name: str, doc: str, geom: Geometry, outputs: list, flux_max: int,
                     src_max: int, cells: bool = False) -> list[str]:
    """Coefficient rows with ``<name>_coefficients(e)`` (numpy, once per e) and the numba
    kernel ``<name>(...)``; with ``cells``, also ``<name>_cells(X, ...)``, the same sums
    on many cells at once (:func:`_cells_kernel_lines`).

    ``outputs``: list of (array name, component index, terms, scale, is_flux).  The per-cell
    kernel evaluates ``sum c_k m_k`` over the monomials ``m_k`` of the fields and gradients,
    grouped by gradient monomial; blocks by gradient order and by whether the term carries
    a product of two Grad fields (``second`` for the local terms, ``grad_second`` for the
    gradient terms).
    """
    nf = len(geom.fields)
    coefs: list[tuple] = []
    # blocks[(gradient order, product?)] -> {(array, comp): {grad mon: [(coef idx, field mon)]}}
    blocks: dict = {}
    for arr, comp, terms, scale, is_flux in outputs:
        for mon, (A, B) in sorted(terms.items()):
            go = _grad_order(mon, geom)
            if go > (flux_max if is_flux else src_max):
                continue
            prod = _field_order(mon, geom) >= 2
            k = len(coefs)
            coefs.append((A, B, scale))
            d = blocks.setdefault((go, prod), {}).setdefault((arr, comp), {})
            d.setdefault(mon[nf:], []).append((k, mon[:nf]))
    L = ["", f"#: coefficient k of :func:`{name}` is sum_p e^p 2 sqrt(pi) (A_p + sqrt(pi) B_p); rows",
         "#: (k, p, numA, denA, numB, denB), exact", f"{name.upper()}_ROWS = ("]
    for k, (A, B, scale) in enumerate(coefs):
        sc = QQ(int(sp.numer(scale)), int(sp.denom(scale)))
        for p in sorted(set(A) | set(B)):
            a = A.get(p, Q0) * sc
            b = B.get(p, Q0) * sc
            L.append(f"    ({k}, {p}, {int(a.numerator)}, {int(a.denominator)}, "
                     f"{int(b.numerator)}, {int(b.denominator)}),")
    L += [")", f"{name.upper()}_NCOEF = {len(coefs)}", "", "",
          f"def {name}_coefficients(e):",
          f'    """The {len(coefs)} coefficients of :func:`{name}` at restitution e."""',
          f"    c = np.zeros({name.upper()}_NCOEF)",
          "    sq = sqrt(pi)",
          f"    for k, p, na, da, nb, db in {name.upper()}_ROWS:",
          "        c[k] += 2.0 * sq * (na / da + sq * (nb / db)) * e**p",
          "    return c"]
    args = list(geom.params)
    arrays = sorted({o[0] for o in outputs})
    sizes = {a: 1 + max(o[1] for o in outputs if o[0] == a) for a in arrays}
    L += ["", "", "@njit(cache=True, nogil=True)",
          f"def {name}({', '.join(args)}, c, order, second, grad_second, {', '.join(arrays)}):",
          f'    """{doc}"""']
    for a in arrays:
        L.append(f"    for _i in range({sizes[a]}):")
        L.append(f"        {a}[_i] = 0.0")
    fsyms = list(geom.params[:nf])
    gsyms = list(geom.params[nf:])

    def mono(exps, syms):
        parts = []
        for sname, p in zip(syms, exps):
            parts += [sname] * p
        return "*".join(parts) if parts else "1.0"

    # field monomials used anywhere
    fmons = sorted({fm for b in blocks.values() for d in b.values() for lst in d.values()
                    for _, fm in lst})
    fname = {}
    for i, fm in enumerate(fmons):
        fname[fm] = f"f{i}"
        L.append(f"    f{i} = {mono(fm, fsyms)}")
    conds = {0: "True", 1: "order >= 1", 2: "order >= 2"}
    for (go, prod) in sorted(blocks):
        cond = conds[go] + (" and " + ("grad_second" if go else "second") if prod else "")
        L.append(f"    if {cond}:")
        gm_all = sorted({gm for d in blocks[(go, prod)].values() for gm in d})
        gname = {}
        for i, gm in enumerate(gm_all):
            if any(gm):
                gname[gm] = f"g{go}{int(prod)}_{i}"
                L.append(f"        {gname[gm]} = {mono(gm, gsyms)}")
        for (arr, comp), d in sorted(blocks[(go, prod)].items()):
            parts = []
            for gm, lst in sorted(d.items()):
                inner = " + ".join(f"c[{k}]*{fname[fm]}" for k, fm in lst)
                parts.append(f"({inner})" if not any(gm) else f"{gname[gm]}*({inner})")
            L.append(f"        {arr}[{comp}] += " + " + ".join(parts))
    if cells:
        L += _cells_kernel_lines(name, geom, blocks, fmons, fname, arrays, sizes, mono)
    return L


def _cells_kernel_lines(name, geom, blocks, fmons, fname, arrays, sizes, mono) -> list[str]:
    """``<name>_cells(X, c, order, second, grad_second, local_source, out)``: the sums of the
    per-cell kernel, the same expressions in the same order (so the same values, bit for
    bit), on the cells (columns) of ``X`` (params x N) into ``out`` (outputs x N, the arrays
    stacked in sorted order).  Blocks of :data:`CELL_BLOCK` cells are copied into a scratch
    array and each gradient block loops over the block's cells innermost, which the compiler
    turns into SIMD code; the coefficients of a block are loaded once per block of cells.
    ``local_source = False`` leaves the order-0 terms out of the first array (the sources)."""
    nf = len(geom.fields)
    params = list(geom.params)
    fsyms = list(geom.params[:nf])
    gsyms = list(geom.params[nf:])
    npar = len(params)
    offs, o = {}, npar
    for a in arrays:
        offs[a] = o
        o += sizes[a]
    nout = o - npar
    B = CELL_BLOCK
    src_arr = arrays[0]
    L = ["", "", "@njit(cache=True, nogil=True)",
         f"def {name}_cells(X, c, order, second, grad_second, local_source, out):",
         f'    """:func:`{name}` on the N cells (columns) of ``X`` ({npar}, N: the arguments',
         f"    of :func:`{name}` in order) into ``out`` ({nout}, N: "
         + ", ".join(f"{a} rows {offs[a] - npar}..{offs[a] - npar + sizes[a] - 1}" for a in arrays)
         + "),",
         "    the same expressions in the same order; ``local_source = False`` leaves the",
         f'    order-0 terms out of ``{src_arr}``.  Blocks of {B} cells in SIMD lanes."""',
         "    N = X.shape[1]",
         f"    S = np.empty(({npar + nout}, {B}))",
         f"    for s0 in range(0, N, {B}):",
         f"        m = min({B}, N - s0)",
         f"        for _j in range({npar}):",
         "            for i in range(m):",
         "                S[_j, i] = X[_j, s0 + i]",
         f"            for i in range(m, {B}):",
         "                S[_j, i] = 0.0",
         f"        for _k in range({npar}, {npar + nout}):",
         f"            for i in range({B}):",
         "                S[_k, i] = 0.0"]
    conds = {0: "True", 1: "order >= 1", 2: "order >= 2"}
    for (go, prod) in sorted(blocks):
        cond = conds[go] + (" and " + ("grad_second" if go else "second") if prod else "")
        gm_all = sorted({gm for d in blocks[(go, prod)].values() for gm in d})
        gname = {gm: f"g{go}{int(prod)}_{i}" for i, gm in enumerate(gm_all) if any(gm)}
        rows = sorted(blocks[(go, prod)].items())
        # order 0: the source rows under local_source, the others always
        groups = ([(cond + " and local_source", [r for r in rows if r[0][0] == src_arr]),
                   (cond, [r for r in rows if r[0][0] != src_arr])] if go == 0
                  else [(cond, rows)])
        for gcond, grows in groups:
            if not grows:
                continue
            exprs, ks, fm_used, gm_used = [], set(), set(), set()
            for (arr, comp), d in grows:
                parts = []
                for gm, lst in sorted(d.items()):
                    inner = " + ".join(f"c{k}*{fname[fm]}" for k, fm in lst)
                    ks.update(k for k, _ in lst)
                    fm_used.update(fm for _, fm in lst)
                    if any(gm):
                        gm_used.add(gm)
                    parts.append(f"({inner})" if not any(gm) else f"{gname[gm]}*({inner})")
                exprs.append(f"S[{offs[arr] + comp}, i] += " + " + ".join(parts))
            syms = set()
            for fm in fm_used:
                syms.update(sy for sy, p in zip(fsyms, fm) if p)
            for gm in gm_used:
                syms.update(sy for sy, p in zip(gsyms, gm) if p)
            L.append(f"        if {gcond}:")
            L += [f"            c{k} = c[{k}]" for k in sorted(ks)]
            L.append(f"            for i in range({B}):")
            L += [f"                {sy} = S[{j}, i]" for j, sy in enumerate(params) if sy in syms]
            L += [f"                {fname[fm]} = {mono(fm, fsyms)}" for fm in fmons if fm in fm_used]
            L += [f"                {gname[gm]} = {mono(gm, gsyms)}" for gm in gm_all if gm in gm_used]
            L += [f"                {x}" for x in exprs]
    L += [f"        for _k in range({nout}):",
          "            for i in range(m):",
          f"                out[_k, s0 + i] = S[{npar} + _k, i]"]
    return L


def _couette_source_lines() -> list[str]:
    D = derive_couette(2, 1)
    outputs = []
    for i, n in enumerate(COUETTE_SOURCES):
        outputs.append(("chi", i, D[("chi", n)], sp.Rational(1, 2), False))
    for i, n in enumerate(COUETTE_FLUXES):
        outputs.append(("theta", i, D[("theta", n)], sp.Integer(-1), True))
    doc = ("Couette Enskog source chi (7: xx, xy, yy, zz, xbb, ybb, aabb) and y-flux theta (9:\n"
           "    x, y, xx, xy, yy, zz, xbb, ybb, aabb) to ``order`` (0, 1, 2) in sigma d/dy (the flux\n"
           "    to order - 1); ``c`` from :func:`couette_kernel_coefficients`; ``second``: products\n"
           "    of two Grad fields in the local terms, ``grad_second``: in the gradient terms.")
    return _monomial_kernel("couette_kernel", doc, COUETTE, outputs, 1, 2, cells=True)


def _general_source_lines() -> list[str]:
    D = derive_general(1, "first")
    outputs = []
    for i, (n, _, _) in enumerate(PRODUCTIONS):
        outputs.append(("chi", i, D[("chi", n)], sp.Rational(1, 2), False))
    for j in range(3):
        for i, (n, _, _) in enumerate(FLUX_MOMENTS):
            outputs.append(("theta", 13 * j + i, D[("theta" + _AX[j], n)], sp.Integer(-1), True))
    doc = ("3-D Enskog source chi (10 components) to ``order`` (0, 1) in sigma grad and the\n"
           "    local collisional fluxes theta_j[psi] (3 x 13, j major); ``c`` from\n"
           "    :func:`general_kernel_coefficients`; ``second``/``grad_second``: field products.")
    return _monomial_kernel("general_kernel", doc, GENERAL_3D, outputs, 0, 1)


def _usf_rows() -> tuple[list, list, list]:
    S = derive_usf_series(USF_NMAX, steady=False)
    comps = ([("pf", n) for n, _, _ in PRODUCTIONS] + [("cp", n) for n, _, _ in PRODUCTIONS]
             + [("Pc", n) for n in ("xx", "xy", "xz", "yy", "yz", "zz")])
    rows, mons = series_table(S, USF, comps)
    return rows, mons, comps


def generate_source() -> str:
    """Source text of ``_enskog_generated.py`` from a fresh derivation."""
    e = sp.Symbol("e")
    rows, mons, comps = _usf_rows()
    cparams = list(COUETTE.params)
    gparams = list(GENERAL_3D.params)
    L = [
        '"""GENERATED by ``python -m granhydro.derive`` -- do not edit.',
        "",
        "Enskog (finite-size) collisional productions and fluxes of Grad's distribution (12),",
        "from :mod:`granhydro.kinetics.enskog` (docs/enskog.md).  All quantities reduced:",
        "velocities by sqrt(T), lengths by sigma, fields pi = Pi/p, qh = q/(rho T^1.5), alpha2;",
        "productions in units of K T^((d+1)/2), fluxes and the collisional stress in units of",
        "K sigma T^((d+1)/2), K = g0 sigma^2 n rho, d the velocity degree of the moment.",
        '"""',
        "",
        "from math import pi, sqrt",
        "",
        "import numpy as np",
        "from numba import njit",
        "",
        "# --- uniform shear: exact series in s = sigma gamma_dot/sqrt(T) ------------------",
        f"USF_NMAX = {USF_NMAX}",
        f"USF_FIELDS = {tuple(USF.params[:-1])!r}",
        f"USF_COMPONENTS = {tuple(comps)!r}",
        "#: exponents of the field monomials (1, fields, products) indexed by the rows",
        f"USF_MONOMIALS = {tuple(mons)!r}",
        "#: rows (n, component, monomial, power of e, numA, denA, numB, denB): the component is",
        "#: sum s^n e^p m 2 sqrt(pi) (A + sqrt(pi) B) (productions pf/cp, collisional stress Pc)",
        "USF_ROWS = (",
    ]
    for n, ic, im, ep, A, B in rows:
        L.append(f"    ({n}, {ic}, {im}, {ep}, {int(A.numerator)}, {int(A.denominator)}, "
                 f"{int(B.numerator)}, {int(B.denominator)}),")
    L += [")", "",
          "",
          "def usf_table():",
          '    """Dense float table C[n, component, monomial, power of e] of ``USF_ROWS``."""',
          "    ne = 1 + max(r[3] for r in USF_ROWS)",
          "    C = np.zeros((USF_NMAX + 1, len(USF_COMPONENTS), len(USF_MONOMIALS), ne))",
          "    sq = sqrt(pi)",
          "    for n, ic, im, ep, na, da, nb, db in USF_ROWS:",
          "        C[n, ic, im, ep] += 2.0 * sq * (na / da + sq * (nb / db))",
          "    return C"]
    L += ["", "", "# --- plane Couette: sources chi and y-fluxes theta -------------------------------",
          f"COUETTE_PARAMS = {tuple(cparams)!r}",
          f"COUETTE_SOURCES = {COUETTE_SOURCES!r}",
          f"COUETTE_FLUXES = {COUETTE_FLUXES!r}"]
    L += _couette_source_lines()
    L += ["", "", "# --- general 3-D gradients, first order ------------------------------------------",
          f"GENERAL_PARAMS = {tuple(gparams)!r}",
          f"GENERAL_SOURCES = {tuple(n for n, _, _ in PRODUCTIONS)!r}",
          f"GENERAL_FLUX_MOMENTS = {tuple(n for n, _, _ in FLUX_MOMENTS)!r}"]
    L += _general_source_lines()
    return "\n".join(L) + "\n"
