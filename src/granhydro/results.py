"""Run files: crash-safe HDF5 writing, reading, resuming; locks, safe replacement, signals.

py-pde's FileStorage leaves an unreadable file when a run is killed; :class:`RunWriter`
appends each stored time to resizable h5py datasets and flushes after every write, so
whatever was written before an exception or a kill stays readable.  Around it:

- **one writer per file**: a lock file ``RUN.h5.lock`` (``fcntl.flock``, holding the
  writer's pid, host and start) refuses a second writer with a message naming the first;
  the kernel drops the lock when the writer dies, so :func:`writer_status` tells a live
  writer from a killed one;
- **no result is lost or replaced by accident**: a target that is not a granhydro run file
  is never written; an existing run is replaced only when asked (``overwrite``); a new run
  is written to ``RUN.h5.part`` and renamed into place once valid (its first stored state
  when nothing was at ``RUN.h5``; only when it *finishes* when it replaces an earlier run,
  which otherwise stays untouched);
- **signals**: :func:`stop_on_signals` turns SIGINT/SIGTERM into a stop at the next stored
  state (:func:`check_stop`), after which the file is marked ``interrupted`` and the
  command exits 130/143 (:class:`RunInterrupted`).

Layout (docs/results.md), readable by ``xarray.open_dataset(path, engine="h5netcdf")``::

    /            attrs: granhydro_version, parameters (JSON), fields (JSON), started,
                        wall_time, stop_reason, status, and the model's scalar parameters
                        flat (model_e, model_St, ..., run_t_end, solver)
    /t           stored times (n,), dimension scale "t"
    /y           cell centres (N,), dimension scale "y"
    /residual    steady residual at each stored time (t)
    /<f>         primitive field f at each stored time (t, y), reduced units
    /fields/<f>  the same datasets (hard links; the layout of granhydro <= 0.1 files)
    /solver/checkpoint   the solver's state at the last two stored times (2, nf, N)
    /coords/<c>  optional coordinates of a multi-dimensional scene (e.g. x, y of a 2-D grid),
                 dimension scales; its fields are then (t, *shape) on those scales (the
                 ``y`` dataset then holds the first coordinate)

Every dataset carries ``units`` and ``long_name``
(:data:`granhydro.levels.fields.FIELD_INFO`).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import signal
import socket
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .errors import GranhydroError

#: run status values stored in the ``status`` attribute
STATUSES = ("running", "finished", "failed", "interrupted", "unsteady")


class RunFileError(GranhydroError):
    """A run file cannot be written or read as asked (target taken, foreign, locked, ...)."""


class RunLockedError(RunFileError):
    """Another live process is writing the run file."""


class RunInterrupted(GranhydroError):
    """A run stopped on SIGINT/SIGTERM; ``exit_code`` is 128 + the signal number.

    Attributes ``t`` (the last stored time), ``path`` (the file holding the run up to then,
    or None when nothing was stored) and ``how`` (what ``--resume`` will do) make the
    one-line message of the command.
    """

    def __init__(self, signum: int, t: float | None = None, path: Path | None = None,
                 how: str = "continues it", command: str | None = None):
        self.signum = int(signum)
        self.t = t
        self.path = path
        self.how = how
        self.command = command   # the command that continues it (default: run --resume)
        super().__init__(self._message())

    @property
    def signame(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    def _message(self) -> str:
        at = "" if self.t is None else f" at t = {self.t:.6g}"
        if self.path is None:
            return f"interrupted by {self.signame}{at}; nothing was stored, run it again"
        cmd = self.command or f"granhydro run --resume {self.path}"
        return (f"interrupted by {self.signame}{at}; {self.path} holds the run up to then: "
                f"`{cmd}` {self.how}")

    def update(self, **kw) -> "RunInterrupted":
        for k, v in kw.items():
            setattr(self, k, v)
        self.args = (self._message(),)
        return self


# ---------------------------------------------------------------------------------------
# what is at a path

def _target(path: Path) -> Path:
    """The run file a path stands for (``RUN.h5.part`` is the unfinished ``RUN.h5``)."""
    return path.with_name(path.name[:-5]) if path.name.endswith(".part") else path


def part_path(path: str | Path) -> Path:
    """Where a new run of ``path`` is written until it is valid."""
    t = _target(Path(path))
    return t.with_name(t.name + ".part")


def lock_path(path: str | Path) -> Path:
    t = _target(Path(path))
    return t.with_name(t.name + ".lock")


def _open_read(path) -> h5py.File:
    """Open for reading without taking HDF5's file lock (a running or killed writer must not
    block a reader); a file this process already has open (e.g. through xarray) is reopened
    with that open's settings."""
    try:
        return h5py.File(path, "r", locking=False)
    except OSError:
        return h5py.File(path, "r")


