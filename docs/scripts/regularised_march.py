"""Time marching of R14 and G14 on a 0.04 lambda grid (docs/regularised.md §5).

    PYTHONPATH=src python docs/scripts/regularised_march.py [--strain 2.5 --chunks 5
        --N 500 --levels G14 R14 --solver imex|implicit --damped --limiter central|mc --cfl 0.4]
    NUMBA_CACHE_DIR=/tmp/nb_VARIANT PYTHONPATH=src python docs/scripts/regularised_march.py \
        --levels R14 --variant VARIANT ...
    PYTHONPATH=src python docs/scripts/regularised_march.py --levels R14 --uniform-start \
        --N 300 --strain 30 --solver implicit --limiter central

The main case (cases/couette_suspension.toml) on N = 500 (dy = 0.04 lambda) with the
central scheme.  The reference is the steady state of the *time-marching* discretisation
(Newton with the grid-scale damping off, ``newton_steady(..., damping=(0, 0))``, started
from the steady solver's damped state); a relative 1e-3 perturbation of P and q (a smooth
mode plus cell noise) is then marched with IMEX (check_grid bypassed, so that G14 can be
shown).  Prints the largest relative distance from the reference over P and q and the
residual after every chunk.  ``--solver implicit`` marches with the fully linearly implicit
ROS2 (:mod:`granhydro.couette.implicit`, no diffusion step limit), so long strains are
affordable; ``--damped`` takes the damped steady state as the reference without trying the
undamped Newton solve.  ``--uniform-start`` marches the case's own uniform start instead and prints where and
when it leaves validity (docs/regularised.md §5, "From the uniform start").  ``--variant`` marches R14 with a split variant of its kurtosis flux
(``zero``, ``noneq``, ``no_alpha2_dT``, ``no_Pi_dT``, ``alpha2_dT_x<c>``:
``docs/scripts/_yform_variants.py``, ``install_flux_part``; analysis only, each in its own
numba cache directory).  (The steady solver's own state, damped at the grid scale, and
the MC scheme's steady state differ from the undamped scheme's by a discretisation error of
the size of the perturbation, so they would not show whether the march converges.)
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from granhydro.case import load_case
from granhydro.couette.drivers import steady_state, time_march
from granhydro.couette.newton import newton_steady
from granhydro.couette.pde import CouettePDE
from granhydro.errors import GranhydroError

ROOT = Path(__file__).resolve().parents[2]


def march(level: str, N: int, strain: float, chunks: int, amp: float = 1e-3,
          solver: str = "imex", damped: bool = False, limiter: str = "central",
          cfl: float = 0.4) -> None:
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    m = dataclasses.replace(case.model, level=level, N=N, limiter=limiter)
    t0 = time.time()
    Ud = steady_state(m, T_star=case.T_star).state
    try:
        if damped:
            raise GranhydroError("not tried (--damped)")
        Us = newton_steady(m, Ud, tolerance=1e-10, dtau0=1e8, damping=(0.0, 0.0)).state
        ref = "steady state of the undamped (time-marching) scheme"
    except GranhydroError as exc:
        Us = Ud
        ref = f"damped steady state (undamped Newton: {exc})"
    y = CouettePDE(m).y
    rng = np.random.default_rng(7)
    U0 = Us.copy()
    for k in (3, 4, 5, 6, 7, 8):
        sc = np.max(np.abs(Us[k])) if k >= 6 else Us[k]
        U0[k] = Us[k] + amp * sc * (np.sin(2 * math.pi * 3 * y / m.H + k) + rng.uniform(-1, 1, N))

    def dist(U):
        return max(np.max(np.abs(U[k] - Us[k])) / np.max(np.abs(Us[k])) for k in range(3, 9))

    print(f"{level} N = {N} (dy = {m.dy / m.mean_free_path:.3f} lambda), reference: {ref}; "
          f"initial distance {dist(U0):.3g}", flush=True)
    U = U0
    for c in range(chunks):
        try:
            r = time_march(m, t_end=strain / chunks, U0=U, solver=solver, cfl=cfl,
                           interval=strain / chunks, tolerance=1e-14)
        except GranhydroError as exc:
            print(f"  failed in strain chunk {c + 1}, after {time.time() - t0:.0f} s: {exc}")
            return
        change = max(np.max(np.abs(r.state[k] - U[k])) / np.max(np.abs(U[k]))
                     for k in range(3, 9))
        last_change = r.state - U
        U = r.state
        c0 = U[3:6, N // 2 - 1:N // 2 + 1].sum(axis=0) / (3 * U[0, N // 2 - 1:N // 2 + 1])
        T_c = float(np.mean(c0)) / (m.gamma_dot * m.gamma_dot / 4.0)
        print(f"  strain {(c + 1) * strain / chunks:.2f}: distance {dist(U):.3g}, residual "
              f"{r.residual:.3g}, change over the chunk {change:.3g}, centre T* {T_c:.2f}, "
              f"{r.n_rhs} rate evaluations, "
              f"{time.time() - t0:.0f} s", flush=True)
    print("  where the last chunk's change lives:")
    mode_report(m.fields, last_change, U)


def uniform_start(level: str, N: int, strain: float, solver: str, limiter: str,
                  cfl: float) -> None:
    """The case's own start (uniform, T* of its [initial] table) marched to ``strain``:
    where and when it leaves validity, or its residual at the end."""
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    m = dataclasses.replace(case.model, level=level, N=N, limiter=limiter)
    t0 = time.time()
    try:
        r = time_march(m, t_end=strain, T_star=case.T_star, solver=solver, cfl=cfl,
                       interval=strain, tolerance=1e-14)
        print(f"{level} N = {N} ({limiter}) from the uniform start: reached t = {strain:g}, "
              f"residual {r.residual:.3g} [{time.time() - t0:.0f} s]")
    except GranhydroError as exc:
        print(f"{level} N = {N} ({limiter}) from the uniform start: {exc} "
              f"[{time.time() - t0:.0f} s]")


def mode_report(fields, dU: np.ndarray, U: np.ndarray) -> None:
    """Where the last chunk's change lives: per field its largest change relative to the
    field's size and the cells where it exceeds half of that."""
    for k, name in enumerate(fields):
        sc = np.max(np.abs(U[k]))
        if sc == 0.0 or name == "u_y":
            continue
        a = np.abs(dU[k]) / sc
        big = np.nonzero(a >= 0.5 * a.max())[0]
        print(f"    {name}: largest relative change {a.max():.2g}, above half of it in cells "
              f"{big.min()}-{big.max()} of {U.shape[1]}")


