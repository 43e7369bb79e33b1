"""Linear stability of a channel's steady state under time marching: the rightmost spectrum.

The grid check (:mod:`.check`) reads the dispersion relation of *uniform* shear
(:mod:`.discrete`); between walls the state is not uniform, and a level can be stable about
uniform shear yet have a growing mode about the channel's steady state.  R14 does: in the
main case (``cases/couette_suspension.toml``) its uniform-shear modes all decay (its
finest-stable-grid table has no restriction there), while on 0.04 lambda its steady
channel state has a mode growing at +0.017 gamma_dot, a standing wave of about 29 cells
(1.2 lambda) in the channel centre, which a long march meets after ~150 strains
(docs/regularised.md §5, "The spectrum of the steady state").  Whether a march *can* converge to a steady state is the sign of the rightmost
eigenvalues of the semi-discrete system linearised about it,

    dV/dt = R(V),   J = dR/dV at R(V_s) ~ 0,   J x = s x,

with ``J`` the steady solver's block-banded finite-difference Jacobian of the marching scheme
(:func:`granhydro.couette.newton.jacobian_blocks`, no grid-scale damping) and the rightmost
``s`` found by shift-invert Arnoldi (``scipy.sparse.linalg.eigs``) about a few real shifts:
the eigenvalues nearest each shift, i.e. every one inside a disc about it
(``SteadySpectrum.covered``), which holds the slow real modes of the channel; a wave with a
large imaginary part outside the discs may be missed.
The zero eigenvalues of the conserved totals (:func:`granhydro.couette.newton._invariants`:
the mass between walls) are removed.

:func:`steady_spectrum` computes it; :func:`check_steady_spectrum` is the check a
time-marching run between walls makes before it starts (``run.spectrum_check``): a growing
mode refuses the run, naming the rate, the cells and the fields of the mode; a mode decaying
slower than :data:`SLOW_DECAY` warns that the approach takes ``1/|s|`` strains per e-fold.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError

#: real shifts (units of gamma_dot) of the shift-invert Arnoldi iterations: the eigenvalues
#: nearest each are found, so a slowly growing mode (the one near +0.02) and a fast one
#: (a runaway near +0.5) are both seen
SHIFTS = (0.05, 0.5)
#: eigenvalues found per shift
N_EIG = 8
#: ``|s|`` (units of gamma_dot) below which an eigenvalue is taken as a conserved total's
NEUTRAL = 1e-6
#: a mode decaying slower than this (units of gamma_dot) makes the approach to the steady
#: state slow: an e-fold per 200 strains or more
SLOW_DECAY = 0.005


@dataclass(frozen=True)
class SteadySpectrum:
    """Rightmost eigenvalues of a channel's semi-discrete system about a state.

    Attributes
    ----------
    eigenvalues : ndarray (complex)
        ``s / gamma_dot``, sorted by decreasing real part, conserved totals' zeros removed.
    modes : ndarray (n, nf, N), complex
        Eigenvectors in the marched variables (rho, rho u_x, rho u_y, P, q, ...), each
        divided by its field's scale and normalised to a largest entry of 1.
    fields : tuple of str
    y : ndarray (N,)
        Cell centres.
    """

    eigenvalues: np.ndarray
    modes: np.ndarray
    fields: tuple[str, ...]
    y: np.ndarray
    #: ``(shift, radius)`` per shift: every eigenvalue within ``radius`` of ``shift`` (units
    #: gamma_dot) is in :attr:`eigenvalues`; one farther away (a wave with a large imaginary
    #: part, the ill-posed kind that :func:`.check.check_grid` covers) may not be
    covered: tuple[tuple[float, float], ...] = ()

    @property
    def growth(self) -> float:
        """Largest ``Re s / gamma_dot`` (> 0: a growing mode)."""
        return float(self.eigenvalues[0].real) if self.eigenvalues.size else -math.inf

    @property
    def verdict(self) -> str:
        """``"growing"`` (a mode grows), ``"decaying slowly"`` (the slowest decays slower
        than :data:`SLOW_DECAY`) or ``"decaying"``."""
        g = self.growth
        return "growing" if g > 0.0 else "decaying slowly" if g > -SLOW_DECAY else "decaying"

    def where(self, i: int = 0) -> tuple[int, int, tuple[str, ...]]:
        """``(first cell, last cell, fields)`` of mode ``i``: the cells where its largest
        field exceeds half its peak, and the fields whose peak exceeds half the mode's."""
        x = np.abs(self.modes[i])
        amp = x.max(axis=1)
        k = int(np.argmax(amp))
        big = np.nonzero(x[k] >= 0.5 * x[k].max())[0]
        order = np.argsort(-amp)
        names = tuple(self.fields[j] for j in order if amp[j] >= 0.5 * amp[k])
        return int(big.min()), int(big.max()), names

    def wavelength_cells(self, i: int = 0) -> float:
        """Mean distance in cells between sign changes of mode ``i``'s largest field, times
        two, over the cells of :meth:`where`: about the mode's wavelength in cells."""
        lo, hi, names = self.where(i)
        x = self.modes[i][self.fields.index(names[0])]
        x = (x * np.exp(-1j * np.angle(x[np.argmax(np.abs(x))]))).real[lo:hi + 1]
        changes = int(np.count_nonzero(np.diff(np.sign(x)) != 0))
        return 2.0 * (hi - lo + 1) / changes if changes else math.inf

    def describe(self, i: int = 0) -> str:
        """One line on mode ``i``: rate, e-folding strain, cells, wavelength, fields."""
        s = self.eigenvalues[i]
        lo, hi, names = self.where(i)
        N = self.modes.shape[2]
        rate = f"s = {s.real:+.4f}{s.imag:+.4f}i gamma_dot"
        fold = f"e-folding {1.0 / abs(s.real):.0f} strains" if s.real != 0 else "neutral"
        lam = self.wavelength_cells(i)
        wave = f", wavelength ~{lam:.0f} cells" if math.isfinite(lam) else ""
        return (f"{rate} ({fold}), in cells {lo}-{hi} of {N}{wave}, mainly "
                f"{', '.join(names)}")


