"""Drivers of the 1-D moment solvers: time marching, the steady pipeline, and ``run_case``.

- :func:`time_march`: py-pde's ``Controller`` with a py-pde Runge–Kutta solver or the
  linearly implicit :class:`~granhydro.couette.imex.IMEXSolver`, the
  :class:`~granhydro.couette.trackers.RunTracker` (validity, grid-scale growth, steady stop,
  flushed HDF5) and an optional progress bar;
- :func:`steady_state`: coarse IMEX relaxation, then Newton
  (:func:`granhydro.couette.newton.newton_steady`) with grid sequencing up to the requested
  ``N``, for G13/G14 whose time-dependent problem is ill posed on fine grids in shear;
- :func:`run_case`: what ``granhydro run`` does for a moment-solver case: choose the solver,
  refuse a grid finer than the finest stable one for time marching, run, store.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CaseFileError, GranhydroError, ParameterError, ValidityError
from ..results import RunInterrupted, RunWriter, check_stop
from .model import SOLVERS, CouetteModel
from .state import check_validity, initial_primitive, interpolate


class _TrackerTimeHint(logging.Filter):
    """py-pde hints that trackers took longer than the stepping; ours do real work
    (residual, validity, storage) by design, so the hint is no warning for a user."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "handling trackers" not in record.getMessage()


@contextlib.contextmanager
def _quiet_tracker_hint():
    logger = logging.getLogger("pde.solvers.controller")
    flt = _TrackerTimeHint()
    logger.addFilter(flt)
    try:
        yield
    finally:
        logger.removeFilter(flt)


@dataclass
class RunSummary:
    t: float
    residual: float
    stop_reason: str
    wall_time: float
    n_rhs: int
    state: np.ndarray        # primitive (nf, N)


