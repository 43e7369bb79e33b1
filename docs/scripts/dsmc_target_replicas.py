"""Cost of a DSMC answer to a requested error on the main case (docs/dsmc.md, "Warm start,
target error, replicas").

    PYTHONPATH=src python docs/scripts/dsmc_target_replicas.py [target] [replicas] [seed] [runs]

The physics and particle settings of cases/couette_suspension_dsmc.toml (e = 0.9, St = 10,
phi = 0.01, H = 20 lambda, N = 200, specular walls, 10000 particles, dt = 0.02).  ``runs`` is
a comma-separated selection (default ``fixed,single,replicas``) of

fixed
    the shipped fixed schedule: uniform start at T* = 100, t_transient = 150, t_average = 800;
single
    warm start from the G14 steady profile (default warm transient) and incremental
    averaging to ``target`` (relative standard error of the centre T*, default 0.01), first
    chunk 100;
replicas
    as ``single`` with ``replicas`` replicas (default 2) in parallel processes
    (:func:`granhydro.dsmc.couette.run_replicas`).

``seed`` (default: the case file's) is the seed of the run (of the first replica).  Printed:
the centre T* with its error, the achieved (combined) error the target was judged on, the
simulated time (all replicas, transients included), the chunks and the wall time.  Run
against an older ``src`` (``PYTHONPATH=<old checkout>/src``) the script measures that
version's ``run_replicas`` in the same way.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from granhydro.case import load_case
from granhydro.couette.drivers import run_case as moments_run
from granhydro.dsmc import couette as dc

ROOT = Path(__file__).resolve().parents[2]


def _centre(r):
    c = dc.centre_cells(r.y.size)
    T = float(np.mean(r.fields["T_star"][c]))
    return T, float(np.mean(r.errors["T_star"][c])) / T


def _chunks(chunks) -> str:
    return ", ".join(f"{c['t_average']:.0f}: {100 * c['standard_error']:.2f} % ({c['n_blocks']})"
                     for c in chunks)


def main(target: float = 0.01, replicas: int = 2, seed: int | None = None,
         runs: str = "fixed,single,replicas") -> None:
    case = load_case(ROOT / "cases" / "couette_suspension_dsmc.toml")
    m, d = case.model, case.dsmc
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "G14.h5"
        moments_run(case.with_overrides(level="G14", solver="steady"), path)
        prof = dc.InitialProfile.from_run(path)
    base = dict(walls=m.walls, n_particles=d["n_particles"], dt=d["dt"],
                seed=d["seed"] if seed is None else seed, on_unsteady="return")
    table = {"fixed": ("fixed schedule (uniform start)",
                       dict(T0_star=case.T_star, t_transient=d["t_transient"],
                            t_average=d["t_average"])),
             "single": (f"warm start + target {target:g}",
                        dict(initial_profile=prof, t_average=100.0, target_error=target)),
             "replicas": (f"warm start + target {target:g}, {replicas} replicas",
                          dict(initial_profile=prof, t_average=100.0, target_error=target,
                               replicas=replicas))}
    print(f"seed {base['seed']}; load average {os.getloadavg()[0]:.2f} "
          f"({os.cpu_count()} cores); granhydro from {Path(dc.__file__).parents[2]}")
    for key in runs.split(","):
        name, kw = table[key]
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = dc.run_replicas(m.e, m.St, m.phi, m.H, m.N, **base, **kw)
        wall = time.perf_counter() - t0
        T, rel = _centre(r)
        dg = r.diagnostics
        k = dg.get("replicas", 1)
        ta = dg.get("replica_t_average", [r.params["t_average"]])
        sim = sum(r.params["t_transient"] + t for t in ta)
        achieved = dg["chunks"][-1]["standard_error"] if "chunks" in dg else rel
        print(f"{name}: centre T* = {T:.1f} +/- {100 * rel:.2f} %; achieved error "
              f"{100 * achieved:.2f} %" + ("" if "target_met" not in dg else
                                          f" (target met: {dg['target_met']})")
              + f"; {k} run(s), t_transient {r.params['t_transient']:g}, t_average "
              + "/".join(f"{t:.0f}" for t in ta)
              + f"; simulated {sim:.0f}/gamma_dot in all; wall time {wall:.1f} s"
              + (f"; rounds {dg['replica_rounds']}" if "replica_rounds" in dg else ""))
        if "replica_chunks" in dg:
            for i, ch in enumerate(dg["replica_chunks"]):
                print(f"    replica {i} (own errors): " + _chunks(ch))
            print(f"    combined: {_chunks(dg['chunks'])}; at the end block "
                  f"{dg['centre_T_star_err_blocks']:.2f}, spread "
                  f"{dg['centre_T_star_err_spread']:.2f} (absolute)")
        elif "chunks" in dg:
            print("    chunks (t_average: error (blocks)): " + _chunks(dg["chunks"]))


def calibrate(n_runs: int = 60) -> None:
    """Block error against the spread of independent runs, on the small thermal-wall channel
    of tests/dsmc/test_couette.py (e = 0.9, St = inf, H = 4 lambda, 8 cells, 1000 particles,
    T_w* = 200, dt = 0.1, transient 20, average 100; seeds 1000, 1001, ...).

        PYTHONPATH=src python docs/scripts/dsmc_target_replicas.py calibrate [n_runs]
    """
    from granhydro import units

    H = 4 * units.mean_free_path(units.number_density(0.01))
    c = dc.centre_cells(8)
    T, E = [], []
    for i in range(n_runs):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = dc.run_couette(0.9, float("inf"), 0.01, H, 8, walls="maxwell", T_w_star=200.0,
                               T0_star=200.0, n_particles=1000, dt=0.1, t_transient=20.0,
                               t_average=100.0, seed=1000 + i, on_unsteady="return")
        T.append(float(np.mean(r.fields["T_star"][c])))
        E.append(float(np.mean(r.errors["T_star"][c])))
    T, E = np.array(T), np.array(E)
    s = T.std(ddof=1)
    print(f"{n_runs} runs: centre T* {T.mean():.1f}; spread {s:.2f} +/- "
          f"{s / np.sqrt(2 * (n_runs - 1)):.2f}; rms block error {np.sqrt((E ** 2).mean()):.2f}")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "calibrate":
        calibrate(int(sys.argv[2]) if len(sys.argv) > 2 else 60)
        sys.exit(0)
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.01,
         int(sys.argv[2]) if len(sys.argv) > 2 else 2,
         int(sys.argv[3]) if len(sys.argv) > 3 and sys.argv[3] != "-" else None,
         sys.argv[4] if len(sys.argv) > 4 else "fixed,single,replicas")
