"""G14 and R14 against the particles over the channel width and the Stokes number
(docs/results.md, "The map by accuracy").

    PYTHONPATH=src python docs/scripts/knudsen_stokes_accuracy.py [--table SWEEP.h5]

Reads the table of ``granhydro sweep cases/sweep_knudsen_stokes_auto.toml`` (default
``cases/runs/sweep_knudsen_stokes_auto.h5``; about 6 min on 2 cores, most points run the
DSMC): every point's run file holds, in its ``model_error`` attribute, the centre T*, mu*, N1
and wall slip of the rungs G14 and R14 (or the error that refused them) and of the DSMC that
was chosen.  Writes ``docs/data/knudsen_stokes_accuracy.csv`` (one row per point and level)
and ``docs/figures/knudsen_stokes_accuracy.png`` (relative error of centre T* and mu* of G14
and R14 against the DSMC, over H/lambda, one line per St; refused points left out) and
prints the markdown table of docs/results.md.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
QUANTITIES = ("T_star", "mu_star", "N1", "slip")


def collect(table: Path) -> list[dict]:
    """One row per point and level: H, St, level, the four centre values (NaN if refused),
    the DSMC's estimate (its largest relative standard error), the point's wall time."""
    from granhydro.inspection import stored_model_error
    from granhydro.results import load_run
    from granhydro.sweep.run import load_table

    cols = load_table(table)["columns"]
    rows = []
    for i in range(cols["point"].size):
        me = stored_model_error(load_run(str(cols["run_file"][i])).attrs)
        for rung in me["levels"]:
            vals = rung.get("centre", {})
            rows.append({"H_lambda": float(cols["H_lambda"][i]), "St": float(cols["St"][i]),
                         "level": rung["level"],
                         **{q: float(vals.get(q, math.nan)) for q in QUANTITIES},
                         "estimate": me["estimate"] if rung["level"] == me["chosen"] else
                         math.nan,
                         "refused": rung.get("error", "")[:80]})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--table", type=Path,
                    default=ROOT / "cases" / "runs" / "sweep_knudsen_stokes_auto.h5")
    args = ap.parse_args()
    rows = collect(args.table)
    out = ROOT / "docs" / "data" / "knudsen_stokes_accuracy.csv"
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    ref = {(r["H_lambda"], r["St"]): r for r in rows if r["level"] == "DSMC"}
    err = {}
    for r in rows:
        d = ref[(r["H_lambda"], r["St"])]
        if r["level"] != "DSMC":
            err[(r["level"], r["H_lambda"], r["St"])] = {
                "T_star": r["T_star"] / d["T_star"] - 1.0,
                "mu_star": r["mu_star"] / d["mu_star"] - 1.0,
                "N1": r["N1"] - d["N1"], "slip": r["slip"] / d["slip"] - 1.0}

    def cell(lv, H, St, q):
        e = err.get((lv, H, St), {}).get(q, math.nan)
        if math.isnan(e):
            return "refused"
        return f"{e:+.3f}" if q == "N1" else f"{e:+.1%}".replace("%", " %")

    print("| H/λ | St | T*: G14 / R14 | DSMC T* (estimate) | μ*: G14 / R14 | DSMC μ* | "
          "N1: G14 / R14 (difference) | DSMC N1 | slip: G14 / R14 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (H, St), d in sorted(ref.items()):
        pair = {q: f"{cell('G14', H, St, q)} / {cell('R14', H, St, q)}"
                for q in ("T_star", "mu_star", "N1", "slip")}
        pair = {q: "refused" if v == "refused / refused" else v for q, v in pair.items()}
        print(f"| {H:g} | {St:g} | {pair['T_star']} | {d['T_star']:.1f} (±"
              f"{d['estimate']:.1%}) | {pair['mu_star']} | {d['mu_star']:.3f} | "
              f"{pair['N1']} | {d['N1']:.3f} | {pair['slip']} |".replace("%)", " %)"))
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(9.5, 3.8))
    Hs = sorted({k[1] for k in err})
    for ax, q, name in zip(axs, ("T_star", "mu_star"), ("centre T*", "centre μ*")):
        for St, c in zip(sorted({k[2] for k in err}), ("C0", "C1", "C2")):
            for lv, ls in (("G14", "--"), ("R14", "-")):
                y = [100 * err.get((lv, H, St), {}).get(q, math.nan) for H in Hs]
                ax.plot(Hs, y, ls, marker="o", color=c, label=f"{lv}, St = {St:g}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xscale("log")
        ax.set_xticks(Hs, [f"{H:g}" for H in Hs])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("H / λ")
        ax.set_ylabel(f"{name}: level / DSMC − 1 (%)")
        ax.set_title(name)
    axs[0].legend(fontsize=7, ncol=2)
    fig.suptitle("Suspension between specular walls (e = 0.9, φ = 0.01, N = 200): moment "
                 "levels against the DSMC; refused points left out", fontsize=9)
    fig.tight_layout()
    png = ROOT / "docs" / "figures" / "knudsen_stokes_accuracy.png"
    fig.savefig(png, dpi=100)
    print(f"wrote {out} and {png}")


if __name__ == "__main__":
    main()
