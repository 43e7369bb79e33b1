"""Level tags: how compiled kernels are told which level to run, one level per compilation.

A kernel that serves every level (the Couette scheme, the steady Newton solver, the
homogeneous solvers) takes a *level tag* instead of the integer dispatch code
(:attr:`granhydro.levels.spec.LevelSpec.code`): the tuple of ``code + 1`` zeros.  numba types
a tuple by its length, so each level is a separate specialisation of such a kernel, and the
generated dispatchers of :mod:`granhydro.levels._generated` choose the level's own kernel
while the caller is *typed* (an ``overload``), not with a run-time ``if`` chain over all of
them.  A scene therefore compiles, caches and loads only the level it runs; with the run-time
chain every kernel carried every registered level's equations (the first run of the main case
compiled for 154 s instead of 53 s, docs/performance.md).

Inside compiled code :func:`level_code` gives the integer code back (a compile-time constant:
the tuple's length) for the per-level constant arrays (``SPEED_FACTOR[code]`` ...).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.core.errors import TypingError


def level_tag(code: int) -> tuple[int, ...]:
    """The tag of dispatch code ``code``: a tuple of ``code + 1`` zeros."""
    if isinstance(code, bool) or not isinstance(code, (int, np.integer)) or code < 0:
        raise ValueError(f"level code must be a non-negative integer, got {code!r}")
    return (0,) * (int(code) + 1)


@njit(cache=True, nogil=True, inline="always")
def level_code(level):
    """Integer dispatch code of the tag ``level`` (inside compiled code)."""
    return len(level) - 1


def typed_level_code(level_type) -> int:
    """Dispatch code of a tag's numba type, at typing time (for the generated overloads)."""
    if isinstance(level_type, types.UniTuple) and isinstance(level_type.dtype, types.Integer):
        return level_type.count - 1
    raise TypingError("the level argument of a generated dispatcher must be a level tag "
                      f"(granhydro.levels.tags.level_tag), got {level_type}")
