"""Fault tests with real processes: kill -9 at a random moment, a second writer while a run
is going, SIGINT/SIGTERM from outside.

The killed run is resumed and must end in the state of the uninterrupted run to 1e-12
(measured: bitwise equal, since the run file keeps the solver's own state and the stored
times are exact products of the interval).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from granhydro.cli import main as cli
from granhydro.results import load_run, read_attrs

SRC = Path(__file__).resolve().parents[1] / "src"
CASE = ('[model]\nlevel = "G10"\nSt = 10.0\n[geometry]\nH_lambda = 5.0\nN = 16\n'
        '[run]\nsolver = "imex"\nt_end = {t_end}\ninterval = 1.0\ntolerance = 1e-14\n')


# The child process is slowed down (a pause after each stored state) so that the test can act
# while it runs: a G10 run on 16 cells otherwise finishes in well under a second.
_SLOW_CHILD = """
import sys, time
from granhydro.couette import trackers
_handle = trackers.RunTracker.handle
def handle(self, field, t):
    _handle(self, field, t)
    time.sleep({pause})
trackers.RunTracker.handle = handle
from granhydro.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _start(case: Path, out: Path, pause: float = 0.05) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    return subprocess.Popen([sys.executable, "-c", _SLOW_CHILD.format(pause=pause), "run",
                             str(case), "--out", str(out), "--no-plot"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_stored(out: Path, n: int, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout:
        assert proc.poll() is None, proc.communicate()
        try:
            if out.exists() and load_run(out).t.size >= n:
                return
        except Exception:  # noqa: BLE001 - a file in the middle of its first write
            pass
        time.sleep(0.05)
    raise AssertionError("the run stored nothing in time")


def test_kill9_double_start_and_resume_give_the_uninterrupted_state(tmp_path, capsys):
    case = tmp_path / "k.toml"
    case.write_text(CASE.format(t_end=120.0))
    ref = tmp_path / "ref.h5"
    assert cli(["run", str(case), "--out", str(ref), "--no-plot", "--quiet"]) == 0
    out = tmp_path / "k.h5"
    proc = _start(case, out)
    try:
        _wait_stored(out, 3, proc)
        # a second writer and a resume are refused while the first one runs
        assert cli(["run", str(case), "--out", str(out), "--overwrite", "--no-plot"]) == 2
        assert f"being written by process {proc.pid}" in capsys.readouterr().err
        assert cli(["run", "--resume", str(out), "--no-plot"]) == 2
        assert "still being written" in capsys.readouterr().err
        time.sleep(random.uniform(0.0, 0.4))   # kill at a random moment
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    killed = load_run(out)   # readable after kill -9
    assert killed.status == "running" and 3 <= killed.t.size < 121
    assert cli(["inspect", str(out)]) == 0
    assert "writer is not running (killed?)" in capsys.readouterr().out
    assert cli(["run", "--resume", str(out), "--no-plot", "--quiet"]) == 0
    a, b = load_run(ref), load_run(out)
    assert b.status == "finished" and np.array_equal(a.t, b.t)
    for k in a.fields:
        scale = np.abs(a.data[k][-1]).max()
        assert np.max(np.abs(b.data[k][-1] - a.data[k][-1])) <= 1e-12 * scale, k


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signals_from_outside_stop_cleanly(tmp_path, sig, code):
    case = tmp_path / "k.toml"
    case.write_text(CASE.format(t_end=5000.0))
    out = tmp_path / "k.h5"
    proc = _start(case, out)
    _wait_stored(out, 3, proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code
    assert f"interrupted by {signal.Signals(sig).name}" in err.strip().splitlines()[-1]
    assert "Traceback" not in err
    assert read_attrs(out)["status"] == "interrupted"


def test_warnings_on_the_command_line_name_the_command_not_the_source_line(capsys):
    import warnings

    from granhydro.cli import _format_warnings

    old = warnings.formatwarning
    try:
        _format_warnings("granhydro run")
        text = warnings.formatwarning("the approach is slow", RuntimeWarning, "drivers.py", 530,
                                      "check_steady_spectrum(model, U)")
    finally:
        warnings.formatwarning = old
    assert text == "granhydro run: warning (RuntimeWarning): the approach is slow\n"
