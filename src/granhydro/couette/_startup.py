"""Start-up of the compiled moment solvers: numba's CPU target without scipy.linalg.

numba initialises its CPU target at the first compiled call of a process (also when it only
loads cached code) and, while doing so, imports ``scipy.linalg.cython_blas`` to check that a
BLAS exists.  Importing that extension module runs ``scipy/linalg/__init__.py``, which
imports all of scipy.linalg and scipy's array-API layer: about 0.3 s of a ~1 s command.
numba needs only the extension module.  :func:`init_numba_target` initialises the target
while a placeholder package stands in for ``scipy.linalg`` (carrying the real package's
path, so the extension module itself is found and loaded), then removes the placeholder:
a later ``import scipy.linalg`` runs the real package and reuses the loaded extension.
Nothing changes if scipy.linalg is already imported, if the target is already initialised,
or if anything goes wrong (the ordinary initialisation then happens at the first call).

:func:`preload_lapack` does the same for ``scipy.linalg.cython_lapack``, which compiled code
with ``np.linalg`` (the IMEX step's block solves) imports at its first call, through the
whole scipy.linalg package (0.1-0.17 s of a time-marching start); the steady path needs no
LAPACK and does not load it.
"""

from __future__ import annotations

import importlib.util
import sys
import types

_done = False


def _with_placeholder(action) -> None:
    """Run ``action()`` while a placeholder package stands in for ``scipy.linalg`` (with the
    real package's path, so its extension modules are found and stay loaded)."""
    spec = importlib.util.find_spec("scipy.linalg")
    if spec is None or not spec.submodule_search_locations:
        return
    stub = types.ModuleType("scipy.linalg")
    stub.__path__ = list(spec.submodule_search_locations)
    sys.modules["scipy.linalg"] = stub
    try:
        action()
    except Exception:  # noqa: BLE001 -- an optimisation only
        pass
    finally:
        if sys.modules.get("scipy.linalg") is stub:
            del sys.modules["scipy.linalg"]
        scipy = sys.modules.get("scipy")
        if scipy is not None and scipy.__dict__.get("linalg") is stub:
            del scipy.__dict__["linalg"]


_lapack_done = False


def preload_lapack() -> None:
    """Load ``scipy.linalg.cython_lapack`` without running the scipy.linalg package."""
    global _lapack_done
    if _lapack_done:
        return
    _lapack_done = True
    if "scipy.linalg" in sys.modules or "scipy.linalg.cython_lapack" in sys.modules:
        return
    try:
        _with_placeholder(lambda: importlib.import_module("scipy.linalg.cython_lapack"))
    except Exception:  # noqa: BLE001 -- the first LAPACK call then imports it normally
        pass


def init_numba_target() -> None:
    """Initialise numba's CPU target without importing the scipy.linalg package."""
    global _done
    if _done:
        return
    _done = True
    if "scipy.linalg" in sys.modules:
        return
    try:
        from numba.core.registry import cpu_target

        _with_placeholder(cpu_target.target_context.refresh)
    except Exception:  # noqa: BLE001 -- the first compiled call will initialise it
        pass
