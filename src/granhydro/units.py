"""Reduced units and the reduced rheological quantities (Saha & Alam, eq. (15); docs/theory.md §1).

One place per fact: every solver (homogeneous, Couette, DSMC) and every plot uses
these definitions.

Conventions
-----------
Reduced units: particle diameter ``sigma = 1``, particle mass ``m = 1``, velocity
unit ``gamma_dot * sigma / 2``, hence time unit ``sigma / (gamma_dot sigma/2) =
2 / gamma_dot`` and ``gamma_dot = 2`` (:data:`GAMMA_DOT_REDUCED`).  Times shown to users
(case files, HDF5 results, DSMC options) are strains, in units of ``1/gamma_dot``.

``mu*`` uses the particle *material* density ``rho_p = 6 m / (pi sigma^3)``
(so ``rho = phi * rho_p``); with it ``mu*`` scales like ``sqrt(T)`` (docs/homogeneous.md).
"""

from __future__ import annotations

import math

import numpy as np

#: shear rate in reduced units (velocity unit gamma_dot*sigma/2, length unit sigma)
GAMMA_DOT_REDUCED = 2.0

#: the quantities a Couette run is summarised (and its model error measured) by: the centre
#: T*, mu*, N1 (mean of the central cells) and the wall slip (mean magnitude of the two
#: walls' ``u_x - u_w``); the auto level compares them, the DSMC can average until each is
#: known to a target error
COUETTE_SUMMARY = ("T_star", "mu_star", "N1", "slip")


def number_density(phi: float, sigma: float = 1.0) -> float:
    """Number density ``n = 6 phi / (pi sigma^3)``."""
    return 6.0 * phi / (math.pi * sigma**3)


def material_density(m: float = 1.0, sigma: float = 1.0) -> float:
    """Particle material density ``rho_p = 6 m / (pi sigma^3)``."""
    return 6.0 * m / (math.pi * sigma**3)


def mean_free_path(n: float, sigma: float = 1.0) -> float:
    """Hard-sphere mean free path ``lambda = 1 / (sqrt(2) pi n sigma^2)`` (docs/couette.md)."""
    return 1.0 / (math.sqrt(2.0) * math.pi * n * sigma**2)


def nu0(n, T, sigma: float = 1.0):
    """Elastic stress relaxation rate ``nu0 = p/eta0 = (16/5) sqrt(pi) n sigma^2 sqrt(T)`` (m = 1)."""
    return 16.0 / 5.0 * math.sqrt(math.pi) * n * sigma**2 * np.sqrt(T)


def shear_unit(gamma_dot: float, sigma: float = 1.0) -> float:
    """Squared velocity unit ``(gamma_dot sigma / 2)^2`` of eq. (15)."""
    return (0.5 * gamma_dot * sigma) ** 2


def reduced_quantities(P, rho: float, phi: float, gamma_dot: float = GAMMA_DOT_REDUCED,
                       sigma: float = 1.0) -> dict:
    """Reduced rheology (15) of a stress tensor ``P`` (3x3, ``P = rho <C C>``).

    Parameters
    ----------
    P : array_like, shape (3, 3)
        Kinetic stress tensor.
    rho : float
        Bulk mass density ``m n``.
    phi : float
        Solid volume fraction (used only for ``mu*`` via ``rho_p = rho/phi``).
    gamma_dot, sigma : float
        Shear rate and diameter in the units of ``P`` and ``rho``.

    Returns
    -------
    dict
        ``T_star``, ``mu_star`` (material-density convention), ``N1``, ``N2`` and
        ``P_star`` (``P / (rho (gamma_dot sigma/2)^2)``).
    """
    P = np.asarray(P, dtype=float)
    u2 = shear_unit(gamma_dot, sigma)
    trP = np.trace(P)
    T = trP / (3.0 * rho)
    rho_p = rho / phi
    return {
        "T_star": T / u2,
        "mu_star": -P[0, 1] / (rho_p * u2),
        "N1": 3.0 * (P[0, 0] - P[1, 1]) / trP,
        "N2": 3.0 * (P[1, 1] - P[2, 2]) / trP,
        "P_star": P / (rho * u2),
    }