def main() -> None:
    warnings.simplefilter("ignore", RuntimeWarning)
    if "--variant" in sys.argv:   # before anything compiles the scheme's kernels
        import granhydro.couette.kernels as K
        import granhydro.levels._regularised_generated as RG

        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import _yform_variants as YV

        v = sys.argv[sys.argv.index("--variant") + 1]
        if not YV.install_flux_part(K, RG, v):
            raise SystemExit(f"unknown variant {v!r}: {sorted(YV.FLUX_PARTS)} or alpha2_dT_x<c>")
        print(f"kurtosis flux variant: {v}", flush=True)
    ap = argparse.ArgumentParser()
    ap.add_argument("--strain", type=float, default=2.5)
    ap.add_argument("--chunks", type=int, default=5)
    ap.add_argument("--N", type=int, default=500)
    ap.add_argument("--levels", nargs="+", default=["G14", "R14"])
    ap.add_argument("--solver", choices=("imex", "implicit"), default="imex")
    ap.add_argument("--damped", action="store_true")
    ap.add_argument("--variant", default="R14")
    ap.add_argument("--limiter", default="central", choices=("central", "mc", "minmod"))
    ap.add_argument("--cfl", type=float, default=0.4)
    ap.add_argument("--uniform-start", action="store_true",
                    help="march from the case's uniform start instead (where and when it fails)")
    a = ap.parse_args()
    for level in a.levels:
        if a.uniform_start:
            uniform_start(level, a.N, a.strain, a.solver, a.limiter, a.cfl)
            continue
        march(level, a.N, a.strain, a.chunks, solver=a.solver, damped=a.damped,
              limiter=a.limiter, cfl=a.cfl)


if __name__ == "__main__":
    main()
