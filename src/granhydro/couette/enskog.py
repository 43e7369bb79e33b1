"""Enskog (finite-size) terms of the 1-D moment scheme: the collisional-transfer fluxes and the
gradient corrections of the collisional sources (docs/enskog.md §6).

Physics: the Enskog collision operator split exactly into a source and a flux (docs/enskog.md
(E1)-(E3)), ``int psi(c) J_E dc = chi[psi] - d_y theta_y[psi]``, with ``chi`` to second and
``theta_y`` to first order in ``sigma d/dy`` from the generated plane-Couette kernel
(:func:`granhydro.kinetics._enskog_generated.couette_kernel`, order 0 = the Boltzmann
production plus the local collisional transfer).  For a moment of the *peculiar* velocity
``C = c - u(y)`` of the cell, ``psi(C)``, the same identity gives (u depends on y)

    int psi(C) J_E dc = chi[psi(C)] - d_y theta_y[psi(C)] - theta_y[d psi/d C_k] d_y u_k,

and the momentum balance gains ``-d_y P^c_yk`` (``P^c_yk = theta_y[C_k]``), which enters the
peculiar balances through the acceleration, ``+ (rho <d psi/d C_k>/rho) d_y P^c_yk``.  So the
rates of the evolved fields gain (``'`` = ``d/dy``; ``Theta_X = theta_y[C_X]``)

    rho u_x, rho u_y : -P^c_xy', -P^c_yy'
    P_xx : chi_xx - Theta_xx' - 2 P^c_xy u_x'        P_yy : chi_yy - Theta_yy' - 2 P^c_yy u_y'
    P_zz : chi_zz - Theta_zz'                         P_xy : chi_xy - Theta_xy' - P^c_yy u_x' - P^c_xy u_y'
    q_x  : (1/2)[chi_xbb - Theta_xbb' - (2 Theta_xx + Theta_bb) u_x' - 2 Theta_xy u_y'
                 + ((2 P_xx + 3p) P^c_xy' + 2 P_xy P^c_yy')/rho]
    q_y  : (1/2)[chi_ybb - Theta_ybb' - 2 Theta_xy u_x' - (2 Theta_yy + Theta_bb) u_y'
                 + (2 P_xy P^c_xy' + (2 P_yy + 3p) P^c_yy')/rho]
    alpha2 : rho dM4/(15 p^2) - 2 (1 + alpha2) dp/p,
             dM4 = chi_aabb - Theta_aabb' - 4 (Theta_xbb u_x' + Theta_ybb u_y') + 8 (q_x P^c_xy' + q_y P^c_yy')/rho

(``chi`` here is the kernel's minus its order-0 part: the Boltzmann production is already in
:func:`granhydro.couette.kernels.rhs`; ``dp`` the trace/3 of the P rows above).  In uniform
shear this is the particle-frame production (E4) and reproduces
:func:`granhydro.homogeneous.steady_shear` with ``enskog="second"``.  The energy flux is
``Theta_bb/2 + u_k P^c_yk`` (conservative; docs/enskog.md §6).

Discretisation: fields and their first and second y-derivatives by central differences on
the ghost-padded cells (the ghost cells of :func:`granhydro.couette.kernels.fill_ghosts`),
the kernel on every interior cell and the adjacent ghost cell, ``theta'`` by central
differences of the cell values (a face flux ``(theta_i + theta_{i+1})/2`` for momentum, so
momentum is conserved to round-off in a periodic cell).  Stencil half-width 2, the scheme's.

**Local g0** (``model.g0 = "local"``, docs/enskog.md §6.2): ``phi_rho > 0`` in
:func:`add_enskog_rate` makes the pair correlation at contact Carnahan–Starling at the local
volume fraction ``phi = phi_rho rho`` of each (ghost-padded) cell in the Enskog terms, and adds
``(g0(phi) - g0) J_B`` to the rate, ``J_B`` the Boltzmann production of
:func:`granhydro.levels._generated.hybrid_source` (linear in g0) and ``g0`` the constant the
Boltzmann rate :func:`granhydro.couette.kernels.rhs` was called with; for the regularised level
R14 also the difference of its regularised face fluxes at the face's g0 (the mean of the two
cells') and at ``g0``.  So the total rate is that of a scheme with g0 of the local density
everywhere.  The gradient of g0 enters the flux ``theta_y`` at its order, the first
(:func:`cell_terms_g0`), and the source not at all (g0 at the contact point).

**Walls** (``contact`` of :func:`add_enskog_rate`, ``model.enskog_walls``; docs/enskog.md
§6, "Walls"): the wall faces are the planes the particle centres cannot cross, so no pair of
centres straddles them and the collisional flux of every moment through a wall face is zero;
a face at distance ``d < sigma`` keeps the share :func:`contact_weight` of its pairs, a pair
centred within ``sigma/2`` of a wall is cut off with the share of :func:`missing_pair_share`.
0 (``"continue"``, default): the fluxes continue into the ghost cells (mirror for specular
walls, extrapolation for Maxwell walls), the scheme before; 1 (``"contact"``): face fluxes
``w (theta_i + theta_i+1)/2``, with the work terms ``theta u'`` of a cell next to a face of
``w < 1`` taking ``u' = [w_R (u_i+1 - u_i) + w_L (u_i - u_i-1)]/(2 dy)``, which keeps the total
energy exact (the collisional work telescopes over the faces); 2 (``"contact_sources"``): that
and the Boltzmann production of the cells within ``sigma/2`` reduced by the share of their
cut-off pairs (isotropic); 3 (``"continue_sources"``): the continued fluxes with that deficit.
Reduced units ``sigma = m = 1`` (``T = p/rho``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import CaseFileError
from ..geometry import BC_PERIODIC
from ..kinetics import _enskog_generated as _gen
from ..levels._generated import hybrid_source
from ..levels._regularised_generated import REGULARISED, kurtosis_flux, regularised_flux
from ..levels.tags import level_code
from .kernels import N_PRODUCTIONS, _slope, fill_ghosts, regularised_rate

#: the evolved-field layouts the Enskog terms are written for (G10, G13, G14)
_COMMON = ("rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy")
ENSKOG_LAYOUTS = (_COMMON, _COMMON + ("q_x", "q_y"), _COMMON + ("q_x", "q_y", "alpha2"))


def check_enskog_level(fields: tuple[str, ...], level: str) -> None:
    """Refuse a level whose fields are not those of G10, G13 or G14, and a level that shares
    them without being a Grad level (A10: its productions are the anisotropic Gaussian's).
    The regularised level R14 (G14's fields and Grad distribution; the regularisation changes
    only the fluxes m, R, Y of the Boltzmann part) takes G14's Enskog terms unchanged
    (docs/enskog.md §6)."""
    from ..levels import get_level

    if get_level(level).family != "grad":
        raise CaseFileError(f"model.enskog = true needs a Grad level (G10, G13, G14); level "
                            f"{level!r} is of the {get_level(level).family} family, which has "
                            "no Enskog terms (docs/anisotropic.md)")
    if tuple(fields) not in ENSKOG_LAYOUTS:
        raise CaseFileError(f"model.enskog = true needs the fields of G10, G13 or G14 (rho, u, "
                            f"P, q, alpha2); level {level!r} has {tuple(fields)}")


@njit(cache=True, nogil=True)
def _reduced_cells(U, red):
    """Reduced fields of the padded cells: rho, T, u_x, u_y, pi_xx, pi_xy, pi_yy, qh_x, qh_y,
    alpha2 (``pi = Pi/p``, ``qh = q/(rho T^1.5)``) into ``red`` (10, M)."""
    nf, M = U.shape
    for a in range(M):
        rho = U[0, a]
        p = (U[3, a] + U[4, a] + U[5, a]) / 3.0
        T = p / rho
        red[0, a] = rho
        red[1, a] = T
        red[2, a] = U[1, a]
        red[3, a] = U[2, a]
        red[4, a] = U[3, a] / p - 1.0
        red[5, a] = U[6, a] / p
        red[6, a] = U[4, a] / p - 1.0
        if nf >= 9:
            s = rho * T * np.sqrt(T)
            red[7, a] = U[7, a] / s
            red[8, a] = U[8, a] / s
        else:
            red[7, a] = 0.0
            red[8, a] = 0.0
        red[9, a] = U[9, a] if nf >= 10 else 0.0


#: volume fraction at which the local Carnahan–Starling g0 is capped (as the ESMC's,
#: docs/enskog.md §8.3; never reached in the measured states)
PHI_LOCAL_MAX = 0.6


@njit(cache=True, nogil=True)
def g0_local(phi):
    """Carnahan–Starling ``(1 - phi/2)/(1 - phi)^3``, ``phi`` capped at :data:`PHI_LOCAL_MAX`."""
    if phi > PHI_LOCAL_MAX:
        phi = PHI_LOCAL_MAX
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


@njit(cache=True, nogil=True)
def cell_terms(U, dy, c, g0, second, chi, theta):
    """Dimensional gradient part of ``chi`` (7) and the flux ``theta_y`` (9) on the padded
    cells ``1 .. M - 2`` of the ghost-filled primitive data ``U`` (nf, M); sigma = m = 1.

    One call of the cell-vectorised kernel
    (:func:`granhydro.kinetics._enskog_generated.couette_kernel_cells`) on all cells, the
    order-0 source terms left out (they are the Boltzmann production, already in the
    scheme's rate).  ``g0`` a constant (:func:`cell_terms_g0` takes one per cell)."""
    G = np.full(U.shape[1], g0)
    cell_terms_g0(U, dy, c, G, second, False, chi, theta)


@njit(cache=True, nogil=True)
def cell_terms_g0(U, dy, c, G, second, grad_g0, chi, theta):
    """:func:`cell_terms` with the pair correlation at contact ``G[a]`` of each padded cell.

    ``grad_g0``: the flux carries the gradient of g0 at its order (first in ``sigma d/dy``):
    in (E3) g0 sits at the pair's midpoint ``y + mu sigma k_y``, as the density product
    ``n(y + (mu - 1/2) sigma k_y) n(y + (mu + 1/2) sigma k_y)`` carries ``2 mu sigma k_y
    d_y ln n``, so its first-order term is the density-gradient term with ``d ln rho`` replaced
    by ``d ln rho + (1/2) d ln g0`` (docs/enskog.md §6.2); the source (E2), with g0 at the
    contact point, has none.  A second kernel call supplies that flux."""
    nf, M = U.shape
    red = np.empty((10, M))
    _reduced_cells(U, red)
    n = M - 2
    X = np.empty((26, n))
    out = np.empty((16, n))
    h1 = 1.0 / (2.0 * dy)
    h2 = 1.0 / (dy * dy)
    for a in range(1, M - 1):
        i = a - 1
        rho = red[0, a]
        T = red[1, a]
        sT = np.sqrt(T)
        # fields (pi_xx, pi_xy, pi_yy, qh_x, qh_y, alpha2)
        for j in range(6):
            X[j, i] = red[4 + j, a]
        # first and second reduced derivatives (sigma = 1) of rho/rho0, T/T0, u/sqrt(T0)
        # and of the six reduced fields
        for j in range(4):
            scale = 1.0 / rho if j == 0 else (1.0 / T if j == 1 else 1.0 / sT)
            X[6 + j, i] = (red[j, a + 1] - red[j, a - 1]) * h1 * scale
            X[16 + j, i] = (red[j, a + 1] - 2.0 * red[j, a] + red[j, a - 1]) * h2 * scale
        for j in range(6):
            X[10 + j, i] = (red[4 + j, a + 1] - red[4 + j, a - 1]) * h1
            X[20 + j, i] = (red[4 + j, a + 1] - 2.0 * red[4 + j, a] + red[4 + j, a - 1]) * h2
    _gen.couette_kernel_cells(X, c, 2, second, second, False, out)
    if grad_g0:
        out2 = np.empty((16, n))
        for a in range(1, M - 1):
            X[6, a - 1] += 0.5 * (G[a + 1] - G[a - 1]) * h1 / G[a]
        _gen.couette_kernel_cells(X, c, 2, second, second, False, out2)
        for j in range(7, 16):
            for i in range(n):
                out[j, i] = out2[j, i]
    for a in range(1, M - 1):
        i = a - 1
        rho = red[0, a]
        T = red[1, a]
        sT = np.sqrt(T)
        K = G[a] * rho * rho
        T15 = T * sT
        T2 = T * T
        T25 = T2 * sT
        for j in range(4):
            chi[j, a] = out[j, i] * K * T15
        chi[4, a] = out[4, i] * K * T2
        chi[5, a] = out[5, i] * K * T2
        chi[6, a] = out[6, i] * K * T25
        theta[0, a] = out[7, i] * K * T
        theta[1, a] = out[8, i] * K * T
        for j in range(2, 6):
            theta[j, a] = out[7 + j, i] * K * T15
        theta[6, a] = out[13, i] * K * T2
        theta[7, a] = out[14, i] * K * T2
        theta[8, a] = out[15, i] * K * T25


@njit(cache=True, nogil=True)
def _local_g0_boltzmann(U, dy, level, G, g0, e, second, limiter, out):
    """The local-g0 correction of the Boltzmann rate (module docstring, "Local g0"): add
    ``(G - g0) J_B`` per cell and, for R14, the difference of the regularised face fluxes at
    the face's local g0 and at ``g0`` (the reconstruction of
    :func:`granhydro.couette.kernels.rhs`), to ``out`` (nf, N)."""
    nf, M = U.shape
    N = M - 4
    prod = np.empty(N_PRODUCTIONS)
    src = np.empty(nf)
    for i in range(N):
        a = i + 2
        hybrid_source(level, U[:, a], 0.0, 0.0, e, 1.0, 1.0, G[a] - g0, second, prod, src)
        for k in range(3, nf):
            out[k, i] += src[k]
    if not REGULARISED[level_code(level)]:
        return
    S = np.zeros((nf, M))
    for a in range(1, N + 3):
        for k in range(nf):
            S[k, a] = _slope(U[k, a - 1], U[k, a], U[k, a + 1], limiter)
    Fd = np.empty((7, N + 1))
    ub = np.empty(nf)
    grad = np.empty(nf)
    v1 = np.empty(6)
    v0 = np.empty(6)
    for j in range(N + 1):
        a = j + 1
        for k in range(nf):
            ub[k] = 0.5 * ((U[k, a] + 0.5 * S[k, a]) + (U[k, a + 1] - 0.5 * S[k, a + 1]))
            grad[k] = (U[k, a + 1] - U[k, a]) / dy
        gf = 0.5 * (G[a] + G[a + 1])
        regularised_flux(ub, grad, e, 1.0, 1.0, gf, v1)
        regularised_flux(ub, grad, e, 1.0, 1.0, g0, v0)
        for k in range(6):
            Fd[k, j] = v1[k] - v0[k]
        Fd[6, j] = (kurtosis_flux(ub, grad, e, 1.0, 1.0, gf)
                    - kurtosis_flux(ub, grad, e, 1.0, 1.0, g0))
    for i in range(N):
        regularised_rate(Fd, i, U[:, i + 2], dy, out)


@njit(cache=True, nogil=True)
def contact_weight(d):
    """Share of the collisional flux through a plane at distance ``d`` (in sigma) from a hard
    wall that survives the wall: pairs of centres across the plane, with the lower centre
    at ``a`` below it, ``a`` uniform in ``[0, sigma |k_y|]``, exist when ``a <= d``, share
    ``min(1, d/|k_y|)``; averaged with the weight ``3 k_y^2`` of the collisional pressure of a
    Maxwellian, ``(3/2) d - d^3/2`` for ``d < 1``, 1 beyond (docs/enskog.md §6, "Walls")."""
    if d >= 1.0:
        return 1.0
    if d <= 0.0:
        return 0.0
    return 1.5 * d - 0.5 * d * d * d


@njit(cache=True, nogil=True)
def missing_pair_share(d0, d1):
    """Mean over ``d`` in ``[d0, d1]`` (distances from a hard wall, in sigma) of the share of
    the pairs centred at ``d`` that the wall cuts off, ``max(0, 1 - 2 d)`` (a pair with
    ``|k_y|`` uniform in [0, 1], the isotropic weight, needs ``d >= |k_y|/2``)."""
    a = min(d0, 0.5)
    b = min(d1, 0.5)
    if b <= a:
        return 0.0
    return ((b - b * b) - (a - a * a)) / (d1 - d0)


@njit(cache=True, nogil=True)
def _one_sided_sources(U, dy, level, G, e, second, out):
    """``enskog_walls = "contact_sources"``: remove from the Boltzmann production of each
    cell within sigma/2 of a wall the share of its pairs the wall cuts off
    (:func:`missing_pair_share` of the cell, the same share for every moment: the
    isotropic approximation; docs/enskog.md §6, "Walls")."""
    nf, M = U.shape
    N = M - 4
    prod = np.empty(N_PRODUCTIONS)
    src = np.empty(nf)
    for i in range(N):
        d0 = min(i, N - 1 - i) * dy
        f = missing_pair_share(d0, d0 + dy)
        if f == 0.0:
            continue
        a = i + 2
        hybrid_source(level, U[:, a], 0.0, 0.0, e, 1.0, 1.0, G[a], second, prod, src)
        for k in range(3, nf):
            out[k, i] -= f * src[k]


@njit(cache=True, nogil=True)
def add_enskog_rate(V, dy, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi, c, g0,
                    second, phi_rho, e, limiter, contact, out):
    """Add the Enskog terms (module docstring) to the rate ``out`` (nf, N) of the hybrid
    data ``V`` (nf, N) (:func:`granhydro.couette.kernels.rhs` has the Boltzmann part, with
    the constant ``g0``).  ``phi_rho = 0``: the constant ``g0``; ``phi_rho > 0``: the local
    Carnahan–Starling g0 at ``phi = phi_rho rho`` (module docstring; ``e`` and ``limiter``
    are the Boltzmann rate's, for its correction).  ``contact`` (walls only; module
    docstring, "Walls"): 0 the fluxes continue into the ghost cells, 1 the hard-wall contact
    (the face fluxes times :func:`contact_weight`, 0 on the wall faces), 2 that and the
    one-sided pairs' deficit of the Boltzmann production (:func:`_one_sided_sources`), 3 the
    continued fluxes with that deficit."""
    nf, N = V.shape
    U = np.empty((nf, N + 4))
    for i in range(N):
        for k in range(nf):
            U[k, i + 2] = V[k, i]
        U[1, i + 2] = V[1, i] / V[0, i]
        U[2, i + 2] = V[2, i] / V[0, i]
    fill_ghosts(U, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi)
    chi = np.zeros((7, N + 4))
    th = np.zeros((9, N + 4))
    G = np.empty(N + 4)
    if phi_rho > 0.0:
        for a in range(N + 4):
            G[a] = g0_local(phi_rho * U[0, a])
        _local_g0_boltzmann(U, dy, level, G, g0, e, second, limiter, out)
    else:
        G[:] = g0
    cell_terms_g0(U, dy, c, G, second, phi_rho > 0.0, chi, th)
    h1 = 1.0 / (2.0 * dy)
    dth = np.empty(9)
    # hard-wall contact: the share of the pairs across each face that no wall cuts off
    # (1 beyond sigma of the walls, 0 on the wall faces; :func:`contact_weight`)
    w = np.ones(N + 1)
    if (contact == 1 or contact == 2) and bc_lo != BC_PERIODIC:
        for j in range(N + 1):
            w[j] = contact_weight(min(j, N - j) * dy)
    if contact >= 2 and bc_lo != BC_PERIODIC:
        _one_sided_sources(U, dy, level, G, e, second, out)
    for i in range(N):
        a = i + 2
        wl = w[i]
        wr = w[i + 1]
        if wl == 1.0 and wr == 1.0:
            dux = (U[1, a + 1] - U[1, a - 1]) * h1
            duy = (U[2, a + 1] - U[2, a - 1]) * h1
            for j in range(9):
                dth[j] = (th[j, a + 1] - th[j, a - 1]) * h1
        else:
            # face fluxes w (theta_a + theta_a+1)/2, and the work terms with each face's
            # u jump weighted by its w: the energy stays exact (module docstring, "Walls")
            for j in range(9):
                dth[j] = (wr * (th[j, a] + th[j, a + 1]) - wl * (th[j, a - 1] + th[j, a])) * h1
            dux = (wr * (U[1, a + 1] - U[1, a]) + wl * (U[1, a] - U[1, a - 1])) * h1
            duy = (wr * (U[2, a + 1] - U[2, a]) + wl * (U[2, a] - U[2, a - 1])) * h1
        pcxy = th[0, a]
        pcyy = th[1, a]
        out[1, i] -= dth[0]
        out[2, i] -= dth[1]
        dpxx = chi[0, a] - dth[2] - 2.0 * pcxy * dux
        dpxy = chi[1, a] - dth[3] - pcyy * dux - pcxy * duy
        dpyy = chi[2, a] - dth[4] - 2.0 * pcyy * duy
        dpzz = chi[3, a] - dth[5]
        out[3, i] += dpxx
        out[4, i] += dpyy
        out[5, i] += dpzz
        out[6, i] += dpxy
        if nf >= 9:
            rho = U[0, a]
            p = (U[3, a] + U[4, a] + U[5, a]) / 3.0
            tbb = th[2, a] + th[4, a] + th[5, a]
            out[7, i] += 0.5 * (chi[4, a] - dth[6] - (2.0 * th[2, a] + tbb) * dux
                                - 2.0 * th[3, a] * duy
                                + ((2.0 * U[3, a] + 3.0 * p) * dth[0]
                                   + 2.0 * U[6, a] * dth[1]) / rho)
            out[8, i] += 0.5 * (chi[5, a] - dth[7] - 2.0 * th[3, a] * dux
                                - (2.0 * th[4, a] + tbb) * duy
                                + (2.0 * U[6, a] * dth[0]
                                   + (2.0 * U[4, a] + 3.0 * p) * dth[1]) / rho)
            if nf >= 10:
                dM4 = (chi[6, a] - dth[8] - 4.0 * (th[6, a] * dux + th[7, a] * duy)
                       + 8.0 * (U[7, a] * dth[0] + U[8, a] * dth[1]) / rho)
                dp = (dpxx + dpyy + dpzz) / 3.0
                out[9, i] += rho * dM4 / (15.0 * p * p) - 2.0 * (1.0 + U[9, a]) * dp / p


@njit(cache=True, nogil=True)
def banded_jacobian_enskog(V, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, c, g0,
                           second, phi_rho, e, limiter, contact, h, radius, ncol, periodic,
                           offsets, weights, E0, Jb):
    """Add the coloured finite-difference Jacobian of :func:`add_enskog_rate` at ``V`` to
    ``Jb`` (the layout of :func:`granhydro.couette.newton.banded_jacobian`; ``E0`` the
    Enskog rate at ``V``)."""
    nf, N = V.shape
    Vp = V.copy()
    Rp = np.empty_like(V)
    acc = np.empty_like(V)
    for k in range(nf):
        hk = h[k]
        for col in range(ncol):
            acc[:, :] = 0.0
            for n in range(offsets.shape[0]):
                w = weights[n]
                if offsets[n] == 0.0:
                    for a in range(nf):
                        for i in range(N):
                            acc[a, i] += w * E0[a, i]
                    continue
                for j in range(col, N, ncol):
                    Vp[k, j] = V[k, j] + offsets[n] * hk
                Rp[:, :] = 0.0
                add_enskog_rate(Vp, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, c, g0,
                                second, phi_rho, e, limiter, contact, Rp)
                for a in range(nf):
                    for i in range(N):
                        acc[a, i] += w * Rp[a, i]
            for j in range(col, N, ncol):
                Vp[k, j] = V[k, j]
                for d in range(-radius, radius + 1):
                    i = j - d
                    if periodic:
                        i = i % N
                    elif i < 0 or i >= N:
                        continue
                    for a in range(nf):
                        Jb[i, radius + d, a, k] += acc[a, i] / hk


__all__ = ["ENSKOG_LAYOUTS", "PHI_LOCAL_MAX", "add_enskog_rate", "banded_jacobian_enskog",
           "cell_terms", "cell_terms_g0", "check_enskog_level", "contact_weight", "g0_local"]