def time_march(model: CouetteModel, *, t_end: float, out=None, interval: float = 1.0,
        tolerance: float = 1e-8, U0: np.ndarray | None = None, t_start: float = 0.0,
        T_star: float = 1.0, adaptive_tolerance: float = 1e-6, progress: bool = False,
        resume: bool = False, parameters: dict | None = None, solver: str = "rk45",
        cfl: float = 0.4, V0: np.ndarray | None = None) -> RunSummary:
    """March ``model`` from ``U0`` (or the default initial state) until steady or ``t_end``.

    SIGINT/SIGTERM under :func:`granhydro.results.stop_on_signals` stop the run at the next
    stored time (:class:`~granhydro.results.RunInterrupted`, the file marked "interrupted").

    Parameters
    ----------
    progress : bool or {"bar", "log"}
        py-pde's progress bar (True / "bar"), a log line on stderr every few seconds
        ("log", for batch logs), or nothing.
    out : path or None
        HDF5 file (see :mod:`granhydro.results`); ``resume`` appends to an existing one.
    t_end, t_start, interval : float
        Times in units of ``1/gamma_dot`` (strain), as stored in the HDF5 file.  py-pde
        integrates in the reduced time of :mod:`granhydro.units` (unit
        ``sigma/(gamma_dot sigma/2) = 2/gamma_dot``); the conversion happens here only.
    tolerance : float
        Steady-state residual at which the run stops.
    solver : {"rk45", "rk4", "imex", "implicit"}
        py-pde's adaptive Runge–Kutta (non-stiff cases), its fixed-step RK4 at the initial
        CFL step, the linearly implicit ROS2-W solver of :mod:`.imex` with implicit local
        sources (stiff sources: coarse cells compared with lambda, small St), or ROS2 with
        the Jacobian of the whole rate (:mod:`.implicit`: R14 on grids finer than lambda,
        whose explicit diffusion limit would set the IMEX step).
    cfl : float
        Courant number of the IMEX / implicit step.
    """
    from pde import Controller
    from pde.solvers import RungeKuttaSolver
    from pde.trackers import ProgressTracker

    from .pde import CouettePDE
    from .trackers import RunTracker

    pde = CouettePDE(model)
    U0 = initial_primitive(model, T_star) if U0 is None else np.asarray(U0, dtype=float)
    check_validity(U0, model.fields, pde.y, t_start)
    state = pde.state_from_primitive(U0)
    if V0 is not None:  # the solver's own state (a resume's checkpoint): no round trip
        state.data[...] = V0
    writer = None
    if out is not None:
        params = dict(parameters or {}, **{"model": model.as_dict()})
        writer = RunWriter(out, params, model.fields, pde.y, resume=resume)
        if resume:  # the final time may have moved (--t-end)
            writer.set_attr("parameters", params)
    G = model.gamma_dot  # strain per unit reduced time
    times = storage_times(t_start, t_start + t_end, interval) / G
    tracker = RunTracker(pde, writer, times, tolerance, t_start if resume else None,
                         log=progress == "log", t_end=t_start + t_end)
    trackers = [tracker]
    if progress and progress != "log":  # a bar (True or "bar"); "log": the tracker's lines
        trackers.append(ProgressTracker(interrupts=times))
    dt0 = 1e-3 * model.dy / math.sqrt(3 * T_star)
    if solver == "rk45":
        solv = RungeKuttaSolver(pde, backend="numpy", adaptive=True, tolerance=adaptive_tolerance)
    elif solver == "rk4":  # fixed step at the initial CFL limit: fails when sources are stiff
        from .imex import cfl_dt

        solv = RungeKuttaSolver(pde, backend="numpy", adaptive=False)
        dt0 = cfl_dt(state.data, model.dy, model.tag, cfl)
    elif solver == "imex":
        from .imex import IMEXSolver

        solv = IMEXSolver(pde, cfl=cfl)
    elif solver == "implicit":
        from .implicit import ImplicitROS2Solver

        solv = ImplicitROS2Solver(pde, cfl=cfl)
    else:
        raise ParameterError(f"solver must be 'rk45', 'rk4', 'imex' or 'implicit', got "
                             f"{solver!r}")
    ctrl = Controller(solv, t_range=(t_start / G, (t_start + t_end) / G), tracker=trackers)
    t0 = time.time()
    reason = "t_end reached"
    try:
        with _quiet_tracker_hint():
            final = ctrl.run(state, dt=dt0)
        if ctrl.info.get("stop_reason") == "User interrupted simulation":
            # py-pde turned a KeyboardInterrupt into a normal return: an interruption
            raise RunInterrupted(2)
    except ValidityError as exc:
        if writer is not None:
            writer.close(f"validity: {exc}", status="failed")
        raise
    except (RunInterrupted, KeyboardInterrupt) as exc:
        # the state after the last stored time is dropped: resuming from the stored one
        # continues exactly as the uninterrupted run (the IMEX steps restart at each stored
        # time), so the file is marked interrupted at that time
        exc = exc if isinstance(exc, RunInterrupted) else RunInterrupted(2)
        t_last = tracker.stored_t if tracker.stored_t is not None else t_start
        exc.update(t=t_last)
        if writer is not None:
            path = writer.close(f"interrupted by {exc.signame} at t = {t_last:.6g}",
                                status="interrupted")
            exc.update(path=path)
        raise exc from None
    except BaseException as exc:  # keep the file readable and say why it stopped
        if writer is not None:
            writer.close(f"failed: {type(exc).__name__}: {exc}", status="failed")
        raise
    if tracker.steady:
        reason = f"steady (residual < {tolerance:g})"
    elif ctrl.info.get("stop_reason"):  # e.g. py-pde turns Ctrl-C into a graceful stop
        reason = str(ctrl.info["stop_reason"])
    if tracker.departure is not None and not tracker.steady:
        from .trackers import describe_departure

        reason += "; " + describe_departure(tracker.departure)
    Uf = pde.primitive(final.data) if final is not None else U0
    t_final, r_final = tracker.residuals[-1] if tracker.residuals else (t_start, math.nan)
    if writer is not None:
        writer.set_attr("residual_history", [list(x) for x in tracker.residuals])
        _write_diagnostics(writer, model, Uf)
        writer.close(reason)
    return RunSummary(t=t_final, residual=r_final, stop_reason=reason,
                      wall_time=time.time() - t0, n_rhs=pde.n_evaluations, state=Uf)


