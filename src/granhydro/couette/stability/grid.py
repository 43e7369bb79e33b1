"""The finest grid on which time marching the 1-D system in shear is stable.

:func:`finest_stable_grid` bisects on ``dy/lambda`` for the smallest spacing at which no
discrete mode grows faster than :data:`GROWTH_THRESHOLD` (0.01 ``gamma_dot``) above the
largest *physical* growth rate of the continuous relation at ``k lambda <= 1``.  The table of
:mod:`.table` stores its results; :func:`.check.check_grid` refuses a finer grid, from the
table where it answers and from this bisection otherwise.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..model import CouetteModel
from .discrete import max_discrete_growth
from .dispersion import PHYSICAL_BAND, physical_growth

#: growth rate (units of gamma_dot) above the physical long-wave growth that counts as unstable
GROWTH_THRESHOLD = 0.01
#: bracket of the bisection on dy/lambda
DY_RANGE = (1e-3, 20.0)
#: relative precision of the finest stable dy from the bisection
DY_RTOL = 2e-3
#: points of the coarse-to-fine log scan of DY_RANGE before the bisection
SCAN_POINTS = 15


@lru_cache(maxsize=512)
def finest_stable_grid(level: str, sources: str, e: float, St: float, phi: float = 0.01,
                       scheme: str = "mc", g0: float = 1.0) -> float:
    """Smallest ``dy/lambda`` at which no discrete mode grows (docs/stability.md).

    A grid is *stable* if the largest growth rate of the linearised scheme
    (:func:`max_discrete_growth`, default method of the scheme) over the wavenumbers
    ``k lambda >= PHYSICAL_BAND`` resolved by the grid does not exceed
    ``physical_growth + GROWTH_THRESHOLD`` (units of gamma_dot), where ``physical_growth`` is
    the continuous relation's largest growth at ``k lambda <= PHYSICAL_BAND`` (0 when the
    long waves decay, as in every case checked).  The long-wave band is excluded because
    there the discrete relation converges to the continuous one as dy -> 0 (the first-order
    scheme carries an O(dy) long-wave growth < 0.02 gamma_dot there, a consistency error
    that vanishes under refinement, not a grid-scale instability).  The spacing is scanned
    from ``DY_RANGE[1]`` down (``SCAN_POINTS`` log-spaced) to the first unstable point, then
    bisected on ``log(dy/lambda)`` to relative precision ``DY_RTOL``; the returned value is
    the stable end of the final bracket.

    Parameters
    ----------
    level, sources, e, St, phi, g0 :
        Model selection (the result in units of lambda is phi-independent in the dilute
        theory; phi only sets the units).
    scheme : str
        Reconstruction limiter of ``CouetteModel`` (none, minmod, mc, central).

    Returns
    -------
    float
        ``dy_min/lambda``; ``0.0`` if even ``DY_RANGE[0]`` is stable (no restriction found,
        e.g. G10), ``inf`` if even ``DY_RANGE[1]`` is unstable.
    """
    model = CouetteModel(level=level, sources=sources, e=e, St=St, phi=phi, g0=g0,
                         geometry="uniform_shear", limiter=scheme)
    limit = physical_growth(model) + GROWTH_THRESHOLD

    def stable(dy):
        return max_discrete_growth(level, sources, e, St, phi, scheme, dy, g0) <= limit

    # coarse-to-fine scan (the stable set need not be an interval a priori), then bisection
    grid = np.geomspace(DY_RANGE[1], DY_RANGE[0], SCAN_POINTS)
    if not stable(grid[0]):
        return math.inf
    hi = grid[0]
    lo = None
    for dy in grid[1:]:
        if stable(dy):
            hi = dy
        else:
            lo = dy
            break
    if lo is None:
        return 0.0
    while hi / lo > 1 + DY_RTOL:
        mid = math.sqrt(lo * hi)
        if stable(mid):
            hi = mid
        else:
            lo = mid
    return float(hi)
