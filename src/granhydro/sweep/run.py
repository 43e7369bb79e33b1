"""Running a sweep on Dask distributed, its journal, its result table, its map.

- :func:`run_sweep`: every point not yet done is submitted to a Dask cluster (an in-process
  ``LocalCluster`` on all cores by default, or a scheduler address); each finished point is
  appended to the journal ``<folder>/points.jsonl`` (flushed and fsynced) as it arrives, so a
  killed sweep loses no finished point and a new call skips them.  The table is written
  from the journal after every point (HDF5 readable by ``xarray.open_dataset(path,
  engine="h5netcdf")``) and as CSV.
- :func:`load_table`, :func:`plot_sweep`: read the table back; maps of the summary over one
  or two swept keys.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from .. import __version__
from ..results import RunInterrupted, _acquire, _open_read, _release, json_safe, stop_on_signals
from .points import COLUMN_INFO, COLUMNS, TEXT_COLUMNS, run_point
from .spec import SweepSpec, _plain

#: seconds between progress log lines when stderr is not a terminal
LOG_EVERY = 5.0


@dataclass
class SweepResult:
    """What :func:`run_sweep` did."""

    table: Path
    csv: Path
    rows: list[dict]        # every point's row, in point order
    computed: int           # points run by this call (the others were in the journal)
    failed: int
    wall_time: float


def _restore(rec: dict) -> dict:
    """A journal record with the numbers strict JSON cannot hold back: "inf" -> inf in the
    parameters and the summary, null -> nan in the summary."""
    def num(v):
        return math.inf if v == "inf" else -math.inf if v == "-inf" else v

    out = {k: (math.nan if v is None else num(v)) if k in COLUMN_INFO else v
           for k, v in rec.items()}
    out["params"] = {k: num(v) for k, v in rec.get("params", {}).items()}
    return out


def _read_journal(path: Path) -> dict[str, dict]:
    done: dict[str, dict] = {}
    if not path.exists():
        return done
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            rec = json.loads(line)
        except ValueError:
            continue   # a line cut by a kill: that point runs again
        if isinstance(rec, dict) and "key" in rec:
            done[rec["key"]] = _restore(rec)
    return done


def _append_journal(path: Path, rec: dict) -> None:
    cut = path.exists() and path.stat().st_size > 0 and not path.read_bytes().endswith(b"\n")
    with open(path, "a", encoding="utf-8") as fh:
        # a line cut by a kill stays a line of its own (and is ignored on reading)
        fh.write(("\n" if cut else "") + json.dumps(json_safe(rec), allow_nan=False) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def _client(scheduler: str | None, workers: int | None, processes: bool):
    # shared with the DSMC replicas (the same import check and connection)
    from ..cluster import dask_client, dask_distributed

    if scheduler:
        return dask_client(scheduler, "granhydro sweep")[0], None
    distributed = dask_distributed("granhydro sweep")
    Client, LocalCluster = distributed.Client, distributed.LocalCluster
    n = workers or os.cpu_count() or 1
    import logging

    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes,
                           dashboard_address=None, silence_logs=logging.CRITICAL)
    return Client(cluster), cluster


class _Progress:
    """A tqdm bar on a terminal, a log line every LOG_EVERY s otherwise, or nothing."""

    def __init__(self, mode, total: int, done: int):
        self.mode, self.total, self.n, self.failed = mode, total, done, 0
        self.t0 = self.last = time.time()
        self.bar = None
        if mode == "bar" or mode is True:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, initial=done, unit="point", desc="granhydro sweep")

    def update(self, row: dict) -> None:
        self.n += 1
        self.failed += row.get("status") != "ok"
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed)
        elif self.mode == "log" and (time.time() - self.last >= LOG_EVERY or self.n == self.total):
            self.last = time.time()
            print(f"granhydro sweep: {self.n}/{self.total} points, {self.failed} failed, wall "
                  f"{self.last - self.t0:.1f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_sweep(spec: SweepSpec, *, scheduler: str | None = None, workers: int | None = None,
              client=None, processes: bool = True, progress=False,
              retry_failed: bool = False) -> SweepResult:
    """Run every point of ``spec`` not yet in its journal; write the table; return the rows.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default ``spec.scheduler``,
        else an in-process ``LocalCluster`` with ``workers`` (default all cores) single-thread
        workers (separate processes unless ``processes=False``).
    client : dask.distributed.Client, optional
        Use this client (and leave it open), e.g. a test's ``LocalCluster``; or the string
        ``"sequential"``: run the points one by one in this process.
    progress : bool or {"bar", "log"}
    retry_failed : bool
        Run again the points whose journal entry is an error.
    """
    t0 = time.time()
    folder = spec.folder
    folder.mkdir(parents=True, exist_ok=True)
    lock = _acquire(spec.table)    # one sweep per table
    try:
        done = _read_journal(spec.journal)
        pts = spec.points()
        todo = [p for p in pts if p["key"] not in done
                or (retry_failed and done[p["key"]].get("status") != "ok")]
        bar = _Progress(progress, len(pts), len(pts) - len(todo))
        computed = 0

        def record(p: dict, row: dict) -> None:
            nonlocal computed
            rec = {"key": p["key"], "index": p["index"], "params": p["params"], **row}
            _append_journal(spec.journal, rec)
            done[p["key"]] = _restore(json.loads(json.dumps(json_safe(rec))))
            computed += 1
            bar.update(row)
            write_table(spec, done)

        args = {p["key"]: (spec.kind, spec.base, p["params"],
                           str(folder / f"p{p['index']:04d}.h5") if spec.kind == "couette"
                           else None, str(spec.base_case) if spec.base_case else None)
                for p in todo}
        try:
            if todo and client == "sequential":
                try:
                    for p in todo:
                        record(p, run_point(*args[p["key"]]))
                except RunInterrupted as exc:
                    raise exc.update(t=None, path=spec.table, how="runs the points not yet done",
                                     command=f"granhydro sweep {spec.source or ''}".strip()) \
                        from None
            elif todo:
                _distributed(spec, todo, args, record, client, scheduler, workers, processes)
        finally:
            bar.close()
            write_table(spec, done)
        rows = [done[p["key"]] for p in pts]
        return SweepResult(table=spec.table, csv=spec.csv, rows=rows, computed=computed,
                           failed=sum(r.get("status") != "ok" for r in rows),
                           wall_time=time.time() - t0)
    finally:
        _release(lock)


def _distributed(spec, todo, args, record, client, scheduler, workers, processes) -> None:
    from dask.distributed import as_completed

    own = None
    if client is None:
        client, own = _client(scheduler or spec.scheduler, workers or spec.workers, processes)
    futures = {}
    try:
        # a signal stops the sweep at once: finished points are in the journal already
        with stop_on_signals(deferred=False):
            for p in todo:
                fut = client.submit(run_point, *args[p["key"]], pure=False,
                                    key=f"granhydro-point-{p['index']}-{os.getpid()}-{time.time_ns()}")
                futures[fut] = p
            for fut in as_completed(list(futures)):
                p = futures.pop(fut)
                try:
                    row = fut.result()
                except Exception as exc:  # noqa: BLE001 - a worker died: the point failed
                    row = {"status": "failed", "error_kind": type(exc).__name__,
                           "error": f"the worker running this point died: {exc}",
                           "run_file": args[p["key"]][3] or "", "wall_time": math.nan}
                record(p, row)
    except RunInterrupted as exc:
        for fut in futures:
            fut.cancel()
        raise exc.update(path=spec.table, command=f"granhydro sweep {spec.source or ''}".strip(),
                         how="runs the points not yet done") from None
    finally:
        if own is not None:
            client.close()
            own.close()


# ---------------------------------------------------------------------------------------
# the table

def _columns(spec: SweepSpec) -> tuple[str, ...]:
    return COLUMNS[spec.kind]


def _var(key: str) -> str:
    """netCDF variable name of a swept key (``geometry.H_lambda`` -> ``H_lambda``)."""
    return key.split(".")[-1]


def write_table(spec: SweepSpec, done: dict[str, dict]) -> None:
    """Write the table (HDF5/netCDF and CSV) of the points in ``done`` (in point order);
    points not done yet have status "pending".  Written to a temporary file and renamed."""
    pts = spec.points()
    cols = _columns(spec)
    rows = []
    for p in pts:
        r = done.get(p["key"])
        rows.append(r if r is not None else {"status": "pending", "params": p["params"]})
    n = len(pts)
    tmp = spec.table.with_name(spec.table.name + ".tmp")
    with h5py.File(tmp, "w") as f:
        f.attrs["granhydro_version"] = __version__
        f.attrs["granhydro_sweep"] = spec.kind
        f.attrs["axes"] = json.dumps([[k, [_plain(v) for v in vals]] for k, vals in
                                      spec.axes.items()])
        f.attrs["base"] = json.dumps(json_safe(spec.base))
        f.attrs["sweep_file"] = str(spec.source) if spec.source else ""
        f.attrs["Conventions"] = "granhydro sweep table: one row per point (dimension point)"
        idx = f.create_dataset("point", data=np.arange(n))
        idx.make_scale("point")
        idx.attrs["long_name"] = "point index (product of the swept values, in file order)"
        idx.attrs["units"] = "1"

        def put(name, data, units, long_name, dtype=None):
            ds = f.create_dataset(name, data=np.asarray(data, dtype=dtype))
            ds.dims[0].attach_scale(idx)
            ds.attrs["units"] = units
            ds.attrs["long_name"] = long_name

        for key in spec.axes:
            vals = [p["params"][key] for p in pts]
            if all(isinstance(v, (int, float)) for v in vals):
                put(_var(key), np.array(vals, dtype=float), "1", f"swept {key}")
            else:
                put(_var(key), [str(v) for v in vals], "", f"swept {key}",
                    dtype=h5py.string_dtype())
        for c in cols + ("wall_time",):
            units, ln = COLUMN_INFO[c]
            put(c, [_float(r.get(c)) for r in rows], units, ln)
        str_t = h5py.string_dtype()
        for c in TEXT_COLUMNS[spec.kind]:
            units, ln = COLUMN_INFO[c]
            put(c, [str(r.get(c, "")) for r in rows], units, ln, dtype=str_t)
        put("status", [str(r.get("status", "")) for r in rows], "",
            "ok | failed | pending | interrupted | unsteady", dtype=str_t)
        put("error_kind", [str(r.get("error_kind", "")) for r in rows], "",
            "exception class of a failed point", dtype=str_t)
        put("error", [str(r.get("error", "")) for r in rows], "", "error of a failed point",
            dtype=str_t)
        put("run_file", [str(r.get("run_file", "")) for r in rows], "",
            "run file of the point", dtype=str_t)
    os.replace(tmp, spec.table)
    tmpc = spec.csv.with_name(spec.csv.name + ".tmp")
    with open(tmpc, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        text = TEXT_COLUMNS[spec.kind]
        w.writerow(["point", *(_var(k) for k in spec.axes), *cols, "wall_time", *text,
                    "status", "error_kind", "error", "run_file"])
        for p, r in zip(pts, rows):
            w.writerow([p["index"], *(_plain(p["params"][k]) for k in spec.axes),
                        *(_float(r.get(c)) for c in cols), _float(r.get("wall_time")),
                        *(r.get(c, "") for c in text),
                        r.get("status", ""), r.get("error_kind", ""), r.get("error", ""),
                        r.get("run_file", "")])
    os.replace(tmpc, spec.csv)


def _float(v) -> float:
    if v is None:
        return math.nan
    if isinstance(v, str):
        return math.inf if v == "inf" else -math.inf if v == "-inf" else math.nan
    return float(v)


def is_sweep_table(path: str | Path) -> bool:
    try:
        if not h5py.is_hdf5(path):
            return False
        with _open_read(path) as f:
            return "granhydro_sweep" in f.attrs
    except OSError:
        return False


def load_table(path: str | Path) -> dict:
    """The table as ``{"kind", "axes": [(key, values)], "columns": {name: array}}``."""
    with _open_read(path) as f:
        kind = f.attrs["granhydro_sweep"]
        kind = kind.decode() if isinstance(kind, bytes) else str(kind)
        axes = [(k, [math.inf if v == "inf" else v for v in vals])
                for k, vals in json.loads(f.attrs["axes"])]
        cols = {}
        for name, ds in f.items():
            v = ds[()]
            if v.dtype.kind in "OS":
                v = np.array([x.decode() if isinstance(x, bytes) else str(x) for x in v])
            cols[name] = v
    return {"kind": kind, "axes": axes, "columns": cols}


def plot_sweep(path: str | Path, png: str | Path) -> None:
    """Map of the summary over the swept keys: lines for one key, colour maps for two (failed
    points marked x); the first two keys of a larger sweep, at the first value of the rest."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tab = load_table(path)
    kind, axes, cols = tab["kind"], tab["axes"], tab["columns"]
    keep = [i for i, (_, v) in enumerate(axes) if len(v) > 1] or [0]
    full = tuple(len(v) for _, v in axes)
    axes = [axes[i] for i in keep]   # single-valued keys are not map axes
    cols = {k: (v.reshape(full).transpose(keep + [i for i in range(len(full)) if i not in keep])
                .reshape(-1) if v.size == int(np.prod(full)) else v) for k, v in cols.items()}
    shape = tuple(len(v) for _, v in axes) + tuple(full[i] for i in range(len(full))
                                                   if i not in keep)
    axes = axes + [tab["axes"][i] for i in range(len(full)) if i not in keep]
    quantities = {"couette": ("T_star", "mu_star", "N1", "slip_upper"),
                  "shear": ("T_star", "mu_star", "N1", "N2"),
                  "critical": ("St_c", "T_star_phi2", "N1", "N2")}[kind]
    ok = (cols["status"] == "ok").reshape(shape)
    sel = tuple([slice(None)] * min(2, len(shape)) + [0] * max(0, len(shape) - 2))
    fig, axs = plt.subplots(1, len(quantities), figsize=(4.2 * len(quantities), 3.6))
    for ax, q in zip(np.atleast_1d(axs), quantities):
        val = np.where(ok, cols[q].reshape(shape), np.nan)[sel]
        good = ok[sel]
        if len(shape) == 1 or val.ndim == 1:
            k, xs = axes[0]
            x = np.arange(len(xs))
            ax.plot(x, val, "o-")
            ax.plot(x[~good], np.zeros((~good).sum()), "rx", label="failed")
            ax.set_xticks(x, [f"{v:g}" if isinstance(v, (int, float)) else str(v) for v in xs])
            ax.set_xlabel(k)
        else:
            (k0, v0), (k1, v1) = axes[0], axes[1]
            im = ax.imshow(val.T, origin="lower", aspect="auto", cmap="viridis")
            fig.colorbar(im, ax=ax)
            bad = np.argwhere(~good)
            if bad.size:
                ax.plot(bad[:, 0], bad[:, 1], "rx", ms=10, mew=2)
            ax.set_xticks(range(len(v0)), [f"{v:g}" if isinstance(v, (int, float)) else str(v)
                                           for v in v0])
            ax.set_yticks(range(len(v1)), [f"{v:g}" if isinstance(v, (int, float)) else str(v)
                                           for v in v1])
            ax.set_xlabel(k0)
            ax.set_ylabel(k1)
        ax.set_title(q)
    fig.suptitle(f"granhydro sweep ({kind}): {Path(path).name}; x = failed point")
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