def storage_times(t_start: float, t_stop: float, interval: float) -> np.ndarray:
    """Stored (and checked) times: ``t_start``, then the multiples ``k * interval`` after it,
    and ``t_stop`` itself when it is not a multiple (a run always stores its final time).

    Computed as products, not running sums, so a run resumed from a stored time steps to
    exactly the same times as the uninterrupted run (its IMEX steps restart at each stored
    time): resume reproduces the uninterrupted state to rounding.
    """
    k0 = math.floor(t_start / interval) + 1
    k1 = math.ceil(t_stop / interval)
    grid = np.arange(k0, k1 + 1, dtype=float) * interval
    grid = grid[(grid > t_start + 1e-9 * interval) & (grid < t_stop + 1e-9 * interval)]
    last = grid[-1] if grid.size else t_start
    tail = [t_stop] if t_stop > last + 1e-9 * interval else []
    return np.concatenate([[t_start], grid, tail])


def _write_diagnostics(writer: RunWriter, model: CouetteModel, U: np.ndarray) -> None:
    """Store max |Im c|/sqrt(T) of the final state: complex characteristic speeds are the
    normal state of G13/G14 in shear (docs/stability.md), reported, not an error."""
    from .stability.speeds import imaginary_speed_profile

    prof = imaginary_speed_profile(model.level, U)
    writer.set_attr("max_imag_speed_over_sqrtT", float(prof.max()))
    writer.write_array("diagnostics/imag_speed_over_sqrtT", prof)


def choose_solver(model: CouetteModel, requested: str = "auto") -> str:
    """The solver a case runs with: ``auto`` picks IMEX time marching for a level that is
    hyperbolic in shear (G10) and the steady (relaxation + Newton) solver otherwise
    (G13/G14: their time-dependent problem is ill posed on fine grids, docs/stability.md)."""
    if requested not in SOLVERS:
        raise ParameterError(f"solver must be one of {SOLVERS}, got {requested!r}")
    if requested != "auto":
        return requested
    return "imex" if model.spec.hyperbolic_in_shear else "steady"


def coarse_cells(model: CouetteModel, dy_min_lambda: float = 0.8) -> int:
    """Cells of the coarse relaxation grid of :func:`steady_state` (dy >= dy_min lambda)."""
    n = int(model.H / (dy_min_lambda * model.mean_free_path))
    return max(8, min(n, model.N))


