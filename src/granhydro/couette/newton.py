"""Direct steady solver of the discretised 1-D equations (Newton + pseudo-transient).

Solves ``R(V) = dV/dt = 0`` for the semi-discrete system of :mod:`.kernels` without
marching the time-dependent problem, so it works where that problem is ill posed
(G13/G14 on grids finer than the finest stable one, docs/couette.md).  Method:

- Jacobian by compiled coloured finite differences (:func:`banded_jacobian`): the rate of
  cell ``i`` reads cells ``i - r .. i + r`` (``r`` = :attr:`CouetteScheme.radius`, a
  property of the scheme), so ``2 r + 1`` colours of cells are perturbed together and the
  Jacobian costs ``(2 r + 1) nf`` rate evaluations, stored as ``nf x nf`` blocks
  ``J[i, r + d] = dR_i/dV_{i+d}`` -- block-banded (block-pentadiagonal for ``r = 2``);
- conserved quantities make ``R`` singular (total mass always; total x-momentum without
  drag in a specular or periodic channel; y-momentum in a periodic cell without drag):
  for each, one equation (that of cell 0) is replaced by the constraint that keeps the
  invariant at its initial value.  The constraint row (a cell sum) is dense; it is handled
  as a bordered system: the banded matrix ``B`` has the identity in place of that row, and
  the constraint is restored by the Sherman–Morrison–Woodbury formula from ``B``'s
  factorisation (one extra banded solve per invariant), which gives the same step as the
  dense row;
- the linear solve is a banded LU with partial pivoting (:func:`band_lu`,
  :func:`band_solve`; ``O(N (r+1)^2 nf^3)``, linear in ``N``) between walls; the periodic
  (Lees–Edwards) cell couples cell 0 to cell ``N-1`` and falls back to a sparse LU;
- pseudo-transient continuation: ``(D/dtau - J) dV = R`` with ``D`` the diagonal field
  scales and ``dtau`` grown by switched evolution relaxation (SER,
  ``dtau_k = dtau_0 (r_0/r_k)``), which becomes Newton's method as ``dtau -> inf``.

Use the differentiable ``limiter="central"`` (or ``"none"``): the MUSCL limiters are not
differentiable at extrema, which stalls Newton.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import GranhydroError
from .kernels import N_PRODUCTIONS, cell_source_jacobian, rate_parts
from .model import CouetteModel
from .scheme import CouetteScheme
from .state import check_validity, field_scales, steady_residual

#: halvings of the residual line search (after the validity damping)
LINE_SEARCH = 6
#: a chord step (old Jacobian factors) is taken while the last step reduced the residual by
#: at least this factor; pure Newton runs only (initial pseudo time step >= CHORD_MIN_DTAU)
CHORD_RATIO = 0.25
CHORD_MIN_DTAU = 1e6


@dataclass
class SteadyResult:
    state: np.ndarray          # primitive fields (nf, N)
    residual: float            # steady_residual of the result
    iterations: int
    history: list[float]       # residual per iteration
    n_rhs: int                 # rate evaluations (Jacobians included)
    floor: float = 0.0         # rounding level of the residual (0: not needed)


def _invariants(model: CouetteModel) -> list[int]:
    """Rows (fields) whose cell sums are conserved by the steady equations (the geometry
    says which, given the drag)."""
    return [model.fields.index(f) for f in model.scene.invariant_fields(model.inv_tau > 0.0)]


def n_colours(N: int, radius: int, periodic: bool) -> int:
    """Number of cell colours: cells ``j`` and ``j + ncol`` never share a stencil (``ncol >=
    2 r + 1``; in a periodic cell also across the period)."""
    ncol = 2 * radius + 1
    if not periodic or N <= ncol:
        return min(ncol, N) if not periodic else N
    while ncol < N:
        if N % ncol == 0 or (N - 1) % ncol + 1 >= 2 * radius + 1:
            return ncol
        ncol += 1
    return N


# compiled kernels ----------------------------------------------------------------------

#: finite-difference stencils of the Jacobian by order: (offsets, weights) in units of h
FD_STENCILS = {1: ((1.0, 0.0), (1.0, -1.0)),
               2: ((1.0, -1.0), (0.5, -0.5)),
               4: ((1.0, -1.0, 2.0, -2.0), (2.0 / 3.0, -2.0 / 3.0, -1.0 / 12.0, 1.0 / 12.0))}
#: relative step (times the field scale) of each order: about eps^(1/(order+1)), the
#: balance of truncation and rounding
FD_STEPS = {1: 1e-7, 2: 1e-5, 4: 1e-3}


@njit(cache=True, nogil=True)
def banded_jacobian(V, y, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, gamma_gas,
                    inv_tau, e, sigma, m, g0, second, limiter, damping, damping_onset, h, radius, ncol,
                    periodic, offsets, weights, Jb):
    """Coloured finite-difference Jacobian of :func:`granhydro.couette.kernels.rhs` at ``V``.

    ``Jb[i, radius + d, a, k] = dR[a, i] / dV[k, i + d]`` (``d = -radius .. radius``, cell
    indices modulo ``N`` if ``periodic``; entries outside the domain are not written: pass
    ``Jb`` zeroed).  ``h[k]`` is the step of field ``k``; the derivative is ``sum_n weights[n] R(V + offsets[n] h e_k) / h``
    (:data:`FD_STENCILS`; an offset 0 uses the rate at ``V``).  Two parts: the transport
    (fluxes, reconstruction, regularised terms) over all cells of one colour at once, ``ncol
    nf`` evaluations of the rate without the local sources per non-zero offset; the local
    sources (collisional production and drag, :func:`~granhydro.couette.kernels.cell_source`)
    cell by cell into the diagonal block, ``nf`` source evaluations per cell and offset
    instead of ``ncol nf`` (the productions of A10/A14 cost 14-40 us per cell, the transport
    far less).
    """
    nf, N = V.shape
    Vp = V.copy()
    Rp = np.empty_like(V)
    acc = np.empty_like(V)
    Rt = np.empty_like(V)
    has_zero = False
    for n in range(offsets.shape[0]):
        if offsets[n] == 0.0:
            has_zero = True
    if has_zero:  # the transport rate at V, for the stencil's zero offset
        rate_parts(V, y, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, gamma_gas,
                   inv_tau, e, sigma, m, g0, second, limiter, damping, damping_onset, False, Rt)
    for k in range(nf):
        hk = h[k]
        for c in range(ncol):
            acc[:, :] = 0.0
            for n in range(offsets.shape[0]):
                w = weights[n]
                if offsets[n] == 0.0:
                    for a in range(nf):
                        for i in range(N):
                            acc[a, i] += w * Rt[a, i]
                    continue
                for j in range(c, N, ncol):
                    Vp[k, j] = V[k, j] + offsets[n] * hk
                rate_parts(Vp, y, dy, level, bc_lo, bc_hi, shift, wall_lo, wall_hi, gamma_gas,
                           inv_tau, e, sigma, m, g0, second, limiter, damping, damping_onset,
                           False, Rp)
                for a in range(nf):
                    for i in range(N):
                        acc[a, i] += w * Rp[a, i]
            for j in range(c, N, ncol):
                Vp[k, j] = V[k, j]
                for d in range(-radius, radius + 1):
                    i = j - d          # cell whose rate reads cell j at offset d
                    if periodic:
                        i = i % N
                    elif i < 0 or i >= N:
                        continue
                    for a in range(nf):
                        Jb[i, radius + d, a, k] = acc[a, i] / hk
    # the local sources: block diagonal
    prod = np.empty(N_PRODUCTIONS)
    u = np.empty(nf)
    x = np.empty(nf)
    f = np.empty(nf)
    sacc = np.empty(nf)
    Jc = np.empty((nf, nf))
    for i in range(N):
        cell_source_jacobian(level, V[:, i], gamma_gas * y[i], inv_tau, e, sigma, m, g0, second,
                             h, offsets, weights, prod, u, x, f, sacc, Jc)
        for a in range(nf):
            for k in range(nf):
                Jb[i, radius, a, k] += Jc[a, k]
    return 0


@njit(cache=True, nogil=True)
def assemble_band(Jb, diag, D, replace, kl, ku, AB):
    """Band storage of ``B = (diag I - J) D`` (cell-major unknowns ``p = i nf + k``).

    ``AB[col, kl + ku + row - col] = B[row, col]`` (LAPACK's band layout, transposed so that
    a column is contiguous; the first ``kl`` offsets are room for the LU's fill-in).  Rows
    listed in ``replace`` become identity rows (the bordered constraints, see the module
    docstring).  Non-periodic only.
    """
    N, nd, nf, _ = Jb.shape
    radius = (nd - 1) // 2
    kv = kl + ku
    AB[:, :] = 0.0
    for i in range(N):
        for d in range(nd):
            j = i + d - radius
            if j < 0 or j >= N:
                continue
            for a in range(nf):
                row = i * nf + a
                for k in range(nf):
                    col = j * nf + k
                    v = -Jb[i, d, a, k]
                    if row == col:
                        v += diag
                    AB[col, kv + row - col] = v * D[k]
    for n in range(replace.shape[0]):
        row = replace[n]
        for col in range(max(0, row - ku), min(AB.shape[0], row + kl + 1)):
            AB[col, kv + row - col] = 0.0
        AB[row, kv] = 1.0


@njit(cache=True, nogil=True)
def band_lu(AB, kl, ku, ipiv):
    """In-place LU with partial pivoting of a band matrix (LAPACK ``dgbtf2``).

    ``AB`` in the layout of :func:`assemble_band` (``n x (2 kl + ku + 1)``, fill-in offsets
    zero).  Returns 0, or ``j + 1`` if the pivot of column ``j`` is zero (singular).
    """
    n = AB.shape[0]
    kv = kl + ku
    ju = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        jp = 0
        amax = abs(AB[j, kv])
        for r in range(1, km + 1):
            a = abs(AB[j, kv + r])
            if a > amax:
                amax = a
                jp = r
        ipiv[j] = j + jp
        if amax == 0.0:
            return j + 1
        ju = max(ju, min(j + ku + jp, n - 1))
        if jp != 0:
            for c in range(j, ju + 1):
                o1 = kv + j - c
                o2 = o1 + jp
                t = AB[c, o1]
                AB[c, o1] = AB[c, o2]
                AB[c, o2] = t
        inv = 1.0 / AB[j, kv]
        for r in range(1, km + 1):
            AB[j, kv + r] *= inv
        for c in range(j + 1, ju + 1):
            o = kv + j - c
            t = AB[c, o]
            if t != 0.0:
                for r in range(1, km + 1):
                    AB[c, o + r] -= AB[j, kv + r] * t
    return 0


@njit(cache=True, nogil=True)
def band_solve(AB, kl, ku, ipiv, b):
    """Solve ``B x = b`` in place with the factors of :func:`band_lu` (LAPACK ``dgbtrs``)."""
    n = AB.shape[0]
    kv = kl + ku
    for j in range(n):
        km = min(kl, n - 1 - j)
        p = ipiv[j]
        if p != j:
            t = b[p]
            b[p] = b[j]
            b[j] = t
        bj = b[j]
        if bj != 0.0:
            for r in range(1, km + 1):
                b[j + r] -= AB[j, kv + r] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= AB[j, kv]
        bj = b[j]
        if bj != 0.0:
            for i in range(max(0, j - kv), j):
                b[i] -= AB[j, kv + i - j] * bj


@njit(cache=True, nogil=True)
def factor_bordered(Jb, diag, D, replace):
    """Band storage (:func:`assemble_band`) and LU (:func:`band_lu`) of ``B`` in one compiled
    call; returns ``(AB, ipiv, ok)``."""
    N, nd, nf, _ = Jb.shape
    radius = (nd - 1) // 2
    kl = (radius + 1) * nf - 1
    ku = kl
    n = N * nf
    AB = np.empty((n, 2 * kl + ku + 1))
    assemble_band(Jb, diag, D, replace, kl, ku, AB)
    ipiv = np.empty(n, dtype=np.int64)
    return AB, ipiv, band_lu(AB, kl, ku, ipiv) == 0


@njit(cache=True, nogil=True)
def solve_bordered(AB, ipiv, kl, ku, replace, b, X):
    """Solve ``B X = [b, e_p ...]`` with the factors of :func:`factor_bordered`: ``X[0]`` the
    particular solution (``b`` with zeros in the replaced rows), ``X[1 + c] = B^-1 e_p`` for
    the replaced rows ``p`` (the Woodbury columns of the bordered constraints; only computed
    if ``X`` has those rows)."""
    X[0, :] = b
    for c in range(replace.shape[0]):
        X[0, replace[c]] = 0.0
    band_solve(AB, kl, ku, ipiv, X[0])
    for c in range(X.shape[0] - 1):
        X[1 + c, :] = 0.0
        X[1 + c, replace[c]] = 1.0
        band_solve(AB, kl, ku, ipiv, X[1 + c])


# Python layer --------------------------------------------------------------------------

def jacobian_blocks(scheme: CouetteScheme, V: np.ndarray, scale: np.ndarray,
                    order: int = 2) -> np.ndarray:
    """Block-banded Jacobian ``(N, 2 r + 1, nf, nf)`` of ``scheme.rate_data`` at ``V``
    (see :func:`banded_jacobian`); ``scale`` the field scales (step ``FD_STEPS[order]
    scale``), ``order`` of the finite differences 1, 2 or 4 (:data:`FD_STENCILS`)."""
    nf, N = V.shape
    r = scheme.radius
    periodic = scheme.model.periodic
    ncol = n_colours(N, r, periodic)
    V = np.ascontiguousarray(V, dtype=float)
    offsets, weights = (np.array(x) for x in FD_STENCILS[order])
    Jb = np.zeros((N, 2 * r + 1, nf, nf))
    step = FD_STEPS[order] * np.asarray(scale, dtype=float)
    banded_jacobian(V, scheme.y, *scheme.kernel_args, step, r, ncol, periodic, offsets,
                    weights, Jb)
    if scheme.enskog_args is not None:
        from .enskog import banded_jacobian_enskog

        # the Enskog rate at V, for a stencil with a zero offset
        E0 = scheme.add_enskog(V, np.zeros_like(V)) if 0.0 in offsets else V
        m = scheme.model
        banded_jacobian_enskog(V, m.dy, m.tag, m.bc[0], m.bc[1], m.shear_shift, scheme._lo,
                               scheme._hi, *scheme.enskog_args, step, r, ncol, periodic, offsets, weights,
                               E0, Jb)
    scheme.n_evaluations += ncol * nf * int(np.count_nonzero(offsets))
    return Jb


def blocks_to_sparse(Jb: np.ndarray, periodic: bool):
    """The Jacobian of :func:`jacobian_blocks` as a scipy CSR matrix in the field-major
    ordering ``k N + i`` of ``V.ravel()``."""
    import scipy.sparse as sps

    N, nd, nf, _ = Jb.shape
    r = (nd - 1) // 2
    i, d, a, k = np.meshgrid(np.arange(N), np.arange(nd), np.arange(nf), np.arange(nf),
                             indexing="ij")
    j = i + d - r
    keep = np.ones(j.shape, dtype=bool) if periodic else (j >= 0) & (j < N)
    j = j % N
    rows = (a * N + i)[keep]
    cols = (k * N + j)[keep]
    return sps.csr_matrix((Jb[keep], (rows, cols)), shape=(nf * N, nf * N))


def jacobian(pde, V: np.ndarray, scale: np.ndarray):
    """Finite-difference Jacobian of ``pde.rate_data`` at ``V`` (scipy CSR, rows and columns
    in the order of ``V.ravel()``); ``pde`` a :class:`CouetteScheme` or ``CouettePDE``."""
    scheme = pde if isinstance(pde, CouetteScheme) else pde.scheme
    return blocks_to_sparse(jacobian_blocks(scheme, V, scale), scheme.model.periodic)


class _BandedFactors:
    """The factored bordered matrix of one Newton step, reusable for chord steps (the
    Woodbury columns ``B^-1 e_p`` depend on the factors only)."""

    def __init__(self, Jb, diag, D, inv):
        N, nd, nf, _ = Jb.shape
        self.shape = (N, nf)
        self.kl = self.ku = ((nd - 1) // 2 + 1) * nf - 1
        self.inv = list(inv)
        self.D = np.asarray(D, dtype=float)
        self.replace = np.array(inv, dtype=np.int64)   # cell 0, field k: row k
        self.AB, self.ipiv, self.ok = factor_bordered(Jb, diag, self.D, self.replace)
        self.Z = None

    def step(self, R, g):
        """Newton step ``dV`` (nf, N) for the rate ``R`` and constraint defects ``g``."""
        N, nf = self.shape
        m = len(self.inv)
        X = np.empty((1 if self.Z is not None else 1 + m, N * nf))
        solve_bordered(self.AB, self.ipiv, self.kl, self.ku, self.replace,
                       np.ascontiguousarray(R.T).ravel(), X)
        if self.Z is None:
            self.Z = X[1:].reshape(m, N, nf)
        x = X[0].reshape(N, nf)
        if m:
            # Woodbury: x = x_p + Z alpha with Z = B^-1 e_p, fixing the cell sums
            Zr = self.Z
            M = np.array([[Zr[c, :, k].sum() for c in range(m)] for k in self.inv])
            rhs_ = np.array([g[c] / self.D[k] - x[:, k].sum() for c, k in enumerate(self.inv)])
            x = x + np.tensordot(np.linalg.solve(M, rhs_), Zr, axes=1)
        return (x * self.D[None, :]).T


def _step_banded(Jb, diag, D, R, inv, g):
    """Newton step ``dV`` (nf, N) of the bordered system between walls, or None if the
    banded matrix is singular."""
    f = _BandedFactors(Jb, diag, D, inv)
    return f.step(R, g) if f.ok else None


def _step_sparse(Jb, diag, D, R, inv, g, periodic):
    """The same step by a sparse LU with dense constraint rows (periodic cell, fallback), or
    None if the matrix is singular."""
    import warnings

    import scipy.sparse as sps
    import scipy.sparse.linalg as spla

    N, _, nf, _ = Jb.shape
    J = blocks_to_sparse(Jb, periodic)
    A = (sps.identity(nf * N, format="csr") * diag - J).tolil()
    b = R.ravel().copy()
    for c, k in enumerate(inv):  # replace one equation per invariant by its constraint
        row = k * N
        A.rows[row] = list(range(k * N, (k + 1) * N))
        A.data[row] = [1.0] * N
        b[row] = g[c]
    Dm = sps.diags(np.repeat(D, N))
    with warnings.catch_warnings():
        warnings.simplefilter("error", spla.MatrixRankWarning)
        try:
            dx = spla.spsolve((A.tocsc() @ Dm).tocsc(), b)
        except spla.MatrixRankWarning:
            return None
    if not np.all(np.isfinite(dx)):
        return None
    return (np.repeat(D, N) * dx).reshape(nf, N)


def rounding_floor(scheme: CouetteScheme, V: np.ndarray, R: np.ndarray,
                   scale: np.ndarray, samples: int = 2, seed: int = 0) -> float:
    """The residual's rounding level at ``V``: the largest change of the scaled rate when
    every entry of ``V`` moves by one unit of its last place (random signs).

    A steady residual below a few times this number cannot be improved in double
    precision (the rate differences large values, e.g. u_x ~ gamma_dot H/2, over fine cells).
    """
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        Vp = V * (1.0 + np.finfo(float).eps * rng.choice((-1.0, 1.0), size=V.shape))
        d = np.abs(scheme.rate_data(Vp) - R) / scale[:, None]
        worst = max(worst, float(d.max()))
    return worst / scheme.model.gamma_dot


#: a residual this many times the rounding floor counts as converged when the requested
#: tolerance is below what double precision can represent at that grid
FLOOR_FACTOR = 4.0


def _step_length(scheme: CouetteScheme, V: np.ndarray, dV: np.ndarray, R: np.ndarray,
                 scale: np.ndarray) -> float:
    """Step length: halved while the step would leave the model's validity, then (up to
    LINE_SEARCH times) while it does not lower the scaled 2-norm of the rate -- Newton
    steps along the nearly neutral modes of G13/G14 overshoot otherwise."""
    model = scheme.model
    lam = 1.0
    for _ in range(30):
        try:
            check_validity(scheme.primitive(V + lam * dV), model.fields, scheme.y, None)
            break
        except GranhydroError:
            lam *= 0.5
    m0 = np.linalg.norm(R / scale[:, None])
    for _ in range(LINE_SEARCH):
        Rt = scheme.rate_data(V + lam * dV)
        if np.linalg.norm(Rt / scale[:, None]) < (1.0 - 1e-4 * lam) * m0:
            break
        lam *= 0.5
    else:
        lam *= 2.0 ** LINE_SEARCH   # no descent found: take the validity-damped step
    return lam


def newton_steady(model: CouetteModel, U0: np.ndarray, *, tolerance: float = 1e-10,
                 maxiter: int = 100, dtau0: float = 0.1,
                 damping: tuple[float, float] | None = None) -> SteadyResult:
    """Steady state of the discretised equations from the primitive guess ``U0``.

    Parameters
    ----------
    U0 : ndarray (nf, N)
        Initial guess, e.g. the state of a relaxation run (it fixes the invariants).
    tolerance : float
        Target of :func:`granhydro.couette.state.steady_residual`.  On very fine grids the
        residual's rounding level (:func:`rounding_floor`) can exceed it; the iteration then
        stops at ``FLOOR_FACTOR`` times that level (``SteadyResult.floor`` says so).
    dtau0 : float
        Initial pseudo time step in units of ``1/gamma_dot`` (``1e8``: Newton from the
        start, for a good guess; ~1 from a far one, e.g. the uniform initial state).
    damping : (float, float), optional
        Grid-scale damping of the discretisation (default: the steady one,
        :func:`granhydro.couette.kernels.scheme_damping`); ``(0, 0)`` gives the steady state
        of the time-marching scheme, e.g. to measure whether a march converges to it
        (docs/regularised.md §5).

    Raises
    ------
    GranhydroError
        If the iteration does not reach ``tolerance`` within ``maxiter`` steps.
    ValidityError
        If an iterate leaves the model's validity (after step damping).
    """
    scheme = CouetteScheme(model, damping, steady=True)
    V = scheme.hybrid(U0)
    nf, N = V.shape
    inv = _invariants(model)
    targets = np.array([V[k].sum() for k in inv])
    history: list[float] = []
    dtau = dtau0
    r0 = None
    periodic = model.periodic
    order = 2           # central differences; 4th order once the iteration stalls
    floor = 0.0
    factors = None
    for it in range(maxiter):
        U = scheme.primitive(V)
        check_validity(U, model.fields, scheme.y, None, where=f"steady solver, iteration {it}: ")
        R = scheme.rate_data(V)
        scale = np.maximum(field_scales(U, model.fields), 1e-300)
        r = steady_residual(scheme, V, U, rate=R)
        history.append(r)
        if r < tolerance:
            return SteadyResult(U, r, it, history, scheme.n_evaluations, floor)
        if r < 100.0 * tolerance:
            floor = max(floor, rounding_floor(scheme, V, R, scale))
            if r < FLOOR_FACTOR * floor:
                return SteadyResult(U, r, it, history, scheme.n_evaluations, floor)
        if it and r > 0.5 * history[-2] and r < 1e-5:
            order = 4   # ill-conditioned (fine G13/G14 grids): a more accurate Jacobian
        if r0 is None:
            r0 = r
        dtau = min(dtau0 * r0 / r, 1e12) if it else dtau0
        diag = 1.0 / (dtau * model.gamma_dot)
        g = targets - np.array([V[k].sum() for k in inv])
        # chord step: reuse the factors while they contract the residual fast enough (pure
        # Newton only: pseudo time steps change the matrix)
        chord = (factors is not None and dtau0 >= CHORD_MIN_DTAU and
                 r < CHORD_RATIO * history[-2])
        if not chord:
            Jb = jacobian_blocks(scheme, V, scale, order=order)
            factors = None if periodic else _BandedFactors(Jb, diag, scale, inv)
            if factors is not None and not factors.ok:
                factors = None
        if factors is not None:
            dV = factors.step(R, g)
        else:
            dV = _step_sparse(Jb, diag, scale, R, inv, g, periodic)
            if dV is None:
                # singular Jacobian (a neutral mode of the pure Newton matrix): one damped
                # step with the initial pseudo time step instead
                dV = _step_sparse(Jb, max(diag, 1.0 / (dtau0 * model.gamma_dot)), scale, R,
                                  inv, g, periodic)
            if dV is None:
                raise GranhydroError(f"steady solver: singular Jacobian at iteration {it} "
                                     f"(residual {r:.3g}), also with a pseudo time step")
        V = V + _step_length(scheme, V, dV, R, scale) * dV
    r = steady_residual(scheme, V)
    raise GranhydroError(f"steady solver did not converge: residual {r:.3g} after {maxiter} "
                         f"iterations (target {tolerance:g}); start from a relaxed state")


#: initial pseudo time steps (units 1/gamma_dot) tried by :func:`pseudo_transient`
PTC_DTAU0 = (1.0, 0.1)


def pseudo_transient(model: CouetteModel, U0: np.ndarray, *, tolerance: float = 1e-10,
                     maxiter: int = 200) -> SteadyResult:
    """Steady state from a far guess (e.g. the uniform initial state) by pseudo-transient
    continuation: :func:`newton_steady` with the initial pseudo time steps of
    :data:`PTC_DTAU0`, the next one if an attempt fails.

    The pseudo time stepping is implicit Euler with the full Jacobian, so it replaces a
    relaxation by time marching on grids where that is well posed; the answer is the same
    zero of the discrete rate with the same invariants (tests/couette/test_newton.py).

    Raises
    ------
    GranhydroError
        If every attempt fails (the message of the last).
    """
    err: GranhydroError | None = None
    for dtau0 in PTC_DTAU0:
        try:
            return newton_steady(model, U0, tolerance=tolerance, maxiter=maxiter, dtau0=dtau0)
        except GranhydroError as exc:
            err = exc
    raise GranhydroError(f"pseudo-transient continuation failed: {err}")


__all__ = ["PTC_DTAU0", "pseudo_transient", "FD_STENCILS", "FD_STEPS", "FLOOR_FACTOR", "SteadyResult", "assemble_band", "band_lu", "band_solve",
           "banded_jacobian", "blocks_to_sparse", "factor_bordered", "solve_bordered", "jacobian", "jacobian_blocks", "n_colours",
           "newton_steady", "rounding_floor"]
