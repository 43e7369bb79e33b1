"""What the steady path and the grid check load at start-up: the shipped finest-stable-grid
table against the bisection it replaces, and the modules a steady run imports (py-pde,
matplotlib, sympy and scipy's sparse/optimize stack only where a command needs them)."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from granhydro.couette.stability import finest_stable_grid
from granhydro.couette.stability import table as T


def test_table_is_current():
    """Every shipped entry was generated from the current kernels and analysis (a stale one
    is ignored: check_grid bisects); levels registered since have no entry until the table
    is regenerated (``python -m granhydro.couette.stability.table``), reported here."""
    assert T.is_current()
    assert ("G14", "second", "mc") not in T.missing_entries()
    print("levels without table entries:", sorted({k[0] for k in T.missing_entries()}))


@pytest.mark.parametrize("level,sources,scheme,e,St,tight", [
    ("G14", "second", "mc", 0.9, 10.0, 0.1),          # the main case's (a node of the table)
    ("G14", "second", "mc", 0.77, 13.0, 0.1),         # inside cells
    ("G13", "linear", "central", 0.62, math.inf, 0.1),
    ("G14", "linear", "none", 0.93, 30.0, 0.1),
    ("G13", "second", "minmod", 0.96, 8.5, 0.1),
    # R14 is restricted only when very inelastic, where its limit changes fast across a
    # cell: the bound is wide there (30 %), which only makes check_grid bisect sooner
    ("R14", "second", "mc", 0.55, 80.0, 0.5),
])
def test_table_bound_holds_against_the_bisection(level, sources, scheme, e, St, tight):
    """Interpolated table value and error bound against the bisection at points between
    the table's nodes: the bisection lies within the bound (so a grid the table accepts
    the bisection accepts too), and the bound is tight (a few per cent for G13/G14)."""
    d_tab, margin = T.lookup(level, sources, e, St, scheme)
    d_bis = finest_stable_grid(level, sources, e, St, 0.01, scheme)
    print(level, sources, scheme, e, St, "table", d_tab, "+-", margin, "bisection", d_bis)
    assert abs(d_bis / d_tab - 1) <= margin + 3e-3   # 3e-3: the bisection's own precision
    assert margin < tight


def test_unrestricted_table_cell_answers_as_the_bisection():
    """Inside a table cell where R14 has no finest grid at the nodes and edge midpoints, the
    table answers "no restriction" (0, 0), and so does the bisection at that point."""
    assert T.lookup("R14", "second", 0.93, 15.0, "mc") == (0.0, 0.0)
    assert finest_stable_grid("R14", "second", 0.93, 15.0, 0.01, "mc") == 0.0


def test_check_grid_verdicts_equal_the_bisection():
    """check_grid accepts (fast, from the table) or refuses exactly as the bisection says,
    on both sides of the limit of a point inside a table cell."""
    from granhydro.couette.model import CouetteModel
    from granhydro.couette.stability import check_grid
    from granhydro.errors import ParameterError

    d = finest_stable_grid("G14", "second", 0.77, 13.0, 0.01, "mc")
    lam = CouetteModel().mean_free_path
    for ratio in (0.97, 1.03, 1.2):
        m = CouetteModel(level="G14", e=0.77, St=13.0, geometry="uniform_shear", limiter="mc",
                         H=64 * ratio * d * lam, N=64)
        if ratio < 1:
            with pytest.raises(ParameterError, match="finer than the finest stable grid"):
                check_grid(m)
        else:
            check_grid(m)


def test_table_falls_back_outside_its_range():
    assert T.lookup("G14", "second", 0.3, math.inf, "mc") is None      # e below the grid
    assert T.lookup("G14", "second", 0.9, 10.0, "mc", g0=1.5) is None   # g0 != 1
    assert T.lookup("G10", "second", 0.9, 10.0, "mc") is None           # hyperbolic level


_PROBE = r"""
import sys
from granhydro.couette.model import CouetteModel
from granhydro.couette.drivers import steady_state
from granhydro.couette.stability import check_grid
H = 20 * CouetteModel().mean_free_path
steady_state(CouetteModel(level="G14", geometry="couette", H=H, N=50, e=0.9, St=10.0),
             T_star=100.0)
check_grid(CouetteModel(level="G14", geometry="couette", H=H, N=40, e=0.9, St=10.0))
print(" ".join(k for k in ("pde", "matplotlib", "sympy", "scipy.sparse", "scipy.optimize")
               if k in sys.modules))
"""


def test_steady_path_imports_no_heavy_modules():
    """A steady solve and the table-backed grid check load neither py-pde (about 1 s of
    import) nor matplotlib, sympy or scipy's sparse and optimize packages."""
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "", out.stdout


_IMEX_PROBE = """
import sys
from granhydro import lazy_scipy
lazy_scipy.defer()   # as granhydro run does (py-pde's scipy imports pull in scipy.linalg)
from granhydro.couette.model import CouetteModel
from granhydro.couette.drivers import time_march
H = 5 * CouetteModel().mean_free_path
s = time_march(CouetteModel(level="G14", geometry="couette", H=H, N=12, e=0.9, St=10.0),
               t_end=0.5, interval=0.25, T_star=100.0, solver="imex")
print("scipy.linalg" in sys.modules, "scipy.linalg.cython_lapack" in sys.modules)
import numpy as np, scipy.linalg
print(float(scipy.linalg.solve(np.array([[2.0]]), np.array([4.0]))[0]))
"""


def test_imex_path_loads_lapack_without_the_scipy_linalg_package():
    """IMEX time marching as ``granhydro run`` starts it (whose step solves small systems
    with LAPACK) runs with only the extension module ``scipy.linalg.cython_lapack`` loaded; a
    later ``import scipy.linalg`` still gives the real package."""
    out = subprocess.run([sys.executable, "-c", _IMEX_PROBE], capture_output=True, text=True,
                         check=True)
    first, second = out.stdout.strip().splitlines()
    assert first == "False True", out.stdout
    assert float(second) == 2.0