def steady_state(model: CouetteModel, *, out=None, T_star: float = 1.0, t_relax: float = 500.0,
               relax_tolerance: float = 1e-6, tolerance: float = 1e-10, interval: float = 5.0,
               parameters: dict | None = None, progress: bool = False,
               refinement_check: bool = True) -> RunSummary:
    """Steady state on a coarse grid, then Newton with grid sequencing.

    1. on ``coarse_cells(model)`` cells, where the time-dependent problem is well posed:
       pseudo-transient Newton from the initial state
       (:func:`granhydro.couette.newton.pseudo_transient`); if that fails, time-march
       (IMEX) until the residual is below ``relax_tolerance`` (or ``t_relax``);
    2. Newton (:func:`granhydro.couette.newton.newton_steady`, unlimited central
       reconstruction) on grids doubling up to ``model.N``, each started from the
       interpolated previous solution.

    Each level's solution is compared with the previous level's
    (:func:`granhydro.couette.refinement.refinement_change`, stored as ``change`` per level);
    if the change grows instead of shrinking (:func:`~granhydro.couette.refinement.diverging`:
    the standing waves of G13/G14 on fine grids) or stays large on grids that resolve the
    mean free path (:func:`~granhydro.couette.refinement.unresolved`: the narrow channels),
    the pipeline stops with :class:`~granhydro.couette.refinement.NotGridConvergedError`
    unless ``refinement_check`` is false.

    The stored result holds the coarse relaxation history and, last, the final state at
    the requested ``N`` (the file's ``y`` is the fine grid; coarse states are stored
    interpolated to it).  Attributes ``steady_solver`` record the grid sequence, Newton
    iterations, residuals and changes.
    """
    from . import refinement
    from .newton import newton_steady, pseudo_transient
    from .scheme import CouetteScheme

    t0 = time.time()
    periodic = model.periodic
    Nc = coarse_cells(model)
    coarse = dataclasses.replace(model, N=Nc)
    try:  # pseudo-transient Newton from the initial state: no time marching needed
        ptc = pseudo_transient(dataclasses.replace(coarse, limiter="central"),
                               initial_primitive(coarse, T_star), tolerance=tolerance)
        rel = RunSummary(t=0.0, residual=ptc.residual, stop_reason="pseudo-transient Newton",
                         wall_time=time.time() - t0, n_rhs=ptc.n_rhs, state=ptc.state)
    except GranhydroError as ptc_exc:  # fall back to relaxation by time marching
        if isinstance(ptc_exc, RunInterrupted):
            raise ptc_exc.update(path=None) from None
        try:
            # the relaxation only provides Newton's start: without the Enskog terms (cheaper,
            # and the start unchanged from the Boltzmann level), which the coarse Newton
            # step below then adds
            rel = time_march(dataclasses.replace(coarse, enskog=False, g0_local=False),
                             t_end=t_relax,
                             out=None, interval=interval,
                             tolerance=relax_tolerance, T_star=T_star, solver="imex",
                             progress=progress)
        except RunInterrupted as exc:  # nothing stored yet: the relaxation is the first stage
            raise exc.update(path=None) from None
    try:  # a signal during the (uninterruptible) pseudo-transient Newton: nothing stored yet
        check_stop(rel.t)
    except RunInterrupted as exc:
        raise exc.update(path=None) from None
    seq = []
    N = Nc
    U = rel.state
    fine = dataclasses.replace(model, limiter="central")
    pde = CouetteScheme(fine)
    writer = None
    if out is not None:
        params = dict(parameters or {}, **{"model": model.as_dict()})
        writer = RunWriter(out, params, model.fields, pde.y, t0=t0)
        writer.append(rel.t, interpolate(rel.state, model.N, periodic), rel.residual)
    while True:
        m = dataclasses.replace(fine, N=N)
        try:
            check_stop(rel.t)  # a safe point: between the grids of the sequence
            res = newton_steady(m, interpolate(U, N, periodic), tolerance=tolerance, dtau0=1e8)
        except (RunInterrupted, KeyboardInterrupt) as exc:
            exc = exc if isinstance(exc, RunInterrupted) else RunInterrupted(2)
            exc.update(t=rel.t, how="recomputes its steady state from the stored case")
            if writer is not None:
                writer.set_attr("steady_solver", {"coarse_N": Nc, "newton": seq,
                                                  "interrupted_at_N": N})
                exc.update(path=writer.close(f"interrupted by {exc.signame} during Newton at "
                                             f"N = {N}", status="interrupted"))
            raise exc from None
        except GranhydroError as exc:
            msg = _steady_failure(model, m, N, Nc, seq, rel, relax_tolerance, exc)
            if writer is not None:
                writer.set_attr("steady_solver", {"coarse_N": Nc, "newton": seq,
                                                  "failed_at_N": N})
                writer.close(f"steady solver failed: {msg}", status="failed")
            raise GranhydroError(msg) from None
        except BaseException as exc:
            if writer is not None:
                writer.close(f"failed: {type(exc).__name__}: {exc}", status="failed")
            raise
        entry = {"N": N, "iterations": res.iterations, "residual": res.residual,
                 "history": res.history}
        if seq and seq[-1]["N"] < N:
            entry["change"], entry["change_field"] = refinement.refinement_change(
                U, res.state, model.fields, periodic)
        if not periodic:
            entry["u_y"] = refinement.transverse_velocity(res.state, model.fields, periodic)
        seq.append(entry)
        if progress:
            import sys

            extra = f", change {entry['change']:.2e} ({entry['change_field']})" \
                if "change" in entry else ""
            print(f"granhydro: Newton at N = {N}: {res.iterations} iterations, residual "
                  f"{res.residual:.3e}{extra}, wall {time.time() - t0:.1f} s", file=sys.stderr,
                  flush=True)
        changes = [s["change"] for s in seq if "change" in s]
        u_y = None if periodic else [s["u_y"] for s in seq]
        dys = [m.H / s["N"] / m.mean_free_path for s in seq if "change" in s]
        msg = None
        if refinement_check and refinement.diverging(changes, u_y):
            msg = refinement.message(model.level, [s["N"] for s in seq][-3:], changes,
                                     entry["change_field"], m.dy / m.mean_free_path,
                                     model.spec.hyperbolic_in_shear
                                     or model.spec.options.get("regularised", False), u_y)
        elif refinement_check and refinement.unresolved(changes, dys):
            msg = refinement.unresolved_message(
                model.level, [s["N"] for s in seq][-3:], changes, entry["change_field"],
                m.dy / m.mean_free_path, None if periodic else m.H / m.mean_free_path)
        if msg is not None:
            if writer is not None:
                writer.set_attr("steady_solver", {"coarse_N": Nc, "newton": seq,
                                                  "failed_at_N": N})
                writer.close(f"steady solver stopped: {msg}", status="failed")
            raise refinement.NotGridConvergedError(msg)
        U = res.state
        if N == model.N:
            break
        N = min(2 * N, model.N)
    if writer is not None:
        writer.append(rel.t, U, seq[-1]["residual"])
        writer.set_attr("steady_solver", {"coarse_N": Nc, "relaxation_t": rel.t,
                                          "relaxation_residual": rel.residual,
                                          "coarse_start": rel.stop_reason,
                                          "newton": seq, "reconstruction": "central"})
        writer.set_attr("residual_history", [h for s in seq for h in s["history"]])
        _write_diagnostics(writer, model, U)
        writer.close(f"steady (Newton, residual < {tolerance:g})")
    return RunSummary(t=rel.t, residual=seq[-1]["residual"],
                      stop_reason=f"steady (Newton, residual < {tolerance:g})",
                      wall_time=time.time() - t0, n_rhs=rel.n_rhs, state=U)


