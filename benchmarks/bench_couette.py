"""Benchmark of the Couette solvers on the shipped main case (issue 13 targets).

    python benchmarks/bench_couette.py [--quick] [--no-commands]

Prints timings and their ratios to the targets (a ratio <= 1 meets it):

- RHS cost per cell and evaluation of each level (N = 200);
- the steady pipeline of ``cases/couette_suspension.toml`` (G14, N = 200): whole pipeline,
  its parts (Jacobian, banded solve) and Newton iterations per grid level; target 0.15 s;
- the steady pipeline's cost against N with the fitted log-log slope (target <= 1.2): G14
  up to the grid where its steady solution stops converging (N = 400 here; refused beyond,
  docs/stability.md §6), the well-posed R14 on N = 100 ... 3200;
- IMEX time marching at the finest grid the grid check allows between walls (N = 90);
- the commands as a user runs them, in fresh processes (numba cache warm):
  ``granhydro run cases/couette_suspension.toml`` with its plot (target 1.5 s) and with
  ``--no-plot`` (target 1.0 s), and ``--solver imex --N 90 --t-end 0.01`` (start-up, grid
  check and the first step: target 1 s to start stepping);
- the first run with an empty numba cache (compilation).

The machine's load is printed: on a shared machine the wall times of the subprocess
measurements carry it (their CPU times are printed as well).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "couette_suspension.toml"


def _best(fun, repeat=5):
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        best = min(best, time.perf_counter() - t0)
    return best


def rhs_cost() -> None:
    from granhydro.case import load_case
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.couette.state import initial_primitive

    case = load_case(CASE)
    for level in ("G10", "G13", "G14"):
        m = dataclasses.replace(case.model, level=level)
        s = CouetteScheme(m)
        V = s.hybrid(initial_primitive(m, 100.0))
        out = np.empty_like(V)
        s.rate_data(V, out=out)
        n = 2000
        t0 = time.perf_counter()
        for _ in range(n):
            s.rate_data(V, out=out)
        dt = (time.perf_counter() - t0) / n
        print(f"RHS {level}: {dt * 1e6:7.1f} us per evaluation, {dt / m.N * 1e9:5.0f} ns per cell")


def steady_pipeline(quick: bool) -> None:
    from granhydro.case import load_case
    from granhydro.couette import newton
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.couette.state import field_scales

    case = load_case(CASE)
    m = case.model
    s = steady_state(m, T_star=case.T_star)           # load the compiled kernels
    t = _best(lambda: steady_state(m, T_star=case.T_star))
    print(f"steady pipeline, G14 N={m.N}: {t:.3f} s to residual {s.residual:.1e} "
          f"(target 0.15 s: ratio {t / 0.15:.2f})")
    fine = dataclasses.replace(m, limiter="central")
    sch = CouetteScheme(fine, steady=True)
    V = sch.hybrid(s.state)
    sc = field_scales(s.state, m.fields)
    R = sch.rate_data(V)
    tj = _best(lambda: newton.jacobian_blocks(sch, V, sc))
    Jb = newton.jacobian_blocks(sch, V, sc)
    inv = newton._invariants(fine)
    ts = _best(lambda: newton._step_banded(Jb, 0.0, sc, R, inv, np.zeros(len(inv))))
    print(f"  one Newton step at N={m.N}: Jacobian {tj * 1e3:.1f} ms (5 colours x {len(m.fields)} "
          f"fields x 2 evaluations), bordered banded solve {ts * 1e3:.1f} ms")
    from granhydro.couette.refinement import NotGridConvergedError
    from granhydro.errors import GranhydroError

    # G14's steady solution stops converging from N = 800 on this case (standing waves of the
    # ill-posed system, docs/stability.md §6: refused); the well-posed R14 carries the
    # scaling up to 3200
    for level in ("G14", "R14"):
        ml = dataclasses.replace(m, level=level)
        steady_state(dataclasses.replace(ml, N=100), T_star=case.T_star)   # load the kernels
        print(f"  {level}: cost against N (grid sequencing from the previous level):")
        Ns, ts_ = [], []
        for N in (100, 200, 400) if quick else (100, 200, 400, 800, 1600, 3200):
            mm = dataclasses.replace(ml, N=N)
            t0 = time.perf_counter()
            try:
                r = steady_state(mm, T_star=case.T_star)
            except NotGridConvergedError as exc:
                print(f"    N = {N:5d}: refused ({str(exc).split(':')[0]})", flush=True)
                break
            except GranhydroError as exc:   # e.g. R14's Newton at N = 3200
                print(f"    N = {N:5d}: failed ({str(exc).split(':')[0]})", flush=True)
                break
            dt = time.perf_counter() - t0
            Ns.append(N)
            ts_.append(dt)
            print(f"    N = {N:5d}: pipeline {dt:7.3f} s, residual {r.residual:.1e}", flush=True)
        slope = np.polyfit(np.log(Ns), np.log(ts_), 1)[0]
        print(f"  {level}: log-log slope of the pipeline's cost over N = {Ns[0]} .. {Ns[-1]}: "
              f"{slope:.2f} (target 1.2: ratio {slope / 1.2:.2f})")


def time_marching() -> None:
    from granhydro.case import load_case
    from granhydro.couette.drivers import time_march
    from granhydro.couette.stability import check_grid

    case = load_case(CASE)
    m = dataclasses.replace(case.model, N=90)
    t0 = time.perf_counter()
    check_grid(m)
    tc = time.perf_counter() - t0
    time_march(dataclasses.replace(m, N=25), t_end=1.0, T_star=case.T_star, solver="imex")
    t0 = time.perf_counter()
    s = time_march(m, t_end=5000, interval=5.0, tolerance=1e-8, T_star=case.T_star,
                   solver="imex")
    print(f"grid check for N = 90 (table): {tc * 1e3:.1f} ms (target 50 ms: ratio {tc / 0.05:.2f})")
    print(f"imex time marching, G14 N=90: {time.perf_counter() - t0:.2f} s to t = {s.t:.0f}, "
          f"residual {s.residual:.1e}, {s.n_rhs} RHS evaluations")


def _command(args, env=None, repeat=3):
    """Best wall time and its CPU time of ``python -m granhydro.cli args`` in a fresh process."""
    best = (math.inf, math.nan)
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "granhydro.cli", *args, "--overwrite"], check=True,
                       capture_output=True, env=env)
        wall = time.perf_counter() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        best = min(best, (wall, cpu))
    return best


def commands() -> None:
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as work:
        out = str(Path(work) / "r.h5")
        _command(["run", str(CASE), "--out", out, "--no-plot"], repeat=1)  # warm the cache
        for label, extra, target in (("with its plot", [], 1.5), ("--no-plot", ["--no-plot"], 1.0)):
            wall, cpu = _command(["run", str(CASE), "--out", out, *extra])
            print(f"granhydro run cases/couette_suspension.toml {label}: {wall:.2f} s wall "
                  f"({cpu:.2f} s CPU; target {target} s: ratio {wall / target:.2f})")
        wall, cpu = _command(["run", str(CASE), "--out", out, "--solver", "imex", "--N", "90",
                              "--t-end", "0.01", "--no-plot"])
        print(f"granhydro run ... --solver imex --N 90 --t-end 0.01 (start-up, grid check, first "
              f"steps): {wall:.2f} s wall ({cpu:.2f} s CPU; target 1 s: ratio {wall:.2f})")
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            wall, cpu = _command(["run", str(CASE), "--out", out, "--no-plot"], env=env, repeat=1)
            print(f"first run with an empty numba cache (compilation): {wall:.1f} s wall")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-commands", action="store_true")
    a = ap.parse_args(argv)
    rhs_cost()
    steady_pipeline(a.quick)
    time_marching()
    if not a.no_commands:
        commands()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
