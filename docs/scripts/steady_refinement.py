"""Does the steady solution converge under grid refinement? (docs/stability.md §6)

    PYTHONPATH=src python docs/scripts/steady_refinement.py [--quick]

Runs the steady pipeline (coarse pseudo-transient Newton, then Newton with grid sequencing)
with ``refinement_check = False`` up to N = 3200 (suspension case) and N = 1536 (dry thermal
walls) for G13, G14 and R14, and prints per grid level: the change from the previous level
in the channel's central half (:func:`granhydro.couette.refinement.refinement_change`; the
quantity the refinement check of ``granhydro run`` watches), its ratio to the previous
change, the central half's largest |u_y| over the thermal speed (the check's second signature),
the centre T* and P_xx, the wall slip ``u_w - u_x(wall)`` (linear extrapolation), Newton
iterations and wall time; also the narrow (H = 5 lambda)
channels of cases/sweep_knudsen_stokes.toml at St = 7 and 20, up to N = 256. Writes
docs/data/steady_refinement.csv and docs/figures/steady_refinement.png (u_y and P_xx near
the centre: u_y vanishes in the continuum, so what it shows is discretisation).
``--quick``: the suspension case at G14 and R14 up to N = 800 only. ``--dry``: the dry
thermal-wall rows only (G13, G14, R14 up to N = 1536; writes ``steady_refinement_dry.*``).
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

from granhydro import inspection  # noqa: E402
from granhydro.case import load_case  # noqa: E402
from granhydro.couette import newton  # noqa: E402
from granhydro.couette.drivers import steady_state  # noqa: E402
from granhydro.errors import GranhydroError  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def levels_of(case_name: str, level: str, N: int, H_lambda: float | None = None,
              St: float | None = None):
    """Each Newton level's (N, state, iterations, wall time) and the pipeline's summary."""
    case = load_case(ROOT / "cases" / f"{case_name}.toml")
    m = dataclasses.replace(case.model, level=level, N=N)
    if H_lambda is not None:
        m = dataclasses.replace(m, H=H_lambda * m.mean_free_path, St=St)
    steady_state(dataclasses.replace(m, N=100), T_star=case.T_star,
                 refinement_check=False)   # compile / load the kernels
    out = []
    orig = newton.newton_steady

    def recording(model, U0, **kw):
        t0 = time.perf_counter()
        res = orig(model, U0, **kw)
        out.append((model.N, res.state, res.iterations, time.perf_counter() - t0))
        return res

    newton.newton_steady = recording
    error = None
    try:
        steady_state(m, T_star=case.T_star, refinement_check=False)
    except GranhydroError as exc:   # e.g. Newton fails on the finest grid
        error = str(exc).split(":")[0]
    finally:
        newton.newton_steady = orig
    by_N = {}     # the coarse grid runs twice (pseudo-transient start, Newton): keep the last
    for n, U, it, wall in out:
        _, _, it0, wall0 = by_N.get(n, (n, U, 0, 0.0))
        by_N[n] = (n, U, it0 + it, wall0 + wall)
    return case, m, sorted(by_N.values(), key=lambda r: r[0]), error


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--dry", action="store_true", help="the dry thermal-wall rows only")
    args = ap.parse_args(argv)
    from granhydro.couette.refinement import refinement_change, transverse_velocity

    dry = [("couette_dry_thermal", lev, 1536) for lev in ("G13", "G14", "R14")]
    runs = ([("couette_suspension", "G14", 800), ("couette_suspension", "R14", 800)]
            if args.quick else dry if args.dry else
            [("couette_suspension", lev, 3200) for lev in ("G13", "G14", "R14")] + dry)
    # narrow channels of cases/sweep_knudsen_stokes.toml (H = 5 lambda): slow convergence,
    # not standing waves (u_y shrinks)
    narrow = [] if args.quick or args.dry else [("couette_suspension", "G14", 256, 5.0, St)
                                    for St in (7.0, 20.0)]
    rows = []
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    print("case level N dy/lambda change ratio u_y centre_T* centre_P_xx slip iterations "
          "wall_s")
    for col, level in enumerate(("G13", "G14", "R14")):
        for case_name, lev, N, *narrowed in runs + (narrow if level == "G14" else []):
            if lev != level:
                continue
            case, m, out, error = levels_of(case_name, level, N, *narrowed)
            if narrowed:
                case_name = f"{case_name}_H{narrowed[0]:g}_St{narrowed[1]:g}"
            prev, last = None, None
            for n, U, it, wall in out:
                change = ratio = float("nan")
                if prev is not None:
                    change, _ = refinement_change(prev[1], U, m.fields, m.periodic)
                    ratio = change / last if last else float("nan")
                    last = change
                y = (np.arange(n) + 0.5) * m.H / n - m.H / 2
                prof = {f: U[i] for i, f in enumerate(m.fields)}
                prof["y"] = y
                c = inspection.centre(prof)
                pxx = U[m.fields.index("P_xx"), n // 2 - 1:n // 2 + 1].mean()
                dyl = m.H / n / m.mean_free_path
                uy = transverse_velocity(U, m.fields, m.periodic)
                # u_w - u_x at the upper wall, u_x extrapolated linearly from the two wall cells
                slip = m.wall_velocity - (1.5 * U[1, -1] - 0.5 * U[1, -2])
                rows.append(dict(case=case_name, level=level, N=n, dy_lambda=dyl, change=change,
                                 ratio=ratio, u_y=uy, T_star=c["T_star"], P_xx=pxx, slip=slip,
                                 iterations=it, wall=wall))
                print(f"{case_name} {level} {n} {dyl:.4g} {change:.3g} {ratio:.3g} {uy:.3g} "
                      f"{c['T_star']:.6g} {pxx:.6g} {slip:.6g} {it} {wall:.3f}", flush=True)
                if case_name == "couette_suspension" and n >= 200:
                    for row, f in enumerate(("u_y", "P_xx")):
                        axes[row, col].plot(y / m.mean_free_path, U[m.fields.index(f)],
                                            lw=0.8, label=f"N = {n}")
                        axes[row, col].set_title(f"{level}: {f}")
                prev = (n, U)
            if error:
                print(f"{case_name} {level}: stopped: {error}")
    for ax in axes[-1]:
        ax.set_xlabel("y / lambda")
        ax.set_xlim(-4, 4)
    axes[0, 1].legend(fontsize=7)
    fig.suptitle("steady solutions of the suspension case near the centre, by grid (u_y = 0 in "
                 "the continuum)")
    fig.tight_layout()
    name = ("steady_refinement_quick" if args.quick else "steady_refinement_dry" if args.dry
            else "steady_refinement")
    fig.savefig(ROOT / "docs" / "figures" / f"{name}.png", dpi=90)
    with open(ROOT / "docs" / "data" / f"{name}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
