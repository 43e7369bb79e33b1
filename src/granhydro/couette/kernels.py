"""Module-level numba kernels of the 1-D Couette scheme (hybrid, Galilean invariant).

Evolved variables ``V`` per cell: the conserved ``rho, rho u_x, rho u_y`` and the
primitive ``P_xx, P_yy, P_zz, P_xy, (q_x, q_y, (alpha2))``.  Semi-discretisation:

- mass and momentum: finite volumes, ``dV_i/dt = -(F_{i+1/2} - F_{i-1/2})/dy + S_i`` with a
  Rusanov (local Lax–Friedrichs) face flux, so mass and momentum are conserved to round-off;
- P, q, alpha2: the quasi-linear primitive form ``dU/dt = -A(U) dU/dy + S_U(U)`` of
  :func:`equations.primitive_system` with ``dU/dy`` from face averages of the reconstructed
  states and the same Rusanov dissipation ``(D_{i+1/2} - D_{i-1/2})/dy``,
  ``D = s (U_R - U_L)/2``, on the primitive jumps.

``A`` and the primitive sources do not contain ``u_x``, and a linear ``u_x`` profile is
reconstructed exactly, so the uniform-shear state is an exact discrete steady state and
equals the homogeneous solution to round-off (a conservative total-velocity form would
carry an O((gamma_dot dy)^2/T) error there).  Faces carry states reconstructed from the
primitive fields (limiter 0: piecewise constant, first order; 1 minmod; 2 monotonised
central; 3 unlimited central slopes, second order and differentiable, for Newton).  Two
ghost cells per side are filled for *all fields jointly* (periodic with Lees–Edwards
shift, specular mirror, Maxwell walls whose odd fields come from the kinetic wall model).

Every kernel is ``@njit(cache=True)`` at module level: a second run of a case loads the
compiled code from the cache instead of recompiling.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..geometry import BC_MAXWELL, BC_PERIODIC
from ..kinetics._walls_generated import maxwell_kinetic_wall
from ..levels._generated import (ODD_INDEX, SPEED_FACTOR, SPEED_PYY_ONLY, cons, hybrid_source,
                                 prim, transport, wall_face)
from ..levels._regularised_generated import (REGULARISED, kurtosis_flux, regularised_flux,
                                             regularised_wall_even)
from ..levels.tags import level_code

LIMITER_NONE, LIMITER_MINMOD, LIMITER_MC, LIMITER_CENTRAL = 0, 1, 2, 3
#: cells a face state reads on each side of its cell (slope of the reconstruction)
RECONSTRUCTION_REACH = 1
#: length of the production work array (kinetics._generated.production_kernel)
N_PRODUCTIONS = 10
_SQRT2PI = np.sqrt(2.0) * np.pi
#: grid-scale damping of the steady solver's central scheme (docs/couette.md): its Rusanov
#: speed ``s`` gets ``+ CENTRAL_DAMPING max(0, lambda/dy - CENTRAL_DAMPING_ONSET) c``
#: (``lambda`` the local mean free path, ``c = kappa sqrt(T)`` of the face average), so grids
#: that resolve the mean free path by more than CENTRAL_DAMPING_ONSET cells get a
#: dissipation ``~ C c lambda dy^2 d4U/dy4 / 8``: second order, like the scheme, and zero on
#: the uniform-shear state
CENTRAL_DAMPING = 4.0
CENTRAL_DAMPING_ONSET = 4.0
#: the damping fades out towards a Maxwell wall: its speed is multiplied by
#: ``1 - exp(-(d / (WALL_DAMPING_FADE lambda))^2)``, ``d`` the face's distance from the wall.
#: The ghost cells of a Maxwell wall extrapolate, so the damping's third differences there
#: are O(dy^2), not O(dy^3): at full strength there, the damping left a wall layer whose slip
#: error shrank like dy^0.6 (docs/stability.md §6). Specular walls mirror exactly and keep the full damping.
WALL_DAMPING_FADE = 1.0
#: regularised moments (outputs of ``regularised_faces``) odd in y: m_yxx, m_yyy, m_yzz,
#: R_xy, Y_y (m_yxy and R_yy are even)
REGULARISED_ODD = (0, 1, 2, 4, 6)
#: index in a wall's data ``(u_w, T_w, chi[, mode])`` of R14's wall condition for its
#: regularised moments on a Maxwell wall (docs/regularised.md §3): absent or 0 the Grad-type
#: condition (odd regularised parts zero), 1 the kinetic (R13-type) conditions
WALL_REGULARISED_MODE = 3


def stencil_radius(level: int, limiter: int) -> int:
    """Half-width of the scheme's stencil: ``rhs`` of cell ``i`` reads cells ``i - r .. i + r``.

    A face between cells ``a`` and ``a + 1`` reads ``a - reach .. a + 1 + reach`` (the
    reconstruction's slopes), and a cell's rate reads its two faces: ``r = 1 + reach`` (2 for
    every level and limiter of this scheme; the first-order scheme reads 1 but shares the
    layout).  Ghost cells read only cells inside the stencil (the wall's two inner cells;
    periodic images), so the Jacobian of ``rhs`` is block-banded with ``2 r + 1`` blocks per
    row (cyclic in a periodic cell).  The steady Newton solver's colouring and band width
    come from this number, not from a literal.
    """
    return 1 + RECONSTRUCTION_REACH


def scheme_damping(limiter: int) -> tuple[float, float]:
    """``(damping, damping_onset)`` arguments of :func:`rhs` for a limiter code: the central
    scheme is damped (:data:`CENTRAL_DAMPING`), the others are not.

    Why: G13/G14 in shear are not hyperbolic; their linearisation about uniform shear has a
    real growth rate that crosses zero at ``k lambda ~ 3`` and grows with ``k``, and the
    central scheme's third-order Rusanov term brings it back below zero only near the grid
    scale.  Each zero crossing is a neutral standing wave of the *steady* discrete
    equations, so the steady solution carries grid-scale wiggles (wavelength ~8 cells at
    dy = lambda/10) and Newton's Jacobian is nearly singular.  The extra dissipation, of
    second order, closes the growing band on grids down to dy ~ lambda/100.
    """
    if limiter == LIMITER_CENTRAL:
        return CENTRAL_DAMPING, CENTRAL_DAMPING_ONSET
    return 0.0, 0.0


@njit(cache=True, nogil=True)
def max_speed(level, u):
    """Bound on the characteristic speeds |u_y| + kappa sqrt(max(P_yy/rho, T))."""
    rho = u[0]
    pyy = u[4] / rho
    T = (u[3] + u[4] + u[5]) / (3.0 * rho)
    code = level_code(level)
    c2 = pyy if SPEED_PYY_ONLY[code] else max(pyy, T)
    return abs(u[2]) + SPEED_FACTOR[code] * np.sqrt(max(c2, 0.0))


@njit(cache=True, nogil=True)
def _slope(a, b, c, limiter):
    dl = b - a
    dr = c - b
    if limiter == 0:
        return 0.0
    if limiter == 3:  # unlimited central slope
        return 0.5 * (dl + dr)
    if dl * dr <= 0.0:
        return 0.0
    if limiter == 1:  # minmod
        return dl if abs(dl) < abs(dr) else dr
    # monotonised central
    s = 0.5 * (dl + dr)
    lim = 2.0 * min(abs(dl), abs(dr))
    return np.sign(s) * min(abs(s), lim)


@njit(cache=True, nogil=True)
def _wall(U, level, inner, g_adj, g_far, second_inner, side, maxwell, wall):
    """Ghost cells of one wall: even fields mirrored (specular) or extrapolated (Maxwell),
    odd fields reflected about the value the wall condition prescribes on the wall face
    (0 for specular; the level's kinetic wall conditions for Maxwell)."""
    nf = U.shape[0]
    for k in range(nf):
        U[k, g_adj] = U[k, inner]
        U[k, g_far] = U[k, second_inner]
    f0, f1, f2 = 0.0, 0.0, 0.0
    if maxwell:
        # a Maxwell wall is no mirror: extrapolate the even fields linearly (mirror where
        # that would make rho or a normal stress non-positive)
        for k in range(nf):
            d = U[k, inner] - U[k, second_inner]
            a = U[k, inner] + d
            b = U[k, inner] + 2.0 * d
            if (k == 0 or 3 <= k <= 5) and (a <= 0.0 or b <= 0.0):
                continue
            U[k, g_adj] = a
            U[k, g_far] = b
        # the wall condition sees the state on the wall face (the mean of the wall cell and
        # its extrapolated ghost), not the wall cell's: second order in dy
        W = 0.5 * (U[:, inner] + U[:, g_adj])
        f0, f1, f2 = wall_face(level, W, side, wall[0], wall[1], wall[2])
    face = (f0, f1, f2)
    for n in range(ODD_INDEX.shape[1]):
        k = ODD_INDEX[level_code(level), n]
        if k >= 0:
            U[k, g_adj] = 2.0 * face[n] - U[k, inner]
            U[k, g_far] = 2.0 * face[n] - U[k, second_inner]


@njit(cache=True, nogil=True)
def fill_ghosts(U, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi):
    """Fill the two ghost cells on each side of ``U`` (nf, N+4) for all fields jointly.

    ``shear_shift`` is the Lees–Edwards jump ``gamma_dot L`` of u_x across the period.
    ``wall_lo/hi`` = (u_w, T_w, chi) of the walls (used by Maxwell walls only).
    """
    nf, M = U.shape
    N = M - 4
    if bc_lo == BC_PERIODIC:
        for g in range(2):
            for k in range(nf):
                U[k, g] = U[k, N + g]
                U[k, N + 2 + g] = U[k, 2 + g]
            U[1, g] -= shear_shift
            U[1, N + 2 + g] += shear_shift
        return
    _wall(U, level, 2, 1, 0, 3, -1, bc_lo == BC_MAXWELL, wall_lo)
    _wall(U, level, N + 1, N + 2, N + 3, N, 1, bc_hi == BC_MAXWELL, wall_hi)


@njit(cache=True, nogil=True)
def hybrid_to_primitive(V, U):
    """Primitive fields of hybrid data (nf, N): only the velocities differ."""
    for i in range(V.shape[1]):
        U[:, i] = V[:, i]
        U[1, i] = V[1, i] / V[0, i]
        U[2, i] = V[2, i] / V[0, i]


@njit(cache=True, nogil=True)
def primitive_to_hybrid(U, V):
    for i in range(U.shape[1]):
        V[:, i] = U[:, i]
        V[1, i] = U[1, i] * U[0, i]
        V[2, i] = U[2, i] * U[0, i]


@njit(cache=True, nogil=True)
def rhs(V, y, dy, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi, gamma_gas, inv_tau,
        e, sigma, m, g0, second, limiter, damping, damping_onset, out):
    """Time derivative ``out = dV/dt`` of the hybrid variables ``V`` (nf, N): transport and
    the cells' local sources (:func:`rate_parts` with both)."""
    rate_parts(V, y, dy, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi, gamma_gas,
               inv_tau, e, sigma, m, g0, second, limiter, damping, damping_onset, True, out)


@njit(cache=True, nogil=True)
def rate_parts(V, y, dy, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi, gamma_gas,
               inv_tau, e, sigma, m, g0, second, limiter, damping, damping_onset, sources, out):
    """Time derivative ``out = dV/dt`` of the hybrid variables ``V`` (nf, N); with
    ``sources = False`` without the cells' local sources (collisional production and drag,
    :func:`cell_source`), whose Jacobian is block diagonal and is taken cell by cell
    (:func:`granhydro.couette.newton.banded_jacobian`).

    Parameters
    ----------
    V : ndarray (nf, N)
        rho, rho u_x, rho u_y, then the primitive P_xx, P_yy, P_zz, P_xy, (q_x, q_y, (alpha2)).
    y : ndarray (N,)
        Cell centres; the gas velocity is ``v_x = gamma_gas * y`` (Stokes Couette flow).
    level : tuple
        Level tag (``LevelSpec.tag``, :mod:`granhydro.levels.tags`): the kernel compiles
        once per level, with that level's equations only.
    second : bool
        Second-order (exact for (12)) collisional sources, else linear.
    limiter : int
        0 none (first order), 1 minmod, 2 monotonised central, 3 unlimited central.
    damping, damping_onset : float
        Grid-scale damping: the Rusanov speed gets ``+ damping max(0, lambda/dy -
        damping_onset) kappa sqrt(T_face)`` (:func:`scheme_damping`: :data:`CENTRAL_DAMPING`
        for the steady solver's central scheme, none otherwise).
    """
    nf, N = V.shape
    U = np.empty((nf, N + 4))
    for i in range(N):
        for k in range(nf):
            U[k, i + 2] = V[k, i]
        U[1, i + 2] = V[1, i] / V[0, i]
        U[2, i + 2] = V[2, i] / V[0, i]
    fill_ghosts(U, level, bc_lo, bc_hi, shear_shift, wall_lo, wall_hi)
    reg = REGULARISED[level_code(level)]
    # R14's kinetic wall conditions: odd wall values and odd regularised moments of each
    # Maxwell wall face (row 0 lower, 1 upper: P_xy, q_y, m_yxx, m_yyy, m_yzz, R_xy, Y_y)
    kin = np.zeros((2, 7))
    kin_lo = reg and bc_lo == BC_MAXWELL and kinetic_walls(wall_lo)
    kin_hi = reg and bc_hi == BC_MAXWELL and kinetic_walls(wall_hi)
    if kin_lo:
        kinetic_wall(U, level, -1, dy, limiter, wall_lo, e, sigma, m, g0, kin[0])
    if kin_hi:
        kinetic_wall(U, level, 1, dy, limiter, wall_hi, e, sigma, m, g0, kin[1])
    Fm = np.empty((3, N + 1))      # mass and momentum face fluxes
    Ub = np.empty((nf, N + 1))     # face averages of the reconstructed states
    D = np.empty((nf, N + 1))      # Rusanov dissipation of the primitive rows
    S = np.zeros((nf, N + 4))      # slopes of the reconstruction (cells 1 .. N + 2)
    for a in range(1, N + 3):
        for k in range(nf):
            S[k, a] = _slope(U[k, a - 1], U[k, a], U[k, a + 1], limiter)
    uL = np.empty(nf)
    uR = np.empty(nf)
    jump = np.empty(nf)
    for j in range(N + 1):
        a = j + 1  # cell left of the face (ghost-padded index)
        for k in range(nf):
            uL[k] = U[k, a] + 0.5 * S[k, a]
            uR[k] = U[k, a + 1] - 0.5 * S[k, a + 1]
            # uR - uL from differences of neighbours: no cancellation of large values
            # (u_x ~ gamma_dot H/2 is many thermal speeds)
            jump[k] = (U[k, a + 1] - U[k, a]) - 0.5 * (S[k, a] + S[k, a + 1])
        s = max(max_speed(level, uL), max_speed(level, uR))
        rl, rr = uL[0], uR[0]
        if damping > 0.0:
            # grid-scale damping: (F - 1) times a *smooth* thermal speed of the face average
            # (no max over the two sides, no |u_y|: the kinks of the Rusanov speed would be
            # amplified F-fold and stall Newton); lambda = m/(sqrt(2) pi rho sigma^2)
            rf = 0.5 * (rl + rr)
            Tf = (uL[3] + uR[3] + uL[4] + uR[4] + uL[5] + uR[5]) / (6.0 * rf)
            extra = damping * max(0.0, m / (_SQRT2PI * rf * sigma * sigma * dy) - damping_onset)
            if bc_lo == BC_MAXWELL or bc_hi == BC_MAXWELL:
                lam_f = m / (_SQRT2PI * rf * sigma * sigma)
                d = (min(j, N - j) if bc_lo == bc_hi else j if bc_lo == BC_MAXWELL
                     else N - j) * dy / (WALL_DAMPING_FADE * lam_f)
                extra *= 1.0 - np.exp(-d * d)
            s += extra * SPEED_FACTOR[level_code(level)] * np.sqrt(max(Tf, 0.0))
        fl0 = rl * uL[2]
        fr0 = rr * uR[2]
        fl1 = uL[6] + rl * uL[1] * uL[2]
        fr1 = uR[6] + rr * uR[1] * uR[2]
        fl2 = uL[4] + rl * uL[2] * uL[2]
        fr2 = uR[4] + rr * uR[2] * uR[2]
        # Rusanov: s/2 times the jumps of rho, rho u_x, rho u_y (rr uR - rl uL); with the
        # grid-scale damping (s up to ~100x) the momentum jumps are formed from differences
        # of neighbours, else the cancellation of rho u_x ~ rho gamma_dot H/2 sets the
        # residual's rounding floor on fine grids
        Fm[0, j] = 0.5 * (fl0 + fr0) - 0.5 * s * (rr - rl)
        if damping > 0.0:
            Fm[1, j] = 0.5 * (fl1 + fr1) - 0.5 * s * (rr * jump[1] + uL[1] * jump[0])
            Fm[2, j] = 0.5 * (fl2 + fr2) - 0.5 * s * (rr * jump[2] + uL[2] * jump[0])
        else:
            Fm[1, j] = 0.5 * (fl1 + fr1) - 0.5 * s * (rr * uR[1] - rl * uL[1])
            Fm[2, j] = 0.5 * (fl2 + fr2) - 0.5 * s * (rr * uR[2] - rl * uL[2])
        for k in range(nf):
            Ub[k, j] = 0.5 * (uL[k] + uR[k])
            D[k, j] = 0.5 * s * jump[k]
    if bc_lo != BC_PERIODIC:
        # walls: no mass flux; the momentum flux is the face value of the wall condition
        # (P_xy from the kinetic wall model, P_yy mirrored), without numerical dissipation
        for j, g, i in ((0, 1, 2), (N, N + 2, N + 1)):
            Fm[0, j] = 0.0
            Fm[1, j] = 0.5 * (U[6, g] + U[6, i])
            Fm[2, j] = 0.5 * (U[4, g] + U[4, i])
    prod = np.empty(N_PRODUCTIONS)
    src = np.empty(nf)
    du = np.empty(nf)
    tr = np.zeros(nf)
    if reg:
        Fr = regularised_faces(U, Ub, dy, level, bc_lo == BC_MAXWELL, bc_hi == BC_MAXWELL,
                               e, sigma, m, g0)
        if kin_lo:
            for n in range(5):
                Fr[REGULARISED_ODD[n], 0] = kin[0, 2 + n]
        if kin_hi:
            for n in range(5):
                Fr[REGULARISED_ODD[n], N] = kin[1, 2 + n]
    else:
        Fr = np.zeros((7, 1))
    for i in range(N):
        ui = U[:, i + 2]
        for k in range(nf):
            du[k] = (Ub[k, i + 1] - Ub[k, i]) / dy
        transport(level, ui, du, tr)
        if sources:
            hybrid_source(level, ui, gamma_gas * y[i], inv_tau, e, sigma, m, g0, second, prod,
                          src)
        else:
            src[:] = 0.0
        for k in range(3):
            out[k, i] = -(Fm[k, i + 1] - Fm[k, i]) / dy + src[k]
        for k in range(3, nf):
            out[k, i] = -tr[k] + (D[k, i + 1] - D[k, i]) / dy + src[k]
        if reg:
            regularised_rate(Fr, i, ui, dy, out)


@njit(cache=True, nogil=True)
def cell_source(level, v, v_x, inv_tau, e, sigma, m, g0, second, prod, u, out):
    """The local source of one cell of :func:`rhs` (``out``, hybrid rows) at its hybrid
    state ``v`` (``u``: work array for the primitive state, ``prod``: for the productions)."""
    for k in range(v.shape[0]):
        u[k] = v[k]
    u[1] = v[1] / v[0]
    u[2] = v[2] / v[0]
    hybrid_source(level, u, v_x, inv_tau, e, sigma, m, g0, second, prod, out)


@njit(cache=True, nogil=True)
def cell_source_jacobian(level, v, v_x, inv_tau, e, sigma, m, g0, second, h, offsets, weights,
                         prod, u, x, f, acc, J):
    """Finite-difference Jacobian ``J[a, k] = d src_a / d v_k`` of one cell's local source
    (:func:`cell_source`) at ``v``: ``sum_n weights[n] src(v + offsets[n] h_k e_k) / h_k``
    (the stencils of ``newton.FD_STENCILS``); ``prod, u, x, f, acc`` are work arrays."""
    nf = v.shape[0]
    for a in range(nf):
        x[a] = v[a]
    for k in range(nf):
        hk = h[k]
        acc[:] = 0.0
        for n in range(offsets.shape[0]):
            x[k] = v[k] + offsets[n] * hk
            cell_source(level, x, v_x, inv_tau, e, sigma, m, g0, second, prod, u, f)
            for a in range(nf):
                acc[a] += weights[n] * f[a]
        x[k] = v[k]
        for a in range(nf):
            J[a, k] = acc[a] / hk


@njit(cache=True, nogil=True)
def regularised_faces(U, Ub, dy, level, maxwell_lo, maxwell_hi, e, sigma, m, g0):
    """Regularised moments (m_yxx, m_yyy, m_yzz, m_yxy, R_xy, R_yy, Y_y) on every face
    (docs/regularised.md eqs. (R4), (R10)): the face average of the reconstructed states and
    the two-point gradient of the adjacent cells (ghost cells at specular walls).

    On the face of a Maxwell wall (``maxwell_lo/hi``) the odd moments (m_yxx, m_yyy, m_yzz,
    R_xy, Y_y) are those of G14's distribution: their regularised parts vanish (a Grad-type
    wall condition, the default; docs/regularised.md §3; :func:`rhs` replaces them by the
    kinetic ones of :func:`kinetic_wall` when the wall data ask for them); the even ones
    (m_yxy, R_yy) take the one-sided
    second-order gradient of the wall's three inner cells (odd fields: of the wall value and
    two cells), not the ghost cells', whose extrapolation leaves the wall condition to the
    grid."""
    nf = U.shape[0]
    nfaces = Ub.shape[1]
    code = level_code(level)
    Fr = np.empty((7, nfaces))
    grad = np.empty(nf)
    val = np.empty(6)
    for j in range(nfaces):
        a = j + 1
        wall = (j == 0 and maxwell_lo) or (j == nfaces - 1 and maxwell_hi)
        if wall:
            i1, i2, i3, sg = (2, 3, 4, 1.0) if j == 0 else (a, a - 1, a - 2, -1.0)
            for k in range(nf):
                grad[k] = sg * (-2.0 * U[k, i1] + 3.0 * U[k, i2] - U[k, i3]) / dy
            for n in range(ODD_INDEX.shape[1]):
                k = ODD_INDEX[code, n]
                if k >= 0:  # the face average is the wall value (ghosts reflected about it)
                    grad[k] = sg * (-8.0 * Ub[k, j] + 9.0 * U[k, i1] - U[k, i2]) / (3.0 * dy)
        else:
            for k in range(nf):
                grad[k] = (U[k, a + 1] - U[k, a]) / dy
        regularised_flux(Ub[:, j], grad, e, sigma, m, g0, val)
        for c in range(6):
            Fr[c, j] = val[c]
        Fr[6, j] = kurtosis_flux(Ub[:, j], grad, e, sigma, m, g0)
        if wall:
            for c in REGULARISED_ODD:
                Fr[c, j] = 0.0
    return Fr


@njit(cache=True, nogil=True)
def kinetic_walls(wall):
    """Whether a wall's data ask for R14's kinetic wall conditions
    (:data:`WALL_REGULARISED_MODE`)."""
    return wall.shape[0] > WALL_REGULARISED_MODE and wall[WALL_REGULARISED_MODE] == 1.0


@njit(cache=True, nogil=True)
def _kinetic_residual(U, level, side, dy, limiter, wall, e, sigma, m, g0, x, res):
    """``res = K(x) - x`` of R14's kinetic wall conditions on a Maxwell wall face for the
    trial wall values ``x = (P_xy, q_y)``; ``res[2:]`` the odd regularised moments.

    The face's even regularised moments m_xyy (= m_yxy) and R_yy are those of
    :func:`regularised_faces` on that face (face average of the reconstructed states, whose
    odd fields equal the wall values; one-sided gradients), evaluated with ``x``, and R_xx
    comes from the same face data (``regularised_wall_even``); ``K`` is
    ``kinetics._walls_generated.maxwell_kinetic_wall`` at the wall state of :func:`_wall`.
    Y_x is set to its Grad value 0: the face's Y_x carries the one-sided wall gradient of
    q_y, which converges slowly, and the wall slip with it (docs/regularised.md §3)."""
    nf = U.shape[0]
    M = U.shape[1]
    N = M - 4
    if side == -1:
        a, inner, g_adj, i1, i2, i3, sg = 1, 2, 1, 2, 3, 4, 1.0
    else:
        a, inner, g_adj, i1, i2, i3, sg = N + 1, N + 1, N + 2, N + 1, N, N - 1, -1.0
    ub = np.empty(nf)
    grad = np.empty(nf)
    for k in range(nf):
        sl = _slope(U[k, a - 1], U[k, a], U[k, a + 1], limiter)
        sr = _slope(U[k, a], U[k, a + 1], U[k, a + 2], limiter)
        ub[k] = 0.5 * (U[k, a] + 0.5 * sl + U[k, a + 1] - 0.5 * sr)
        grad[k] = sg * (-2.0 * U[k, i1] + 3.0 * U[k, i2] - U[k, i3]) / dy
    ub[2], ub[6], ub[8] = 0.0, x[0], x[1]
    for k in (2, 6, 8):
        grad[k] = sg * (-8.0 * ub[k] + 9.0 * U[k, i1] - U[k, i2]) / (3.0 * dy)
    val = np.empty(6)
    regularised_flux(ub, grad, e, sigma, m, g0, val)
    ev = np.empty(2)
    regularised_wall_even(ub, grad, e, sigma, m, g0, ev)
    w = np.empty(nf)
    for k in range(nf):
        w[k] = 0.5 * (U[k, inner] + U[k, g_adj])
    out = maxwell_kinetic_wall(side, w[0], w[1], w[3], w[4], w[5], w[7], w[9], wall[0],
                               wall[1], wall[2], val[3], ev[0], val[5], 0.0)
    for n in range(7):
        res[n] = out[n]
    res[0] -= x[0]
    res[1] -= x[1]


@njit(cache=True, nogil=True)
def kinetic_wall(U, level, side, dy, limiter, wall, e, sigma, m, g0, kin):
    """R14's kinetic (R13-type) wall conditions on one Maxwell wall (docs/regularised.md §3).

    The wall values ``x = (P_xy, q_y)`` of G14's conditions gain the face's even
    regularised moments (``walls.kinetic_regularised_conditions``), which in turn depend on
    ``x`` through the face state and the one-sided gradients of the odd fields.  Both
    dependences are affine (every term of m_xyy, R_yy is a field times a gradient, and even
    in y), so ``x = K(x)`` is a 2x2 linear system: its matrix from differences with steps of
    the wall's pressure scale (exact for an affine map), then Newton steps to round-off.
    On return the odd ghosts are reflected about ``x``; ``kin`` holds ``x`` and the odd
    regularised moments (m_yxx, m_yyy, m_yzz, R_xy, Y_y) of the face."""
    inner, g_adj, g_far, second = (2, 1, 0, 3) if side == -1 else (
        U.shape[1] - 3, U.shape[1] - 2, U.shape[1] - 1, U.shape[1] - 4)
    x = np.array([0.5 * (U[6, inner] + U[6, g_adj]), 0.5 * (U[8, inner] + U[8, g_adj])])
    rho = U[0, inner]
    T = (U[3, inner] + U[4, inner] + U[5, inner]) / (3.0 * rho)
    h = np.array([rho * T, rho * T * np.sqrt(T)])
    r0 = np.empty(7)
    r1 = np.empty(7)
    J = np.empty((2, 2))
    _kinetic_residual(U, level, side, dy, limiter, wall, e, sigma, m, g0, x, r0)
    for c in range(2):
        xp = x.copy()
        xp[c] += h[c]
        _kinetic_residual(U, level, side, dy, limiter, wall, e, sigma, m, g0, xp, r1)
        J[0, c] = (r1[0] - r0[0]) / h[c]
        J[1, c] = (r1[1] - r0[1]) / h[c]
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    for _ in range(3):
        dx0 = (J[1, 1] * r0[0] - J[0, 1] * r0[1]) / det
        dx1 = (J[0, 0] * r0[1] - J[1, 0] * r0[0]) / det
        x[0] -= dx0
        x[1] -= dx1
        _kinetic_residual(U, level, side, dy, limiter, wall, e, sigma, m, g0, x, r0)
        if abs(r0[0]) <= 1e-14 * h[0] and abs(r0[1]) <= 1e-14 * h[1]:
            break
    kin[0], kin[1] = x[0], x[1]
    for n in range(5):
        kin[2 + n] = r0[2 + n]
    for k, v in ((6, x[0]), (8, x[1])):
        U[k, g_adj] = 2.0 * v - U[k, inner]
        U[k, g_far] = 2.0 * v - U[k, second]


@njit(cache=True, nogil=True)
def regularised_rate(Fr, i, ui, dy, out):
    """Add R14's extra rates of cell i (state ``ui``; docs/regularised.md eq. (R6)):
    ``dP_ab/dt -= d_y m_yab``, ``dq_a/dt -= (1/2) d_y R_ya`` and
    ``dalpha2/dt -= d_y Y_y / (15 rho T^2)``, differences of the face values of
    :func:`regularised_faces` (conservative for P, q and rho <C^4>)."""
    for c in range(4):
        out[3 + c, i] -= (Fr[c, i + 1] - Fr[c, i]) / dy
    out[7, i] -= 0.5 * (Fr[4, i + 1] - Fr[4, i]) / dy
    out[8, i] -= 0.5 * (Fr[5, i + 1] - Fr[5, i]) / dy
    T = (ui[3] + ui[4] + ui[5]) / (3.0 * ui[0])
    out[9, i] -= (Fr[6, i + 1] - Fr[6, i]) / dy / (15.0 * ui[0] * T * T)
