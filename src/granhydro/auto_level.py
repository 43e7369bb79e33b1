"""``model.level = "auto"``: choose the level of a sheared Couette case by accuracy.

The moment levels of :data:`LADDER` (G14 -> R14: Grad's closure, then the regularised one)
are run one after the other, each with its steady solver (:func:`granhydro.couette.drivers.
run_case`), and compared on the centre quantities that ``granhydro inspect`` shows
(:data:`QUANTITIES`: centre T*, mu*, N1 from :func:`granhydro.inspection.centre`, and the
mean magnitude of the two wall slips from :func:`granhydro.inspection.wall_slip`).  The
ladder stops at the first pair of consecutive levels that agree within ``model.accuracy``
on all four (relative to the higher level); the higher level of that pair is chosen and the
largest relative difference of the pair is the estimated model error.  If the top moment
level still disagrees, the case escalates to the particle solver (the Couette DSMC of
:mod:`granhydro.dsmc.couette`, warm-started from the best moment level's stored profiles of
rho, u_x and P, :class:`granhydro.dsmc.couette.InitialProfile`, with the short warm-start
transient unless the case gives ``dsmc.t_transient``); its estimated error is the largest
relative standard error of the four quantities.  The DSMC is one run with incremental
averaging (:func:`granhydro.dsmc.couette.run_couette` ``target_error`` with ``target_on`` all
four): the first chunk averages a quarter (:data:`PILOT_FRACTION`) of the case's
``dsmc.t_average``, and further chunks follow (each to the time the ``t^-1/2`` law of the
standard error predicts) until the relative standard error of each of the four is at most
the accuracy (or ``dsmc.target_error`` if that is smaller) with at least :data:`MIN_BLOCKS` blocks of >= 5 autocorrelation times, or until
``dsmc.t_average_max`` (default :data:`T_AVERAGE_MAX_FACTOR` ``* dsmc.t_average``).  The
chunks are recorded in the rung's ``runs`` (``t_average``, ``standard_error``,
``n_blocks`` after each chunk).  With ``dsmc.replicas = k`` the rung is ``k`` independent
replicas advanced in lock step in parallel processes until their combined errors
(:func:`granhydro.dsmc.couette.combine_replicas`) meet the target, and ``runs`` holds the
combined chunks (:func:`granhydro.dsmc.couette.run_replicas`).

The chosen run is the stored result (the normal HDF5 run file, written by that level's
solver); its root attribute ``model_error`` (JSON) holds ``levels`` (every rung run: level,
centre values, wall time, the difference to the rung before, or the error that stopped it),
``estimate``, ``chosen``, ``accuracy`` and ``basis`` (``"levels agree"``, ``"dsmc standard
error"``, or ``"dsmc standard error above the accuracy"``).  This is orchestration only: no
level's physics is touched (docs/architecture.md, floor 4).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Callable

from . import units
from .errors import CaseFileError, GranhydroError

#: the moment levels in the order they are tried: two different closures of the same 14
#: fields.  G13 is not a rung: it shares Grad's closure (and its transport error) with G14, so
#: the pair can agree while both are wrong -- measured on the shipped suspension case, G13 and
#: G14 agree within 0.122 while G14's centre T* is 16 % and its slip 22 % off the DSMC, and
#: between thermal walls within 0.025 while G14's slip is 13 % off (docs/regularised.md §8);
#: the uniform-shear ladder (:mod:`granhydro.auto_shear`) left it out for the same reason
LADDER = ("G14", "R14")
#: the quantities two levels must agree on (keys of :func:`centre_values`)
QUANTITIES = units.COUETTE_SUMMARY
#: the default relative accuracy (``model.accuracy``)
DEFAULT_ACCURACY = 0.02
#: the name of the particle rung in ``model_error["levels"]``
DSMC = "DSMC"
#: the DSMC's first averaging chunk is this fraction of the case's ``dsmc.t_average``
PILOT_FRACTION = 0.25
#: blocks (of >= 5 autocorrelation times) the DSMC error needs to be trusted
MIN_BLOCKS = 8
#: the DSMC's averaging cap, without ``dsmc.t_average_max``: this multiple of ``dsmc.t_average``
T_AVERAGE_MAX_FACTOR = 16.0


def check_accuracy(accuracy, where: str = "'model.accuracy'") -> float:
    """``accuracy`` as a float in the open interval (0, 1), else :class:`CaseFileError`."""
    if isinstance(accuracy, bool) or not isinstance(accuracy, (int, float)) or \
            not (math.isfinite(accuracy) and 0.0 < accuracy < 1.0):
        raise CaseFileError(f"{where} = {accuracy!r} must be a relative error in the open "
                            "range (0, 1), e.g. 0.02")
    return float(accuracy)


def ladder(model) -> tuple[str, ...]:
    """The moment levels tried for ``model``: :data:`LADDER` (every rung runs the Enskog terms
    too: R14 takes G14's, docs/enskog.md §6)."""
    return LADDER


def check_case(case) -> None:
    """Refuse an ``auto`` case the ladder cannot run (errors name the key)."""
    m = case.model
    if m.geometry != "couette":
        raise CaseFileError(f"model.level = \"auto\" needs 'geometry.kind' = \"couette\" (it "
                            f"compares centre and wall-slip values of wall-bounded runs, and in "
                            f"uniform shear R14 equals G14, so that pair would always agree); "
                            f"got {m.geometry!r}: choose a level (G13, G14, R14, A14)")
    if case.method != "moments":
        raise CaseFileError(f"model.level = \"auto\" cannot apply with 'solver.method' = "
                            f"{case.method!r}: the auto level runs the moment levels and "
                            "escalates to the DSMC by itself; leave solver.method out")
    if case.solver not in ("auto", "steady"):
        raise CaseFileError(f"model.level = \"auto\" cannot apply with 'run.solver' = "
                            f"{case.solver!r}: every level of the ladder runs its steady solver; "
                            "set run.solver = \"auto\" or \"steady\" (or --solver steady)")
    check_accuracy(case.accuracy)


# ---------------------------------------------------------------------------------------
# the comparison


def centre_values(run) -> dict[str, float]:
    """Centre T*, mu*, N1 (:func:`granhydro.inspection.centre`) and ``slip``, the mean
    magnitude of the two wall slips (:func:`granhydro.inspection.wall_slip`), of a stored
    run."""
    from .inspection import centre, profiles, wall_slip

    prof = profiles(run)
    c = centre(prof)
    s = wall_slip(run, prof)
    slip = 0.5 * (abs(s["lower"]) + abs(s["upper"])) if s else math.nan
    return {"T_star": c["T_star"], "mu_star": c["mu_star"], "N1": c["N1"], "slip": float(slip)}


def relative_difference(lower: dict, higher: dict,
                        quantities: tuple[str, ...] = QUANTITIES) -> float:
    """Largest relative difference over ``quantities`` (default :data:`QUANTITIES`), relative
    to the ``higher`` level: ``max_q |lower_q - higher_q| / |higher_q|`` (inf if a value is
    not finite)."""
    d = 0.0
    for q in quantities:
        a, b = float(lower[q]), float(higher[q])
        if not (math.isfinite(a) and math.isfinite(b)) or b == 0.0:
            if a == b == 0.0:
                continue
            return math.inf
        d = max(d, abs(a - b) / abs(b))
    return d


@dataclasses.dataclass
class ModelError:
    """What ``model_error`` stores: the rungs run, the estimate, the chosen level."""

    levels: list
    estimate: float
    chosen: str
    accuracy: float
    basis: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def climb(levels: tuple[str, ...], measure: Callable[[str], dict], accuracy: float,
          dsmc: Callable[[dict | None], tuple[dict, float, list]] | None = None,
          quantities: tuple[str, ...] = QUANTITIES) -> ModelError:
    """Run ``measure(level)`` (the centre values of a level's run) up ``levels`` until two
    consecutive successful levels agree within ``accuracy``; then the higher is chosen and
    the estimate is their :func:`relative_difference`.  A level whose run fails
    (:class:`~granhydro.errors.GranhydroError`) is recorded with its error and skipped.  If
    no pair agrees, ``dsmc(best)`` (``best``: the centre values of the last successful level,
    or None) returns ``(centre values, relative standard errors, runs)`` (a dict per compared
    quantity, or one number for the centre T*) and is chosen, with the largest of those
    errors as the estimate; without ``dsmc``
    :class:`~granhydro.errors.GranhydroError` says that no pair agreed.  ``quantities``: the
    keys compared (:func:`relative_difference`; uniform shear has no wall slip)."""
    from .results import RunInterrupted

    rungs: list[dict] = []
    ok: list[dict] = []
    for lv in levels:
        t0 = time.perf_counter()
        try:
            vals = measure(lv)
        except RunInterrupted:
            raise
        except GranhydroError as exc:
            rungs.append({"level": lv, "error": str(exc),
                          "wall_time": time.perf_counter() - t0})
            continue
        rung = {"level": lv, "centre": dict(vals), "wall_time": time.perf_counter() - t0}
        if ok:
            rung["difference"] = relative_difference(ok[-1]["centre"], vals, quantities)
            rung["compared_with"] = ok[-1]["level"]
        rungs.append(rung)
        ok.append(rung)
        if len(ok) >= 2 and rung["difference"] <= accuracy:
            return ModelError(levels=rungs, estimate=float(rung["difference"]), chosen=lv,
                              accuracy=accuracy, basis="levels agree")
    if dsmc is None:
        raise GranhydroError(f"no two consecutive levels of {levels} agree within {accuracy:g}")
    t0 = time.perf_counter()
    vals, errs, runs = dsmc(ok[-1]["centre"] if ok else None)
    if not isinstance(errs, dict):      # a DSMC that reports the T* error alone
        errs = {"T_star": float(errs)}
    err = max(float(v) for v in errs.values())
    rung = {"level": DSMC, "centre": dict(vals), "wall_time": time.perf_counter() - t0,
            "standard_error_T_star": float(errs.get("T_star", math.nan)),
            "standard_errors": {k: float(v) for k, v in errs.items()}, "runs": runs}
    if ok:
        rung["difference"] = relative_difference(ok[-1]["centre"], vals, quantities)
        rung["compared_with"] = ok[-1]["level"]
    rungs.append(rung)
    basis = ("dsmc standard error" if err <= accuracy
             else "dsmc standard error above the accuracy")
    return ModelError(levels=rungs, estimate=float(err), chosen=DSMC, accuracy=accuracy,
                      basis=basis)


# ---------------------------------------------------------------------------------------
# the runs


def _level_case(case, level: str):
    """The case with a fixed level (the run file stores that level as an override)."""
    return case.with_overrides(level=level)


def _dsmc_centre_error(path) -> tuple[dict, float]:
    """Centre values of a stored DSMC run and the relative standard error of centre T*."""
    import h5py
    import numpy as np

    from .results import load_run

    res = load_run(path)
    vals = centre_values(res)
    n = res.y.size
    idx = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
    with h5py.File(path, "r", locking=False) as f:
        err = f["errors/T_star"][()]
    e = float(np.mean(err[idx])) / abs(vals["T_star"])
    return vals, e


def run_auto(case, out: str | Path, *, progress=False, measure=None, dsmc=None):
    """Run an ``auto`` case into ``out`` (inside the caller's :func:`granhydro.results.claim`).

    Each level runs into a scratch folder next to ``out``; the chosen level's run file,
    with the ``model_error`` attribute added, replaces ``out``.  ``measure`` and ``dsmc`` are
    for tests (see :func:`climb`).  Returns ``(summary of the chosen run, ModelError)``.
    """
    import h5py

    from .couette.drivers import run_case as moments_run
    from .results import load_run

    check_case(case)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.auto-", dir=out.parent))
    summaries: dict[str, object] = {}
    last_ok: list[str] = []
    try:
        def run_level(level: str) -> dict:
            path = tmp / f"{level}.h5"
            summaries[level] = moments_run(_level_case(case, level), path, progress=progress)
            vals = centre_values(load_run(path))
            last_ok[:] = [level]     # the level climb passes to the DSMC as ``best``
            return vals

        def run_dsmc(best: dict | None):
            from .dsmc.couette import InitialProfile, run_case as dsmc_run

            d = dict(case.dsmc or {})
            T0 = best["T_star"] if best and math.isfinite(best["T_star"]) else case.T_star
            model = case.model
            if (case.raw.get("model") or {}).get("g0") in (None, "local"):
                # the DSMC is dilute (case.py); "local" is the moment levels' local g0
                model = dataclasses.replace(model, g0=1.0, g0_local=False)
            path = tmp / f"{DSMC}.h5"
            # warm start from the best moment level's stored profile (its steady solution)
            prof = None
            if best is not None and last_ok and (tmp / f"{last_ok[0]}.h5").exists():
                prof = InitialProfile.from_run(tmp / f"{last_ok[0]}.h5")
            # one run with incremental averaging: the first chunk is a quarter of
            # dsmc.t_average, then chunks until the centre T* error meets the accuracy (or
            # dsmc.target_error if smaller), capped at dsmc.t_average_max (default 16
            # dsmc.t_average)
            t_case = float(d.get("t_average", 1000.0))
            target = case.accuracy if d.get("target_error") is None else \
                min(float(d["target_error"]), case.accuracy)
            t_max = d.get("t_average_max")
            t_max = float(t_max) if t_max is not None else T_AVERAGE_MAX_FACTOR * t_case
            t_avg = PILOT_FRACTION * t_case
            # the target holds for every compared quantity (the DSMC's errors of mu*, N1
            # and the slip are larger than that of T*, and the estimate is their maximum)
            dcase = dataclasses.replace(case, method="dsmc", T_star=float(T0), model=model,
                                        dsmc=dict(d, t_average=t_avg, target_error=target,
                                                  t_average_max=max(t_max, t_avg),
                                                  target_on=list(QUANTITIES)))
            res = dsmc_run(dcase, dcase.model, path, progress=progress, initial_profile=prof)
            summaries[DSMC] = res
            vals, _ = _dsmc_centre_error(path)
            runs = [dict(c) for c in res.diagnostics["chunks"]]
            return vals, dict(runs[-1]["errors"]), runs

        me = climb(ladder(case.model), measure or run_level, case.accuracy,
                   dsmc=dsmc or run_dsmc)
        src = tmp / f"{me.chosen}.h5"
        with h5py.File(src, "a") as f:
            from .results import json_safe

            f.attrs["model_error"] = json.dumps(json_safe(me.to_dict()))
            f.attrs["model_error_estimate"] = float(me.estimate)
            f.attrs["model_error_chosen"] = me.chosen
        os.replace(src, out)
        return summaries.get(me.chosen), me
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def describe(me: dict) -> str:
    """One line for ``granhydro run`` / ``inspect`` / ``shear``.

    When a moment level was chosen (``basis = "levels agree"``) the line says that the
    estimate is a difference between closures, which cannot see an error they share.
    """
    rungs = ", ".join(
        f"{r['level']} ({r['wall_time']:.1f} s"
        + (f", diff {r['difference']:.3g}" if r.get("difference") is not None else "")
        + (", failed" if r.get("error") else "") + ")" for r in me.get("levels", []))
    line = (f"{me.get('estimate', math.nan):.3g} (chosen {me.get('chosen')}, accuracy "
            f"{me.get('accuracy', math.nan):g}, {me.get('basis')}; levels run: {rungs})")
    if me.get("basis") == "levels agree":
        # measured: between thermal walls R14 is chosen at accuracy 0.05 with estimate 0.038
        # and a slip 8.6 % off the particles (docs/regularised.md §8)
        line += ("; the difference of two closures: an error both share (between thermal "
                 "walls, e.g., the wall model's) is not in it")
    return line
