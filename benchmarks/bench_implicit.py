"""Time marching with the whole-Jacobian ROS2 (``--solver implicit``) against IMEX.

    python benchmarks/bench_implicit.py [--strain 0.2] [--N 100 200 500]

The main case (cases/couette_suspension.toml, e = 0.9, St = 10, H = 20 lambda) with R14 on
N cells, from its steady state with a relative 1e-3 perturbation of P and q, marched for
``--strain`` with both solvers at CFL 0.4 (numba cache warm: one short march of each first).
Printed per N: wall time, rate evaluations and steps of each, the ratio IMEX / implicit,
and the largest scaled difference between the two final states (their time-stepping errors;
the IMEX step is the explicit diffusion limit, far below the CFL step on fine grids).  G14 on
N = 90 (the finest grid its march is allowed; CFL-limited, no diffusion) shows the case
where the implicit solver does not pay.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _perturbed(model, T_star):
    from granhydro.couette.drivers import steady_state

    U = steady_state(model, T_star=T_star).state
    r = np.random.default_rng(7)
    U0 = U.copy()
    U0[3:9] *= 1.0 + 1e-3 * r.uniform(-1.0, 1.0, U0[3:9].shape)
    return U0


def _run(model, U0, solver, strain):
    from granhydro.couette.drivers import time_march

    t0 = time.perf_counter()
    s = time_march(model, t_end=strain, U0=U0, solver=solver, tolerance=0.0, interval=strain)
    return time.perf_counter() - t0, s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strain", type=float, default=0.2)
    ap.add_argument("--N", type=int, nargs="+", default=[100, 200, 500])
    a = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    from granhydro.case import load_case

    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    print(f"load average {os.getloadavg()[0]:.2f}")
    rows = [("R14", N) for N in a.N] + [("G14", 90)]
    for level in ("R14", "G14"):   # compile / load the caches outside the timings
        warm = dataclasses.replace(case.model, level=level, N=20)
        for solver in ("imex", "implicit"):
            _run(warm, _perturbed(warm, case.T_star), solver, 0.05)
    for level, N in rows:
        m = dataclasses.replace(case.model, level=level, N=N)
        U0 = _perturbed(m, case.T_star)
        (te, se), (ti, si) = (_run(m, U0, s, a.strain) for s in ("imex", "implicit"))
        sc = [np.max(np.abs(se.state[k])) for k in range(U0.shape[0])]
        d = max(np.max(np.abs(se.state[k] - si.state[k])) / sc[k]
                for k in range(U0.shape[0]) if sc[k] > 0 and k != 2)
        lam = m.mean_free_path
        print(f"{level} N = {N} (dy = {m.dy / lam:.3f} lambda), strain {a.strain:g}: "
              f"imex {te:.2f} s ({se.n_rhs} rates), implicit {ti:.2f} s ({si.n_rhs} rates "
              f"incl. Jacobians); ratio imex/implicit {te / ti:.1f}; largest scaled "
              f"difference (u_y aside) {d:.1e}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
