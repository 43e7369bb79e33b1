"""``model.level = "auto"`` on the shipped Couette cases against their DSMC twins
(docs/regularised.md, "Choosing the level by accuracy").

    PYTHONPATH=src python docs/scripts/auto_level_cases.py [--accuracy 0.02 0.1] [--case NAME]

For each case and accuracy: ``granhydro run CASE --model auto`` (the case's own grid), then
the levels run, the estimate, the chosen level, the wall time of the whole command, and the
true error of the stored result against the DSMC reference profiles of docs/data/dsmc_*.csv
(centre T*, mu*, N1 with the centre of :func:`granhydro.inspection.centre` and the mean wall
slip, all computed from the reference profiles with the same functions as the run's).  Prints
one markdown row per run.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granhydro import inspection, units
from granhydro.auto_level import QUANTITIES
from granhydro.inspection import stored_model_error
from granhydro.cli import main as cli
from granhydro.geometry import get_geometry
from granhydro.results import load_run

ROOT = Path(__file__).resolve().parents[2]
CASES = {"couette_suspension": "dsmc_couette_suspension.csv",
         "couette_dry_thermal": "dsmc_couette_dry_thermal.csv"}


def reference(csv_name: str) -> dict[str, float]:
    """Centre T*, mu*, N1 and mean wall slip of a DSMC reference CSV (one row per cell)."""
    with open(ROOT / "docs" / "data" / csv_name) as fh:
        rows = list(csv.DictReader(fh))
    col = {k: np.array([float(r[k]) for r in rows]) for k in
           ("y", "rho", "u_x", "P_xx", "P_yy", "P_zz", "P_xy", "T_star", "T_star_err")}
    c = inspection.centre(col)
    r0 = rows[0]
    geo = get_geometry("couette", walls=r0["walls"], chi=float(r0["chi"]),
                       T_w_star=float(r0["T_w_star"]))
    s = geo.wall_slip(col["y"], col["u_x"], float(r0["H"]), units.GAMMA_DOT_REDUCED)
    n = col["y"].size
    idx = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
    return {"T_star": c["T_star"], "mu_star": c["mu_star"], "N1": c["N1"],
            "slip": 0.5 * (abs(s["lower"]) + abs(s["upper"])),
            "T_star_err": float(np.mean(col["T_star_err"][idx]))}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--accuracy", type=float, nargs="+", default=[0.02, 0.1])
    ap.add_argument("--case", choices=list(CASES), nargs="+", default=list(CASES))
    args = ap.parse_args()
    print("| case | accuracy | levels run (difference to the one before) | estimate | chosen "
          "| wall time | true error T*, mu*, N1, slip (max) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.case:
            ref = reference(CASES[name])
            print(f"<!-- {name} DSMC reference: "
                  + ", ".join(f"{q} {ref[q]:.5g}" for q in (*QUANTITIES, "T_star_err"))
                  + " -->", file=sys.stderr)
            for acc in args.accuracy:
                tmpcase = Path(tmp) / f"{name}_{acc}.toml"
                text = (ROOT / "cases" / f"{name}.toml").read_text()
                tmpcase.write_text(text.replace("[model]", f"[model]\naccuracy = {acc}", 1))
                out = Path(tmp) / f"{name}_{acc}.h5"
                t0 = time.perf_counter()
                rc = cli(["run", str(tmpcase), "--model", "auto", "--out", str(out),
                          "--no-plot", "--quiet"])
                wall = time.perf_counter() - t0
                if rc:
                    print(f"| {name} | {acc:g} | failed (exit {rc}) | | | {wall:.1f} s | |")
                    continue
                me = stored_model_error(load_run(out).attrs)
                got = me["levels"][-1]["centre"] if me["chosen"] == "DSMC" else next(
                    r["centre"] for r in me["levels"] if r["level"] == me["chosen"])
                err = {q: abs(got[q] / ref[q] - 1.0) for q in QUANTITIES}
                rungs = ", ".join(
                    r["level"] + (" (failed)" if r.get("error") else "")
                    + (f" ({r['difference']:.3f})" if r.get("difference") is not None else "")
                    for r in me["levels"])
                errs = ", ".join(f"{err[q]:.3f}" for q in QUANTITIES)
                print(f"| {name} | {acc:g} | {rungs} | {me['estimate']:.4f} | {me['chosen']} | "
                      f"{wall:.1f} s | {errs} ({max(err.values()):.3f}) |")
                print(json.dumps(me), file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