def run_file_kind(path: str | Path) -> str:
    """``"missing"``, ``"directory"``, ``"run"`` (a granhydro run file) or ``"foreign"``."""
    path = Path(path)
    if not path.exists():
        return "missing"
    if path.is_dir():
        return "directory"
    try:
        if not h5py.is_hdf5(path):
            return "foreign"
        with _open_read(path) as f:
            a = f.attrs
            ok = "granhydro_version" in a and "fields" in a and "t" in f
    except (OSError, ValueError):
        return "foreign"
    return "run" if ok else "foreign"


def read_attrs(path: str | Path) -> dict:
    """Root attributes of a run file (strings decoded), without reading the fields."""
    with _open_read(path) as f:
        return {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}


# ---------------------------------------------------------------------------------------
# one writer per file

@dataclass
class _Lock:
    path: Path
    fd: int
    count: int = 1
    overwrite: bool = True


_HELD: dict[str, _Lock] = {}   # resolved target -> lock this process holds
_HELD_GUARD = threading.Lock()


def _key(target: Path) -> str:
    return str(target.resolve())


def _writable_parent(target: Path) -> None:
    parent = target.parent
    for p in (parent, *parent.parents):
        if p.exists():
            if not p.is_dir():
                raise RunFileError(f"cannot write {target}: {p} is a file, not a folder")
            break
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunFileError(f"cannot write {target}: {exc.strerror or exc}") from None


def _acquire(target: Path, overwrite: bool | None = None) -> _Lock:
    """Take (or re-enter) the exclusive lock of ``target``; refuse a live other writer."""
    target = _target(target)
    key = _key(target)
    with _HELD_GUARD:
        held = _HELD.get(key)
        if held is not None:
            held.count += 1
            return held
        _writable_parent(target)
        lp = lock_path(target)
        while True:
            try:
                fd = os.open(lp, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise RunFileError(f"cannot write {target}: {exc.strerror or exc}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                info = _read_lock(fd)
                os.close(fd)
                who = (f"process {info.get('pid')} on {info.get('host')} (started "
                       f"{info.get('started')})" if info else "another process")
                raise RunLockedError(
                    f"{target} is being written by {who}; wait for it to finish, stop it "
                    f"(kill -INT {info.get('pid', '<pid>')}), or choose another --out") from None
            try:  # the file we locked must still be the lock file (not unlinked meanwhile)
                same = os.fstat(fd).st_ino == os.stat(lp).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
                                 "argv": sys.argv}).encode())
        os.fsync(fd)
        lk = _Lock(lp, fd, overwrite=True if overwrite is None else overwrite)
        _HELD[key] = lk
        return lk


def _release(lk: _Lock) -> None:
    with _HELD_GUARD:
        lk.count -= 1
        if lk.count > 0:
            return
        for k, v in list(_HELD.items()):
            if v is lk:
                del _HELD[k]
        with contextlib.suppress(FileNotFoundError):
            os.unlink(lk.path)
        os.close(lk.fd)


