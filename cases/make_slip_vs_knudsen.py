"""Wall slip, temperature jump and wall shear stress against the Knudsen number.

    python cases/make_slip_vs_knudsen.py [--out docs/figures] [--no-dsmc | --reuse-dsmc]

Dry granular Couette flow (e = 0.9, St = inf, phi = 0.01) between moving thermal walls
(Maxwell, chi = 1, T_w* = 1000) for H/lambda = 2.5, 5, 10, 20 (Kn = 0.4 ... 0.05): the
steady states of G14 with linear and second-order sources (steady solver, dy = lambda/8) and
the DSMC of the same kinetic problem (points with standard errors).  Writes
``slip_vs_knudsen.{csv,png}``: wall slip ``1 - u_x(wall)/U_w``, temperature jump
``T(wall) - T_w`` over ``T_w``, wall shear stress ``-P_xy`` and centre ``T*``.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro.couette.model import CouetteModel  # noqa: E402
from granhydro.couette.drivers import steady_state as steady_run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
E, PHI, TW = 0.9, 0.01, 1000.0
WIDTHS = (2.5, 5.0, 10.0, 20.0)
LEVELS = (("G14", "linear"), ("G14", "second"))


def _wall_values(y, ux, T, Pxy, Uw):
    """Slip, temperature jump (linear extrapolation to the upper wall), wall shear stress."""
    u_w = 1.5 * ux[-1] - 0.5 * ux[-2]
    T_wall = 1.5 * T[-1] - 0.5 * T[-2]
    return 1.0 - u_w / Uw, (T_wall - TW) / TW, -Pxy[-1]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    ap.add_argument("--no-dsmc", action="store_true", help="moment levels only")
    ap.add_argument("--reuse-dsmc", action="store_true",
                    help="take the DSMC rows of the existing slip_vs_knudsen.csv instead of "
                         "running the particles again (moment levels only)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    old_dsmc = {}
    if args.reuse_dsmc:
        with open(out / "slip_vs_knudsen.csv", newline="") as fh:
            for r in csv.DictReader(fh):
                if r["method"] == "DSMC":
                    old_dsmc[float(r["H_lambda"])] = {
                        k: (v if k == "method" else float(v)) for k, v in r.items()}
    lam = CouetteModel(phi=PHI).mean_free_path
    rows = []
    for Hl in WIDTHS:
        N = int(round(8 * Hl))
        for level, sources in LEVELS:
            m = CouetteModel(level=level, sources=sources, e=E, St=math.inf, phi=PHI,
                             H=Hl * lam, N=N, walls="maxwell", chi=1.0, T_w_star=TW)
            t0 = time.perf_counter()
            U = steady_run(m, T_star=TW, t_relax=600.0).state
            T = (U[3] + U[4] + U[5]) / (3 * U[0])
            slip, jump, tau = _wall_values(None, U[1], T, U[6], m.wall_velocity)
            rows.append({"method": f"{level}/{sources}", "Kn": 1 / Hl, "H_lambda": Hl,
                         "slip": slip, "slip_err": 0.0, "T_jump": jump, "T_jump_err": 0.0,
                         "wall_shear": tau, "wall_shear_err": 0.0,
                         "T_centre": T[N // 2 - 1: N // 2 + 1].mean(), "T_centre_err": 0.0,
                         "wall_s": time.perf_counter() - t0})
            print(rows[-1])
        if args.no_dsmc:
            continue
        if args.reuse_dsmc:
            rows.append(old_dsmc[float(Hl)])
            continue
        from granhydro.dsmc.couette import run_couette

        t0 = time.perf_counter()
        r = run_couette(E, math.inf, PHI, Hl * lam, N, walls="maxwell", chi=1.0, T_w_star=TW,
                        T0_star=TW, n_particles=6000, dt=0.02, t_transient=200.0,
                        t_average=800.0, seed=700 + int(Hl * 10))
        f, err = r.fields, r.errors
        Uw = Hl * lam  # U/2 = gamma_dot H / 2 with gamma_dot = 2
        slip, jump, _ = _wall_values(None, f["u_x"], f["T_star"], f["P_xy"], Uw)
        # errors of the extrapolated wall values from the two cells used
        e_slip = math.hypot(1.5 * err["u_x"][-1], 0.5 * err["u_x"][-2]) / Uw
        e_jump = math.hypot(1.5 * err["T_star"][-1], 0.5 * err["T_star"][-2]) / TW
        w = r.wall["upper"]
        rows.append({"method": "DSMC", "Kn": 1 / Hl, "H_lambda": Hl, "slip": slip,
                     "slip_err": e_slip, "T_jump": jump, "T_jump_err": e_jump,
                     "wall_shear": abs(w["shear_stress"]),
                     "wall_shear_err": w.get("shear_stress_err", 0.0),
                     "T_centre": f["T_star"][N // 2 - 1: N // 2 + 1].mean(),
                     "T_centre_err": err["T_star"][N // 2 - 1: N // 2 + 1].mean(),
                     "wall_s": time.perf_counter() - t0})
        print(rows[-1])
    with open(out / "slip_vs_knudsen.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    for ax, key, label in zip(axes, ("slip", "T_jump", "wall_shear", "T_centre"),
                              ("wall slip 1 - u_x(wall)/U_w", "(T(wall) - T_w)/T_w",
                               "wall shear stress -P_xy", "centre T*")):
        for method, style in (("G14/linear", "s--"), ("G14/second", "o-")):
            pts = [r for r in rows if r["method"] == method]
            ax.plot([r["Kn"] for r in pts], [r[key] for r in pts], style, label=method)
        pts = [r for r in rows if r["method"] == "DSMC"]
        if pts:
            ax.errorbar([r["Kn"] for r in pts], [r[key] for r in pts],
                        yerr=[r[f"{key}_err"] for r in pts], fmt="k^", capsize=3, label="DSMC")
        ax.set_xscale("log")
        ax.set_xticks([1 / h for h in WIDTHS], [f"{1 / h:g}" for h in WIDTHS])
        ax.minorticks_off()
        ax.set_xlabel("Kn = lambda/H")
        ax.set_title(label)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"dry granular Couette flow, thermal walls (chi = 1, T_w* = {TW:g}), "
                 f"e = {E}, phi = {PHI}")
    fig.tight_layout()
    fig.savefig(out / "slip_vs_knudsen.png", dpi=100)


if __name__ == "__main__":
    main()