def _steady_failure(model: CouetteModel, m: CouetteModel, N: int, Nc: int, seq: list,
                    rel: RunSummary, relax_tolerance: float, exc: Exception) -> str:
    """What failed in the steady pipeline, and what to try."""
    from ..doclinks import doc

    dy = m.dy / m.mean_free_path
    if seq:  # a coarser grid converged: the fine grid is the problem
        last = seq[-1]["N"]
        why = (f"On grids this fine the discrete {model.level}/{model.sources} equations carry "
               f"the grid-scale oscillations of the ill-posed system ({doc('couette.md')})"
               if not (model.spec.hyperbolic_in_shear
                       or model.spec.options.get("regularised", False)) else
               f"Newton did not reach the {model.level} solution of this grid from the "
               f"interpolated N = {last} one")
        return (f"steady solver failed at N = {N} (dy = {dy:.3g} lambda) after converging at "
                f"N = {last}: {exc}. {why}; use N <= {last}"
                + (" or G14" if model.level == "G13" else ""))
    if not rel.residual < relax_tolerance:
        return (f"no steady state: the coarse relaxation (N = {Nc}, IMEX) did not settle by "
                f"t = {rel.t:.6g} (residual {rel.residual:.3g} > {relax_tolerance:g}) and Newton "
                f"from its state diverged at N = {Nc} ({exc}). Raise run.t_end (the relaxation "
                "time) or start closer to the steady state (initial.T_star); with drag, check "
                "St > St_c (`granhydro shear --critical --e ...`)")
    return (f"Newton diverged on the coarse grid N = {Nc} (dy = {dy:.3g} lambda) from a relaxed "
            f"state (residual {rel.residual:.3g}): {exc}. Try the time-dependent solver "
            "(--solver imex) with a coarser grid")


