"""Uniform shear with the level chosen by accuracy (``granhydro shear --model auto``).

Orchestration beside :mod:`granhydro.auto_level` (the user's face: it runs the homogeneous
solvers and the DSMC, and changes neither).

The homogeneous counterpart of :mod:`granhydro.auto_level` (docs/regularised.md §8): the
moment levels of :func:`ladder` are solved in order and compared on T*, mu* and N1
(:data:`QUANTITIES`).  The first pair of consecutive levels that agree within ``accuracy``
(relative to the higher level) decides: the higher level is chosen and the pair's largest
relative difference is the estimated model error.  If no pair agrees, the state escalates to
the homogeneous DSMC (:func:`granhydro.dsmc.run_homogeneous_shear`), started at the best
moment level's temperature, and the estimate is the relative standard error of its T* (the
averaging time is scaled up once if the first run's error is above the accuracy: the error
falls as ``t_average^-1/2``).

The ladder is G14 -> A14: a Grad level against the anisotropic-Gaussian one, two different
closures.  G13 is not a rung: it shares Grad's closure with G14, and their agreement is no
evidence (measured on the stored DSMC states: where G13 and G14 agree within 5 %, G14 is
still off by up to 18 %, docs/regularised.md §8); in uniform shear G10 equals G13 and R14
equals G14.  With the Enskog terms (``enskog=True``) only G14 carries them, so the ladder has
one rung and the state always goes to the DSMC with the Enskog shift, started at G14's
temperature.  How the estimate compares with the true (DSMC) error on the stored states:
``python docs/scripts/homogeneous_auto_table.py``.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from typing import Any

from .auto_level import DEFAULT_ACCURACY, DSMC, MIN_BLOCKS, ModelError, check_accuracy, climb
from .errors import ParameterError

#: the moment levels tried, in order (without the Enskog terms): two different closures
LADDER = ("G14", "A14")
#: the quantities two levels must agree on
QUANTITIES = ("T_star", "mu_star", "N1")
#: the DSMC's default particle number and averaging time (1/gamma_dot) for the escalation
DSMC_PARTICLES = 2000
DSMC_T_AVERAGE = 1000.0


def ladder(enskog: bool) -> tuple[str, ...]:
    """The levels tried: :data:`LADDER`, less the levels without Enskog terms if ``enskog``."""
    from .levels import get_level

    if not enskog:
        return LADDER
    return tuple(lv for lv in LADDER if get_level(lv).homogeneous_fields)


@dataclasses.dataclass(frozen=True)
class AutoShearState:
    """The chosen level's uniform-shear state and how it was chosen.

    Attributes
    ----------
    chosen : str
        The chosen level, or ``"DSMC"``.
    values : dict
        ``T_star, mu_star, N1, N2, alpha2`` of the chosen level (the DSMC's also carry
        ``*_err``, their standard errors).
    state : object
        The chosen solver's own result (:class:`~granhydro.homogeneous.ShearState`, the
        A-levels' state, or :class:`~granhydro.dsmc.homogeneous.HomogeneousShearResult`).
    model_error : ModelError
        The rungs run (level, values, wall time, difference to the rung before, or the
        error that stopped it), the estimate, the chosen level, the accuracy and the basis.
    """

    chosen: str
    values: dict
    state: Any
    model_error: ModelError

    def to_dict(self) -> dict:
        out = dict(self.values)
        out["model"] = "auto"
        out["model_error"] = self.model_error.to_dict()
        return out


def _values(st) -> dict:
    return {k: float(getattr(st, k)) for k in ("T_star", "mu_star", "N1", "N2", "alpha2")}


def steady_shear_auto(e: float, St: float, phi: float, *, accuracy: float = DEFAULT_ACCURACY,
                      enskog: bool = False, g0: float | None = None, dsmc: bool = True,
                      dsmc_particles: int = DSMC_PARTICLES,
                      dsmc_t_average: float = DSMC_T_AVERAGE, seed: int = 0,
                      progress: bool = False) -> AutoShearState:
    """Steady uniform shear at the cheapest level that meets ``accuracy`` (module docstring).

    Parameters
    ----------
    e, St, phi : float
        As :func:`granhydro.homogeneous.steady_shear`.
    accuracy : float
        Relative tolerance in (0, 1) on T*, mu*, N1.
    enskog : bool
        With the Enskog terms (levels) and the Enskog shift (DSMC).
    g0 : float, optional
        Pair correlation of the moment levels (as ``steady_shear``); the DSMC is dilute.
    dsmc : bool
        Escalate to the DSMC when no pair of levels agrees; ``False`` raises
        :class:`~granhydro.errors.GranhydroError` instead.
    dsmc_particles, dsmc_t_average, seed : int, float, int
        The DSMC's particles, first averaging time (1/gamma_dot) and seed.

    Raises
    ------
    ParameterError
        ``accuracy`` outside (0, 1), or inputs the levels refuse.
    GranhydroError
        No pair of levels agrees and ``dsmc`` is false.
    """
    from .errors import CaseFileError
    from .homogeneous import steady_shear
    from .levels import get_level

    try:
        accuracy = check_accuracy(accuracy, "accuracy")
    except CaseFileError as exc:
        raise ParameterError(str(exc)) from None
    states: dict[str, Any] = {}

    def measure(level: str) -> dict:
        spec = get_level(level)
        kw: dict[str, Any] = {"enskog": enskog}
        if spec.homogeneous_fields:
            kw["g0"] = g0
        elif g0 not in (None, 1.0):
            raise ParameterError(f"level {level} is dilute (g0 = 1); got g0 = {g0:g}")
        st = steady_shear(e, St, phi, model=level, sources=spec.default_sources, **kw)
        states[level] = st
        return _values(st)

    def run_dsmc(best: dict | None):
        from .dsmc import run_homogeneous_shear

        T0 = best["T_star"] if best and math.isfinite(best["T_star"]) else None
        t_avg = float(dsmc_t_average)
        runs = []
        for attempt in range(2):
            with warnings.catch_warnings():
                if attempt == 0:   # too few blocks are judged below (and re-run)
                    warnings.simplefilter("ignore", RuntimeWarning)
                r = run_homogeneous_shear(e, St, phi, n_particles=dsmc_particles,
                                          t_average=t_avg, seed=seed, enskog_shift=enskog,
                                          T0_star=T0, progress=progress)
            err = r.errors["T_star"] / abs(r.values["T_star"])
            nb, tau = int(r.diagnostics["n_blocks"]), float(r.diagnostics["tau_int"])
            runs.append({"t_average": t_avg, "standard_error": err, "n_blocks": nb})
            if err <= accuracy and nb >= MIN_BLOCKS:
                break
            # the error falls as t_average^-1/2; and enough blocks of >= 5 tau_int to trust it
            t_avg = max(t_avg * 1.1 * max(err / accuracy, 1.0) ** 2,
                        1.1 * MIN_BLOCKS * 5.0 * tau)
        vals = dict(r.values)
        vals.update({k + "_err": v for k, v in r.errors.items()})
        states[DSMC] = r
        return vals, err, runs

    me = climb(ladder(enskog), measure, accuracy, dsmc=run_dsmc if dsmc else None,
               quantities=QUANTITIES)
    chosen = me.chosen
    st = states[chosen]
    values = me.levels[-1]["centre"] if chosen == DSMC else _values(st)
    return AutoShearState(chosen=chosen, values=values, state=st, model_error=me)
