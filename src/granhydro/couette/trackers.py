"""py-pde tracker of every time-dependent 1-D run: validity, grid-scale growth, steady stop,
flushed storage.

At every storage interval :class:`RunTracker`

1. converts to primitive fields and checks the model's validity (finite values, rho > 0,
   T > 0, P positive definite): a violation stops the run with a
   :class:`~granhydro.errors.ValidityError` naming field, position and time;
2. stops the run when the checkerboard (``k dy = pi``) content of P, q or alpha2 exceeds
   :data:`GRID_SCALE_THRESHOLD` of its size and grew over the last :data:`GRID_SCALE_CHECKS`
   checks (the short-wave instability of G13/G14 in shear, docs/stability.md);
3. computes the steady residual (:func:`granhydro.couette.state.steady_residual`) and stops
   the run once it is below the tolerance; warns (once) when the residual, having fallen to
   :data:`DEPARTURE_FLOOR`, grows :data:`DEPARTURE_FACTOR` times again (the march leaves the
   steady state it approached; :func:`residual_departure`);
4. appends the state to the HDF5 file (flushed: readable after a kill);
5. stops the run (:class:`~granhydro.results.RunInterrupted`) if SIGINT/SIGTERM asked for
   it (:func:`granhydro.results.stop_on_signals`): a stored state is the safe point.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from pde import FieldCollection
from pde.trackers.base import FinishedSimulation, TrackerBase

from ..errors import ValidityError
from ..results import RunWriter, check_stop
from .pde import CouettePDE
from .state import check_validity, checkerboard_amplitude, steady_residual

#: grid-scale instability: the checkerboard (k dy = pi) amplitude of a field, relative to
#: its natural size, above which a run stops if it also grew over the last checks
GRID_SCALE_THRESHOLD = 1e-2
GRID_SCALE_CHECKS = 3
#: seconds between progress log lines of a run whose stderr is not a terminal
LOG_EVERY = 5.0
#: departure from a steady state: after the steady residual has fallen to at most
#: DEPARTURE_FLOOR, a later residual DEPARTURE_FACTOR times its minimum says that the march
#: leaves the state it approached (R14 in the main case on 0.04 lambda: docs/regularised.md §5)
DEPARTURE_FLOOR = 1e-3
DEPARTURE_FACTOR = 10.0


def residual_departure(residuals: list[tuple[float, float]], floor: float = DEPARTURE_FLOOR,
                       factor: float = DEPARTURE_FACTOR) -> tuple[float, float, float, float] | None:
    """``(t_min, r_min, t, r)`` if the residual history ``[(t, r), ...]`` fell to a minimum
    ``r_min <= floor`` at ``t_min`` and a later residual ``r >= factor r_min`` (the first such,
    at ``t``); else None.  A start-up transient whose residual rises before it first falls
    below ``floor`` is not a departure."""
    t_min, r_min = None, np.inf
    for t, r in residuals:
        if not np.isfinite(r):
            continue
        if r < r_min:
            t_min, r_min = t, r
        elif r_min <= floor and r >= factor * r_min:
            return t_min, r_min, t, r
    return None


class RunTracker(TrackerBase):
    """Validity check, grid-scale instability check, steady-state stop and flushed HDF5
    storage (see module docstring)."""

    def __init__(self, pde: CouettePDE, writer: RunWriter | None, interval: float,
                 tolerance: float, skip_time: float | None = None, log: bool = False,
                 t_end: float | None = None):
        super().__init__(interrupts=interval)
        self.log = log          # one stderr line (t, residual, wall time) every LOG_EVERY s
        self.t_end = t_end
        self._wall0 = self._last_log = time.time()
        self.skip_time = skip_time  # a resumed run does not store its start state twice
        self.pde = pde
        self.writer = writer
        self.tolerance = tolerance
        self.residuals: list[tuple[float, float]] = []
        self.grid_scale: list[np.ndarray] = []
        self.steady = False
        self.stored_t: float | None = None   # last time handled (stored, if writing)
        #: (t_min, r_min, t, r) once the march leaves a steady state it approached
        #: (:func:`residual_departure`), else None
        self.departure: tuple[float, float, float, float] | None = None

    def handle(self, field: FieldCollection, t: float) -> None:
        t = t * self.pde.model.gamma_dot  # py-pde's reduced time -> strain (units 1/gamma_dot)
        U = self.pde.primitive(field.data)
        check_validity(U, self.pde.model.fields, self.pde.y, t)
        self._check_grid_scale(U, t)
        r = steady_residual(self.pde, field.data, U)
        self.residuals.append((t, r))
        if self.departure is None:
            self.departure = residual_departure(self.residuals)
            if self.departure is not None:
                import warnings

                warnings.warn(describe_departure(self.departure), RuntimeWarning, stacklevel=2)
        if self.writer is not None and (self.skip_time is None or t > self.skip_time):
            self.writer.append(t, U, r, state=field.data)
        self.stored_t = t
        if self.log and time.time() - self._last_log >= LOG_EVERY:
            self._last_log = time.time()
            end = "" if self.t_end is None else f" of {self.t_end:.6g}"
            wall = self._last_log - self._wall0
            print(f"granhydro: t = {t:.6g}{end}  residual = {r:.3e}  wall {wall:.1f} s",
                  file=sys.stderr, flush=True)
        if r < self.tolerance:
            self.steady = True
            raise FinishedSimulation(f"steady: residual {r:.3g} < {self.tolerance:g}")
        check_stop(t)

    def _check_grid_scale(self, U: np.ndarray, t: float) -> None:
        """Stop when the checkerboard content of a field exceeds GRID_SCALE_THRESHOLD and
        has grown over the last GRID_SCALE_CHECKS checks (the signature of the short-wave
        instability of G13/G14 in shear, docs/stability.md)."""
        # P, q, alpha2 only: the velocities carry legitimate kinks at slipping walls, and the
        # short-wave instability of the non-hyperbolic fields shows in P and q first
        a = checkerboard_amplitude(U, self.pde.model.fields)
        a[:3] = 0.0
        self.grid_scale.append(a)
        hist = self.grid_scale[-(GRID_SCALE_CHECKS + 1):]
        if len(hist) <= GRID_SCALE_CHECKS:
            return
        growing = np.all(np.diff(np.array(hist), axis=0) > 0, axis=0)
        bad = np.nonzero((a > GRID_SCALE_THRESHOLD) & growing)[0]
        if bad.size:
            k = int(bad[np.argmax(a[bad])])
            name = self.pde.model.fields[k]
            raise ValidityError(
                f"grid-scale instability in {name} at t = {t:.6g}: its k dy = pi amplitude is "
                f"{a[k]:.3g} of its size (threshold {GRID_SCALE_THRESHOLD:g}) and grew over the "
                f"last {GRID_SCALE_CHECKS} checks; use a coarser grid, G10 or the steady solver",
                field=name, time=t)


def describe_departure(dep: tuple[float, float, float, float]) -> str:
    """One sentence for a :func:`residual_departure` (warning, stop reason)."""
    t_min, r_min, t, r = dep
    return (f"the steady residual grew from {r_min:.3g} at t = {t_min:.6g} to {r:.3g} at "
            f"t = {t:.6g}: the march leaves the steady state it approached (an unstable "
            "steady state of the discretised model, or none; docs/stability.md, "
            "docs/regularised.md §5)")