def steady_spectrum(model, U: np.ndarray, *, shifts: tuple[float, ...] = SHIFTS,
                    n_eig: int = N_EIG, tol: float = 1e-10) -> SteadySpectrum:
    """The rightmost eigenvalues of the marching scheme of ``model`` linearised about ``U``.

    Parameters
    ----------
    model : CouetteModel
        The run's model (grid, scheme, walls); the Jacobian is that of the time-marching
        discretisation (no grid-scale damping).
    U : ndarray (nf, N)
        Primitive state, normally a steady state (the steady solver's).
    shifts : tuple of float
        Real shifts (units of gamma_dot) of the shift-invert iterations.
    n_eig : int
        Eigenvalues per shift.

    Returns
    -------
    SteadySpectrum
    """
    import scipy.sparse as sps
    import scipy.sparse.linalg as spla

    from ..newton import _invariants, blocks_to_sparse, jacobian_blocks
    from ..scheme import CouetteScheme
    from ..state import field_scales

    scheme = CouetteScheme(model)            # the marching scheme: no grid-scale damping
    V = scheme.hybrid(U)
    nf, N = V.shape
    scale = np.maximum(field_scales(U, model.fields), 1e-300)
    D = np.repeat(scale, N)
    J = blocks_to_sparse(jacobian_blocks(scheme, V, scale, order=2), model.periodic)
    # in units of the field scales (and of gamma_dot): the eigenvectors then compare fields
    A = (sps.diags(1.0 / D) @ J @ sps.diags(D) / model.gamma_dot).tocsc()
    k = min(n_eig, nf * N - 2)
    vals, vecs, covered = [], [], []
    v0 = np.random.default_rng(0).standard_normal(nf * N)   # reproducible Arnoldi start
    for sigma in shifts:
        w, x = spla.eigs(A, k=k, sigma=sigma, which="LM", tol=tol, maxiter=20 * nf * N,
                         v0=v0)
        vals.append(w)
        vecs.append(x)
        covered.append((float(sigma), float(np.max(np.abs(w - sigma)))))
    w = np.concatenate(vals)
    x = np.concatenate(vecs, axis=1)
    # the duplicates the shifts found twice, then the zeros of the conserved totals
    keep: list[int] = []
    for i in np.argsort(-w.real):
        if not any(abs(w[i] - w[j]) <= 1e-8 * max(1.0, abs(w[i])) for j in keep):
            keep.append(int(i))
    neutral = sorted(keep, key=lambda i: abs(w[i]))[:len(_invariants(model))]
    keep = [i for i in keep if not (i in neutral and abs(w[i]) < NEUTRAL)]
    modes = x[:, keep].T.reshape(len(keep), nf, N)
    for m in modes:
        m /= m.flat[np.argmax(np.abs(m))]
    return SteadySpectrum(w[keep], modes, tuple(model.fields), scheme.y.copy(),
                          tuple(covered))


def check_steady_spectrum(model, U: np.ndarray, *, what: str = "time marching",
                          spectrum: SteadySpectrum | None = None,
                          coarser: int | None = None) -> SteadySpectrum:
    """Refuse time marching towards a steady state that is linearly unstable on this grid.

    Parameters
    ----------
    spectrum : SteadySpectrum, optional
        :func:`steady_spectrum` of ``model`` about ``U`` if already computed.
    coarser : int, optional
        The largest number of cells found stable, named in the error as the way out.

    Raises
    ------
    ParameterError
        If a mode of :func:`steady_spectrum` about ``U`` grows (``Re s > 0``), naming its
        rate, cells and fields.  A mode decaying slower than :data:`SLOW_DECAY` gives a
        ``RuntimeWarning`` (the approach takes ``1/|s|`` strains per e-fold).
    """
    spec = steady_spectrum(model, U) if spectrum is None else spectrum
    lam = model.dy / model.mean_free_path
    where = "in the Lees–Edwards cell" if model.periodic else "between walls"
    grid = (f"{model.level}/{model.sources} {where} on N = {model.N} "
            f"(dy = {lam:.3g} lambda, scheme {model.limiter!r})")
    if spec.verdict == "growing":
        raise ParameterError(
            f"{what} of {grid} cannot converge: the grid's steady state is linearly unstable "
            f"for the time-dependent equations, {spec.describe()} (docs/regularised.md §5); "
            f"use {f'N <= {coarser}' if coarser else 'a coarser grid'}, or the steady "
            f"solver (run.solver = \"steady\"), or "
            f"run.spectrum_check = false to march anyway")
    if spec.verdict == "decaying slowly":
        warnings.warn(f"{what} of {grid}: the steady state's slowest mode decays slowly, "
                      f"{spec.describe()}: the approach takes ~{1.0 / abs(spec.growth):.0f} "
                      "strains per e-fold", RuntimeWarning, stacklevel=2)
    return spec


__all__ = ["N_EIG", "NEUTRAL", "SHIFTS", "SLOW_DECAY", "SteadySpectrum",
           "check_steady_spectrum", "steady_spectrum"]
