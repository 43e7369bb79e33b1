"""Level tags: a dispatcher compiled for one level runs that level's kernel and contains no
other level's (granhydro.levels.tags, docs/performance.md "One level per compilation")."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba.core.errors import TypingError

from granhydro.levels import _generated as G
from granhydro.levels import all_levels, get_level
from granhydro.levels.tags import level_tag

SRC = Path(__file__).resolve().parents[2] / "src"


def _state(spec, rng):
    u = np.zeros(spec.nf)
    u[0] = 1.0 + 0.2 * rng.random()
    u[1], u[2] = rng.normal(size=2)
    u[3:6] = 1.0 + 0.1 * rng.random(3)
    u[6] = 0.1 * rng.normal()
    u[7:] = 0.05 * rng.normal(size=spec.nf - 7)
    return u


def test_tag_of_every_code_and_bad_codes():
    assert [len(s.tag) - 1 for s in all_levels()] == [s.code for s in all_levels()]
    for bad in (-1, 1.5, "G14"):
        with pytest.raises((ValueError, TypeError), match="level code"):
            level_tag(bad)


@pytest.mark.parametrize("name", [s.name for s in all_levels()])
def test_dispatcher_runs_the_tagged_level_only(name, rng):
    spec = get_level(name)
    u = _state(spec, rng)
    du = rng.normal(size=spec.nf)
    got, ref = np.zeros(spec.nf), np.zeros(spec.nf)
    G.transport(spec.tag, u, du, got)
    getattr(G, f"transport_{name}")(u, du, ref)
    assert np.array_equal(got, ref)


_FRESH = """
import numpy as np
from granhydro.levels import _generated as G, get_level
spec = get_level("G13")
u = np.ones(spec.nf)
G.transport(spec.tag, u, u.copy(), np.zeros(spec.nf))
print(sorted(n for n in G.LEVEL_CODES if getattr(G, "transport_" + n).signatures))
"""


def test_a_dispatcher_compiles_only_the_tagged_level(tmp_path):
    """In a fresh process with an empty numba cache, compiling ``transport`` for G13 compiles
    ``transport_G13`` and no other level's kernel (a run-time dispatch would type them all)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(SRC), env.get("PYTHONPATH")]))
    out = subprocess.run([sys.executable, "-c", _FRESH], env=env, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "['G13']"


def test_integer_level_is_refused_with_a_message():
    spec = get_level("G14")
    u = np.ones(spec.nf)
    with pytest.raises(TypingError, match="level tag"):
        G.transport(spec.code, u, u.copy(), np.empty(spec.nf))
