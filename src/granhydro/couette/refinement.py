"""Does the steady solution converge under grid refinement?  The check of the grid sequence.

The steady pipeline (:func:`granhydro.couette.drivers.steady_state`) solves on grids doubling
up to the requested ``N``, so every level's solution can be compared with the previous one
at no extra cost.  For a well-posed steady problem the change between two levels shrinks
with the grid (by 4 for a second-order scheme, 2 at first order, e.g. the Maxwell-wall
slip).  For G13 and G14 in shear it does not beyond a level- and case-dependent grid: the
steady equations of an ill-posed system carry standing waves (the zero crossings of the
growth rate about uniform shear, docs/stability.md §6), and once the grid resolves them the
solution in the channel's interior changes more from one level to the next than before
(measured on the shipped suspension case: G14 from N = 800, dy = λ/40; G13 from N = 800;
R14 converges smoothly up to N = 3200).  Such a solution depends on the grid, not on the
model, and is refused (:class:`NotGridConvergedError`) unless the case sets
``run.refinement_check = false``.

A second signature needs no growth: a solution that keeps changing by a large part of its
own size on grids that resolve the mean free path (:func:`unresolved`).  Measured in the
5 and 10 lambda channels of the suspension, where every level's velocity profile changes by
0.4 to 7 thermal speeds from one grid to the next up to N = 256 (docs/stability.md §6).
"""

from __future__ import annotations

import numpy as np

from ..errors import GranhydroError
from .state import field_scales, interpolate

#: a change this many times the previous level's is growth, not convergence: a convergent
#: sequence shrinks (ratio 0.25 / 0.5 at second / first order); pre-asymptotic ratios of
#: 1.0-1.3 were measured on coarse grids (N = 400, where the steady scheme's grid-scale
#: damping switches on), the onset of the standing waves gives 2.3 (G14) and 23 (G13)
GROWTH = 1.5
#: changes below this (relative to the field scales) are converged whatever their ratio
FLOOR = 1e-3
#: a change this large (in field scales: the thermal speed for velocities) is an error of
#: the size of the fields themselves; beyond lambda/5 the 20 and 40 lambda channels change by
#: at most 0.1 (main case 0.03 onto N = 200), the 5 lambda channels by 0.9 to 7
LARGE = 0.25
#: grids at least this fine (dy in mean free paths) resolve the mean free path; coarser
#: levels of a narrow channel may change by several field scales and still converge after
#: (10 lambda, St = 7: 4.9 and 1.2 onto N = 24 and 48, dy = 0.42 and 0.21 lambda)
RESOLVED = 1.0 / 8.0


class NotGridConvergedError(GranhydroError, RuntimeError):
    """The steady solution changes more from one grid level to the next than before."""


