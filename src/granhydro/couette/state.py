"""State helpers shared by every 1-D solver: initial state, validity, scales, residual.

No solver lives here; :mod:`.trackers`, :mod:`.imex`, :mod:`.newton` and :mod:`.drivers` use
these and nothing else from each other's modules.
"""

from __future__ import annotations

import math

import numpy as np

from .. import units
from ..errors import ValidityError
from ..levels import field_info
from .model import CouetteModel

_DEFAULT_FIELDS = ("rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy", "q_x", "q_y", "alpha2")


def cell_centres(model: CouetteModel) -> np.ndarray:
    """Cell centres of the model's grid on ``[-H/2, H/2]``."""
    y = np.linspace(-model.H / 2, model.H / 2, model.N + 1)
    return 0.5 * (y[1:] + y[:-1])


def initial_primitive(model: CouetteModel, T_star: float = 1.0) -> np.ndarray:
    """The geometry's initial state at temperature ``T_star`` (units (gamma_dot sigma/2)^2)."""
    T = T_star * units.shear_unit(model.gamma_dot)
    return model.scene.initial_primitive(model.fields, cell_centres(model), model.rho, T,
                                         model.gamma_dot)


def check_validity(U: np.ndarray, fields: tuple[str, ...], y: np.ndarray, t: float | None,
                   where: str = "") -> None:
    """Raise :class:`ValidityError` if the state left the validity of the model.

    ``t`` is the time in units of ``1/gamma_dot`` (``None`` for a steady iteration, which has
    none); ``where`` prefixes the message (e.g. ``"steady solver, iteration 3: "``).
    """
    when = "" if t is None else f", t = {t:.6g}"

    def fail(msg, field, i):
        raise ValidityError(f"{where}{msg} at y = {y[i]:.6g}{when}", field=field,
                            position=float(y[i]), time=t)

    bad = ~np.isfinite(U)
    if bad.any():
        k, i = np.argwhere(bad)[0]
        fail(f"{fields[k]} is not finite", fields[k], i)
    rho, Pxx, Pyy, Pzz, Pxy = U[0], U[3], U[4], U[5], U[6]
    for name, arr in (("rho", rho), ("T", Pxx + Pyy + Pzz)):
        if np.any(arr <= 0):
            fail(f"{name} <= 0", name, int(np.argmin(arr)))
    minor = np.minimum(np.minimum(Pxx, Pyy), Pzz)
    det2 = Pxx * Pyy - Pxy**2
    worst = np.minimum(minor, det2 / np.maximum(Pxx + Pyy, 1e-300))
    if np.any(worst <= 0):
        i = int(np.argmin(worst))
        raise ValidityError(f"{where}P is not positive definite at y = {y[i]:.6g}{when} "
                            f"(P_xx={Pxx[i]:.4g}, P_yy={Pyy[i]:.4g}, P_zz={Pzz[i]:.4g}, "
                            f"P_xy={Pxy[i]:.4g})", field="P", position=float(y[i]), time=t)


def field_dimensions(fields: tuple[str, ...]) -> tuple[tuple[int, int], ...]:
    """(power of rho, power of the velocity scale) of the *evolved* (hybrid) variables'
    natural size: the momenta carry one power of rho more than the velocities."""
    out = []
    for f in fields:
        a, b = field_info(f).dimension
        out.append((1, b) if f.startswith("u_") else (a, b))
    return tuple(out)


def field_scales(U: np.ndarray, fields: tuple[str, ...] | None = None) -> np.ndarray:
    """Natural size of each evolved field: ``rho_max c^d`` with ``c = sqrt(max T)``
    (alpha2: 1), so fields that vanish by symmetry are not divided by zero.

    ``fields`` defaults to the Grad-14 layout truncated to ``U``'s rows."""
    rho = U[0]
    T = (U[3] + U[4] + U[5]) / (3 * rho)
    c = math.sqrt(np.max(T))
    dims = field_dimensions(fields if fields is not None else _DEFAULT_FIELDS[: U.shape[0]])
    return np.array([np.max(rho) ** a * c**b for a, b in dims])


def steady_residual(pde, V: np.ndarray, U: np.ndarray | None = None,
                    rate: np.ndarray | None = None) -> float:
    """``max_k ||dV_k/dt||_inf / (gamma_dot scale_k)``: every field's time derivative per
    unit shear time, relative to its natural size (:func:`field_scales`).

    ``pde`` is a :class:`~granhydro.couette.scheme.CouetteScheme` or ``CouettePDE``; ``U``
    (the primitive form of ``V``) and ``rate`` (its rate) when the caller has them already.
    """
    if rate is None:
        rate = pde.rate_data(V)
    scale = field_scales(pde.primitive(V) if U is None else U, pde.model.fields)
    return float(np.max(np.max(np.abs(rate), axis=1) / scale) / pde.model.gamma_dot)


