"""Steady uniform shear of a suspension: the public face of the homogeneous solvers.

:func:`steady_shear` validates and dispatches: the Boltzmann level (:mod:`.boltzmann`: the
ignited and the unstable branch), the Enskog terms (:mod:`.enskog`) or a level's own
uniform-shear solver (``LevelSpec.homogeneous_solver``: the A-levels).  Physics: Saha & Alam,
eq. (14) with the kurtosis balance (11) and the reduced rheology (15); docs/homogeneous.md.
"""

from __future__ import annotations

import math

import numpy as np

from .. import units
from ..errors import NoSteadyStateError, ParameterError, check_range
from ..kinetics.enskog_sources import enskog_order
from ._core import _residual, _workspace
from .boltzmann import (_GAMMA, _NU0_FACTOR, _SHEAR_UNIT, ShearState, _boltzmann_state,
                        fast_ignited)
from .enskog import _Model, steady_shear_enskog
from .params import check_e, check_heating, check_phi, check_St, level_spec, level_tag

__all__ = ["ShearState", "shear_residual", "steady_shear"]


def _enskog_state(e, St, phi, model, sources, g0, branch, enskog) -> ShearState:
    """The ``enskog`` path of :func:`steady_shear`: :func:`.enskog.steady_shear_enskog`
    (particle-frame productions with the exact uniform-shear shift) as a :class:`ShearState`."""
    if branch != "ignited":
        raise ParameterError("branch = 'unstable' is solved at the Boltzmann level only "
                             "(enskog = False); the Enskog solver follows the ignited branch")
    try:
        r = steady_shear_enskog(e, St, phi, g0=g0, model=model, sources=sources, enskog=enskog)
    except NoSteadyStateError as exc:
        raise NoSteadyStateError(
            f"{exc} (with the Enskog terms: the Newton solve starts from the Boltzmann-level "
            "state, whose fold is quoted; the finite-size terms move the fold by O(phi))"
        ) from exc
    n = units.number_density(phi)
    sqT = math.sqrt(r.T_star * _SHEAR_UNIT)
    st = object.__new__(ShearState)
    st.__dict__.update(e=r.e, St=r.St, phi=r.phi, model=model, sources=sources, branch=branch,
                       T_star=r.T_star, mu_star=r.mu_star, N1=r.N1, N2=r.N2, alpha2=r.alpha2,
                       P_star=r.P_star, gamma_dot_over_nu0=_GAMMA / (_NU0_FACTOR * n * sqT),
                       eps=r.eps, residual=r.residual, iterations=r.iterations, g0=r.g0,
                       enskog=enskog, _Pc=r.P_star_collisional)
    return st


def _enskog_name(enskog) -> str:
    if enskog is True:
        return "exact"
    if enskog is False or enskog is None:
        return "off"
    from ..kinetics.enskog_sources import ENSKOG_ORDERS

    if enskog not in ENSKOG_ORDERS:
        raise ParameterError(f"enskog must be True, False or one of {ENSKOG_ORDERS}, "
                             f"got {enskog!r}")
    return enskog


_GENERATED: set[str] = set()   # levels with a generated homogeneous kernel (seen valid)


def _own_solver(model: str, sources: str, enskog: str):
    """The ``LevelSpec.homogeneous_solver`` of a level without a generated homogeneous
    kernel (empty ``homogeneous_fields``), else None."""
    # on every state's path: the registry lookup costs ~1 us
    if isinstance(model, str) and model in _GENERATED:
        return None
    from ..levels import get_level

    spec = get_level(model)
    if spec.homogeneous_fields:
        _GENERATED.add(model)
        return None
    spec.check_sources(sources)
    if enskog != "off":
        raise ParameterError(f"level {model} has no Enskog terms (a dilute, Boltzmann-level "
                             "theory): use enskog=False")
    return spec.own_solver("homogeneous")


