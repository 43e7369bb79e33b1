"""Steady solutions past the grids the pipeline accepts (docs/stability.md §6,
docs/performance.md "Cost against N").

    PYTHONPATH=src python docs/scripts/steady_fine_grids.py r14 [--ptc]
    PYTHONPATH=src python docs/scripts/steady_fine_grids.py narrow [--level G14|R14] [--check]

``r14``: R14 on the main case (``cases/couette_suspension_r14.toml``) solved by the steady
pipeline at N = 1600, then Newton on N = 2000, 2400, 2800, 3200, each started from the
previous grid's solution (cubic interpolation, as the pipeline does); prints the Newton
steps, the centre T* and the largest |u_y| (reduced units). ``--ptc``
also starts N = 3200 directly from N = 1600 with pseudo-time steps dtau0 = 100, 10, 1
(1/gamma_dot; 200 steps each).  About 2 min (``--ptc`` adds about 4 min).

``narrow``: the main case's suspension with H = 5, 10, 20, 40 lambda and St = 7, 10, 20, inf,
steady pipeline up to N = 256 (400 from 20 lambda) with the refinement check off; prints
each grid level's change (field scales, the field it is in) and checks the channel's
symmetry (u_x odd, rho even).  St = inf between specular walls has no sheared state (u_x is
rounding noise), so its rows' changes and symmetry defect measure noise.  ``--check`` keeps
the pipeline's refinement check on and prints which rows it refuses, and why (the first
200 characters of the error).  About 1 min.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from granhydro.case import load_case
from granhydro.couette import newton, state
from granhydro.couette.drivers import steady_state
from granhydro.errors import GranhydroError

ROOT = Path(__file__).resolve().parents[2]


def _centre_T(U: np.ndarray) -> float:
    T = (U[3] + U[4] + U[5]) / (3.0 * U[0])
    n = U.shape[1]
    return float(T[n // 2 - 1:n // 2 + 1].mean())


def r14(ptc: bool) -> None:
    case = load_case(ROOT / "cases" / "couette_suspension_r14.toml")
    U0 = steady_state(dataclasses.replace(case.model, N=1600), T_star=case.T_star).state
    print(f"N = 1600 (pipeline): centre T* {_centre_T(U0):.3f}", flush=True)
    U = U0
    for N in (2000, 2400, 2800, 3200):
        m = dataclasses.replace(case.model, N=N, limiter="central")
        t0 = time.time()
        try:
            r = newton.newton_steady(m, state.interpolate(U, N, False), tolerance=1e-10,
                                     dtau0=1e8)
        except GranhydroError as exc:
            print(f"N = {N}: Newton failed: {exc}", flush=True)
            break
        U = r.state
        print(f"N = {N}: {r.iterations} steps, centre T* {_centre_T(U):.3f}, max |u_y| "
              f"{np.abs(U[2]).max():.2e}, {time.time() - t0:.1f} s", flush=True)
    if ptc:
        m = dataclasses.replace(case.model, N=3200, limiter="central")
        for d in (100.0, 10.0, 1.0):
            try:
                r = newton.newton_steady(m, state.interpolate(U0, 3200, False),
                                         tolerance=1e-10, dtau0=d, maxiter=200)
                print(f"N = 3200 from 1600, dtau0 = {d:g}: converged, centre T* "
                      f"{_centre_T(r.state):.3f}", flush=True)
            except GranhydroError as exc:
                print(f"N = 3200 from 1600, dtau0 = {d:g}: {str(exc)[:100]}", flush=True)


def narrow(level: str, check: bool = False) -> None:
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    tmp = Path(tempfile.mkdtemp())
    for H in (5.0, 10.0, 20.0, 40.0):
        for St in (7.0, 10.0, 20.0, math.inf):
            m = dataclasses.replace(case.model, level=level, St=St,
                                    H=H * case.model.mean_free_path, N=256 if H <= 10 else 400)
            out = tmp / f"H{H:g}_St{St:g}.h5"
            try:
                steady_state(m, out=out, T_star=case.T_star, refinement_check=check,
                             parameters={"model": m.as_dict()})
            except GranhydroError as exc:
                print(f"H = {H:g} lambda, St = {St:g}: {str(exc)[:200 if check else 90]}",
                      flush=True)
                continue
            with h5py.File(out, "r") as f:
                seq = json.loads(f.attrs["steady_solver"])["newton"]
                u, rho = f["u_x"][-1], f["rho"][-1]
            levels = " ".join(f"{s['N']}:{s['change']:.3g}({s['change_field']})"
                              for s in seq if "change" in s)
            sym = max(np.abs(u + u[::-1]).max() / np.abs(u).max(),
                      np.abs(rho - rho[::-1]).max() / rho.max())
            print(f"H = {H:g} lambda, St = {St:g}: changes onto N = {levels}; symmetry "
                  f"defect {sym:.1e}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("r14", "narrow"))
    ap.add_argument("--ptc", action="store_true")
    ap.add_argument("--level", default="G14")
    ap.add_argument("--check", action="store_true",
                    help="narrow: keep the refinement check on (which rows it refuses)")
    args = ap.parse_args()
    if args.what == "r14":
        r14(args.ptc)
    else:
        narrow(args.level, args.check)


if __name__ == "__main__":
    main()
