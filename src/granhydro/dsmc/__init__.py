"""Direct simulation Monte Carlo of the dilute inelastic Boltzmann problem (docs/theory.md §1).

Public API (docs/theory.md §4, docs/homogeneous.md, docs/couette.md):

- :func:`run_homogeneous_shear` -- uniform shear with Stokes drag, reduced outputs (15);
- :func:`run_homogeneous_cooling` -- homogeneous cooling state (alpha2, Haff rate);
- :func:`run_couette` -- 1-D plane Couette (specular / Maxwell / Lees–Edwards walls, docs/couette.md),
  :func:`granhydro.dsmc.couette.run_case` for ``granhydro run`` case files; warm start from a
  moment solution (:class:`InitialProfile`), averaging to a target error, and independent
  replicas in parallel processes (:func:`run_replicas`), docs/dsmc.md;
- :mod:`granhydro.dsmc.kernels` -- numba kernels (collision kernel reusable per cell).

See ``docs/dsmc.md``.
"""

from .homogeneous import (MIN_PARTICLES, HomogeneousCoolingResult, HomogeneousShearResult,
                          elastic_collision_rate, haff_zeta_over_nu0, run_homogeneous_cooling,
                          run_homogeneous_shear, van_noije_ernst_alpha2)

from .couette import CouetteDSMCResult, InitialProfile, run_couette, run_replicas

__all__ = [
    "CouetteDSMCResult", "InitialProfile", "run_couette", "run_replicas",
    "MIN_PARTICLES", "HomogeneousCoolingResult", "HomogeneousShearResult",
    "elastic_collision_rate", "haff_zeta_over_nu0", "run_homogeneous_cooling",
    "run_homogeneous_shear", "van_noije_ernst_alpha2",
]