def _no_steady_sheared_state(model: CouetteModel) -> str | None:
    """Why ``model`` has no steady sheared state (None if it may have one).

    Without drag (St = inf) only the boundaries drive the shear: specular walls exert no
    shear stress, so between them nothing drives it (the grains come to rest, cooling for
    e < 1); Lees–Edwards images drive it, but with e = 1 nothing removes the viscous heat.
    """
    if not math.isinf(model.St):
        return None
    if not model.periodic and model.walls == "specular":
        return ("St = inf between specular walls has no steady sheared state: specular walls "
                "exert no shear stress and without drag nothing else drives the shear (the "
                "grains come to rest" + (", cooling without bound" if model.e < 1 else "")
                + "); use a finite St (the gas drives the grains) or maxwell walls")
    if model.e == 1.0 and (model.periodic or model.walls == "specular"):
        return ("e = 1 with St = inf has no steady sheared state in uniform shear: without "
                "inelastic dissipation, drag or a thermal wall nothing balances the viscous "
                "heating (T grows without bound); use e < 1, a finite St or maxwell walls, or "
                "follow the heating with --solver imex")
    return None


#: peak memory of the steady pipeline for n unknowns (fields x cells): a + b n^2 bytes,
#: fitted above the measured peaks of Newton on G14 (n = 5e3, 1e4, 2e4: 77, 127, 302 MB;
#: n = 1.6e5: > 9 GB, the LU factors fill in), and of time marching: c n (docs/results.md)
NEWTON_BYTES_PER_UNKNOWN = 16000.0
NEWTON_BYTES_PER_UNKNOWN_SQUARED = 0.8
MARCH_BYTES_PER_UNKNOWN = 800.0


def memory_estimate(model: CouetteModel, solver: str) -> float:
    """Upper estimate of the peak memory (bytes) of a run of ``model`` with ``solver``."""
    n = float(len(model.fields) * model.N)
    if solver == "steady":
        return NEWTON_BYTES_PER_UNKNOWN * n + NEWTON_BYTES_PER_UNKNOWN_SQUARED * n * n
    if solver == "implicit":
        # the band LU (3 (3 nf - 1) + 1 diagonals) and the Jacobian blocks (5 nf per row)
        nf = len(model.fields)
        return (MARCH_BYTES_PER_UNKNOWN + 8.0 * (9 * nf + 5 * nf)) * n
    return MARCH_BYTES_PER_UNKNOWN * n


def check_memory(model: CouetteModel, solver: str) -> None:
    """Refuse up front a grid whose run would not fit in memory (names ``N`` and its limit)."""
    from ..resources import MEMORY_FRACTION, available_memory, require_memory

    need = memory_estimate(model, solver)
    if need > MEMORY_FRACTION * available_memory():
        lo, hi = 4, model.N   # largest N that fits (the estimate grows with N)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            fits = memory_estimate(dataclasses.replace(model, N=mid), solver) <= \
                MEMORY_FRACTION * available_memory()
            lo, hi = (mid, hi) if fits else (lo, mid)
        require_memory(need, f"the {solver} solver", "N", model.N, limit=lo)


#: relative precision of :func:`stable_cells`'s bisection on N
STABLE_CELLS_RTOL = 0.05


def stable_cells(model: CouetteModel, T_star: float) -> int | None:
    """The largest number of cells below ``model.N`` whose steady state has no growing mode
    (:func:`granhydro.couette.stability.spectrum.steady_spectrum`), by bisection on N to
    :data:`STABLE_CELLS_RTOL` from the coarse relaxation grid (:func:`coarse_cells`); assumes
    the growth rises with N, as measured in the main case (docs/regularised.md §5).  None if
    the coarse grid is unstable too or its steady state cannot be found."""
    from .stability.spectrum import steady_spectrum

    def stable(N: int) -> bool:
        m = dataclasses.replace(model, N=N)
        U = steady_state(m, T_star=T_star, refinement_check=False).state
        return steady_spectrum(m, U).growth <= 0.0

    lo, hi = coarse_cells(model), model.N
    try:
        if lo >= hi or not stable(lo):
            return None
        while hi - lo > max(1, int(STABLE_CELLS_RTOL * lo)):
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    except GranhydroError:
        return None
    return lo


