"""Scatter of the main case's Couette DSMC: warm-start transient, particle number and seed
(docs/regularised.md §8, "Does the estimate bracket the true error?"; docs/dsmc.md).

    PYTHONPATH=src python docs/scripts/main_case_dsmc_scatter.py [--quick]

Eleven independent runs of ``cases/couette_suspension.toml`` (e = 0.9, St = 10, phi = 0.01,
specular walls, H = 20 lambda, 200 cells) with the DSMC, printing the centre T* and its block
error of each:

- warm start from R14's steady profile (the auto level's DSMC start), transient 50 and 250
  /gamma_dot, average 1000, 20000 particles, seeds 0 and 1;
- uniform start (T* = 100, transient 150, average 800) with 20000 (seeds 0, 1), 10000 and 40000
  particles (seed 0);
- the shipped reference's settings (10000 particles, seeds 501, 502, 503; seed 501 is
  ``docs/data/dsmc_couette_suspension.csv``).

Then the mean and standard deviation of the eleven values.  About 7 min on one core;
``--quick`` runs the three reference-settings seeds only.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.dsmc.couette import InitialProfile, centre_cells, run_couette

ROOT = Path(__file__).resolve().parents[2]


def centre(r) -> tuple[float, float]:
    c = centre_cells(r.y.size)
    return float(np.mean(r.fields["T_star"][c])), float(np.mean(r.errors["T_star"][c]))


def r14_profile(model, T_star) -> InitialProfile:
    """R14's steady state of the case as the warm-start profile (via a run file)."""
    import dataclasses

    m = dataclasses.replace(model, level="R14")
    path = Path(tempfile.mkdtemp()) / "r14.h5"
    steady_state(m, out=path, T_star=T_star, parameters={"model": m.as_dict()})
    return InitialProfile.from_run(path)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    m = case.model
    runs = []
    if not args.quick:
        prof = r14_profile(m, case.T_star)
        for ttr, seed in [(50.0, 0), (250.0, 0), (50.0, 1), (250.0, 1)]:
            runs.append((f"warm (R14), transient {ttr:g}, 20000 particles, seed {seed}",
                         dict(n_particles=20000, t_transient=ttr, t_average=1000.0, seed=seed,
                              initial_profile=prof)))
        for npart, seed in [(20000, 0), (20000, 1), (10000, 0), (40000, 0)]:
            runs.append((f"uniform, {npart} particles, seed {seed}",
                         dict(n_particles=npart, t_transient=150.0, t_average=800.0, seed=seed,
                              T0_star=100.0)))
    for seed in (501, 502, 503):
        runs.append((f"reference settings, 10000 particles, seed {seed}",
                     dict(n_particles=10000, t_transient=150.0, t_average=800.0, seed=seed,
                          T0_star=100.0)))
    vals = []
    for label, kw in runs:
        r = run_couette(m.e, m.St, m.phi, m.H, m.N, dt=0.02, on_unsteady="return", **kw)
        T, e = centre(r)
        vals.append(T)
        print(f"{label}: centre T* {T:.2f} +- {e:.2f}", flush=True)
    v = np.array(vals)
    print(f"mean {v.mean():.2f} +- {v.std(ddof=1) / np.sqrt(v.size):.2f} "
          f"(standard deviation {v.std(ddof=1):.2f}, {v.size} runs)")


if __name__ == "__main__":
    main()
