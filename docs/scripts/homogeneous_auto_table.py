"""Does the "auto" estimate of uniform shear bracket the true (DSMC) error?

    PYTHONPATH=src python docs/scripts/homogeneous_auto_table.py

For every stored Boltzmann-level DSMC state of uniform shear (docs/data/dsmc_homogeneous_shear.csv,
docs/data/aniso_dsmc_shear.csv: 4000 particles, t_average = 2000/gamma_dot, steady states only)
and accuracy 0.02 and 0.05, :func:`granhydro.auto_shear.steady_shear_auto` without the
DSMC escalation (``dsmc=False``): the chosen level, its estimate, and its true error, the
largest relative deviation of T*, mu*, N1 from the DSMC; a state where no pair of levels
agrees would escalate to the DSMC (its estimate is then the DSMC's own standard error).
Writes docs/data/homogeneous_auto.csv and prints a Markdown table (a few seconds).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from granhydro.auto_level import relative_difference
from granhydro.errors import GranhydroError
from granhydro.auto_shear import QUANTITIES, steady_shear_auto

DATA = Path(__file__).resolve().parents[1] / "data"
SOURCES = ("dsmc_homogeneous_shear.csv", "aniso_dsmc_shear.csv")
ACCURACIES = (0.02, 0.05)


def dsmc_states() -> list[dict]:
    rows = []
    for name in SOURCES:
        with open(DATA / name) as f:
            for r in csv.DictReader(f):
                if r["state"] != "steady" or r["enskog_shift"] != "False":
                    continue
                rows.append({"e": float(r["e"]), "St": float(r["St"]), "phi": float(r["phi"]),
                             **{q: float(r[q]) for q in QUANTITIES}})
    return sorted(rows, key=lambda r: (r["e"], -r["St"]))


def main() -> None:
    out = []
    for s in dsmc_states():
        for acc in ACCURACIES:
            row = {"e": s["e"], "St": s["St"], "phi": s["phi"], "accuracy": acc}
            try:
                r = steady_shear_auto(s["e"], s["St"], s["phi"], accuracy=acc, dsmc=False)
            except GranhydroError:
                row.update(chosen="DSMC (escalates)", estimate=math.nan, true_error=math.nan,
                           bracketed="")
            else:
                true = relative_difference(r.values, s, QUANTITIES)
                row.update(chosen=r.chosen, estimate=r.model_error.estimate, true_error=true,
                           bracketed=true <= r.model_error.estimate)
            out.append(row)
    with open(DATA / "homogeneous_auto.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]))
        w.writeheader()
        w.writerows(out)
    print("| e | St | accuracy | chosen | estimate | true error (DSMC) | bracketed |")
    print("|---|---|---|---|---|---|---|")
    for r in out:
        est = "" if math.isnan(r["estimate"]) else f"{100 * r['estimate']:.2f} %"
        tru = "" if math.isnan(r["true_error"]) else f"{100 * r['true_error']:.2f} %"
        br = {True: "yes", False: "**no**", "": ""}[r["bracketed"]]
        print(f"| {r['e']:g} | {r['St']:g} | {r['accuracy']:g} | {r['chosen']} | {est} | {tru} "
              f"| {br} |")


if __name__ == "__main__":
    main()
