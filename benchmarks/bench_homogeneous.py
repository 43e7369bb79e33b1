"""Benchmark of the homogeneous uniform-shear solver (issue 3 speed targets).

Usage::

    python benchmarks/bench_homogeneous.py

Targets (warm process, after numba compilation): one steady point <= 10 us through the
public :func:`granhydro.homogeneous.steady_shear` (issue 13; issue 3 asked 100 us); the
vectorised :func:`granhydro.homogeneous.steady_shear_many` over 10^5 states (a 100 x 1000
grid of e x St, including states beyond the saddle-node, which get a reason) <= 1 s; the
full Fig. 1-3 sweep (all four model levels, >= 300 ignited points) <= 2 s.  Prints the
ratio to each target; exit code 1 if a target is missed.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from granhydro.errors import NoSteadyStateError
from granhydro.homogeneous import critical_stokes, steady_shear, steady_shear_many
from granhydro.homogeneous._core import _solve_fixed_s
from granhydro.homogeneous.fold import _critical
from granhydro.levels import get_level

LEVELS = [("G13", "linear"), ("G13", "second"), ("G14", "linear"), ("G14", "second")]


def sweep_points() -> list[tuple[float, float]]:
    """(e, St) of the Fig. 1-3 sweep: 1/St in [0, 0.2] at e = 0.9; e in (0, 1) at St = inf, 10."""
    pts = [(0.9, math.inf if x == 0 else 1 / x) for x in np.linspace(0, 0.2, 101)]
    es = np.concatenate([np.linspace(0.01, 0.99, 99), [0.995, 0.999]])
    pts += [(e, math.inf) for e in es] + [(e, 10.0) for e in es]
    return pts


def sweep() -> int:
    n = 0
    for model, sources in LEVELS:
        for e, St in sweep_points():
            try:
                steady_shear(e, St, 0.01, model=model, sources=sources)
                n += 1
            except NoSteadyStateError:
                pass  # Fig. 1 beyond the saddle-node
    return n


def best_of(fun, repeat: int = 5, number: int = 1) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fun()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def main() -> int:
    t0 = time.perf_counter()
    steady_shear(0.9, 10.0, 0.01)          # compile / load the numba cache
    for model, sources in LEVELS:
        critical_stokes(0.9, model=model, sources=sources)
    print(f"first call (compile or cache load): {time.perf_counter() - t0:.2f} s")
    ok = True
    print("one steady point (e = 0.9, phi = 0.01), best of 5 x 2000 calls:")
    for model, sources in LEVELS:
        for St in (math.inf, 10.0):
            t = best_of(lambda: steady_shear(0.9, St, 0.01, model=model, sources=sources),
                        number=2000)
            v = np.empty(6)
            code = get_level(model).tag
            tk = best_of(lambda: _solve_fixed_s(2 / St, code, 0.9, sources == "second", v),
                         number=2000)
            flag = "ok" if t <= 10e-6 else "SLOW"
            ok &= t <= 10e-6
            print(f"  {model}/{sources:6s} St = {St:>4g}: {t * 1e6:6.1f} us, ratio to 10 us "
                  f"{t / 10e-6:.2f} (compiled Newton alone {tk * 1e6:5.1f} us)  {flag}")
    e = np.linspace(0.5, 0.99, 100)
    St = np.geomspace(2.0, 1e4, 1000)
    E, S = np.meshgrid(e, St, indexing="ij")
    steady_shear_many(E[:2], S[:2], 0.01)
    for model, sources in (("G14", "second"), ("G13", "linear")):
        res = steady_shear_many(E, S, 0.01, model=model, sources=sources)   # folds cached
        t = best_of(lambda: steady_shear_many(E, S, 0.01, model=model, sources=sources),
                    repeat=3)
        flag = "ok" if t <= 1.0 else "SLOW"
        ok &= t <= 1.0
        print(f"steady_shear_many {model}/{sources}, 10^5 states (100 e x 1000 St, "
              f"{int(res.ok.sum())} ignited, {int((~res.ok).sum())} with a reason): "
              f"{t:.3f} s, {t / 1e5 * 1e6:.2f} us per state, ratio to 1 s {t:.2f}  {flag}")
    n = sweep()
    t = best_of(sweep, repeat=3)
    flag = "ok" if (t <= 2.0 and n >= 300) else "SLOW"
    ok &= t <= 2.0 and n >= 300
    print(f"Fig. 1-3 sweep: {n} ignited points, all 4 levels: {t * 1e3:.1f} ms  {flag}")
    def uncached():
        _critical.cache_clear()
        critical_stokes(0.9)
    c = best_of(uncached, repeat=3)
    print(f"critical_stokes(0.9), G14/second, uncached (fold by continuation + Brent): "
          f"{c * 1e3:.1f} ms")
    tag_call_overhead()
    return 0 if ok else 1


def tag_call_overhead() -> None:
    """What the level tag (granhydro.levels.tags) costs a call from Python: a trivial
    compiled kernel called with an integer code and with G14's and A14's tags."""
    from numba import njit

    from granhydro.levels import get_level

    @njit
    def f(level, x):
        return x + 1.0

    args = (2, get_level("G14").tag, get_level("A14").tag)
    for a in args:
        f(a, 1.0)
    t = [best_of(lambda a=a: f(a, 1.0), number=200000) for a in args]
    print(f"Python call of a trivial kernel: integer {t[0] * 1e9:.0f} ns, G14 tag "
          f"{t[1] * 1e9:.0f} ns, A14 tag {t[2] * 1e9:.0f} ns (the tag costs "
          f"{(t[1] - t[0]) * 1e9:.0f} ns)")


if __name__ == "__main__":
    sys.exit(main())
