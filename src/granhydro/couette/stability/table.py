"""Precomputed finest stable grids: the table behind :func:`~.check.check_grid`.

:func:`~.grid.finest_stable_grid` bisects over discrete linearisations (0.2-1 s per
parameter set); a time-marching run needs its answer before the first step.  This module
ships the bisection's results on a grid in ``(e, 1/St)`` for every registered level that is
not hyperbolic in shear, both production orders and every scheme (``_grid_table.py``,
written by ``python -m granhydro.couette.stability.table``), and interpolates them:

- bilinearly in ``(e, 1/St)`` on ``log(dy_min/lambda)``: exact at the grid's nodes;
- with an error bound: the table also holds the bisection at the midpoints of every cell
  edge, where the interpolation's error ``err_e`` (along e) and ``err_x`` (along 1/St) is
  measured; inside a cell at fractions ``(a, b)`` the bilinear error is
  ``4 a (1-a) err_e + 4 b (1-b) err_x`` to leading order, times :data:`SAFETY`;
- only for ``g0 = 1`` (the result in units of lambda is phi-independent in the dilute
  theory, docs/stability.md).

Each level's entries carry a key (:func:`table_key`: a hash of the level's generated
kernels, of the sources of the scheme and of the analysis); an entry whose key is not
current is ignored, so registering or regenerating another level leaves the others valid.

:func:`lookup` returns ``(dy_min, margin)``, or ``None`` outside the table, at cells with a
missing corner (no ignited state there) or for a stale entry.  :func:`~.check.check_grid` accepts a grid at once when it
is coarser than ``dy_min (1 + margin)`` and bisects otherwise, so its verdict is the
bisection's.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import time
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
#: the files whose content the table depends on (besides the generated level kernels)
_SOURCES = (_HERE.parent / "kernels.py", _HERE / "discrete.py", _HERE / "dispersion.py",
            _HERE / "grid.py")
TABLE_FILE = _HERE / "_grid_table.py"

#: grid of the table: restitution and inverse Stokes number (0: dry)
E_GRID = (0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.97, 0.99)
INV_ST_GRID = (0.0, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15, 0.2)
#: factor on the measured edge-midpoint interpolation errors
SAFETY = 2.0


#: the generated functions of a level the analysis evaluates (their source is hashed)
_LEVEL_KERNELS = ("transport", "hybrid_source", "source", "jac_W", "jac_F",
                  "homogeneous_rate", "cons", "prim", "flux")


def table_key(level: str) -> str:
    """Hash of everything a level's entries depend on: the source of the level's generated
    kernels, of the productions' kernel and the level's constants (a level added or
    regenerated elsewhere leaves the others' entries valid), the scheme's and the analysis'
    source files and the bisection's constants."""
    from ...kinetics import _generated as kin
    from ...levels import _generated as gen
    from ...levels import get_level
    from . import grid

    code = get_level(level).code
    # the source text of the kernels themselves, not the generated files' INPUTS_HASH, which
    # changes with any input of the derivation (another level, a docstring)
    h = hashlib.sha256(_generated_blocks(Path(kin.__file__)).get("production_kernel",
                                                                  "").encode())
    blocks = _generated_blocks(Path(gen.__file__))
    for name in _LEVEL_KERNELS:
        h.update(blocks.get(f"{name}_{level}", "").encode())
    h.update(repr((gen.SPEED_FACTOR[code], gen.SPEED_PYY_ONLY[code], tuple(gen.ODD_INDEX[code]),
                   gen.FIELDS[level], gen.HOMOGENEOUS_FIELDS[level])).encode())
    for f in _SOURCES:
        h.update(f.read_bytes())
    h.update(repr((grid.GROWTH_THRESHOLD, grid.DY_RANGE, grid.DY_RTOL, grid.SCAN_POINTS,
                   E_GRID, INV_ST_GRID)).encode())
    return h.hexdigest()[:16]


_BLOCKS: dict[Path, dict[str, str]] = {}


def _generated_blocks(path: Path) -> dict[str, str]:
    """Source text of every top-level function of a generated module, by name (read once;
    cheaper than ``inspect.getsource`` per function, which tokenises the whole file)."""
    if path not in _BLOCKS:
        out: dict[str, str] = {}
        name, lines = None, []
        for line in path.read_text().splitlines():
            if line.startswith("def "):
                if name:
                    out[name] = "\n".join(lines)
                name, lines = line[4:line.index("(")], []
            elif line and not line[0].isspace() and not line.startswith("@") and name:
                out[name] = "\n".join(lines)
                name, lines = None, []
            if name:
                lines.append(line)
        if name:
            out[name] = "\n".join(lines)
        _BLOCKS[path] = out
    return _BLOCKS[path]


_loaded: dict | None = None


def _table() -> dict:
    """The shipped table's entries whose level key is current (cached per process)."""
    global _loaded
    if _loaded is None:
        try:
            from . import _grid_table as t
        except ImportError:
            _loaded = {}
        else:
            keys: dict[str, str] = {}
            _loaded = {}
            for entry, vals in t.TABLE.items():
                lev = entry[0]
                try:
                    keys.setdefault(lev, table_key(lev))
                except Exception:       # the level is no longer registered
                    continue
                if t.KEYS.get(lev) == keys[lev]:
                    _loaded[entry] = vals
    return _loaded


def is_current() -> bool:
    """Whether every entry of the shipped table is current (its level's kernels and the
    analysis unchanged since the table was generated)."""
    try:
        from . import _grid_table as t
    except ImportError:
        return False
    return len(_table()) == len(t.TABLE)


def missing_entries() -> list[tuple[str, str, str]]:
    """(level, sources, scheme) the table should hold but does not hold current (a level
    registered or regenerated since; :func:`~.check.check_grid` bisects for those)."""
    tab = _table()
    return [key for key in _entries() if key not in tab]


def lookup(level: str, sources: str, e: float, St: float, scheme: str,
           g0: float = 1.0) -> tuple[float, float] | None:
    """``(dy_min/lambda, relative error bound)`` from the table, or ``None`` if the table
    cannot answer (see the module docstring)."""
    entry = _table().get((level, sources, scheme))
    if entry is None or g0 != 1.0:
        return None
    nodes, emid, xmid = entry
    x = 0.0 if math.isinf(St) else 1.0 / St
    E, X = E_GRID, INV_ST_GRID
    if not (E[0] <= e <= E[-1] and X[0] <= x <= X[-1]):
        return None
    i = min(int(np.searchsorted(E, e, side="right")) - 1, len(E) - 2)
    j = min(int(np.searchsorted(X, x, side="right")) - 1, len(X) - 2)
    corners = (nodes[i][j], nodes[i + 1][j], nodes[i][j + 1], nodes[i + 1][j + 1])
    if all(c == 0.0 for c in corners):
        # no restriction at the four nodes and at the four edge midpoints (their stored
        # error is 0 only then): the bisection finds none either (finest_stable_grid = 0)
        edges = (emid[i][j], emid[i][j + 1], xmid[i][j], xmid[i + 1][j])
        return (0.0, 0.0) if all(v == 0.0 for v in edges) else None
    if not all(math.isfinite(c) and c > 0.0 for c in corners):
        return None
    a = (e - E[i]) / (E[i + 1] - E[i])
    b = (x - X[j]) / (X[j + 1] - X[j])
    lg = [math.log(c) for c in corners]
    v = (1 - a) * (1 - b) * lg[0] + a * (1 - b) * lg[1] + (1 - a) * b * lg[2] + a * b * lg[3]
    err_e = max(emid[i][j], emid[i][j + 1])
    err_x = max(xmid[i][j], xmid[i + 1][j])
    if not (math.isfinite(err_e) and math.isfinite(err_x)):
        return None
    margin = SAFETY * (4 * a * (1 - a) * err_e + 4 * b * (1 - b) * err_x)
    return math.exp(v), margin


def _entries():
    from ...levels import all_levels
    from ..model import LIMITERS

    for spec in all_levels():
        if spec.hyperbolic_in_shear:
            continue
        for sources in spec.sources:
            for scheme in LIMITERS:
                yield spec.name, sources, scheme


def _compute(level, sources, scheme, e, x) -> float:
    from ...errors import GranhydroError
    from .grid import finest_stable_grid

    St = math.inf if x == 0.0 else 1.0 / x
    try:
        return float(finest_stable_grid(level, sources, e, St, 0.01, scheme))
    except GranhydroError:        # no steady uniform shear (fold, unbalanced heating)
        return math.nan


def _edge_errors(nodes: np.ndarray, mids: np.ndarray, axis: int) -> np.ndarray:
    """Relative error of interpolating (linearly in log) the edge midpoints ``mids`` from
    the two nodes of their edge along ``axis``; NaN where a value is missing or cannot be
    interpolated, 0 where the two nodes and the midpoint are all 0 (no restriction at all:
    a well-posed level such as R14 at moderate inelasticity)."""
    lo = np.take(nodes, range(nodes.shape[axis] - 1), axis=axis)
    hi = np.take(nodes, range(1, nodes.shape[axis]), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        est = np.sqrt(lo * hi)          # the log-linear interpolation at the midpoint
        err = np.abs(est / mids - 1.0)
    ok = np.isfinite(err) & (lo > 0) & (hi > 0) & (mids > 0)
    free = (lo == 0.0) & (hi == 0.0) & (mids == 0.0)
    return np.where(ok, err, np.where(free, 0.0, np.nan))


def generate(path: Path = TABLE_FILE, verbose: bool = True) -> None:
    """Bisect every node and edge midpoint (tens of minutes of CPU) and write the table
    module ``path``."""
    E, X = np.array(E_GRID), np.array(INV_ST_GRID)
    Em, Xm = 0.5 * (E[1:] + E[:-1]), 0.5 * (X[1:] + X[:-1])
    rows = {}
    t0 = time.time()
    for key in _entries():
        nodes = np.array([[_compute(*key, e, x) for x in X] for e in E])
        emid = _edge_errors(nodes, np.array([[_compute(*key, e, x) for x in X] for e in Em]), 0)
        xmid = _edge_errors(nodes, np.array([[_compute(*key, e, x) for x in Xm] for e in E]), 1)
        rows[key] = (nodes, emid, xmid)
        if verbose:
            print(f"{key}: {time.time() - t0:.0f} s, edge-midpoint interpolation errors: "
                  f"median {np.nanmedian(np.r_[emid.ravel(), xmid.ravel()]):.2%}, "
                  f"max {np.nanmax(np.r_[emid.ravel(), xmid.ravel()]):.2%}", flush=True)

    write_table(rows, Path(path))
    if verbose:
        print(f"wrote {path} ({len(rows)} entries) in {time.time() - t0:.0f} s")


def write_table(rows: dict, path: Path = TABLE_FILE) -> None:
    """Write the table module: ``rows[(level, sources, scheme)] = (nodes, emid, xmid)``,
    keyed per level by the current :func:`table_key`."""
    def fmt(v):
        return "nan" if not math.isfinite(v) else repr(float(v))

    def block(a):
        return ["        (" + ", ".join(fmt(v) for v in row) + ")," for row in a]

    lines = ['"""GENERATED by ``python -m granhydro.couette.stability.table`` -- do not edit.',
             "", "Per (level, sources, scheme): finest stable dy/lambda of",
             "granhydro.couette.stability.finest_stable_grid at the nodes of",
             "table.E_GRID x table.INV_ST_GRID (phi = 0.01, g0 = 1), and the relative",
             "interpolation errors at the midpoints of the edges along e and along 1/St.",
             '"""', "", "from math import nan", "",
             "#: per level: table.table_key of the kernels and analysis the entries came from",
             "KEYS = {" + ", ".join(f"{lev!r}: {table_key(lev)!r}"
                                    for lev in sorted({k[0] for k in rows})) + "}",
             "TABLE = {"]
    for key, (nodes, emid, xmid) in rows.items():
        lines.append(f"    {key!r}: (")
        for arr in (nodes, emid, xmid):
            lines.append("      (")
            lines += block(arr)
            lines.append("      ),")
        lines.append("    ),")
    lines.append("}")
    Path(path).write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Regenerate the finest-stable-grid table.")
    ap.add_argument("--out", default=str(TABLE_FILE))
    ap.add_argument("--check", action="store_true",
                    help="only say whether the shipped table is current")
    a = ap.parse_args(argv)
    if a.check:
        ok = is_current()
        miss = missing_entries()
        print("table is current" if ok else "table is stale or missing: regenerate with "
              "python -m granhydro.couette.stability.table")
        if miss:
            print(f"no current entry (check_grid bisects): {miss}")
        return 0 if ok and not miss else 1
    generate(Path(a.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