def steady_shear(e: float, St: float, phi: float, *, model: str = "G14", sources: str = "second",
                 g0: float | None = None, branch: str = "ignited",
                 enskog: bool | str = False) -> ShearState:
    """Steady uniform shear state of a suspension (docs/homogeneous.md, eq. (14) with (11);
    with ``enskog``, the finite-size collision terms of docs/enskog.md §4).

    Parameters
    ----------
    e : float
        Restitution coefficient, ``0 < e <= 1``.
    St : float
        Stokes number ``gamma_dot tau_v`` (> 0; ``math.inf``: dry granular gas).
    phi : float
        Volume fraction, ``0 < phi < 0.5`` (:class:`DiluteWarning` above 0.1).
    model : str
        A registered level (``granhydro.levels.level_names()``); in uniform shear q = 0, so
        G10 and G13 coincide; G14 adds alpha2 (11).
    sources : {"second", "linear"}
        Production order (docs/theory.md §2.2).
    g0 : float, optional
        Pair correlation at contact multiplying the collision rate (and, with ``enskog``,
        the collisional transfer).  Default: 1 (dilute) without Enskog terms,
        Carnahan–Starling ``(1 - phi/2)/(1 - phi)^3`` with them.
    branch : {"ignited", "unstable"}
        The high-temperature branch (default), or the unstable middle branch between it
        and the quenched state T = 0 (exists only for finite St above St_c; Boltzmann
        level only).
    enskog : bool or {"off", "first", "second", "exact"}
        Finite-size (Enskog) collision terms (docs/enskog.md §4): the particle-frame
        productions with the relative velocity shifted by ``gamma_dot sigma k_y`` (``True`` =
        ``"exact"``: the shift to all orders; ``"first"``/``"second"``: cut at that power of
        ``s = sigma gamma_dot/sqrt(T)``) and the collisional stress ``P^c`` in the output
        (total stress ``P^k + P^c``).  ``False`` (default) = ``"off"``: the Boltzmann level,
        bit-identical to the solver without this option.

    Returns
    -------
    ShearState
        Converged (max scaled residual < 1e-13 or stagnated at rounding) and physical
        (T > 0, P positive definite, 1 + alpha2 > 3/5).

    Raises
    ------
    ParameterError
        Inputs out of range.
    UnbalancedHeatingError
        ``e = 1`` and ``St = inf``.
    NoSteadyStateError
        St below the critical Stokes number of :func:`critical_stokes` (the message names it).
    """
    if enskog is False and g0 is None and branch == "ignited":
        st = fast_ignited(e, St, phi, model, sources)   # the common call, checks folded in
        if st is not None:
            return st
    e = check_e(e)
    St = check_St(St)
    enskog = _enskog_name(enskog)
    if enskog == "off":
        own = _own_solver(model, sources, enskog)
        if own is None:  # validates phi (dilute warning), the level and g0 itself
            return _boltzmann_state(e, St, phi, model, sources, g0, branch)
        # a level with its own uniform-shear solver (A10, A14)
        return own(e, St, check_phi(phi), level=model, g0=1.0 if g0 is None else g0,
                   branch=branch)
    # the dilute warning is about g0 = 1 without collisional transfer, which enskog replaces
    phi = check_range("phi", phi, 0.0, 0.5)
    _own_solver(model, sources, enskog)   # refuses the levels without Enskog terms
    level_tag(model, sources)             # validates the level and its sources
    check_heating(e, St)
    return _enskog_state(e, St, phi, model, sources, g0, branch, enskog)


def shear_residual(state: ShearState) -> np.ndarray:
    """Scaled residual (R_xx, R_xy, R_yy, R_zz, R_alpha2) of ``state`` (for checks; with
    Enskog terms, that of :mod:`.enskog`, the kinetic stress and the shift productions)."""
    if state.enskog != "off":
        Pk = state.P_star_kinetic
        x = np.array([state.eps, Pk[0, 0] / state.T_star - 1, Pk[0, 1] / state.T_star,
                      Pk[1, 1] / state.T_star - 1, state.alpha2])
        kappa = state.g0 * units.number_density(state.phi)
        return _Model(state.e, state.St, kappa, state.model == "G14", state.sources,
                      enskog_order(state.enskog)).residual(x)
    Ps = state.P_star
    p = np.trace(Ps) / 3.0
    v = np.array([state.eps, Ps[0, 0] / p - 1, Ps[0, 1] / p, Ps[1, 1] / p - 1, state.alpha2,
                  2.0 / state.St])
    R = np.empty(5)
    spec, second = level_spec(state.model, state.sources)
    _residual(spec.tag, v, state.e, second, _workspace(), R)
    return R