def check_march_spectrum(model: CouetteModel, T_star: float) -> dict | None:
    """Before time marching a level that is not hyperbolic in shear between walls: refuse a
    grid whose steady state (the steady pipeline's, computed here) has a growing mode
    (:func:`granhydro.couette.stability.spectrum.check_steady_spectrum`), which the
    uniform-shear grid check cannot see (docs/regularised.md §5).

    Only differentiable schemes (``central``, ``none``) are checked: the limiters of
    ``minmod`` and ``mc`` have no linearisation at the channel's extrema, where the
    finite-difference Jacobian then shows modes a march does not have (measured: +0.33
    gamma_dot in the 4 centre cells of R14's main case on N = 700 with ``mc``, while the
    march stays put).  For a limited scheme the central scheme's steady state on the same
    grid is checked instead, and a growing mode there gives a ``RuntimeWarning`` (not a
    refusal: the limited scheme's own modes differ, e.g. -0.0026 against -0.021 gamma_dot
    on N = 200).  If the steady pipeline fails, the march is not checked (a
    ``RuntimeWarning`` says why) and goes ahead.

    Returns
    -------
    dict or None
        ``{"scheme", "growth", "slowest"}`` of the spectrum checked (the central scheme's for
        a limited one; ``slowest`` describes the rightmost mode), None if none was computed.
    """
    import warnings

    from .stability.discrete import DIFFERENTIABLE
    from .stability.spectrum import check_steady_spectrum, steady_spectrum

    if model.periodic:
        return None
    limited = model.limiter not in DIFFERENTIABLE
    m = dataclasses.replace(model, limiter="central") if limited else model
    try:
        U = steady_state(m, T_star=T_star, refinement_check=False).state
    except GranhydroError as exc:
        warnings.warn(f"time marching of {model.level} on N = {model.N}: the steady state's "
                      f"spectrum is not checked, the steady solver failed ({exc})",
                      RuntimeWarning, stacklevel=2)
        return None
    sp = steady_spectrum(m, U)
    if not limited:
        coarser = stable_cells(model, T_star) if sp.growth > 0.0 else None
        check_steady_spectrum(model, U, spectrum=sp, coarser=coarser)
    summary = {"scheme": m.limiter, "growth": sp.growth, "slowest": sp.describe()}
    if limited and sp.growth > 0.0:
        warnings.warn(f"time marching of {model.level} on N = {model.N} with the "
                      f"{model.limiter!r} limiter is not checked (no linearisation at the "
                      f"profile's extrema), but on this grid the central scheme's steady state "
                      f"is linearly unstable, {sp.describe()}: the march may not converge "
                      "(docs/regularised.md §5)", RuntimeWarning, stacklevel=2)
    return summary


def initial_state_from_run(model: CouetteModel, path: Path) -> np.ndarray:
    """Primitive initial state (nf, N) of ``model`` from the last stored state of the run
    file ``path`` (``initial.from_run``), resampled to ``model.N`` cells by
    :func:`granhydro.couette.state.interpolate`: e.g. a coarse grid's march through the
    start-up, continued on a finer grid (docs/regularised.md §5).

    Raises
    ------
    CaseFileError
        If the file does not exist or is not a moment run, or its fields, geometry or
        channel width differ from ``model``'s.
    """
    from ..results import load_run

    path = Path(path)
    if not path.exists():
        raise CaseFileError(f"initial.from_run: no such run file: {path}")
    res = load_run(path)
    stored = dict(res.parameters.get("model") or {})
    if res.attrs.get("method") == "dsmc" or not stored:
        raise CaseFileError(f"initial.from_run: {path} is not a moment-solver run")
    if tuple(res.fields) != model.fields:
        raise CaseFileError(f"initial.from_run: {path} has the fields {tuple(res.fields)}, the "
                            f"case's level {model.level} needs {model.fields}")
    if stored.get("geometry") != model.geometry or not math.isclose(
            float(stored.get("H", math.nan)), model.H, rel_tol=1e-9):
        raise CaseFileError(f"initial.from_run: {path} is a {stored.get('geometry')} run of "
                            f"H = {stored.get('H')}, the case a {model.geometry} of H = "
                            f"{model.H:.6g}")
    U = res.last_state(model.fields)
    if U.shape[1] != model.N:
        U = interpolate(U, model.N, model.periodic)
    return U


