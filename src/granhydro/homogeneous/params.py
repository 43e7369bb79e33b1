"""Validation of the homogeneous solvers' inputs, and their warnings and errors."""

from __future__ import annotations

import math
import warnings

from ..errors import NoSteadyStateError, ParameterError, check_range
from ..levels import LevelSpec, get_level

BRANCHES = ("ignited", "unstable")
#: above this volume fraction a dilute (g0 = 1, no collisional transfer) theory is stretched
DILUTE_WARNING_PHI = 0.1
#: lower bound of the excess kurtosis: <C^4> >= <C^2>^2 gives 1 + alpha2 >= 3/5
ALPHA2_MIN = -0.4


class DiluteWarning(UserWarning):
    """phi is above :data:`DILUTE_WARNING_PHI`, where the dilute theory is stretched."""


class UnbalancedHeatingError(NoSteadyStateError, ParameterError):
    """e = 1 without drag: nothing removes the viscous heating, so no steady state exists.

    Both a :class:`NoSteadyStateError` (physics) and a :class:`ParameterError` (the
    combination of inputs is not allowed).
    """


def level_spec(model: str, sources: str) -> tuple[LevelSpec, bool]:
    """The registered level and the ``second`` flag of its production order."""
    spec = get_level(model)
    return spec, spec.check_sources(sources) == "second"


_CODES: dict[tuple[str, str], tuple[tuple[int, ...], bool]] = {}


def level_tag(model: str, sources: str) -> tuple[tuple[int, ...], bool]:
    """Level tag of the level's kernels (granhydro.levels.tags) and the ``second`` flag,
    validated as in :func:`level_spec` (the valid pairs are remembered: this is on every
    state's path)."""
    try:
        return _CODES[(model, sources)]
    except (KeyError, TypeError):
        spec, second = level_spec(model, sources)
        _CODES[(model, sources)] = out = (spec.tag, second)
        return out


def check_e(e: float) -> float:
    return check_range("e", e, 0.0, 1.0, hi_open=False)


def check_St(St: float) -> float:
    return check_range("St", St, 0.0, None)


def check_phi(phi: float) -> float:
    phi = check_range("phi", phi, 0.0, 0.5)
    if phi > DILUTE_WARNING_PHI:
        warnings.warn(f"phi = {phi:g} > {DILUTE_WARNING_PHI:g}: the dilute theory (g0 = 1, no "
                      "collisional transfer) is stretched; steady_shear(..., enskog=True) "
                      "(granhydro shear --enskog) adds the finite-size terms", DiluteWarning,
                      stacklevel=3)
    return phi


def check_heating(e: float, St: float) -> None:
    if e == 1.0 and math.isinf(St):
        raise UnbalancedHeatingError(
            "e = 1 with St = inf has no steady uniform shear state: without inelastic "
            "dissipation or drag nothing balances the viscous heating (T grows without bound)")
