"""Numba kernels of the plane-Couette DSMC: exact free flight with walls, cell sorting,
sampling, and the step loop (the method is described in :mod:`granhydro.dsmc.couette`).

Wall kinds are the package's one boundary-condition enumeration
(:data:`granhydro.geometry.BC_SPECULAR`, ``BC_MAXWELL``, ``BC_PERIODIC``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..geometry import BC_MAXWELL, BC_PERIODIC, BC_SPECULAR  # noqa: F401  (kernel constants)
from . import kernels

#: per-wall counters: hits, sum dc_x, sum dc_y, sum d(c^2/2) (gas gains), diffuse emissions,
#: sum (c_x - u_w) of emitted, sum (c_x - u_w)^2 of emitted, sum c_y^2 of emitted
N_WALL = 8
#: per-cell accumulators: count, w_x, w_y, w_z, w_xx, w_yy, w_zz, w_xy, w_xz, w_yz,
#: w^2 w_x, w^2 w_y, w^2 w_z, w^4
N_ACC = 14
#: per-cell collisional (virial) accumulators: sum (1+e)/2 (g.k) sigma k_a k_b over the
#: collisions of the cell, components xx, yy, zz, xy, xz, yz (docs/enskog.md §8)
N_COLL = 6
_MAX_SUB = 200


@numba.njit(cache=True)
def flight(y, c, t, gamma_dot, inv_tau):
    """Exact free flight of one particle under Stokes drag toward ``v = gamma_dot y e_x``.

    Parameters
    ----------
    y : float
        Start position.
    c : ndarray, shape (3,)
        Velocity, modified in place.
    t : float
        Flight time.
    gamma_dot, inv_tau : float
        Gas shear rate and ``1/tau_v`` (0: no drag).

    Returns
    -------
    float
        End position (no walls; see module docstring for the closed form).
    """
    if inv_tau == 0.0:
        return y + c[1] * t
    E = math.exp(-t * inv_tau)
    L = -math.expm1(-t * inv_tau) / inv_tau  # tau (1 - E), accurate for small t/tau
    return _flight_EL(y, c, t, E, L, gamma_dot, inv_tau)


@numba.njit(cache=True)
def _flight_EL(y, c, t, E, L, gamma_dot, inv_tau):
    """:func:`flight` with precomputed ``E = exp(-t/tau)``, ``L = tau (1 - E)`` (shared by
    every particle that flies the whole step)."""
    if inv_tau == 0.0:
        return y + c[1] * t
    y1 = y + c[1] * L
    c[0] = gamma_dot * y1 + (c[0] - gamma_dot * y - gamma_dot * c[1] * t) * E
    c[1] *= E
    c[2] *= E
    return y1


@numba.njit(cache=True)
def _hit_time(y, cy, yw, inv_tau):
    """Time to reach ``yw`` (caller knows it is reached): ``tau (1-E) = (yw - y)/cy``."""
    s = (yw - y) / cy
    if s <= 0.0:
        return 0.0
    if inv_tau == 0.0:
        return s
    a = s * inv_tau
    if a >= 1.0:
        return math.inf
    return -math.log1p(-a) / inv_tau


@numba.njit(cache=True)
def _wall(c, side, kind, uw, Tw, chi, rng, acc):
    """Apply the wall rule to ``c`` at wall ``side`` (0 lower, 1 upper); count the exchange."""
    cx0, cy0, cz0 = c[0], c[1], c[2]
    if kind == BC_MAXWELL and rng.random() < chi:
        s = math.sqrt(Tw)
        c[0] = uw + s * rng.standard_normal()
        c[2] = s * rng.standard_normal()
        cy = math.sqrt(-2.0 * Tw * math.log(1.0 - rng.random()))
        c[1] = cy if side == 0 else -cy
        acc[side, 4] += 1.0
        acc[side, 5] += c[0] - uw
        acc[side, 6] += (c[0] - uw) ** 2
        acc[side, 7] += cy * cy
    else:
        c[1] = -c[1]
    acc[side, 0] += 1.0
    acc[side, 1] += c[0] - cx0
    acc[side, 2] += c[1] - cy0
    acc[side, 3] += 0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - cx0 * cx0 - cy0 * cy0
                           - cz0 * cz0)


@numba.njit(cache=True)
def move(y, v, t, H, gamma_dot, inv_tau, kind, uw_lo, uw_hi, Tw, chi, rng, wall_acc):
    """Free flight of all particles for a time ``t`` with exact wall interactions.

    Parameters
    ----------
    y : ndarray, shape (N,)
        Positions in ``[-H/2, H/2]``, modified in place.
    v : ndarray, shape (N, 3)
        Velocities, modified in place.
    t : float
        Flight time.
    H : float
        Channel width.
    gamma_dot, inv_tau : float
        Gas shear rate and ``1/tau_v``.
    kind : int
        ``BC_SPECULAR``, ``BC_MAXWELL`` or ``BC_PERIODIC`` (Lees–Edwards).
    uw_lo, uw_hi, Tw, chi : float
        Wall velocities, wall temperature and accommodation (Maxwell).
    rng : numpy.random.Generator
    wall_acc : ndarray, shape (2, N_WALL)
        Wall counters (lower, upper), accumulated.

    Returns
    -------
    int
        Number of particles found outside the channel afterwards (always 0).
    """
    h2 = 0.5 * H
    c = np.empty(3)
    lost = 0
    E_t = math.exp(-t * inv_tau)
    L_t = t if inv_tau == 0.0 else -math.expm1(-t * inv_tau) / inv_tau
    for i in range(y.shape[0]):
        yi = y[i]
        c[0] = v[i, 0]
        c[1] = v[i, 1]
        c[2] = v[i, 2]
        rem = t
        for it in range(10000):
            cy = c[1]
            # end position without walls
            if it == 0:
                y_end = yi + cy * L_t
            elif inv_tau == 0.0:
                y_end = yi + cy * rem
            else:
                y_end = yi - cy * math.expm1(-rem * inv_tau) / inv_tau
            if -h2 <= y_end <= h2:
                if it == 0:
                    yi = _flight_EL(yi, c, rem, E_t, L_t, gamma_dot, inv_tau)
                else:
                    yi = flight(yi, c, rem, gamma_dot, inv_tau)
                if yi > h2:  # rounding
                    yi = h2
                elif yi < -h2:
                    yi = -h2
                break
            side = 1 if y_end > h2 else 0
            yw = h2 if side == 1 else -h2
            th = _hit_time(yi, cy, yw, inv_tau)
            if th > rem:
                th = rem
            flight(yi, c, th, gamma_dot, inv_tau)
            rem -= th
            if kind == BC_PERIODIC:
                if side == 1:
                    yi = -h2
                    c[0] -= gamma_dot * H
                else:
                    yi = h2
                    c[0] += gamma_dot * H
                wall_acc[side, 0] += 1.0
            else:
                yi = yw
                _wall(c, side, kind, uw_hi if side == 1 else uw_lo, Tw, chi, rng, wall_acc)
        y[i] = yi
        v[i, 0] = c[0]
        v[i, 1] = c[1]
        v[i, 2] = c[2]
        if not (-h2 <= yi <= h2):
            lost += 1
    return lost


@numba.njit(cache=True)
def sort_cells(y, H, n_cells, order, start, cnt, cell, fill):
    """Counting sort of particles into ``n_cells`` equal cells of ``[-H/2, H/2]``.

    ``order[start[k]:start[k] + cnt[k]]`` are the particles of cell ``k``; ``cell`` (N,)
    and ``fill`` (n_cells,) are work arrays.
    """
    dy = H / n_cells
    cnt[:] = 0
    for i in range(y.shape[0]):
        k = int((y[i] + 0.5 * H) / dy)
        if k < 0:
            k = 0
        elif k >= n_cells:
            k = n_cells - 1
        cell[i] = k
        cnt[k] += 1
    s = 0
    for k in range(n_cells):
        start[k] = s
        s += cnt[k]
    fill[:] = start
    for i in range(y.shape[0]):
        k = cell[i]
        order[fill[k]] = i
        fill[k] += 1


@numba.njit(cache=True)
def sample(y, v, H, n_cells, gamma_dot, acc):
    """Add the per-cell sums of ``1, w, w w, w^2 w, w^4`` (``w = c - gamma_dot y_cell e_x``)."""
    dy = H / n_cells
    for i in range(y.shape[0]):
        k = int((y[i] + 0.5 * H) / dy)
        if k < 0:
            k = 0
        elif k >= n_cells:
            k = n_cells - 1
        yc = -0.5 * H + (k + 0.5) * dy
        wx = v[i, 0] - gamma_dot * yc
        wy = v[i, 1]
        wz = v[i, 2]
        w2 = wx * wx + wy * wy + wz * wz
        acc[k, 0] += 1.0
        acc[k, 1] += wx
        acc[k, 2] += wy
        acc[k, 3] += wz
        acc[k, 4] += wx * wx
        acc[k, 5] += wy * wy
        acc[k, 6] += wz * wz
        acc[k, 7] += wx * wy
        acc[k, 8] += wx * wz
        acc[k, 9] += wy * wz
        acc[k, 10] += w2 * wx
        acc[k, 11] += w2 * wy
        acc[k, 12] += w2 * wz
        acc[k, 13] += w2 * w2


@numba.njit(cache=True)
def _u_at(yq, U, yc0, dy, n_cells, periodic, shift_le):
    """Cell-mean velocity profile ``u_x(y)``, piecewise linear through the cell centres.

    ``U[k]`` is the mean ``c_x`` of cell ``k`` at ``yc0 + k dy``.  Periodic (Lees–Edwards):
    the image ``k + N`` has ``U[k] + shift_le`` (``shift_le = gamma_dot H``).  Walls: linear
    extrapolation of the end segments beyond the outer cell centres (also beyond a wall, where
    a contact partner at ``y + sigma k_y`` may lie).
    """
    t = (yq - yc0) / dy
    if periodic:
        kf = math.floor(t)
        fr = t - kf
        k = int(kf)
        q0 = k // n_cells
        r0 = k - q0 * n_cells
        k1 = k + 1
        q1 = k1 // n_cells
        r1 = k1 - q1 * n_cells
        u0 = U[r0] + q0 * shift_le
        u1 = U[r1] + q1 * shift_le
        return u0 + fr * (u1 - u0)
    if n_cells == 1:
        return U[0]
    kf = math.floor(t)
    k = int(kf)
    if k < 0:
        k = 0
    elif k > n_cells - 2:
        k = n_cells - 2
    fr = t - k
    return U[k] + fr * (U[k + 1] - U[k])


@numba.njit(cache=True)
def profile_slope_bound(U, dy, n_cells, periodic, shift_le):
    """Lipschitz constant ``max |dU/dy|`` of :func:`_u_at` (all segments, the periodic
    wrap-around segment included): ``|u(y1) - u(y2)| <= S |y1 - y2|`` for all ``y1, y2``."""
    S = 0.0
    for k in range(n_cells - 1):
        d = abs(U[k + 1] - U[k]) / dy
        if d > S:
            S = d
    if periodic:
        d = abs(U[0] + shift_le - U[n_cells - 1]) / dy
        if d > S:
            S = d
    return S


@numba.njit(cache=True)
def collide_cell_enskog(y, v, members, count, dt, pair_factor, sigma, e, U, yc0, dy, n_cells,
                        periodic, shift_le, S, rng, pc):
    """Collisions of one cell with the Enskog mean-velocity shift (docs/enskog.md §8).

    Particle ``i`` (at ``y_i``) meets a partner ``j`` of its cell; with the contact direction
    ``k`` the partner stands for a particle at ``y_i + sigma k_y``, so its velocity is taken
    about the mean there:

        g(k) = (c_i - c_j) - [u(y_i + sigma k_y) - u(y_j)] e_x

    (``u`` = :func:`_u_at` of the profile ``U``).  The pair collides at rate density
    ``pair_factor sigma^2 (g(k).k)_+`` per solid angle, and the rule of docs/theory.md §1 with
    this ``g`` acts on the *lab* velocities, ``c_i -= D``, ``c_j += D``,
    ``D = (1+e)/2 (g.k) k`` (momentum exact; the pair's energy changes by
    ``-(1-e^2)/4 (g.k)^2 - D_x [u(y_i + sigma k_y) - u(y_j)]``, dissipation plus the work of
    the collisional stress).

    Sampling (exact thinning, as :func:`granhydro.dsmc.kernels.collide_cell`): split
    ``g(k) = g_a - b(k) e_x`` with ``g_a = c_i - c_j - [u(y_i) - u(y_j)] e_x`` and
    ``b = u(y_i + sigma k_y) - u(y_i)``.  With the Lipschitz bound ``S`` of the profile,
    ``|u(y_i) - u(y_j)| <= S dy`` and ``|b k_x| <= S sigma |k_x k_y| <= S sigma/2``, so
    ``(g(k).k)_+ <= (g_a.k)_+ + s/2`` (``s = S sigma``): candidates at
    ``N_pairs pi sigma^2 pair_factor W``, ``W = 2 v_max + S dy + 2 s``, pair kept with
    ``(|g_a| + 2 s)/W``, ``k`` from the mixture ``∝ (g_a.k)_+ + s/2``, accepted with
    ``(g(k).k)_+ / ((g_a.k)_+ + s/2)``.

    Parameters
    ----------
    y, v : ndarray
        Positions (N,) and lab velocities (N, 3); ``v`` is modified in place.
    members, count, dt, pair_factor, sigma, e, rng
        As :func:`granhydro.dsmc.kernels.collide_cell`.
    U, yc0, dy, n_cells, periodic, shift_le
        The cell-mean profile (see :func:`_u_at`).
    S : float
        :func:`profile_slope_bound` of ``U``.
    pc : ndarray, shape (N_COLL,)
        Virial sums ``(1+e)/2 (g.k) sigma k_a k_b`` (xx, yy, zz, xy, xz, yz), accumulated.

    Returns
    -------
    n_coll, n_cand : int
    """
    n_coll = 0
    n_cand = 0
    if count < 2:
        return n_coll, n_cand
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    for ii in range(count):
        i = members[ii]
        w0 += v[i, 0]
        w1 += v[i, 1]
        w2 += v[i, 2]
    w0 /= count
    w1 /= count
    w2 /= count
    vmax = kernels._max_speed(v, members, count, w0, w1, w2)
    # the profile at the members' positions (fixed during the collision step)
    um = np.empty(count)
    for ii in range(count):
        um[ii] = _u_at(y[members[ii]], U, yc0, dy, n_cells, periodic, shift_le)
    npairs = 0.5 * count * (count - 1)
    s_abs = S * sigma
    a_max = S * dy
    beta = 0.5 * (1.0 + e)
    k = np.empty(3)
    t = 0.0
    while True:
        wmax = 2.0 * vmax + a_max + 2.0 * s_abs
        rate = npairs * math.pi * sigma * sigma * pair_factor * wmax
        if rate <= 0.0:
            break
        t += rng.standard_exponential() / rate
        if t > dt:
            break
        n_cand += 1
        ii = rng.integers(0, count)
        jj = rng.integers(0, count - 1)
        if jj >= ii:
            jj += 1
        i = members[ii]
        j = members[jj]
        ui = um[ii]
        g0 = v[i, 0] - v[j, 0] - (ui - um[jj])
        g1 = v[i, 1] - v[j, 1]
        g2 = v[i, 2] - v[j, 2]
        gn = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if rng.random() * wmax >= gn + 2.0 * s_abs:
            continue
        if rng.random() * (gn + 2.0 * s_abs) < gn:
            kernels._cosine_k(g0 / gn, g1 / gn, g2 / gn, rng, k)
        else:
            kernels._uniform_k(rng, k)
        b = _u_at(y[i] + sigma * k[1], U, yc0, dy, n_cells, periodic, shift_le) - ui
        gk0 = g0 * k[0] + g1 * k[1] + g2 * k[2]
        gk = gk0 - b * k[0]
        if gk <= 0.0 or rng.random() * (max(gk0, 0.0) + 0.5 * s_abs) >= gk:
            continue
        a = beta * gk
        for d in range(3):
            v[i, d] -= a * k[d]
            v[j, d] += a * k[d]
        a *= sigma
        pc[0] += a * k[0] * k[0]
        pc[1] += a * k[1] * k[1]
        pc[2] += a * k[2] * k[2]
        pc[3] += a * k[0] * k[1]
        pc[4] += a * k[0] * k[2]
        pc[5] += a * k[1] * k[2]
        n_coll += 1
        s1 = math.sqrt((v[i, 0] - w0) ** 2 + (v[i, 1] - w1) ** 2 + (v[i, 2] - w2) ** 2)
        s2 = math.sqrt((v[j, 0] - w0) ** 2 + (v[j, 1] - w1) ** 2 + (v[j, 2] - w2) ** 2)
        if s1 > vmax:
            vmax = s1
        if s2 > vmax:
            vmax = s2
    return n_coll, n_cand


#: columns of the ESMC collision log (:func:`collide_esmc`): i, j, k_x, k_y, k_z, g.k,
#: image shift of the partner's c_x, y_i, y_j
N_LOG = 9


@numba.njit(cache=True)
def _add_segment(pc, y0, y1, H, n_cells, periodic, a, k):
    """Add the virial ``a k_a k_b`` of one collision to the sampling cells, shared in
    proportion to the length of the segment ``[y0, y1]`` (centre of ``i`` to that of the
    partner) in each cell: the momentum flux across the planes ``y = const`` (Irving–Kirkwood).
    ``periodic``: the segment may leave ``[-H/2, H/2]`` and is wrapped."""
    dy = H / n_cells
    lo = min(y0, y1)
    hi = max(y0, y1)
    v0 = a * k[0] * k[0]
    v1 = a * k[1] * k[1]
    v2 = a * k[2] * k[2]
    v3 = a * k[0] * k[1]
    v4 = a * k[0] * k[2]
    v5 = a * k[1] * k[2]
    span = hi - lo
    if span <= 1e-12 * dy:
        c = int(math.floor((lo + 0.5 * H) / dy))
        if periodic:
            c = c % n_cells
        c = min(n_cells - 1, max(0, c))
        pc[c, 0] += v0
        pc[c, 1] += v1
        pc[c, 2] += v2
        pc[c, 3] += v3
        pc[c, 4] += v4
        pc[c, 5] += v5
        return
    c0 = int(math.floor((lo + 0.5 * H) / dy))
    c1 = int(math.floor((hi + 0.5 * H) / dy))
    for c in range(c0, c1 + 1):
        a0 = max(lo, -0.5 * H + c * dy)
        a1 = min(hi, -0.5 * H + (c + 1) * dy)
        if a1 <= a0:
            continue
        w = (a1 - a0) / span
        if periodic:
            cc = c % n_cells
        elif c < 0 or c >= n_cells:
            continue        # beyond a wall (mirror partners): no plane of the channel
        else:
            cc = c
        pc[cc, 0] += w * v0
        pc[cc, 1] += w * v1
        pc[cc, 2] += w * v2
        pc[cc, 3] += w * v3
        pc[cc, 4] += w * v4
        pc[cc, 5] += w * v5


@numba.njit(cache=True)
def _window_max(a, m, R, n_fine, periodic, mirror):
    """Largest ``a`` over the fine cells within ``R`` of ``m`` (periodic images, mirror images
    beyond a wall, or none there); 0 if there is none."""
    best = a[m] * 0
    for d in range(-R, R + 1):
        mm = m + d
        if periodic:
            mm = mm % n_fine
        elif mirror and mm < 0:
            mm = -1 - mm
        elif mirror and mm >= n_fine:
            mm = 2 * n_fine - 1 - mm
        elif mm < 0 or mm >= n_fine:
            continue
        if a[mm] > best:
            best = a[mm]
    return best


@numba.njit(cache=True)
def _esmc_bound(vi0, vi1, vi2, mc, R, n_fine, periodic, shift_le, cnt, wref, rref,
                mirror=False):
    """Upper bound of ``|c_i - c_j|`` over the partners ``j`` of the fine cells within ``R`` of
    ``mc``: ``max_m (|c_i - w_m| + r_m)`` (``w_m`` mean, ``r_m`` largest deviation of cell
    ``m``; periodic images carry the Lees–Edwards shift of ``c_x``, mirror images beyond a wall
    the reversed ``c_y``)."""
    W = 0.0
    for d in range(-R, R + 1):
        m = mc + d
        sx = 0.0
        sy = 1.0
        if mirror and not periodic and (m < 0 or m >= n_fine):
            m = -1 - m if m < 0 else 2 * n_fine - 1 - m
            sy = -1.0
        if periodic:
            if m < 0:
                m += n_fine
                sx = -shift_le
            elif m >= n_fine:
                m -= n_fine
                sx = shift_le
        elif m < 0 or m >= n_fine:
            continue
        if cnt[m] == 0:
            continue
        b = math.sqrt((vi0 - wref[m, 0] - sx) ** 2 + (vi1 - sy * wref[m, 1]) ** 2
                      + (vi2 - wref[m, 2]) ** 2) + rref[m]
        if b > W:
            W = b
    return W


@numba.njit(cache=True)
def collide_esmc(y, v, h, pf_fine, sigma, e, H, n_fine, periodic, shift_le, rng, order,
                 start, cnt, cellf, n_cells, pc, do_pc, log, counts, mirror=False, g0c=1.0,
                 g0f=None):
    """Enskog simulation Monte Carlo collisions of all particles during ``h`` (docs/enskog.md
    §8.3; the ESMC of Montanero & Santos (1996), with the pair correlation at contact of
    standard Enskog theory).

    The particles are sorted into ``n_fine`` collision cells of width ``dyf = H/n_fine``
    (``order, start, cnt, cellf`` of :func:`sort_cells` with ``n_fine``).  Particle ``i``
    meets partners at rate density ``(1/2) (F_N/V_f) sigma^2 (g.k)_+`` per solid angle of the
    contact direction ``k`` (``F_N/V_f = pf_fine``), the partner ``j`` being any particle of the
    fine cell that contains ``y_i + sigma k_y`` (``j != i``), ``g = c_i - c_j`` with the actual
    velocities; the factor ``1/2`` counts each pair once, since ``j`` draws ``i`` with ``-k``
    too.  The rate density carries the pair correlation at contact: the constant ``g0c``, or,
    with ``g0f``, the value ``g0f[m]`` of the collision cell ``m`` that contains the midpoint
    ``y_i + sigma k_y/2`` of the two centres (standard Enskog theory, Chapman & Cowling, ch. 16:
    ``g0`` at the local density of the contact point, as in Montanero & Santos (1996); symmetric
    in ``i, j``, so the pair is still counted once).  A contact point beyond a wall has no
    partner (excluded volume); in a Lees–Edwards cell the partner image beyond ``+/-H/2`` has
    ``c_x +/- shift_le``.  The collision rule is that of docs/theory.md §1, ``c_i -= D``,
    ``c_j += D``, ``D = (1+e)/2 (g.k) k``, so the momentum ``D`` is carried from ``y_i`` to
    ``y_j`` (the collisional transfer).

    Sampling (thinning): per particle a Poisson stream of candidates at the rate
    ``(1/2) pf_fine g0c sigma^2 4 pi C_i W_i G_i`` (``C_i`` the largest count of the fine
    cells in reach, ``W_i`` :func:`_esmc_bound`, recomputed after each of ``i``'s collisions,
    ``G_i`` the largest ``g0f`` of the cells within ``sigma/2`` of ``y_i``, 1 without
    ``g0f``); a candidate draws ``k`` uniform on the sphere and a slot ``r < C_i`` of the
    partner cell (empty slot: rejected), and is accepted with ``(g.k)_+/W_i`` (with ``g0f``:
    ``(g.k)_+ g0f[m]/(W_i G_i)``, ``g0f[m] <= G_i`` by construction).  ``counts[3]`` counts
    the (rare) candidates with ``g.k > W_i`` (a partner changed after the bound was taken).

    Parameters
    ----------
    y, v : ndarray
        Positions (N,) and lab velocities (N, 3); ``v`` is modified in place.
    h : float
        Time step.
    pf_fine : float
        ``F_N/V_f = n n_fine/N``.
    sigma, e : float
        Diameter and restitution coefficient.
    H : float
        Channel width.
    n_fine : int
        Collision cells.
    periodic : bool
        Lees–Edwards cell (else walls).
    shift_le : float
        ``gamma_dot H``.
    rng : numpy.random.Generator
    order, start, cnt, cellf : ndarray
        Fine-cell sort (:func:`sort_cells`).
    n_cells : int
        Sampling cells of ``pc``.
    pc : ndarray, shape (n_cells, N_COLL)
        Virial sums ``(1+e)/2 (g.k) sigma k_a k_b``, shared along the segment ``i``-``j``
        (:func:`_add_segment`); added to only if ``do_pc``.
    log : ndarray, shape (M, N_LOG)
        The first ``M`` collisions (columns: :data:`N_LOG`); ``M = 0``: none.
    counts : ndarray of int64, shape (>= 4,)
        ``counts[3]`` += bound violations.
    mirror : bool
        Diagnostic (walls only): a contact point beyond a wall has the mirror image of the
        particle at the reflected position as partner (``c_y`` reversed, the change ``D`` given
        back to the real particle reflected), i.e. no excluded volume at the walls, as a specular
        wall seen by a gas that fills its mirror image.
    g0c : float
        Constant pair correlation at contact (> 0; 1: the dilute ESMC, bit for bit).
    g0f : ndarray, shape (n_fine,), optional
        Local pair correlation per collision cell (:func:`local_g0`), evaluated at the
        midpoint of the colliding centres; ``None``: ``g0c`` everywhere.

    Returns
    -------
    n_coll, n_cand : int
    """
    N = y.shape[0]
    dyf = H / n_fine
    R = int(math.floor(sigma / dyf)) + 1
    wref = np.zeros((n_fine, 3))
    rref = np.zeros(n_fine)
    for m in range(n_fine):
        c = cnt[m]
        if c == 0:
            continue
        for q in range(start[m], start[m] + c):
            i = order[q]
            wref[m, 0] += v[i, 0]
            wref[m, 1] += v[i, 1]
            wref[m, 2] += v[i, 2]
        wref[m, 0] /= c
        wref[m, 1] /= c
        wref[m, 2] /= c
        rref[m] = kernels._max_speed(v, order[start[m]:start[m] + c], c, wref[m, 0],
                                     wref[m, 1], wref[m, 2])
    cmax = np.zeros(n_fine, dtype=np.int64)
    for m in range(n_fine):
        cmax[m] = _window_max(cnt, m, R, n_fine, periodic, mirror)
    local = g0f is not None
    # the midpoint y_i + sigma k_y/2 lies within Rh cells of y_i's cell
    Rh = int(math.floor(0.5 * sigma / dyf)) + 1
    gmax = np.ones(n_fine)
    if local:
        for m in range(n_fine):
            gmax[m] = _window_max(g0f, m, Rh, n_fine, periodic, mirror)
    beta = 0.5 * (1.0 + e)
    base = 0.5 * pf_fine * sigma * sigma * 4.0 * math.pi
    if g0c != 1.0:
        base *= g0c
    k = np.empty(3)
    n_coll = 0
    n_cand = 0
    n_log = log.shape[0]
    h2 = 0.5 * H
    for i in range(N):
        mi = cellf[i]
        Ci = cmax[mi]
        if Ci == 0:
            continue
        W = _esmc_bound(v[i, 0], v[i, 1], v[i, 2], mi, R, n_fine, periodic, shift_le, cnt,
                        wref, rref, mirror)
        Gi = gmax[mi]
        t = 0.0
        while True:
            rate = base * Ci * W
            if local:
                rate *= Gi
            if rate <= 0.0:
                break
            t += rng.standard_exponential() / rate
            if t > h:
                break
            n_cand += 1
            kernels._uniform_k(rng, k)
            yp = y[i] + sigma * k[1]
            sx = 0.0
            yq = yp
            sy = 1.0
            if yp > h2:
                if periodic:
                    yq = yp - H
                    sx = shift_le
                elif mirror:
                    yq = H - yp
                    sy = -1.0
                else:
                    continue
            elif yp < -h2:
                if periodic:
                    yq = yp + H
                    sx = -shift_le
                elif mirror:
                    yq = -H - yp
                    sy = -1.0
                else:
                    continue
            m = int((yq + h2) / dyf)
            if m < 0:
                m = 0
            elif m >= n_fine:
                m = n_fine - 1
            r = int(rng.random() * Ci)
            if r >= cnt[m]:
                continue
            j = order[start[m] + r]
            if j == i:
                continue
            g0 = v[i, 0] - v[j, 0] - sx
            g1 = v[i, 1] - sy * v[j, 1]
            g2 = v[i, 2] - v[j, 2]
            gk = g0 * k[0] + g1 * k[1] + g2 * k[2]
            if gk <= 0.0:
                continue
            if local:
                # g0 at the midpoint of the centres (its image beyond a wall / the period)
                ym = y[i] + 0.5 * sigma * k[1]
                if ym > h2:
                    ym = ym - H if periodic else H - ym
                elif ym < -h2:
                    ym = ym + H if periodic else -H - ym
                mm = int((ym + h2) / dyf)
                if mm < 0:
                    mm = 0
                elif mm >= n_fine:
                    mm = n_fine - 1
                gm = g0f[mm]
                if gk > W:
                    counts[3] += 1
                    if rng.random() * Gi >= gm:
                        continue
                elif rng.random() * W * Gi >= gk * gm:
                    continue
            elif gk > W:
                counts[3] += 1
            elif rng.random() * W >= gk:
                continue
            if n_coll < n_log:
                row = log[n_coll]
                row[0] = i
                row[1] = j
                row[2] = k[0]
                row[3] = k[1]
                row[4] = k[2]
                row[5] = gk
                row[6] = sx
                row[7] = y[i]
                row[8] = y[j]
            a = beta * gk
            v[i, 0] -= a * k[0]
            v[i, 1] -= a * k[1]
            v[i, 2] -= a * k[2]
            v[j, 0] += a * k[0]
            v[j, 1] += sy * a * k[1]
            v[j, 2] += a * k[2]
            if do_pc:
                _add_segment(pc, y[i], yp, H, n_cells, periodic, a * sigma, k)
            n_coll += 1
            # partner cell's spread may have grown; i's bound is recomputed
            mj = cellf[j]
            s2 = math.sqrt((v[j, 0] - wref[mj, 0]) ** 2 + (v[j, 1] - wref[mj, 1]) ** 2
                           + (v[j, 2] - wref[mj, 2]) ** 2)
            if s2 > rref[mj]:
                rref[mj] = s2
            s1 = math.sqrt((v[i, 0] - wref[mi, 0]) ** 2 + (v[i, 1] - wref[mi, 1]) ** 2
                           + (v[i, 2] - wref[mi, 2]) ** 2)
            if s1 > rref[mi]:
                rref[mi] = s1
            W = _esmc_bound(v[i, 0], v[i, 1], v[i, 2], mi, R, n_fine, periodic, shift_le,
                            cnt, wref, rref, mirror)
    return n_coll, n_cand


#: local volume fraction above which :func:`local_g0` stops following Carnahan–Starling (a
#: cap, reached only in a transient or a state outside the fluid range of Enskog's theory)
PHI_LOCAL_MAX = 0.6


@numba.njit(cache=True)
def g0_cs(phi):
    """Carnahan–Starling contact value ``(1 - phi/2)/(1 - phi)^3`` (the function of
    :func:`granhydro.kinetics.enskog_sources.g0_carnahan_starling`), ``phi`` capped at
    :data:`PHI_LOCAL_MAX`."""
    if phi > PHI_LOCAL_MAX:
        phi = PHI_LOCAL_MAX
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


@numba.njit(cache=True)
def local_g0(cnt, lam, dens, pf_fine, sigma, g0f):
    """Local pair correlation of the collision cells (docs/enskog.md §8.3).

    ``dens[m]`` relaxes toward the current count ``cnt[m]`` of collision cell ``m`` with
    weight ``lam`` (an exponential running average, as :func:`update_profile`), and
    ``g0f[m] = g0_cs(pi/6 n_m sigma^3)`` with the cell's number density
    ``n_m = pf_fine dens[m]`` (Carnahan–Starling at the local volume fraction).  The average
    keeps the instantaneous count of the partner's cell out of ``g0``: with the count itself
    the rate would carry ``Cov(count, g0(count))``, a relative bias of about
    ``phi g0'(phi)/(g0 <count>)`` (1 % at phi = 0.05 and 11 particles per cell).
    """
    c = math.pi / 6.0 * pf_fine * sigma ** 3
    for m in range(cnt.shape[0]):
        dens[m] += lam * (cnt[m] - dens[m])
        g0f[m] = g0_cs(c * dens[m])


@numba.njit(cache=True)
def update_profile(y, v, H, n_cells, lam, A, U):
    """Running (exponential) average of the cell-mean ``c_x`` (docs/enskog.md §8.1).

    ``A[k, 0]`` (count) and ``A[k, 1]`` (sum of ``c_x``) relax toward the current cell sums with
    weight ``lam`` per call (``lam = dt/tau_u``); ``U[k] = A[k, 1]/A[k, 0]``.
    """
    dy = H / n_cells
    for k in range(n_cells):
        A[k, 0] *= 1.0 - lam
        A[k, 1] *= 1.0 - lam
    for i in range(y.shape[0]):
        k = int((y[i] + 0.5 * H) / dy)
        if k < 0:
            k = 0
        elif k >= n_cells:
            k = n_cells - 1
        A[k, 0] += lam
        A[k, 1] += lam * v[i, 0]
    for k in range(n_cells):
        if A[k, 0] > 0.0:
            U[k] = A[k, 1] / A[k, 0]


@numba.njit(cache=True)
def run_steps(y, v, n_steps, h, H, n_cells, gamma_dot, inv_tau, pair_factor, e, kind,
              uw_lo, uw_hi, Tw, chi, rng, wall_acc, acc, do_sample, series, counts,
              enskog, sigma, lam, prof_A, prof_U, pc_acc, n_fine=1, esmc_log=None,
              esmc_mirror=False, esmc_g0=1.0, esmc_dens=None):
    """Advance ``n_steps`` Strang steps (flight ``h/2``, collide ``h``, flight ``h/2``).

    Parameters
    ----------
    y, v : ndarray
        Particle positions (N,) and velocities (N, 3), modified in place.
    n_steps : int
        Steps.
    h : float
        Internal step (``dt/gamma_dot`` in user units).
    H, n_cells, gamma_dot, inv_tau, pair_factor, e, kind, uw_lo, uw_hi, Tw, chi, rng
        See :func:`move` and :func:`granhydro.dsmc.kernels.collide_cell`.
    wall_acc : ndarray, shape (2, N_WALL)
        Wall counters.
    acc : ndarray, shape (n_cells, N_ACC)
        Cell sums (added to only if ``do_sample``).
    do_sample : bool
        Sample after every step.
    series : ndarray, shape (n_steps, 3)
        Per step: channel mean of ``|w|^2/3``, of ``w_x w_y`` and the collisions.
    counts : ndarray of int64, shape (4,)
        Accumulated collisions, candidates, particles found outside (always 0) and ESMC bound
        violations (:func:`collide_esmc`).
    enskog : int
        Collisions: ``0`` (or ``False``) the Boltzmann DSMC, unchanged; ``1`` (or ``True``) the
        Enskog mean-velocity shift (:func:`collide_cell_enskog`); ``2`` the Enskog simulation
        Monte Carlo (:func:`collide_esmc`, partner at ``y_i + sigma k_y``).
    sigma : float
        Particle diameter (contact distance of the shift).
    lam : float
        Weight of the current step in the running averages of the shift's profile and of
        the ESMC's local density (``dt/tau_u``).
    prof_A : ndarray, shape (n_cells, 2)
        Running-average state of :func:`update_profile` (modified in place).
    prof_U : ndarray, shape (n_cells,)
        Cell-mean ``c_x`` profile used by the shift (modified in place).
    pc_acc : ndarray, shape (n_cells, N_COLL)
        Virial sums of the collisions (added to only if ``enskog`` and ``do_sample``).
    n_fine : int
        ESMC collision cells (``enskog = 2``).
    esmc_log : ndarray, shape (M, N_LOG), optional
        ESMC: log of the first ``M`` collisions of each step (tests).
    esmc_mirror : bool
        ESMC diagnostic: mirror partners beyond the walls (:func:`collide_esmc`).
    esmc_g0 : float
        ESMC: constant pair correlation at contact (1: dilute; ignored with ``esmc_dens``).
    esmc_dens : ndarray, shape (n_fine,), optional
        ESMC with the local Carnahan–Starling ``g0``: running-average counts of the collision
        cells (:func:`local_g0`, weight ``lam``; modified in place).  ``None``: ``esmc_g0``.
    """
    N = y.shape[0]
    order = np.empty(N, dtype=np.int64)
    start = np.empty(n_cells, dtype=np.int64)
    cnt = np.empty(n_cells, dtype=np.int64)
    cell = np.empty(N, dtype=np.int64)
    fill = np.empty(n_cells, dtype=np.int64)
    dy = H / n_cells
    yc0 = -0.5 * H + 0.5 * dy
    periodic = kind == BC_PERIODIC
    shift_le = gamma_dot * H
    pc_dummy = np.zeros(N_COLL)
    if enskog == 2:
        f_order = np.empty(N, dtype=np.int64)
        f_start = np.empty(n_fine, dtype=np.int64)
        f_cnt = np.empty(n_fine, dtype=np.int64)
        f_cell = np.empty(N, dtype=np.int64)
        f_fill = np.empty(n_fine, dtype=np.int64)
        # F_N/V_f from the sampling cells' F_N/V (pair_factor = n n_cells/N)
        pf_fine = pair_factor * n_fine / n_cells
    else:
        f_order = order
        f_start = start
        f_cnt = cnt
        f_cell = cell
        f_fill = fill
        pf_fine = 0.0
    if esmc_log is None:
        log = np.zeros((0, N_LOG))
    else:
        log = esmc_log
    g0f = np.ones(n_fine)
    for s in range(n_steps):
        counts[2] += move(y, v, 0.5 * h, H, gamma_dot, inv_tau, kind, uw_lo, uw_hi, Tw, chi,
                          rng, wall_acc)
        sort_cells(y, H, n_cells, order, start, cnt, cell, fill)
        nc_step = 0
        if enskog == 2:
            sort_cells(y, H, n_fine, f_order, f_start, f_cnt, f_cell, f_fill)
            if esmc_dens is None:
                nc, nd = collide_esmc(y, v, h, pf_fine, sigma, e, H, n_fine, periodic,
                                      shift_le, rng, f_order, f_start, f_cnt, f_cell, n_cells,
                                      pc_acc, do_sample, log, counts, esmc_mirror, esmc_g0)
            else:
                local_g0(f_cnt, lam, esmc_dens, pf_fine, sigma, g0f)
                nc, nd = collide_esmc(y, v, h, pf_fine, sigma, e, H, n_fine, periodic,
                                      shift_le, rng, f_order, f_start, f_cnt, f_cell, n_cells,
                                      pc_acc, do_sample, log, counts, esmc_mirror, 1.0, g0f)
            nc_step += nc
            counts[1] += nd
        elif enskog:
            update_profile(y, v, H, n_cells, lam, prof_A, prof_U)
            S = profile_slope_bound(prof_U, dy, n_cells, periodic, shift_le)
            for k in range(n_cells):
                if cnt[k] > 1:
                    pc_row = pc_acc[k] if do_sample else pc_dummy
                    nc, nd = collide_cell_enskog(y, v, order[start[k]:start[k] + cnt[k]],
                                                 cnt[k], h, pair_factor, sigma, e, prof_U,
                                                 yc0, dy, n_cells, periodic, shift_le, S, rng,
                                                 pc_row)
                    nc_step += nc
                    counts[1] += nd
        else:
            for k in range(n_cells):
                if cnt[k] > 1:
                    nc, nd, _ = kernels.collide_cell(v, order[start[k]:start[k] + cnt[k]],
                                                     cnt[k], h, pair_factor, 1.0, e, 0.0, False,
                                                     rng)
                    nc_step += nc
                    counts[1] += nd
        counts[0] += nc_step
        counts[2] += move(y, v, 0.5 * h, H, gamma_dot, inv_tau, kind, uw_lo, uw_hi, Tw, chi,
                          rng, wall_acc)
        if do_sample:
            sample(y, v, H, n_cells, gamma_dot, acc)
        t2 = 0.0
        txy = 0.0
        for i in range(N):
            k = min(n_cells - 1, max(0, int((y[i] + 0.5 * H) / dy)))
            wx = v[i, 0] - gamma_dot * (-0.5 * H + (k + 0.5) * dy)
            t2 += wx * wx + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
            txy += wx * v[i, 1]
        series[s, 0] = t2 / (3.0 * N)
        series[s, 1] = txy / N
        series[s, 2] = nc_step


# ------------------------------------------------------------------------------------
# moments -> fields
# ------------------------------------------------------------------------------------