def _read_lock(fd_or_path) -> dict:
    try:
        if isinstance(fd_or_path, int):
            os.lseek(fd_or_path, 0, 0)
            raw = os.read(fd_or_path, 65536)
        else:
            raw = Path(fd_or_path).read_bytes()
        return json.loads(raw.decode() or "{}")
    except (OSError, ValueError):
        return {}


def writer_status(path: str | Path) -> dict | None:
    """Who writes ``path``: None when no writer left a lock, else its lock info with
    ``alive`` (the lock is held: the writer runs) or not (it died without closing: kill -9)."""
    lp = lock_path(path)
    if _key(_target(Path(path))) in _HELD:
        return {"pid": os.getpid(), "alive": True}
    try:
        fd = os.open(lp, os.O_RDONLY)
    except FileNotFoundError:
        return None
    except OSError:
        return None
    try:
        info = _read_lock(fd)
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            alive = False
            fcntl.flock(fd, fcntl.LOCK_UN)
        except BlockingIOError:
            alive = True
    finally:
        os.close(fd)
    return dict(info, alive=alive)


def describe_writer(path: str | Path, status: str) -> str:
    """``status`` with what is known about its writer (for ``inspect``)."""
    if status != "running":
        return status
    w = writer_status(path)
    if w is not None and w["alive"]:
        return f"running (written by process {w.get('pid')} on {w.get('host', '?')})"
    return "running, but its writer is not running (killed?): resume it with --resume"


def check_target(path: str | Path, *, overwrite: bool = False) -> str:
    """Refuse a target that must not be written; return its kind (``missing`` / ``run``)."""
    target = _target(Path(path))
    kind = run_file_kind(target)
    if kind == "directory":
        raise RunFileError(f"{target} is a folder; --out needs a file name (e.g. {target}/run.h5)")
    if kind == "foreign":
        raise RunFileError(f"{target} exists and is not a granhydro run file: it is not "
                           "overwritten; choose another --out")
    if kind == "run" and not overwrite:
        st = read_attrs(target).get("status", "unknown")
        raise RunFileError(f"{target} already holds a run (status {st}): pass --overwrite to "
                           f"replace it, or --resume {target} to continue it")
    return kind


@contextlib.contextmanager
def claim(path: str | Path, *, overwrite: bool = False, resume: bool = False):
    """Hold the lock of run file ``path`` for a whole run, after checking the target.

    Writers created inside (:class:`RunWriter`) re-enter the lock and take ``overwrite``
    from the claim.  ``resume`` claims an existing run file for appending.
    """
    path = Path(path)
    lk = _acquire(path, overwrite=overwrite)
    try:
        if resume:
            if run_file_kind(path) != "run":
                raise RunFileError(f"{path} is not a granhydro run file; nothing to resume")
        else:
            check_target(path, overwrite=overwrite)
        yield lk
    finally:
        _release(lk)


# ---------------------------------------------------------------------------------------
# writing

CHECKPOINT = "solver/checkpoint"


def _describe(ds, units: str, long_name: str) -> None:
    ds.attrs["units"] = units
    ds.attrs["long_name"] = long_name


def flat_parameters(parameters: dict) -> dict:
    """The scalar parameters of a run as flat attributes (``model_e``, ``run_t_end``,
    ``solver``, ...): numbers and strings only, so that netCDF tools show them."""
    out: dict = {}
    for sec in ("model", "run"):
        for k, v in (parameters.get(sec) or {}).items():
            if isinstance(v, bool):
                v = int(v)
            if isinstance(v, (int, float, str)) and not isinstance(v, bool):
                out[f"{sec}_{k}"] = v
    if isinstance(parameters.get("solver"), str):
        out["solver"] = parameters["solver"]
    return out

