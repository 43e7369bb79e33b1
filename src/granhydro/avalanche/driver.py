"""Driver of the avalanche scene: case -> run -> HDF5 -> summary (the lead's integration API).

* :func:`run_case` ``(case, out_path=None, *, progress=False) -> dict`` runs a validated
  :class:`~.case.AvalancheCase` (or a path to a TOML file), writes the crash-safe HDF5 run
  (:mod:`granhydro.results`; fields h, u[, v] of shape (n, Nx[, Ny]), coordinates in
  /coords, diagnostics in /diagnostics, the exact reference in /reference) and returns
  :func:`summary` of it.
* :func:`summary` ``(path) -> dict``: ``time, mass, front, tail, max_depth, velocity`` (mean
  downslope velocity = momentum/mass), ``max_speed, outflow, dim, stop_reason, status,
  steps, wall_time`` and, when the case has an exact reference, ``reference`` (its kind),
  ``reference_error`` (relative L1 error of the depth at the final time),
  ``reference_front``, ``reference_tail``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import GranhydroError
from ..results import load_run
from .case import AvalancheCase, load_case
from .diagnostics import margins, state_diagnostics
from .references import DamBreak, SimilarityCap, relative_l1
from .dispatch import run


def initial_state(case: AvalancheCase) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Cell-averaged initial depth and velocities (h, u, v) of a case."""
    d, ini = case.domain, case.initial
    xe = np.linspace(d.x_min, d.x_max, d.N + 1)
    if ini.shape == "dam":
        fx = (np.clip(ini.dam_x, xe[:-1], xe[1:]) - xe[:-1]) / d.dx   # wet fraction
        h = ini.height * fx
        if d.dim == 2:
            h = np.repeat(h[:, None], d.Ny, axis=1)
    elif ini.shape == "box":
        lo, hi = ini.center - ini.half_length, ini.center + ini.half_length
        fx = (np.clip(hi, xe[:-1], xe[1:]) - np.clip(lo, xe[:-1], xe[1:])) / d.dx
        h = ini.height * fx
        if d.dim == 2:
            ye = np.linspace(d.y_min, d.y_max, d.Ny + 1)
            lo, hi = ini.center_y - ini.half_width, ini.center_y + ini.half_width
            fy = (np.clip(hi, ye[:-1], ye[1:]) - np.clip(lo, ye[:-1], ye[1:])) / d.dy
            h = h[:, None] * fy[None, :]
    else:  # cap
        if d.dim == 1:
            h = _cap_average(xe, ini.center, ini.half_length, ini.height)
        else:
            h = _cap2d_average(d, ini)
    shape = d.shape
    u = np.full(shape, ini.velocity)
    v = np.zeros(shape) if d.dim == 2 else None
    return np.ascontiguousarray(h), u, v


def _cap_average(edges: np.ndarray, xc: float, l0: float, h0: float) -> np.ndarray:
    """Exact cell averages of h0 (1 - ((x - xc)/l0)^2)_+."""
    lo = np.clip(edges[:-1] - xc, -l0, l0)
    hi = np.clip(edges[1:] - xc, -l0, l0)
    prim = lambda s: h0 * (s - s**3 / (3.0 * l0 * l0))  # noqa: E731
    return (prim(hi) - prim(lo)) / np.diff(edges)


def _cap2d_average(d, ini, sub: int = 4) -> np.ndarray:
    """Elliptic paraboloid h0 (1 - (dx/a)^2 - (dy/b)^2)_+ averaged on sub x sub points/cell."""
    ox = (np.arange(sub) + 0.5) / sub
    xs = d.x_min + (np.arange(d.N)[:, None] + ox[None, :]) * d.dx
    ys = d.y_min + (np.arange(d.Ny)[:, None] + ox[None, :]) * d.dy
    X = ((xs - ini.center) / ini.half_length) ** 2
    Y = ((ys - ini.center_y) / ini.half_width) ** 2
    val = np.maximum(1.0 - X[:, None, :, None] - Y[None, :, None, :], 0.0)
    return ini.height * val.mean(axis=(2, 3))


def reference_solution(case: AvalancheCase):
    """The exact solution object of a case (None if it has none)."""
    m, ini = case.model, case.initial
    if case.reference == "none":
        return None
    beta = m.eps * m.K_spreading * math.cos(m.bed.zeta0)
    if case.reference == "similarity":
        return SimilarityCap(m.bed.zeta0, m.delta, beta, ini.height, ini.half_length, ini.center)
    return DamBreak(m.bed.zeta0, m.delta, beta, ini.height, ini.dam_x)


