"""The nine-panel profile figure of a Couette run, drawn here or in a child process.

:func:`draw_profiles` draws the panels on a bare :class:`matplotlib.figure.Figure` with the
Agg canvas and fixed margins (no pyplot, no tight-layout pass, titles at a fixed height:
each of those costs a layout pass of every axes).

:class:`BackgroundFigure` starts ``python -m granhydro.profile_figure`` when a run begins.
The child imports matplotlib (0.3-0.5 s, about as long as the whole steady solve of the main
case) on the second core while the parent solves, then waits for the panels on its standard
input and draws them.  The figure is the same as :func:`draw_profiles` in-process; only the
import moves off the command's critical path (docs/performance.md).  This module imports
numpy only, so the child loads neither numba nor h5py.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

#: exit status of the child when the figure cannot be written (permissions, disk)
_EXIT_OS_ERROR = 3


def _empty_figure():
    """The 3 x 3 grid of axes without data (what the child builds while the parent solves)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 8))
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 3, sharex=True)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.07, top=0.91, wspace=0.28, hspace=0.25)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("y / sigma")
    return fig, axes


def _fill(fig, axes, y: np.ndarray, panels: Sequence[tuple[str, np.ndarray]], title: str,
          path: str | os.PathLike) -> None:
    for ax, (name, val) in zip(axes.flat, panels):
        ax.plot(y, val, "-")
        ax.set_title(name, y=1.0)   # a given height: no search for overlapping tick labels
    fig.suptitle(title)
    fig.savefig(path, dpi=90)


def draw_profiles(y: np.ndarray, panels: Sequence[tuple[str, np.ndarray]], title: str,
                  path: str | os.PathLike) -> None:
    """Write the PNG of ``panels`` (name, values on ``y``) as a 3 x 3 grid to ``path``."""
    fig, axes = _empty_figure()
    _fill(fig, axes, y, panels, title, path)


class BackgroundFigure:
    """A child process that has matplotlib imported by the time the panels are ready.

    Start it before the solve; :meth:`draw` sends the panels and waits for the PNG;
    :meth:`cancel` stops the child when the run fails.  If the child cannot be started, the
    figure is drawn in this process.
    """

    def __init__(self) -> None:
        import granhydro

        src = str(Path(granhydro.__file__).resolve().parents[1])
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
        try:
            self._proc: subprocess.Popen | None = subprocess.Popen(
                [sys.executable, "-m", "granhydro.profile_figure"], stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
        except OSError:
            self._proc = None

    def draw(self, y: np.ndarray, panels: Sequence[tuple[str, np.ndarray]], title: str,
             path: str | os.PathLike) -> None:
        """Draw the figure (in the child) and wait for it.

        Raises
        ------
        OSError
            The PNG cannot be written (the child's message).
        RuntimeError
            The child failed otherwise (its last line of output).
        """
        proc, self._proc = self._proc, None
        job = (np.asarray(y), [(n, np.asarray(v)) for n, v in panels], title, str(path))
        if proc is None:
            draw_profiles(*job)
            return
        try:
            _, err = proc.communicate(pickle.dumps(job, protocol=pickle.HIGHEST_PROTOCOL))
        except BrokenPipeError:   # the child died before reading: say why
            err = proc.stderr.read() if proc.stderr else b""
            proc.wait()
        msg = (err or b"").decode(errors="replace").strip().splitlines()
        last = msg[-1] if msg else f"exit status {proc.returncode}"
        if proc.returncode == _EXIT_OS_ERROR:
            raise OSError(last)
        if proc.returncode != 0:
            raise RuntimeError(f"the profile figure failed: {last}")

    def cancel(self) -> None:
        """Stop the child (a run that fails draws no figure)."""
        proc, self._proc = self._proc, None
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()

    def __del__(self) -> None:
        self.cancel()


def _serve() -> int:
    """The child: import matplotlib and build the empty figure, then draw the one figure sent
    on standard input."""
    fig, axes = _empty_figure()    # the imports and the axes run ahead of the parent
    data = sys.stdin.buffer.read()
    if not data:   # the parent cancelled
        return 0
    job = pickle.loads(data)
    try:
        _fill(fig, axes, *job)
    except OSError as exc:
        print(f"{exc.strerror or exc}: {job[3]}", file=sys.stderr)
        return _EXIT_OS_ERROR
    return 0


if __name__ == "__main__":
    sys.exit(_serve())