class RunWriter:
    """Append-only, flushed HDF5 writer of a run (see module docstring).

    Parameters
    ----------
    path : path
        The run file.  A new run is written to ``path + ".part"`` and renamed to ``path``
        once valid; with ``resume`` the file is appended in place.
    overwrite : bool, optional
        Replace an existing run at ``path``; default: the enclosing :func:`claim`'s setting,
        or True for library calls outside one.  A file that is not a run is never replaced.
    """

    def __init__(self, path: str | Path, parameters: dict, fields: tuple[str, ...], y: np.ndarray,
                 *, resume: bool = False, t0: float | None = None, overwrite: bool | None = None,
                 shape: tuple[int, ...] | None = None, coords: dict | None = None):
        """``shape``: shape of one stored field (default ``(len(y),)``); ``coords``: extra
        coordinate arrays stored under /coords (e.g. ``{"x": x, "y": y}`` of a 2-D grid)."""
        self.target = _target(Path(path))
        self._shape = (len(y),) if shape is None else tuple(int(k) for k in shape)
        self._coords = dict(coords or {})
        self.fields = tuple(fields)
        self._t0 = time.time() if t0 is None else t0  # wall-clock start of the run
        self._lock = _acquire(self.target, overwrite)
        try:
            if resume:
                self.path = Path(path)
                if run_file_kind(self.path) != "run":
                    raise RunFileError(f"{self.path} is not a granhydro run file; nothing to "
                                       "resume")
                self._replaces = self.path != self.target and self.target.exists()
                self.f = h5py.File(self.path, "a")
                self._elapsed = float(self.f.attrs.get("wall_time", 0.0))
            else:
                ow = self._lock.overwrite if overwrite is None else overwrite
                self._replaces = check_target(self.target, overwrite=ow) == "run"
                self.path = part_path(self.target)
                with contextlib.suppress(FileNotFoundError):
                    self.path.unlink()   # left by a writer that died (we hold the lock)
                try:
                    self.f = h5py.File(self.path, "w")
                except OSError as exc:
                    raise RunFileError(f"cannot write {self.target}: {exc}") from None
                self._elapsed = 0.0
                self._create(parameters, y)
            self.f.attrs["status"] = "running"
            self.f.flush()
        except BaseException:
            _release(self._lock)
            raise

    def _create(self, parameters: dict, y: np.ndarray) -> None:
        from .levels.fields import FIELD_INFO

        a = self.f.attrs
        a["granhydro_version"] = __version__
        a["parameters"] = json.dumps(json_safe(parameters))
        a["fields"] = json.dumps(self.fields)
        a["started"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        a["status"] = "running"
        a["stop_reason"] = "running"
        for k, v in flat_parameters(parameters).items():
            a[k] = v
        f = self.f
        td = f.create_dataset("t", shape=(0,), maxshape=(None,), dtype=float, chunks=(256,))
        td.make_scale("t")
        _describe(td, "1/gamma_dot", "strain gamma_dot t (stored time)")
        scales = []
        if self._coords:   # a scene with its own coordinates: they are the field axes
            # netCDF needs dimensions at the root: the scales live there, /coords links them
            cg = f.create_group("coords")
            for name, arr in self._coords.items():
                cd = f.create_dataset(name, data=np.asarray(arr, dtype=float))
                cd.make_scale(name)
                _describe(cd, "scene units", f"coordinate {name}")
                cg[name] = cd
                scales.append(cd)
            if "y" not in f:   # the first coordinate, as the 1-D layout's y
                yd = f.create_dataset("y", data=np.asarray(y, dtype=float))
                if scales[0].shape == yd.shape:
                    yd.dims[0].attach_scale(scales[0])
                else:
                    yd.make_scale("y")
                _describe(yd, "scene units", "first coordinate of the fields")
        else:
            yd = f.create_dataset("y", data=np.asarray(y, dtype=float))
            yd.make_scale("y")
            _describe(yd, "sigma", "cell centre y (walls at -H/2, +H/2)")
            scales = [yd]
        rd = f.create_dataset("residual", shape=(0,), maxshape=(None,), dtype=float,
                              chunks=(256,))
        rd.dims[0].attach_scale(td)
        _describe(rd, "gamma_dot (scaled rate)", "steady residual: max scaled |dU/dt|")
        g = f.create_group("fields")
        shp = self._shape
        for name in self.fields:
            ds = f.create_dataset(name, shape=(0, *shp), maxshape=(None, *shp), dtype=float,
                                  chunks=(1, *shp))
            ds.dims[0].attach_scale(td)
            for ax, sc in enumerate(scales[:len(shp)]):
                if sc.shape[0] == shp[ax]:
                    ds.dims[ax + 1].attach_scale(sc)
            info = FIELD_INFO.get(name)
            _describe(ds, info.units if info else "", info.moment if info else name)
            g[name] = ds   # hard link: the same data under /fields (older readers)

    def _move_into_place(self) -> None:
        if self.path != self.target:
            os.replace(self.path, self.target)
            self.path = self.target

    def append(self, t: float, U: np.ndarray, residual: float,
               state: np.ndarray | None = None) -> None:
        """Store primitive fields ``U`` (nf, N) at time ``t``; flushed at once.

        ``state`` (the solver's own variables at ``t``, e.g. the conserved fields) is kept
        in ``/checkpoint`` so that a resumed run restarts from exactly the state the solver
        had (no round trip through the primitive fields).  Its two slots are written in
        turn: raw data reaches the disk before the flush that makes it current, so the
        slot of the last flushed time is never the one being overwritten (kill -9 safe).
        """
        k = self.f["t"].shape[0]
        if state is not None:
            state = np.asarray(state, dtype=float)
            ck = self.f.get(CHECKPOINT)
            if ck is None or ck.shape != (2, *state.shape):
                if ck is not None:
                    del self.f[CHECKPOINT]
                ck = self.f.create_dataset(CHECKPOINT, shape=(2, *state.shape), dtype=float)
                ck.attrs["t"] = np.array([math.nan, math.nan])
                _describe(ck, "reduced units", "solver state (conserved fields) at the last "
                          "two stored times, slot = index of the time mod 2")
            slot = k % 2
            ck[slot] = state
            ts = np.array(ck.attrs["t"], dtype=float)
            ts[slot] = t
            ck.attrs["t"] = ts
        for ds in (self.f["t"], self.f["residual"]):
            ds.resize((k + 1,))
        self.f["t"][k] = t
        self.f["residual"][k] = residual
        for i, name in enumerate(self.fields):
            ds = self.f[name] if name in self.f else self.f["fields"][name]
            ds.resize((k + 1, *ds.shape[1:]))
            ds[k] = U[i]
        self.f.attrs["wall_time"] = self._elapsed + time.time() - self._t0
        self.f.flush()
        if not self._replaces:   # valid now: nothing else is at the target, so move in
            self._move_into_place()

    def write_array(self, name: str, data) -> None:
        """Store (or replace, on resume) a dataset ``name``; flushed at once.  A profile
        (length N) is attached to the ``y`` scale."""
        if name in self.f:
            del self.f[name]
        ds = self.f.create_dataset(name, data=np.asarray(data))
        if ds.ndim == 1 and ds.shape[0] == self.f["y"].shape[0]:
            ds.dims[0].attach_scale(self.f["y"])
        self.f.flush()

    def set_attr(self, key: str, value) -> None:
        self.f.attrs[key] = (value if isinstance(value, (str, int, float))
                             else json.dumps(json_safe(value)))
        if key == "parameters" and isinstance(value, dict):
            for k, v in flat_parameters(value).items():
                self.f.attrs[k] = v
        self.f.flush()

    def close(self, stop_reason: str, status: str = "finished") -> Path | None:
        """Mark the run, close it and move it into place (see module docstring).

        Returns the path that holds the run now (``RUN.h5``, or ``RUN.h5.part`` when an
        unfinished replacement leaves the earlier run untouched), or None when nothing was
        stored (the partial file is removed).
        """
        if not self.f.id.valid:
            return self.path
        try:
            self.f.attrs["stop_reason"] = stop_reason
            self.f.attrs["status"] = status
            self.f.attrs["wall_time"] = self._elapsed + time.time() - self._t0
            empty = self.f["t"].shape[0] == 0
            self.f.flush()
            self.f.close()
            if empty and self.path != self.target:
                self.path.unlink()
                return None
            if status == "finished" or not self._replaces:
                self._move_into_place()
            return self.path
        finally:
            _release(self._lock)


# ---------------------------------------------------------------------------------------
# signals

_STOP: dict = {"signum": None}


@contextlib.contextmanager
def stop_on_signals(*, deferred: bool = True):
    """SIGINT / SIGTERM stop a run at its next stored state instead of killing it.

    With ``deferred`` the first signal only sets a flag that :func:`check_stop` turns into
    :class:`RunInterrupted` at the next safe point (a stored state); a second signal (or
    the first, without ``deferred``: runs that store nothing on the way) raises it at once.
    Outside the main thread (a sweep's worker) signals are left alone.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        if not deferred or _STOP["signum"] is not None:
            raise RunInterrupted(signum)
        _STOP["signum"] = signum
        print(f"granhydro: {signal.Signals(signum).name} received, stopping at the next stored "
              "state (send it again to stop at once)", file=sys.stderr, flush=True)

    sigs = (signal.SIGINT, signal.SIGTERM)
    old = {s: signal.signal(s, handler) for s in sigs}
    try:
        yield
    finally:
        for s in sigs:
            signal.signal(s, old[s])
        _STOP["signum"] = None


def stop_requested() -> int | None:
    """The signal number of a pending stop request, or None."""
    return _STOP["signum"]


def check_stop(t: float | None = None) -> None:
    """Raise :class:`RunInterrupted` if a stop was requested (call at safe points)."""
    if _STOP["signum"] is not None:
        raise RunInterrupted(_STOP["signum"], t)


# ---------------------------------------------------------------------------------------
# reading

def json_safe(obj):
    """``obj`` with numpy types made plain and non-finite floats made strict-JSON safe:
    NaN -> None (``null``), +-inf -> the strings ``"inf"`` / ``"-inf"``."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        if math.isnan(v):
            return None
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return v
    if isinstance(obj, Path):
        return str(obj)
    return obj


@dataclass
class RunResult:
    """A stored run, as read back by :func:`load_run`."""

    path: Path
    parameters: dict
    fields: tuple[str, ...]
    y: np.ndarray
    t: np.ndarray
    residual: np.ndarray
    data: dict[str, np.ndarray]   # name -> (n, N) or (n, *shape)
    attrs: dict
    checkpoint: np.ndarray | None = None   # solver state at t[-1], if stored
    coords: dict[str, np.ndarray] | None = None   # extra coordinates (/coords), if stored

    def last(self) -> dict[str, np.ndarray]:
        return {k: v[-1] for k, v in self.data.items()}

    def last_state(self, fields) -> np.ndarray:
        """The last stored values of ``fields``, stacked in that order: ``(nf, *shape)``."""
        return np.array([self.data[k][-1] for k in fields], dtype=float)

    @property
    def status(self) -> str:
        return str(self.attrs.get("status", "unknown"))


def load_run(path: str | Path, *, allow_empty: bool = False) -> RunResult:
    """Read a run file written by :class:`RunWriter` (also one that was interrupted)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no such run file: {path}")
    kind = run_file_kind(path)
    if kind == "directory":
        raise RunFileError(f"{path} is a folder, not a run file")
    if kind == "foreign":
        raise RunFileError(f"{path} is not a granhydro run file (not HDF5, or HDF5 without "
                           "granhydro's attributes: written by another program?)")
    for attempt in range(20):
        try:
            return _read_run(path, allow_empty)
        except RunFileError:
            # a live writer may be in the middle of a flush: read again shortly
            w = writer_status(path)
            if attempt == 19 or w is None or not w["alive"]:
                raise
            time.sleep(0.1)
    raise AssertionError("unreachable")  # pragma: no cover


def _read_run(path: Path, allow_empty: bool) -> RunResult:
    try:
        # locking=False: a running (or killed) writer must not block inspection
        with _open_read(path) as f:
            attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
            fields = tuple(json.loads(attrs["fields"]))
            data = {k: (f[k] if k in f else f["fields"][k])[()] for k in fields}
            coords = ({k: v[()] for k, v in f["coords"].items()} if "coords" in f else None)
            params = json.loads(attrs.get("parameters", "{}"))
            ck = None
            if CHECKPOINT in f and f["t"].shape[0]:
                c = f[CHECKPOINT]
                ts = np.asarray(c.attrs.get("t", [math.nan, math.nan]), dtype=float)
                slot = (f["t"].shape[0] - 1) % 2   # the slot written with the last time
                if c.ndim >= 1 and c.shape[0] == 2 and ts[slot] == float(f["t"][-1]):
                    ck = c[slot]
            out = RunResult(path=path, parameters=params if isinstance(params, dict) else {},
                            fields=fields, y=f["y"][()], t=f["t"][()],
                            residual=f["residual"][()], data=data, attrs=attrs,
                            checkpoint=ck, coords=coords)
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise RunFileError(f"{path} is not a readable granhydro run file ({exc})") from None
    if out.t.size == 0 and not allow_empty:
        raise RunFileError(f"{path} holds no stored time yet")
    return out


# ---------------------------------------------------------------------------------------
# py-pde face of a stored run

def _as_run(run) -> RunResult:
    return run if isinstance(run, RunResult) else load_run(run)


def pde_grid(run):
    """The py-pde ``CartesianGrid`` of a stored run (cells of the file's ``y``; periodic for
    Lees–Edwards uniform shear)."""
    from pde import CartesianGrid

    run = _as_run(run)
    if any(v.ndim != 2 for v in run.data.values()):
        raise RunFileError(f"{run.path}: to_pde handles 1-D runs (fields of shape (t, N))")
    y = run.y
    dy = float(y[1] - y[0]) if y.size > 1 else 1.0
    periodic = run.parameters.get("model", {}).get("geometry") == "uniform_shear"
    return CartesianGrid([(float(y[0]) - dy / 2, float(y[-1]) + dy / 2)], [y.size],
                         periodic=periodic)


def to_pde_fields(run, index: int = -1):
    """The stored fields at one stored time as a py-pde ``FieldCollection`` (labels = names)."""
    from pde import FieldCollection, ScalarField

    run = _as_run(run)
    grid = pde_grid(run)
    return FieldCollection([ScalarField(grid, run.data[k][index], label=k) for k in run.fields],
                           labels=list(run.fields))


def to_pde(run, field: str | None = None):
    """A py-pde ``MemoryStorage`` of a stored run, for py-pde's plots and movies
    (``pde.plot_kymograph(to_pde(run, "P_xx"))``, ``pde.plot_kymographs(to_pde(run))``,
    ``pde.movie(to_pde(run), "run.mp4")``).

    Parameters
    ----------
    run : RunResult or path
    field : str, optional
        One field (a storage of ``ScalarField``); default all (of ``FieldCollection``).
    """
    from pde import MemoryStorage, ScalarField

    run = _as_run(run)
    if field is not None:
        if field not in run.data:
            raise RunFileError(f"{run.path} has no field {field!r}; it has {', '.join(run.fields)}")
        obj = ScalarField(pde_grid(run), run.data[field][0], label=field)
        data = [np.array(run.data[field][i]) for i in range(run.t.size)]
    else:
        obj = to_pde_fields(run, 0)
        data = [np.array([run.data[k][i] for k in run.fields]) for i in range(run.t.size)]
    return MemoryStorage(times=[float(t) for t in run.t], data=data, field_obj=obj,
                         info={"granhydro_run": str(run.path), "time_units": "1/gamma_dot"})
