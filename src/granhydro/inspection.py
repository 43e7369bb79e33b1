"""Inspection of stored runs: reduced profiles, centre-line rheology, wall slip, plots."""

from __future__ import annotations

import json

import numpy as np

from . import units
from .levels import all_levels
from .results import RunResult

#: the 1-D fields of every level, in a fixed order (absent fields of a run read as zero)
PROFILE_FIELDS = tuple(dict.fromkeys(f for lv in all_levels() for f in lv.fields))


def profiles(run: RunResult, index: int = -1) -> dict[str, np.ndarray]:
    """All profile fields at a stored time (absent fields of a level are exactly zero)."""
    n = run.y.size
    out = {"y": run.y.copy()}
    for name in PROFILE_FIELDS:
        out[name] = run.data[name][index].copy() if name in run.data else np.zeros(n)
    out["T_star"] = (out["P_xx"] + out["P_yy"] + out["P_zz"]) / (3 * out["rho"])
    return out


def local_rheology(prof: dict[str, np.ndarray], i: int) -> dict[str, float]:
    """T*, mu* (material-density convention), N1, N2 of cell ``i`` (eq. (15))."""
    P = np.array([[prof["P_xx"][i], prof["P_xy"][i], 0.0],
                  [prof["P_xy"][i], prof["P_yy"][i], 0.0],
                  [0.0, 0.0, prof["P_zz"][i]]])
    rho = prof["rho"][i]
    rq = units.reduced_quantities(P, rho, rho / units.material_density(),
                                  units.GAMMA_DOT_REDUCED)
    return {k: float(rq[k]) for k in ("T_star", "mu_star", "N1", "N2")}


def centre(prof: dict[str, np.ndarray]) -> dict[str, float]:
    """Rheology at the channel centre (mean of the two central cells for even N)."""
    n = prof["y"].size
    idx = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
    vals = [local_rheology(prof, i) for i in idx]
    return {k: float(np.mean([v[k] for v in vals])) for k in vals[0]}


def wall_slip(run: RunResult, prof: dict[str, np.ndarray]) -> dict[str, float] | None:
    """u_x at each wall (linear extrapolation to the face) minus the wall velocity."""
    from .geometry import get_geometry

    model = run.parameters.get("model", {})
    if "geometry" not in model:
        return None
    geo = get_geometry(model["geometry"], walls=model.get("walls", "specular"),
                       chi=model.get("chi", 1.0), T_w_star=model.get("T_w_star", 1.0))
    return geo.wall_slip(prof["y"], prof["u_x"], float(model["H"]), units.GAMMA_DOT_REDUCED)


def summary(run: RunResult) -> dict:
    """The ``granhydro inspect --json`` object (``model_error``: the levels run, estimate and
    chosen level of a ``model.level = "auto"`` run, :mod:`granhydro.auto_level`; None
    otherwise)."""

    prof = profiles(run)
    return {
        "parameters": run.parameters,
        "time": float(run.t[-1]),
        "residual": float(run.residual[-1]),
        "stop_reason": str(run.attrs.get("stop_reason", "unknown")),
        "status": str(run.attrs.get("status", "unknown")),
        "wall_time": float(run.attrs.get("wall_time", float("nan"))),
        "n_stored": int(run.t.size),
        "wall_slip": wall_slip(run, prof),
        "centre": centre(prof),
        "profiles": {k: v.tolist() for k, v in prof.items()},
        "version": str(run.attrs.get("granhydro_version", "")),
        "max_imag_speed_over_sqrtT": float(run.attrs.get("max_imag_speed_over_sqrtT",
                                                        float("nan"))),
        "solver": run.parameters.get("solver"),
        "model_error": stored_model_error(run.attrs),
        "grid_convergence": stored_grid_convergence(run.attrs),
    }


def stored_grid_convergence(attrs: dict) -> dict | None:
    """The last grid level's change of a steady run (``steady_solver`` attribute written by
    :func:`granhydro.couette.drivers.steady_state`; :mod:`granhydro.couette.refinement`):
    ``{"N_from", "N", "change", "field", "u_y"}``, or None (time marching, or a single
    grid level)."""
    raw = attrs.get("steady_solver")
    try:
        seq = json.loads(raw)["newton"] if raw is not None else []
    except (TypeError, ValueError, KeyError):
        return None
    levels = [e for e in seq if "change" in e]
    if not levels:
        return None
    last = levels[-1]
    Ns = [e["N"] for e in seq]
    k = len(Ns) - 1 - Ns[::-1].index(last["N"])
    return {"N_from": Ns[k - 1] if k > 0 else None, "N": last["N"],
            "change": last["change"], "field": last.get("change_field"),
            "u_y": last.get("u_y")}


def profile_panels(run: RunResult) -> tuple[np.ndarray, list[tuple[str, np.ndarray]], str]:
    """``y``, the nine panels (T*, u_x, P_xy, N1, N2, rho, q_x, q_y, alpha2) and the title of
    the profile figure of a run at its last stored time."""
    prof = profiles(run)
    n = prof["y"].size
    loc = [local_rheology(prof, i) for i in range(n)]
    panels = [("T_star", prof["T_star"]), ("u_x", prof["u_x"]), ("P_xy", prof["P_xy"]),
              ("N1", np.array([v["N1"] for v in loc])), ("N2", np.array([v["N2"] for v in loc])),
              ("rho", prof["rho"]), ("q_x", prof["q_x"]), ("q_y", prof["q_y"]),
              ("alpha2", prof["alpha2"])]
    m = run.parameters.get("model", {})
    title = (f"{m.get('level')} {m.get('sources')} e={m.get('e')} St={m.get('St')} "
             f"phi={m.get('phi')} {m.get('geometry')} walls={m.get('walls')}  "
             f"t={run.t[-1]:.4g}")
    return prof["y"], panels, title


def plot_profiles(run: RunResult, path, figure=None) -> None:
    """PNG of T*, u_x, P_xy, N1, N2, rho, q_x, q_y, alpha2 against y.

    ``figure`` is a started :class:`~granhydro.profile_figure.BackgroundFigure` (the figure
    is then drawn by its child process, which imported matplotlib during the run), or None
    to draw in this process (:func:`~granhydro.profile_figure.draw_profiles`).
    """
    from .profile_figure import draw_profiles

    y, panels, title = profile_panels(run)
    if figure is None:
        draw_profiles(y, panels, title, path)
    else:
        figure.draw(y, panels, title, path)


def stored_model_error(attrs: dict) -> dict | None:
    """The ``model_error`` of a run's root attributes, written by :mod:`granhydro.auto_level`
    for a ``model.level = "auto"`` run (None for a run of a fixed level)."""
    raw = attrs.get("model_error")
    if raw is None:
        return None
    try:
        return json.loads(raw)
    except (TypeError, ValueError):
        return None