def default_output(case: AvalancheCase) -> Path:
    if case.output is not None:
        return case.output
    stem = case.source.stem if case.source else "avalanche"
    base = case.source.parent if case.source else Path.cwd()
    return base / "runs" / f"{stem}.h5"


def run_case(case: AvalancheCase | str | Path, out_path: str | Path | None = None, *,
             progress: bool = False) -> dict:
    """Run a case to ``run.t_end`` (or rest), store it, return :func:`summary` of the file."""
    if not isinstance(case, AvalancheCase):
        case = load_case(case)
    out = Path(out_path) if out_path is not None else default_output(case)
    h0, u0, v0 = initial_state(case)
    thr = case.front_threshold * float(np.max(h0))
    res = run(case.model, case.domain, h0, u0, v0, t_end=case.t_end, interval=case.interval,
              out=out, parameters=case.parameters(), cfl=case.cfl,
              stop_at_rest=case.stop_at_rest, threshold=thr, progress=progress)
    ref = reference_solution(case)
    if ref is not None:
        _store_reference(out, case, ref, res.t, res.state[0], thr)
    _store_threshold(out, thr)
    return summary(out)


def _store_threshold(path: Path, thr: float) -> None:
    import h5py

    with h5py.File(path, "a") as f:
        f.attrs["front_threshold"] = thr


def _store_reference(path: Path, case: AvalancheCase, ref, t: float, h: np.ndarray,
                     thr: float) -> None:
    """Exact cell averages at the final time, the L1 error and the exact front/tail (at the
    same depth threshold as the numerical ones)."""
    import h5py

    d = case.domain
    edges = np.linspace(d.x_min, d.x_max, d.N + 1)
    href = ref.cell_average_depth(edges, t)
    err = relative_l1(h, href)
    xs = np.linspace(d.x_min, d.x_max, 200 * d.N + 1)
    hs = ref.depth(xs, t)
    wet = np.nonzero(hs > thr)[0]
    front = float(xs[wet[-1]]) if wet.size else math.nan
    tail = float(xs[wet[0]]) if wet.size else math.nan
    with h5py.File(path, "a") as f:
        if "reference" in f:
            del f["reference"]
        g = f.create_group("reference")
        g.create_dataset("h", data=href)
        g.create_dataset("u", data=ref.velocity(0.5 * (edges[1:] + edges[:-1]), t))
        g.attrs["time"] = t
        g.attrs["kind"] = case.reference
        f.attrs["reference"] = case.reference
        f.attrs["reference_error"] = err
        f.attrs["reference_front"] = front
        f.attrs["reference_tail"] = tail


def summary(path: str | Path) -> dict:
    """Scalar summary of an avalanche run file (module docstring lists the keys)."""
    r = load_run(path)
    if r.parameters.get("scene") != "avalanche":
        raise GranhydroError(f"{path} is not an avalanche run file")
    dom = r.parameters["domain"]
    x = r.coords["x"]
    dx = (dom["x_max"] - dom["x_min"]) / dom["N"]
    two_d = dom.get("Ny") is not None
    y = r.coords.get("y") if two_d else None
    dy = (dom["y_max"] - dom["y_min"]) / dom["Ny"] if two_d else None
    U = r.last_state(("h", "u", "v") if two_d else ("h", "u"))
    thr = float(r.attrs.get("front_threshold", 1e-3 * float(np.max(r.data["h"][0]))))
    diag = state_diagnostics(U, x, dx, dx * (dy or 1.0), thr, y, dy)
    out = {"time": float(r.t[-1]), **diag, "dim": 2 if two_d else 1,
           "stop_reason": r.attrs.get("stop_reason"), "status": r.attrs.get("status"),
           "steps": int(r.attrs.get("steps", 0)), "wall_time": float(r.attrs.get("wall_time", 0))}
    import h5py

    with h5py.File(path, "r", locking=False) as f:
        if "diagnostics/outflow" in f:
            out["outflow"] = float(f["diagnostics/outflow"][-1])
        if "reference_error" in f.attrs:
            out["reference"] = str(f.attrs["reference"])
            out["reference_error"] = float(f.attrs["reference_error"])
            out["reference_front"] = float(f.attrs["reference_front"])
            out["reference_tail"] = float(f.attrs["reference_tail"])
    return out


__all__ = ["run_case", "summary", "initial_state", "reference_solution", "margins"]
