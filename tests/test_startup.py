"""Start-up helpers of the commands: lazily imported scipy sub-packages, the profile figure
drawn in a child process (granhydro.lazy_scipy, granhydro.profile_figure)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granhydro.profile_figure import BackgroundFigure, draw_profiles

SRC = str(Path(__file__).resolve().parents[1] / "src")


def test_deferred_scipy_subpackages_load_on_first_use():
    """After ``defer``, py-pde imports without running scipy.integrate/optimize/sparse, and
    each works on first use (against closed forms)."""
    code = """
import math, sys
from granhydro import lazy_scipy
assert lazy_scipy.defer() == list(lazy_scipy.DEFERRED)
import pde
lazy = {n: type(sys.modules[n]).__name__ for n in lazy_scipy.DEFERRED}
assert set(lazy.values()) == {"_LazyModule"}, lazy
g = pde.CartesianGrid([[0.0, 2.0]], 16)
assert abs(pde.ScalarField(g, 1.5).integral - 3.0) < 1e-14
import scipy.integrate, scipy.optimize, scipy.sparse
from scipy.optimize import brentq
assert abs(scipy.integrate.quad(lambda x: x * x, 0.0, 1.0)[0] - 1.0 / 3.0) < 1e-14
assert abs(brentq(lambda x: x * x - 2.0, 0.0, 2.0) - math.sqrt(2.0)) < 1e-12
assert scipy.sparse.identity(3).toarray().trace() == 3.0
assert lazy_scipy.defer() == []   # already imported: nothing to do
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={"PYTHONPATH": SRC, "PATH": ""}, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def _panels(n=40):
    y = np.linspace(-1.0, 1.0, n)
    return y, [(f"f{k}", np.sin((k + 1) * y)) for k in range(9)], "test figure"


def test_background_figure_draws_the_in_process_figure(tmp_path):
    """The child's PNG has the same pixels as the one drawn in this process."""
    import matplotlib.image

    y, panels, title = _panels()
    draw_profiles(y, panels, title, tmp_path / "here.png")
    fig = BackgroundFigure()
    fig.draw(y, panels, title, tmp_path / "child.png")
    a = matplotlib.image.imread(tmp_path / "here.png")
    b = matplotlib.image.imread(tmp_path / "child.png")
    assert a.shape == b.shape == (720, 990, 4)
    assert np.array_equal(a, b)


def test_background_figure_reports_an_unwritable_path(tmp_path):
    y, panels, title = _panels()
    target = tmp_path / "missing-dir" / "p.png"
    with pytest.raises(OSError, match="missing-dir"):
        BackgroundFigure().draw(y, panels, title, target)


def test_cancelled_background_figure_leaves_no_process():
    fig = BackgroundFigure()
    proc = fig._proc
    fig.cancel()
    assert proc is not None and proc.poll() is not None
    fig.cancel()   # twice is harmless


def test_run_command_writes_the_profile_figure_of_the_stored_run(tmp_path, capsys):
    """``granhydro run`` with its plot: the PNG (drawn by the child) equals the figure drawn
    in this process from the stored run."""
    import matplotlib.image

    from granhydro.cli import main as cli
    from granhydro.inspection import plot_profiles
    from granhydro.results import load_run

    case = tmp_path / "c.toml"
    case.write_text('[model]\nlevel = "G14"\nSt = 10.0\n[geometry]\nH_lambda = 5.0\nN = 16\n'
                    '[run]\nsolver = "steady"\n')
    out = tmp_path / "r.h5"
    assert cli(["run", str(case), "--out", str(out), "--quiet"]) == 0, capsys.readouterr().err
    plot_profiles(load_run(out), tmp_path / "here.png")
    a = matplotlib.image.imread(out.with_suffix(".png"))
    b = matplotlib.image.imread(tmp_path / "here.png")
    assert np.array_equal(a, b)
