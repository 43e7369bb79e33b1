"""The check that refuses time marching on a grid finer than the finest stable one.

:func:`check_grid` reads the limit from the precomputed table (:mod:`.table`) where it
answers and bisects (:func:`.grid.finest_stable_grid`) otherwise; docs/stability.md.  It
lives apart from both so that the table, which is generated from the bisection, and the
bisection do not import each other.
"""

from __future__ import annotations

import math

from ...errors import ParameterError
from .grid import finest_stable_grid

#: safety factor on the finest stable grid of the uniform-shear analysis for walled Couette
#: flow, whose transient and Knudsen layers pass through states more anisotropic than the
#: homogeneous one (measured: the shipped suspension case, G14/second, mc, diverges at
#: 1.05 dy_min by t = 55 and reaches steady state at 2 dy_min; benchmarks/bench_couette.py)
COUETTE_SAFETY = 2.0


def check_grid(model, factor: float | None = None) -> None:
    """Raise :class:`ParameterError` if ``model.dy`` is finer than the finest stable grid.

    For the case/model validation of time-dependent runs (docs/stability.md).  A grid
    coarser than the shipped table's bound (:mod:`.table`: interpolated limit times one
    plus its error bound) passes at once; otherwise :func:`finest_stable_grid` (bisection,
    memoised per process) decides, so the verdict and the message are the bisection's.
    ``factor`` multiplies the uniform-shear limit (default 1 for the Lees–Edwards cell,
    :data:`COUETTE_SAFETY` between walls).
    """
    if factor is None:
        factor = 1.0 if model.periodic else COUETTE_SAFETY
    # imported here: the package's face imports this module, and `python -m` of the table
    # module must find it not yet imported
    from .table import lookup

    dyl = model.dy / model.mean_free_path
    tab = lookup(model.level, model.sources, float(model.e), float(model.St), model.limiter,
                 float(model.g0))
    if tab is not None and dyl >= factor * tab[0] * (1.0 + tab[1]):
        return  # coarser than the table's bound: stable, no bisection needed
    # near or below the limit, or outside the table: the bisection decides
    dmin = factor * finest_stable_grid(model.level, model.sources, float(model.e),
                                       float(model.St), float(model.phi), model.limiter,
                                       float(model.g0))
    if dyl < dmin:
        nmax = int(math.floor(model.H / (dmin * model.mean_free_path)))
        raise ParameterError(
            f"N = {model.N} gives dy = {dyl:.4g} lambda, finer than the finest stable grid "
            f"{dmin:.4g} lambda of {model.level}/{model.sources} with scheme {model.limiter!r} "
            f"(e = {model.e:g}, St = {model.St:g}); use N <= {nmax} or G10 or the steady solver")
