"""R14 beside G14 and the DSMC in the shipped Couette cases (docs/regularised.md §6).

    PYTHONPATH=src python docs/scripts/regularised_main_case.py

Steady solver (relaxation + Newton) for G14/second and R14/second on the suspension case
(N = 100 ... 800) and the dry thermal-wall case (its N); centre T*, mu*, N1, N2 (mean of the
two central cells), wall-cell alpha2 and rho/n, wall time and rate evaluations (after a
warm-up run that compiles both levels); the DSMC twins from docs/data/dsmc_*.csv.
Writes docs/data/regularised_couette_suspension.csv (R14's profiles at N = 200) and
docs/figures/regularised_couette_suspension.png (T*, rho/n, alpha2, P_xy, q_x, q_y of DSMC,
G14 and R14 at N = 200).
"""

from __future__ import annotations

import csv
import dataclasses
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro import inspection, units
from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.couette.refinement import NotGridConvergedError

ROOT = Path(__file__).resolve().parents[2]


def centre_of(U, fields, H):
    N = U.shape[1]
    prof = {f: U[i] for i, f in enumerate(fields)}
    prof["y"] = (np.arange(N) + 0.5) * H / N - H / 2
    return inspection.centre(prof)


def dsmc(name):
    rows = list(csv.DictReader(open(ROOT / "docs" / "data" / f"dsmc_{name}.csv")))
    n = len(rows)
    prof = {k: np.array([float(r[k]) for r in rows]) for k in ("rho", "P_xx", "P_yy", "P_zz",
                                                               "P_xy", "alpha2")}
    prof["y"] = np.array([float(r["y"]) for r in rows])
    c = inspection.centre(prof)
    err = np.mean([float(rows[i]["T_star_err"]) for i in (n // 2 - 1, n // 2)])
    return c, err, prof["alpha2"][0], prof["rho"][0] / units.number_density(float(rows[0]["phi"]))


def profile_figure(states, m, path):
    """DSMC points with error bars and the moment levels' profiles over the channel."""
    rows = list(csv.DictReader(open(ROOT / "docs" / "data" / "dsmc_couette_suspension.csv")))
    d = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k[0] in "yrTPqau"
         and k not in ("walls",)}
    y = (np.arange(m.N) + 0.5) * m.H / m.N - m.H / 2
    lam = m.mean_free_path
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    n = units.number_density(m.phi)
    for ax, (key, label, sc) in zip(axes.ravel(), (
            ("T_star", "T*", 1.0), ("rho", "rho / n", 1.0 / n), ("alpha2", "alpha2", 1.0),
            ("P_xy", "P_xy", 1.0), ("q_x", "q_x", 1.0), ("q_y", "q_y", 1.0))):
        ax.errorbar(d["y"] / lam, d[key] * sc, yerr=d[f"{key}_err"] * sc, fmt="k.", ms=3,
                    elinewidth=0.6, label="DSMC")
        for level, style in (("G14", "b--"), ("R14", "r-")):
            U = states[level]
            v = (U[3] + U[4] + U[5]) / (3 * U[0]) if key == "T_star" else \
                U[m.fields.index(key)]
            ax.plot(y / lam, v * sc, style, lw=1.2, label=f"{level}/second")
        ax.set_xlabel("y / lambda")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("cases/couette_suspension.toml: e = 0.9, St = 10, H = 20 lambda, N = 200")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    warnings.simplefilter("ignore", RuntimeWarning)
    warm = load_case(ROOT / "cases" / "couette_suspension.toml")
    for level in ("G14", "R14"):      # compile both levels' kernels before timing
        steady_state(dataclasses.replace(warm.model, level=level, N=50), T_star=warm.T_star)
    at200 = {}
    for name, Ns in (("couette_suspension", (100, 200, 400, 800)), ("couette_dry_thermal", (100,))):
        case = load_case(ROOT / "cases" / f"{name}.toml")
        c, err, a2w, rw = dsmc(name)
        print(f"{name}: DSMC centre T* {c['T_star']:.1f} +- {err:.1f}, mu* {c['mu_star']:.4f}, "
              f"N1 {c['N1']:.4f}, N2 {c['N2']:.4f}; wall-cell alpha2 {a2w:.3f}, rho/n {rw:.2f}")
        for level in ("G14", "R14"):
            for N in Ns:
                m = dataclasses.replace(case.model, level=level, N=N)
                t0 = time.time()
                try:
                    r = steady_state(m, T_star=case.T_star)
                except NotGridConvergedError as exc:   # G14 at N = 800: stability.md §6
                    print(f"  {level} N = {N}: refused ({str(exc).split(':')[0]})")
                    continue
                wall = time.time() - t0
                U = r.state
                cc = centre_of(U, m.fields, m.H)
                print(f"  {level} N = {N}: centre T* {cc['T_star']:.2f} "
                      f"({cc['T_star'] / c['T_star'] - 1:+.1%}), mu* {cc['mu_star']:.4f} "
                      f"({cc['mu_star'] / c['mu_star'] - 1:+.1%}), N1 {cc['N1']:.4f} "
                      f"({cc['N1'] / c['N1'] - 1:+.1%}), N2 {cc['N2']:.4f} "
                      f"({cc['N2'] / c['N2'] - 1:+.1%}); wall-cell alpha2 {U[9, 0]:.4f}, "
                      f"rho/n {U[0, 0] / m.rho:.3f}; residual {r.residual:.1e}; "
                      f"{wall:.1f} s, {r.n_rhs} rate evaluations", flush=True)
                if name == "couette_suspension" and N == 200:
                    at200[level] = (U, m)
                if name == "couette_suspension" and N == 200 and level == "R14":
                    out = ROOT / "docs" / "data" / "regularised_couette_suspension.csv"
                    y = (np.arange(N) + 0.5) * m.H / N - m.H / 2
                    with open(out, "w", newline="") as fh:
                        w = csv.writer(fh)
                        w.writerow(("y",) + m.fields + ("T_star",))
                        T = (U[3] + U[4] + U[5]) / (3 * U[0])
                        for i in range(N):
                            w.writerow([f"{v:.8g}" for v in (y[i], *U[:, i], T[i])])
    m = at200["R14"][1]
    profile_figure({lv: u for lv, (u, _) in at200.items()}, m,
                   ROOT / "docs" / "figures" / "regularised_couette_suspension.png")


if __name__ == "__main__":
    main()
