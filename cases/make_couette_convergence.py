"""Grid convergence of the shipped suspension case, steady solver versus time marching.

    python cases/make_couette_convergence.py [--out docs/figures]

For ``cases/couette_suspension.toml`` (G14/second, e = 0.9, St = 10, phi = 0.01, specular
walls, H = 20 lambda) computes the steady state with the steady pipeline (Newton, central
reconstruction with the steady discretisation's grid-scale damping) at N = 25 .. 800 and
with IMEX time marching (mc limiter) on the grids where the time-dependent problem is
stable, and writes ``couette_convergence.{csv,png}``: centre-line T*, mu*, N1, N2, wall slip,
the grid-scale wiggle of N1 (``max |D2 N1| / 4``, the amplitude a checkerboard would have)
over the central half ``|y| <= H/4`` (``N1_wiggle_centre``) and over the whole channel, where
the wall layers' curvature dominates (``N1_wiggle``), the wall time of each run, and
``grid_converged``: false where ``granhydro run``'s refinement check refuses the steady
solution (N = 800, docs/stability.md §6; the row is computed with the check off).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro.case import load_case  # noqa: E402
from granhydro.couette.drivers import steady_state as steady_run  # noqa: E402
from granhydro.couette.refinement import NotGridConvergedError  # noqa: E402
from granhydro.couette.drivers import time_march as run  # noqa: E402
from granhydro.homogeneous import steady_shear  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _centre(U):
    n = U.shape[1]
    c = slice(n // 2 - 1, n // 2 + 1)
    tr = U[3] + U[4] + U[5]
    T = (tr / (3 * U[0]))[c].mean()
    mu = (-U[6][c] / (6 / np.pi)).mean()
    N1 = (3 * (U[3] - U[4]) / tr)[c].mean()
    N2 = (3 * (U[4] - U[5]) / tr)[c].mean()
    return T, mu, N1, N2


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    out = Path(ap.parse_args(argv).out)
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    m0 = case.model
    rows = []
    for method, Ns in (("steady", (25, 50, 100, 200, 400, 800)), ("imex", (25, 50, 90))):
        for N in Ns:
            m = dataclasses.replace(m0, N=N)
            t0 = time.perf_counter()
            converged = True
            if method == "steady":
                try:
                    s = steady_run(m, T_star=case.T_star, t_relax=case.t_end)
                except NotGridConvergedError:   # kept for the table, marked (stability.md §6)
                    converged = False
                    t0 = time.perf_counter()
                    s = steady_run(m, T_star=case.T_star, t_relax=case.t_end,
                                   refinement_check=False)
            else:
                s = run(m, t_end=5000, interval=5.0, tolerance=1e-9, T_star=case.T_star,
                        solver="imex")
            wall = time.perf_counter() - t0
            T, mu, N1, N2 = _centre(s.state)
            slip = m.wall_velocity - (1.5 * s.state[1, -1] - 0.5 * s.state[1, -2])
            U = s.state
            N1p = 3 * (U[3] - U[4]) / (U[3] + U[4] + U[5])
            d2 = np.abs(np.diff(N1p, 2)) / 4
            yc = ((np.arange(N) + 0.5) / N - 0.5)[1:-1]
            rows.append({"method": method, "N": N, "dy_lambda": m.dy / m.mean_free_path,
                         "T_star": T, "mu_star": mu, "N1": N1, "N2": N2, "wall_slip": slip,
                         "N1_wiggle": float(d2.max()),
                         "N1_wiggle_centre": float(d2[np.abs(yc) <= 0.25].max()),
                         "residual": s.residual, "wall_s": wall,
                         "grid_converged": converged})
            print({k: (round(v, 6) if isinstance(v, float) else v) for k, v in rows[-1].items()})
    hom = steady_shear(m0.e, m0.St, m0.phi, model=m0.level, sources=m0.sources)
    with open(out / "couette_convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    for ax, key in zip(axes, ("T_star", "mu_star", "N1", "N2")):
        for method, mk in (("steady", "o-"), ("imex", "s--")):
            pts = [r for r in rows if r["method"] == method]
            ax.plot([r["N"] for r in pts], [r[key] for r in pts], mk, label=method)
        ax.axhline(getattr(hom, key), color="k", lw=0.8, ls=":", label="homogeneous shear")
        ax.set_xscale("log")
        ax.set_xlabel("N (H = 20 lambda)")
        ax.set_title(f"centre {key}")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("couette_suspension: G14/second, e = 0.9, St = 10, specular walls")
    fig.tight_layout()
    fig.savefig(out / "couette_convergence.png", dpi=100)


if __name__ == "__main__":
    main()
