"""One point of a sweep, as a worker runs it: a case with overrides (or a homogeneous state)
through the library, returning one row of the result table.  A point that fails (no steady
state below St_c, validity loss, a refused grid) returns its error instead of raising."""

from __future__ import annotations

import copy
import math
import time
import traceback
from pathlib import Path

#: summary columns of each kind (besides the parameters, status, error, wall time)
COLUMNS = {
    "couette": ("T_star", "mu_star", "N1", "N2", "slip_lower", "slip_upper", "residual", "t",
                "grid_change", "model_error"),
    "shear": ("T_star", "mu_star", "N1", "N2", "alpha2", "T_star_phi2", "gamma_dot_over_nu0",
              "residual"),
    "critical": ("St_c", "T_star_phi2", "N1", "N2", "alpha2"),
}
#: text columns of each kind (after the numbers)
TEXT_COLUMNS = {"couette": ("result_level",), "shear": (), "critical": ()}
#: units and long names of the summary columns
COLUMN_INFO = {
    "grid_change": ("1", "last change of the steady grid sequence (field scales): the size of "
                         "the discretisation error"),
    "model_error": ("1", "estimated model error of model.level = auto (NaN at a fixed level)"),
    "result_level": ("", "level that made the result (the chosen one under auto, or DSMC)"),
    "T_star": ("1", "centre granular temperature T / (gamma_dot sigma/2)^2"),
    "mu_star": ("1", "viscosity -P_xy / (rho_p (gamma_dot sigma/2)^2)"),
    "N1": ("1", "first normal stress difference (P_xx - P_yy)/p"),
    "N2": ("1", "second normal stress difference (P_yy - P_zz)/p"),
    "slip_lower": ("gamma_dot sigma/2", "u_x slip at the lower wall"),
    "slip_upper": ("gamma_dot sigma/2", "u_x slip at the upper wall"),
    "residual": ("gamma_dot (scaled rate)", "steady residual at the end"),
    "t": ("1/gamma_dot", "final time"),
    "alpha2": ("1", "excess kurtosis alpha2"),
    "T_star_phi2": ("1", "T* phi^2"),
    "gamma_dot_over_nu0": ("1", "gamma_dot / nu0 (collision frequency)"),
    "St_c": ("1", "critical Stokes number of the ignited branch"),
    "wall_time": ("s", "wall-clock time of the point"),
}


def _fail(row: dict, exc: BaseException) -> dict:
    from ..errors import GranhydroError

    row["status"] = "failed"
    row["error_kind"] = type(exc).__name__
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if not isinstance(exc, GranhydroError):  # a bug, not a physics answer: keep where it was
        msg += " | " + traceback.format_exc(limit=-2).strip().splitlines()[-3].strip()
    row["error"] = msg
    return row


def couette_case(base: dict, params: dict, source: Path | None):
    """The validated case of a couette point: the base tables with ``params`` set."""
    from ..case import case_from_dict

    raw = copy.deepcopy(base)
    raw.pop("output", None)   # the sweep names each point's run file
    for key, v in params.items():
        sec, _, name = key.partition(".")
        raw.setdefault(sec, {})[name] = "inf" if isinstance(v, float) and math.isinf(v) else v
    return case_from_dict(raw, source=source)


def run_point(kind: str, base: dict, params: dict, run_file: str | None = None,
              source: str | None = None) -> dict:
    """Run one point and return its row (parameters, summary, status, error, wall time)."""
    t0 = time.time()
    row: dict = {"status": "ok", "error": "", "error_kind": "", "run_file": run_file or ""}
    try:
        if kind == "couette":
            from ..inspection import summary
            from ..results import load_run
            from ..scenes import run_case

            case = couette_case(base, params, Path(source) if source else None)
            run_case(case, run_file, progress=False, overwrite=True)
            s = summary(load_run(run_file))
            row.update(s["centre"])
            slip = s["wall_slip"] or {"lower": math.nan, "upper": math.nan}
            row.update(slip_lower=slip["lower"], slip_upper=slip["upper"],
                       residual=s["residual"], t=s["time"])
            grid, me = s["grid_convergence"], s["model_error"]
            row["grid_change"] = grid["change"] if grid else math.nan
            row["model_error"] = me["estimate"] if me else math.nan
            row["result_level"] = (me["chosen"] if me else "DSMC" if case.method == "dsmc"
                            else case.model.level)
            if s["status"] != "finished":
                row["status"] = s["status"]
        elif kind == "shear":
            from ..homogeneous import steady_shear

            a = {**base, **params}
            st = steady_shear(float(a["e"]), _St(a["St"]), float(a["phi"]), model=a["model"],
                              sources=a["sources"], branch=a["branch"])
            row.update({k: float(getattr(st, k)) for k in COLUMNS["shear"]})
        elif kind == "critical":
            from ..homogeneous import critical_stokes

            a = {**base, **params}
            c = critical_stokes(float(a["e"]), model=a["model"], sources=a["sources"])
            row.update({k: float(getattr(c, k)) for k in COLUMNS["critical"]})
        else:
            raise ValueError(f"unknown sweep kind {kind!r}")
    except Exception as exc:  # noqa: BLE001 - a failed point is a row, not a crash
        from ..results import RunInterrupted

        if isinstance(exc, RunInterrupted):   # the user stops the sweep: not a point error
            raise
        _fail(row, exc)
    row["wall_time"] = time.time() - t0
    return row


def _St(v) -> float:
    if isinstance(v, str):
        return math.inf if v.strip().lower() in ("inf", "infinity") else float(v)
    return float(v)