def checkerboard_amplitude(U: np.ndarray, fields: tuple[str, ...] | None = None) -> np.ndarray:
    """Amplitude of the highest resolvable wavenumber (k dy = pi) of each field, relative to
    the field's natural size :func:`field_scales`.

    Measured on second differences (a pure checkerboard of amplitude a has
    ``D2 U = -4 a (-1)^i``), so linear profiles such as ``u_x = gamma_dot y`` and smooth
    ones (``D2 U ~ dy^2 U''``) do not count.
    """
    d2 = U[:, 2:] - 2.0 * U[:, 1:-1] + U[:, :-2]
    sign = (-1.0) ** np.arange(d2.shape[1])
    return np.abs(d2 @ sign) / (4.0 * d2.shape[1]) / np.maximum(field_scales(U, fields), 1e-300)


def interpolate(U: np.ndarray, N: int, periodic: bool) -> np.ndarray:
    """Primitive fields resampled to ``N`` cells.

    Between walls: cubic (4-point Lagrange through the nearest cell centres, one-sided at
    the walls), each value clipped to the range of its four points widened by their largest
    second difference (a smooth extremum keeps its cubic shape, a steep front gains no new
    extremum beyond that), and a density or normal stress that would not be positive takes
    the linear value; the steady solver's grid sequencing starts each
    level from this (its first residual is ~100x smaller than after linear interpolation,
    measured on the shipped suspension case).  Periodic: linear with the period.  The cell
    means of rho and of the momenta rho u_x, rho u_y are kept exactly (the invariants the
    steady solver holds fixed).
    """
    out = _resample(U, N, periodic)
    # keep the cell means of rho, rho u_x, rho u_y (the invariants a steady solve keeps)
    out[0] *= U[0].mean() / out[0].mean()
    for k in (1, 2):
        out[k] += ((U[0] * U[k]).mean() - (out[0] * out[k]).mean()) / out[0].mean()
    return out


#: rows of the primitive fields that must stay positive (rho, P_xx, P_yy, P_zz)
_POSITIVE = (0, 3, 4, 5)


def _resample(U: np.ndarray, N: int, periodic: bool) -> np.ndarray:
    n = U.shape[1]
    yo = (np.arange(n) + 0.5) / n
    yn = (np.arange(N) + 0.5) / N
    if periodic or n < 4:
        return np.array([np.interp(yn, yo, u, period=1.0 if periodic else None) for u in U])
    x = yn * n - 0.5                                  # position in units of old cells
    i0 = np.clip(np.floor(x).astype(int) - 1, 0, n - 4)  # first of the 4 stencil points
    t = x - i0                                        # in [0, 3] up to the one-sided ends
    w = np.empty((4, N))
    for a in range(4):
        w[a] = np.prod([(t - b) / (a - b) for b in range(4) if b != a], axis=0)
    pts = np.stack([U[:, i0 + a] for a in range(4)])  # (4, nf, N)
    out = np.einsum("an,afn->fn", w, pts)
    # linear inter/extrapolation between the two nearest centres widens the clip range at
    # the walls (the first and last fine cells lie outside the coarse centres)
    j = np.clip(np.floor(x).astype(int), 0, n - 2)
    lin = U[:, j] + (x - j) * (U[:, j + 1] - U[:, j])
    # the range also admits the cubic's own overshoot at a smooth extremum (bounded by the
    # stencil's second differences): clipping there left a kink of size dy^2 u'' at the
    # channel centre, which the regularised level's second-derivative terms turned into an
    # O(1) residual that Newton did not remove (R14 at N = 3200, docs/performance.md)
    d2 = np.maximum(np.abs(pts[0] - 2.0 * pts[1] + pts[2]), np.abs(pts[1] - 2.0 * pts[2] + pts[3]))
    lo = np.minimum(pts.min(axis=0), lin) - d2
    hi = np.maximum(pts.max(axis=0), lin) + d2
    out = np.clip(out, lo, hi)
    # a density or normal stress the wider range let reach zero takes the linear value
    pos = [k for k in _POSITIVE if k < U.shape[0]]
    bad = out[pos] <= 0.0
    out[pos] = np.where(bad, lin[pos], out[pos])
    return out
