"""Defer the scipy sub-packages that py-pde imports but granhydro's paths do not use.

``import pde`` runs ``from scipy import integrate, optimize`` in
``pde.grids.coordinates.base`` (for the cell volumes and Jacobians of curvilinear
coordinates; Cartesian grids never call them).  The two imports pull in
``scipy.spatial.transform``, ``scipy.special`` and most of ``scipy.optimize``: 0.35-0.45 s, a
third of a time-marching command's start-up (docs/performance.md).

:func:`defer` registers both as lazy modules (:class:`importlib.util.LazyLoader`, the standard
library's lazy import): the module object exists at once, its code runs on the first
attribute access, so any later user of ``scipy.integrate`` gets the real package unchanged.
`granhydro run` calls it first; nothing changes for a sub-package already imported or
if anything goes wrong.
"""

from __future__ import annotations

import importlib.util
import sys

#: sub-packages imported by py-pde at import time and used by none of granhydro's commands
#: before their first attribute access
DEFERRED = ("scipy.integrate", "scipy.optimize", "scipy.sparse")


def defer(names: tuple[str, ...] = DEFERRED) -> list[str]:
    """Register ``names`` as lazy modules; return those deferred (not already imported)."""
    done = []
    for name in names:
        if name in sys.modules:
            continue
        try:
            parent = importlib.import_module(name.rpartition(".")[0])
            spec = importlib.util.find_spec(name)
            if spec is None or spec.loader is None:
                continue
            loader = importlib.util.LazyLoader(spec.loader)
            spec.loader = loader
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            loader.exec_module(module)
        except Exception:  # noqa: BLE001 -- an optimisation only: the normal import then
            sys.modules.pop(name, None)
            continue
        # the attribute on the parent, so ``from scipy import integrate`` finds the lazy
        # module without going through the import system (which would load it)
        setattr(parent, name.rpartition(".")[2], module)
        done.append(name)
    return done
