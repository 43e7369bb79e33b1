"""Transient of the Couette DSMC from the uniform start and from the G14 profile (docs/dsmc.md,
"Warm start").

    PYTHONPATH=src python docs/scripts/dsmc_warm_start.py [main|small] [t_total] [n_seeds]

``main``: cases/couette_suspension.toml (e = 0.9, St = 10, phi = 0.01, H = 20 lambda, N = 200,
specular walls) with the particle settings of cases/couette_suspension_dsmc.toml (10000
particles, dt = 0.02).  ``small``: the tiny DSMC case of tests/dsmc/test_couette.py (H = 3
lambda, N = 6, 400 particles, T_star = 300).  Both starts run ``t_total`` (1/gamma_dot) with no
discarded transient for ``n_seeds`` seeds (501, 502, ...); the recorded history is the
channel-mean peculiar energy ``|c - gamma_dot y_cell e_x|^2/3`` at every step (``T_series``),
averaged over windows of 5/gamma_dot and over the seeds.  The steady band is the mean of the
last 40 % of both starts +/- max(3 standard deviations of the window means there, 1 %); the
time to the band is the end of the last window outside it.
"""
from __future__ import annotations

import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from granhydro.case import case_from_dict, load_case
from granhydro.couette.drivers import run_case as moments_run
from granhydro.dsmc import couette as dc

ROOT = Path(__file__).resolve().parents[2]
SMALL = {"model": {"e": 0.9, "St": 10.0, "phi": 0.01},
         "geometry": {"kind": "couette", "H_lambda": 3.0, "N": 6},
         "walls": {"kind": "specular"}, "initial": {"T_star": 300.0}}


def main(which: str = "main", t_total: float = 300.0, n_seeds: int = 4,
         seed: int = 501) -> None:
    if which == "main":
        case = load_case(ROOT / "cases" / "couette_suspension.toml")
        n_particles, dt = 10000, 0.02
    else:
        case = case_from_dict(SMALL)
        n_particles, dt = 400, 0.05
    m = case.model
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "G14.h5"
        moments_run(case.with_overrides(level="G14", solver="steady"), path)
        prof = dc.InitialProfile.from_run(path)
    t_warm_default = dc.warm_transient(prof, m.phi, m.H)
    w = int(round(5.0 / dt))
    hist = {}
    for name, ip in (("uniform", None), ("G14 profile", prof)):
        runs, wt = [], 0.0
        for k in range(n_seeds):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                r = dc.run_couette(m.e, m.St, m.phi, m.H, m.N, walls=m.walls,
                                   T0_star=case.T_star, n_particles=n_particles, dt=dt,
                                   t_transient=0.0, t_average=t_total, seed=seed + k,
                                   on_unsteady="return", initial_profile=ip)
            runs.append(r.T_series[: (r.T_series.size // w) * w].reshape(-1, w).mean(1))
            wt += r.diagnostics["wall_time"]
        n = min(x.size for x in runs)
        hist[name] = (np.mean([x[:n] for x in runs], axis=0), wt)
    n = min(h[0].size for h in hist.values())
    late = np.concatenate([h[0][int(0.6 * n):n] for h in hist.values()])
    mid, half = late.mean(), max(3.0 * late.std(ddof=1), 0.01 * late.mean())
    c = [m.N // 2 - 1, m.N // 2] if m.N % 2 == 0 else [m.N // 2]
    Tc = np.mean((prof.P_xx + prof.P_yy + prof.P_zz)[c] / (3 * prof.rho[c]))
    print(f"case {which}: {n_particles} particles, dt = {dt}, t_total = {t_total}, {n_seeds} "
          f"seeds; G14 centre T* = {Tc:.1f}")
    print(f"steady band of the channel energy: {mid:.2f} +/- {half:.2f} "
          f"({100 * half / mid:.1f} %); warm_transient default {t_warm_default:.1f}/gamma_dot")
    for name, (s, wt) in hist.items():
        out = np.abs(s[:n] - mid) > half
        k = (np.nonzero(out)[0].max() + 1) if out.any() else 0
        print(f"  {name:12s}: start {s[0]:8.2f}, last window outside the band ends at t = "
              f"{k * 5.0:6.1f}/gamma_dot; wall time {wt:.1f} s")
        print("    window means (every 5/gamma_dot): "
              + " ".join(f"{x:.1f}" for x in s[: min(n, 40)]))


def centre_after(t_transient: float = 50.0, t_average: float = 100.0, n_seeds: int = 4,
                 seed: int = 601) -> None:
    """Main case: centre T* averaged over [t_transient, t_transient + t_average] from both
    starts, mean and standard error over ``n_seeds`` seeds (compare with the shipped fixed
    schedule, t_transient = 150, t_average = 800).

        PYTHONPATH=src python docs/scripts/dsmc_warm_start.py centre [t_transient] [n_seeds]
    """
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    m = case.model
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "G14.h5"
        moments_run(case.with_overrides(level="G14", solver="steady"), path)
        prof = dc.InitialProfile.from_run(path)
    c = dc.centre_cells(m.N)
    for name, ip in (("uniform", None), ("G14 profile", prof)):
        T = []
        for k in range(n_seeds):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                r = dc.run_couette(m.e, m.St, m.phi, m.H, m.N, walls=m.walls,
                                   T0_star=case.T_star, n_particles=10000, dt=0.02,
                                   t_transient=t_transient, t_average=t_average, seed=seed + k,
                                   on_unsteady="return", initial_profile=ip)
            T.append(float(np.mean(r.fields["T_star"][c])))
        print(f"  {name:12s}: centre T* over [{t_transient:g}, {t_transient + t_average:g}] = "
              f"{np.mean(T):.1f} +/- {np.std(T, ddof=1) / np.sqrt(n_seeds):.1f} "
              f"({n_seeds} seeds: {', '.join(f'{x:.0f}' for x in T)})")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "centre":
        centre_after(float(sys.argv[2]) if len(sys.argv) > 2 else 50.0,
                     n_seeds=int(sys.argv[3]) if len(sys.argv) > 3 else 4)
        sys.exit(0)
    main(sys.argv[1] if len(sys.argv) > 1 else "main",
         float(sys.argv[2]) if len(sys.argv) > 2 else 300.0,
         int(sys.argv[3]) if len(sys.argv) > 3 else 4)