def interior(N: int, periodic: bool) -> slice:
    """The cells compared: the central half between walls (the wall layers converge at their
    own, possibly first, order and do not carry the standing waves), all cells if periodic."""
    return slice(0, N) if periodic else slice(N // 4, N - N // 4)


def refinement_change(U_coarse: np.ndarray, U_fine: np.ndarray, fields: tuple[str, ...],
                      periodic: bool) -> tuple[float, str]:
    """Largest change from the coarse level's solution (interpolated) to the fine one.

    Returns ``(change, field)``: ``max_k max_i |U_fine - I U_coarse|_{k,i} / scale_k`` over
    the cells of :func:`interior`, with the natural field scales
    (:func:`granhydro.couette.state.field_scales`), and the field where it is largest.
    """
    N = U_fine.shape[1]
    sl = interior(N, periodic)
    dU = np.abs(U_fine - interpolate(U_coarse, N, periodic))[:, sl]
    d = dU.max(axis=1) / np.maximum(field_scales(U_fine, fields), 1e-300)
    k = int(np.argmax(d))
    return float(d[k]), fields[k]


def transverse_velocity(U: np.ndarray, fields: tuple[str, ...], periodic: bool) -> float:
    """Largest ``|u_y|`` over the cells of :func:`interior`, relative to the thermal speed
    ``sqrt(max T)``.  Between walls no mass crosses any plane, so the continuum has
    ``u_y = 0`` and the discrete ``u_y`` is discretisation error alone: it shrinks under
    refinement (as ``dy^2``, e.g. R14 on the suspension case), unless the grid carries the
    standing waves, whose ``u_y`` oscillates with an amplitude that grows."""
    N = U.shape[1]
    c = float(np.sqrt(np.max((U[3] + U[4] + U[5]) / (3.0 * U[0]))))
    return float(np.max(np.abs(U[fields.index("u_y"), interior(N, periodic)]))) / c


def diverging(changes: list[float], u_y: list[float] | None = None) -> bool:
    """Whether the last level of a grid sequence shows the standing waves.

    ``changes`` (:func:`refinement_change`): the last must exceed :data:`FLOOR` and
    ``GROWTH`` times each of the two before it (one change can be small by accident, where
    a quantity converging non-monotonically crosses its limit, e.g. the wall slip between
    Maxwell walls).  ``u_y`` (:func:`transverse_velocity` of each level, between walls): its
    last value must also exceed ``GROWTH`` times the one before.  A change that grows while
    ``u_y`` shrinks is not the waves; it need not be convergence either (the 5 lambda channels
    of docs/stability.md §6), which :func:`unresolved` catches when it stays large.
    """
    grows = (len(changes) >= 2 and changes[-1] > FLOOR
             and changes[-1] > GROWTH * max(changes[-3:-1]))
    if u_y is not None and len(u_y) >= 2:
        grows = grows and u_y[-1] > GROWTH * u_y[-2]
    return grows


def unresolved(changes: list[float], dy_lambda: list[float]) -> bool:
    """Whether the last two levels of a grid sequence show no convergence at all.

    ``changes`` (:func:`refinement_change`) and ``dy_lambda`` (each of those levels' cell
    size in mean free paths): true if the last two changes both exceed :data:`LARGE` on
    grids at least :data:`RESOLVED` fine.  A convergent second-order sequence that changed
    by ``LARGE`` changes by about a quarter of it on the next level; two such changes in a
    row on grids that resolve the mean free path leave the result with an error as large as
    its fields, whether they grow or not.
    """
    return (len(changes) >= 2 and min(changes[-2:]) > LARGE
            and max(dy_lambda[-2:]) <= RESOLVED)


def unresolved_message(level: str, Ns: list[int], changes: list[float], field: str,
                       dy_lambda: float, H_lambda: float | None) -> str:
    """What :class:`NotGridConvergedError` says for :func:`unresolved`: the two changes,
    the grids, the channel and what to do.  ``Ns`` are the last three grid levels."""
    from ..doclinks import doc

    n0, n1, n2 = Ns[-3:]
    where = f" in the {H_lambda:.3g} lambda channel" if H_lambda is not None else ""
    return (f"the steady {level} solution does not converge under grid refinement{where}: "
            f"its interior changed by {changes[-2]:.3g} and then {changes[-1]:.3g} times the "
            f"fields' natural size (in {field}) from N = {n0} to {n1} to {n2} (dy = "
            f"{dy_lambda:.3g} lambda), grids that resolve the mean free path, so its error is "
            f"as large as the fields themselves ({doc('stability.md', '§6')}). No moment "
            f"level converges in the narrowest channels measured (5 lambda); "
            f"solver.method = \"dsmc\" simulates the particles, model.level = \"auto\" "
            f"escalates past the levels that fail; run.refinement_check = false keeps the "
            f"solution anyway")


def message(level: str, Ns: list[int], changes: list[float], field: str, dy_lambda: float,
            well_posed: bool, u_y: list[float] | None = None) -> str:
    """What :class:`NotGridConvergedError` says: where the refinement stopped converging, by
    how much, and what to do.  ``Ns`` are the last three grid levels, ``changes`` the
    changes onto the last two; ``well_posed``: the level is hyperbolic in shear or
    regularised (then no standing waves of an ill-posed system are to blame)."""
    from ..doclinks import doc

    why = ("the steady equations of the ill-posed (not hyperbolic in shear) system carry "
           "standing waves that this grid resolves" if not well_posed else
           "Newton from the interpolated coarser solution reached a different solution of "
           "this grid's discrete equations")
    alt = " or the well-posed level R14" if not well_posed else ""
    n0, n1, n2 = Ns[-3:]
    uy = (f", and the transverse velocity u_y (zero in the continuum) grew from "
          f"{u_y[-2]:.3g} to {u_y[-1]:.3g} of the thermal speed" if u_y else "")
    return (f"the steady {level} solution stops converging under grid refinement at N = {n2} "
            f"(dy = {dy_lambda:.3g} lambda): its largest change in the channel's interior grew "
            f"from {changes[-2]:.3g} (N = {n0} -> {n1}) to {changes[-1]:.3g} (N = {n1} -> {n2}), "
            f"in {field}{uy}; {why} ({doc('stability.md', '§6')}). Use N <= {n1}{alt}; "
            f"run.refinement_check = false keeps the solution anyway")
