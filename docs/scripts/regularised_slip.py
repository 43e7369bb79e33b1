"""Wall slip, temperature jump, wall shear stress and centre T* of R14 against Kn
(docs/regularised.md §6).

    PYTHONPATH=src python docs/scripts/regularised_slip.py [--per-lambda 8] [--walls kinetic]

The dry thermal-wall problem of cases/make_slip_vs_knudsen.py (e = 0.9, St = inf,
phi = 0.01, Maxwell walls chi = 1, T_w* = 1000, dy = lambda/8, H/lambda = 2.5 ... 20):
steady states of G14/second and R14/second, beside the DSMC rows of the shipped
docs/figures/slip_vs_knudsen.csv (no particles are run here).  Wall values as in that script
(linear extrapolation of the last two cells to the upper wall). ``--per-lambda n``: grids of
dy = lambda/n instead (steady pipeline with grid sequencing, no refinement check), e.g. 32
and 64 for the grid-converged values.  ``--walls kinetic``: R14 with the kinetic (R13-type)
wall conditions of its regularised moments (``walls.regularised = "kinetic"``,
docs/regularised.md §3) instead of the Grad-type ones; G14 is unchanged.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "cases"))

from granhydro.couette.drivers import steady_state  # noqa: E402
from granhydro.couette.model import CouetteModel  # noqa: E402
from make_slip_vs_knudsen import E, PHI, TW, WIDTHS, _wall_values  # noqa: E402

KEYS = ("slip", "T_jump", "wall_shear", "T_centre")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-lambda", type=int, default=8, help="cells per mean free path")
    ap.add_argument("--walls", choices=("grad", "kinetic"), default="grad",
                    help="R14's wall condition of m, R, Y (docs/regularised.md §3)")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    rows = list(csv.DictReader(open(ROOT / "docs" / "figures" / "slip_vs_knudsen.csv")))
    dsmc = {float(r["H_lambda"]): r for r in rows if r["method"] == "DSMC"}
    lam = CouetteModel(phi=PHI).mean_free_path
    print("Kn | quantity | DSMC | G14/second | R14/second")
    for Hl in WIDTHS:
        N = int(round(args.per_lambda * Hl))
        got = {}
        for level in ("G14", "R14"):
            m = CouetteModel(level=level, sources="second", e=E, St=math.inf, phi=PHI,
                             H=Hl * lam, N=N, walls="maxwell", chi=1.0, T_w_star=TW,
                             wall_regularised=args.walls if level == "R14" else "grad")
            U = steady_state(m, T_star=TW, t_relax=600.0,
                             refinement_check=args.per_lambda == 8).state
            T = (U[3] + U[4] + U[5]) / (3 * U[0])
            slip, jump, tau = _wall_values(None, U[1], T, U[6], m.wall_velocity)
            got[level] = dict(zip(KEYS, (slip, jump, tau, T[N // 2 - 1: N // 2 + 1].mean())))
        d = dsmc[Hl]
        for k in KEYS:
            ref, err = float(d[k]), float(d[f"{k}_err"])
            print(f"{1 / Hl:g} | {k} | {ref:.4g} ± {err:.2g} | "
                  + " | ".join(f"{got[lv][k]:.4g} ({got[lv][k] / ref - 1:+.1%})"
                               for lv in ("G14", "R14")), flush=True)


if __name__ == "__main__":
    main()