def run_case(case, out: str | Path, *, progress: bool = False, resume=None) -> RunSummary:
    """Run a moment-solver case (:class:`granhydro.case.Case`) into the run file ``out``.

    Chooses the solver (:func:`choose_solver`), refuses time marching of a level that is not
    hyperbolic in shear on a grid finer than its finest stable one
    (:func:`granhydro.couette.stability.check_grid`) or, between walls, whose steady state
    is linearly unstable (:func:`check_march_spectrum`, ``case.spectrum_check``), and runs
    the steady pipeline or time marching (from ``case.initial_run`` if set,
    :func:`initial_state_from_run`); ``resume`` (a stored
    :class:`~granhydro.results.RunResult`, whose stored case ``case`` is) continues a
    time-marching run from its last state up to the same final time ``case.t_end``, and
    recomputes a steady one (its pipeline keeps no intermediate state).
    """
    model = case.model
    solver = choose_solver(model, case.solver)
    if solver == "steady" and case.initial_run is not None:
        raise CaseFileError("initial.from_run starts a time march; the steady solver starts "
                            "from its own relaxation (set run.solver = \"imex\" or "
                            "\"implicit\", or drop initial.from_run)")
    spectrum = None
    if model.enskog:
        from .enskog import check_enskog_level

        check_enskog_level(model.fields, model.level)
    if solver != "steady" and not model.spec.hyperbolic_in_shear:
        from .stability.check import check_grid

        check_grid(model)
        if resume is not None:     # checked when the run started
            spectrum = (getattr(resume, "parameters", None) or {}).get("spectrum")
        elif case.spectrum_check:
            spectrum = check_march_spectrum(model, case.T_star)
    check_memory(model, solver)
    params = dict(case.parameters(), solver=solver)
    if spectrum is not None:   # what the march can reach, for `inspect`
        params["spectrum"] = spectrum
    if solver == "steady":
        why = _no_steady_sheared_state(model)
        if why is not None:
            from ..errors import NoSteadyStateError

            raise NoSteadyStateError(why)
        return steady_state(model, out=out, T_star=case.T_star, t_relax=case.t_end,
                            tolerance=min(case.tolerance, 1e-10), interval=case.interval,
                            parameters=params, progress=progress,
                            refinement_check=case.refinement_check)
    U0, V0, t_start = None, None, 0.0
    if resume is None and case.initial_run is not None:
        U0 = initial_state_from_run(model, case.initial_run)
    if resume is not None:
        if tuple(resume.fields) != model.fields:
            raise CaseFileError(f"the stored run has fields {resume.fields}, the case "
                                f"{model.fields}: --resume continues the stored model")
        U0 = resume.last_state(model.fields)
        V0 = resume.checkpoint if resume.checkpoint is not None and \
            resume.checkpoint.shape == U0.shape else None
        t_start = float(resume.t[-1])
        if not t_start < case.t_end:
            raise CaseFileError(f"{out} already reached t = {t_start:.6g}, not before the final "
                                f"time t_end = {case.t_end:.6g}")
    return time_march(model, t_end=case.t_end - t_start, out=out, interval=case.interval,
                      tolerance=case.tolerance, U0=U0, t_start=t_start, T_star=case.T_star,
                      progress=progress, resume=resume is not None, parameters=params,
                      solver=solver, V0=V0 if resume is not None else None)
