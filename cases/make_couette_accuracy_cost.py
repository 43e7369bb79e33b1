"""Speed against accuracy for the main job: every level x grid x solver, and the DSMC.

    python cases/make_couette_accuracy_cost.py [--out docs/figures] [--quick]

For the shipped main case (``cases/couette_suspension.toml``: G14/second, e = 0.9, St = 10,
specular walls, H = 20 lambda) and the dry thermal-wall case (``cases/couette_dry_thermal.toml``:
St = inf, Maxwell walls at T_w* = 1000, H = 10 lambda):

- every registered level with the case's sources x N in {25, 50, 100, 200, 400} x solver
  (the steady pipeline; IMEX time marching where the grid check allows it), timed in a warm
  process (compiled kernels loaded; a command adds about a second of start-up);
- the DSMC at n_particles in {1250, 2500, 5000, 10000}, each averaged over 100, 200, 400
  and 800 strain units after the case's transient (prefixes of one run's time-ordered
  blocks, costed by the share of the run's steps they need).

Errors are relative RMS errors of the temperature profile T*(y) (P_xy and N1 errors are in
the CSV too), measured two ways: against the DSMC reference profile of
``docs/data/dsmc_couette_<case>.csv`` (model + discretisation error; that profile's own
statistical error is ~0.3 %), and against the same level's steady solution at N = 800 (the
discretisation error alone), or at the finest grid where the level's steady solution still
converges under refinement (N = 400 for G13/G14 on the suspension case, whose N = 800
solution the refinement check refuses: docs/stability.md §6).
DSMC rows are measured against the reference DSMC run (their statistical error).

Writes ``couette_accuracy_cost.{csv,png}`` (and prints the cheapest setting that reaches
1, 5 and 10 % against DSMC per case) and ``cost_scaling.{csv,png}``: wall time of the
steady pipeline against N (R14 on N = 100 ... 3200; G14 up to the grid where its steady
solution stops converging) and of IMEX time marching, with the fitted log-log slopes.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro.case import load_case  # noqa: E402
from granhydro.couette.drivers import steady_state, time_march  # noqa: E402
from granhydro.couette.refinement import NotGridConvergedError  # noqa: E402
from granhydro.couette.stability import check_grid  # noqa: E402
from granhydro.errors import GranhydroError  # noqa: E402
from granhydro.levels import all_levels  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = {"suspension": ("couette_suspension.toml", "dsmc_couette_suspension.csv"),
         "dry_thermal": ("couette_dry_thermal.toml", "dsmc_couette_dry_thermal.csv")}
NS = (25, 50, 100, 200, 400)
N_CONVERGED = 800
PARTICLES = (1250, 2500, 5000, 10000)
AVERAGING = (100.0, 200.0, 400.0, 800.0)
SCALING_NS = (100, 200, 400, 800, 1600, 3200)
MARKERS = {"steady": "o", "imex": "s"}


def _profiles(U: np.ndarray) -> dict[str, np.ndarray]:
    """T*, P_xy and N1 of primitive fields (reduced units: (gamma_dot sigma/2)^2 = 1)."""
    tr = U[3] + U[4] + U[5]
    return {"T": tr / (3 * U[0]), "P_xy": U[6], "N1": 3 * (U[3] - U[4]) / tr}


def _errors(y: np.ndarray, prof: dict, y_ref: np.ndarray, ref: dict) -> dict[str, float]:
    """Relative RMS errors of T and P_xy, absolute RMS error of N1, on the reference's y."""
    out = {}
    for k in ("T", "P_xy", "N1"):
        m = np.interp(y_ref, y, prof[k])
        d = np.sqrt(np.mean((m - ref[k]) ** 2))
        out[f"err_{k}"] = d if k == "N1" else d / np.sqrt(np.mean(ref[k] ** 2))
    return out


def _read_dsmc(path: Path) -> tuple[np.ndarray, dict, dict]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k not in ("case", "walls")}
    U = np.array([col[k] for k in ("rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy")])
    return col["y"], _profiles(U), rows[0]


def _moment_runs(case, y_ref, ref, quick: bool) -> list[dict]:
    rows = []
    for spec in all_levels():
        # the case's source order where the level has it, else the level's default
        # ("exact" for the anisotropic levels)
        sources = case.model.sources if case.model.sources in spec.sources else spec.sources[-1]
        base = dataclasses.replace(case.model, level=spec.name, sources=sources)
        try:
            steady_state(dataclasses.replace(base, N=NS[0]), T_star=case.T_star)
        except GranhydroError as exc:
            # e.g. G10 between specular walls: without heat conduction no steady state
            print(f"  {spec.name}: no steady state on the coarsest grid, level skipped "
                  f"({exc})"[:200])
            continue
        n_conv = N_CONVERGED
        try:
            try:
                conv = steady_state(dataclasses.replace(base, N=n_conv), T_star=case.T_star)
            except NotGridConvergedError:   # G13/G14: the finest grid that still converges
                n_conv //= 2
                print(f"  {spec.name}: not grid-converged at N = {N_CONVERGED}, reference "
                      f"N = {n_conv}")
                conv = steady_state(dataclasses.replace(base, N=n_conv), T_star=case.T_star)
        except GranhydroError as exc:
            print(f"  {spec.name}: no steady solution at N = {n_conv} ({exc})"[:160])
            conv = None
        for N in NS[:3] if quick else NS:
            m = dataclasses.replace(base, N=N)
            solvers = ["steady"]
            # time marching for the Grad levels only: R14's explicit diffusion limit and A14's
            # per-cell production cost make a march to steady state take hours
            marches = spec.family == "grad" and not spec.options.get("regularised", False)
            try:
                if marches:
                    check_grid(m) if not spec.hyperbolic_in_shear else None
                if marches and N <= 100:  # CFL-bound: seconds at N = 50, minutes at 400
                    solvers.append("imex")
            except GranhydroError:
                pass
            for solver in solvers:
                t0 = time.perf_counter()
                try:
                    if solver == "steady":
                        s = steady_state(m, T_star=case.T_star)
                    else:
                        s = time_march(m, t_end=2000.0, interval=5.0, tolerance=1e-8,
                                       T_star=case.T_star, solver="imex")
                        if "steady" not in s.stop_reason:
                            raise GranhydroError(s.stop_reason)
                except GranhydroError as exc:
                    print(f"  {spec.name} N={N} {solver}: failed ({exc})"[:160])
                    continue
                wall = time.perf_counter() - t0
                y = (np.arange(N) + 0.5) * m.dy - m.H / 2
                prof = _profiles(s.state)
                row = {"level": spec.name, "solver": solver, "N": N, "n_particles": "",
                       "t_average": "", "wall_s": wall,
                       "N_converged": n_conv if conv is not None else ""}
                row.update({f"{k}_vs_dsmc": v for k, v in _errors(y, prof, y_ref, ref).items()})
                if conv is not None:
                    yc = (np.arange(n_conv) + 0.5) * m.H / n_conv - m.H / 2
                    pc = _profiles(conv.state)
                    row.update({f"{k}_vs_converged": v
                                for k, v in _errors(y, prof, yc, pc).items()})
                rows.append(row)
                print(f"  {spec.name:4s} N={N:4d} {solver:6s} {wall:7.3f} s  T error vs DSMC "
                      f"{row['err_T_vs_dsmc']:.2%}, vs N={n_conv} "
                      f"{row.get('err_T_vs_converged', math.nan):.2%}", flush=True)
    return rows


def _dsmc_runs(case, y_ref, ref, meta, quick: bool) -> list[dict]:
    from granhydro.dsmc.couette import run_couette

    m = case.model
    rows = []
    parts = PARTICLES[:2] if quick else PARTICLES
    t_tr = float(meta["t_transient"])
    run_couette(m.e, m.St, m.phi, m.H, int(meta["N"]), walls=m.walls, chi=m.chi,  # compile
                T_w_star=m.T_w_star, T0_star=case.T_star, n_particles=200,
                dt=float(meta["dt"]), t_transient=1.0, t_average=2.0, on_unsteady="return")
    for k, n_p in enumerate(parts):
        t_av = AVERAGING[-1] / (8 if quick else 1)
        res = run_couette(m.e, m.St, m.phi, m.H, int(meta["N"]), walls=m.walls, chi=m.chi,
                          T_w_star=m.T_w_star, T0_star=case.T_star, n_particles=n_p,
                          dt=float(meta["dt"]), t_transient=t_tr, t_average=t_av,
                          seed=7000 + 17 * k, on_unsteady="return")
        wall = res.diagnostics["wall_time"]
        B = res.blocks                        # (n_blocks, 10, cells), time-ordered
        nb = B.shape[0]
        t_total = t_tr + t_av
        for t_a in AVERAGING:
            t_a = t_a / (8 if quick else 1)
            kb = max(1, int(round(nb * t_a / t_av)))
            U = B[:kb].mean(axis=0)[:7]
            prof = _profiles(U)
            row = {"level": "DSMC", "solver": "dsmc", "N": int(meta["N"]), "n_particles": n_p,
                   "t_average": t_a, "wall_s": wall * (t_tr + kb / nb * t_av) / t_total}
            row.update({f"{k2}_vs_dsmc": v
                        for k2, v in _errors(res.y, prof, y_ref, ref).items()})
            rows.append(row)
            print(f"  DSMC n={n_p:6d} t_av={t_a:5.0f} {row['wall_s']:7.2f} s  T error vs "
                  f"reference {row['err_T_vs_dsmc']:.2%}", flush=True)
    return rows


def _old_dsmc_rows(path: Path) -> dict[str, list[dict]]:
    """The DSMC rows of a previous run's CSV, per case (``--reuse-dsmc``)."""
    if not path.exists():
        raise SystemExit(f"--reuse-dsmc: {path} does not exist; run without it first")
    out: dict[str, list[dict]] = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["level"] != "DSMC":
                continue
            row = {k: (float(v) if v not in ("", None) and k not in ("case", "level", "solver")
                       else v) for k, v in r.items() if v != ""}
            row["N"], row["n_particles"] = int(row["N"]), int(row["n_particles"])
            out.setdefault(r["case"], []).append(row)
    return out


def _cheapest(rows: list[dict], key: str = "err_T_vs_dsmc") -> dict[float, dict | None]:
    out = {}
    for thr in (0.01, 0.05, 0.10):
        ok = [r for r in rows if r.get(key, math.inf) <= thr]
        out[thr] = min(ok, key=lambda r: r["wall_s"]) if ok else None
    return out


def _describe(r: dict | None) -> str:
    if r is None:
        return "none reaches it"
    if r["level"] == "DSMC":
        return (f"DSMC, {r['n_particles']} particles, t_average {r['t_average']:g} "
                f"({r['wall_s']:.2f} s)")
    return f"{r['level']} N={r['N']} {r['solver']} ({r['wall_s'] * 1e3:.0f} ms)"


def _scaling(case, out: Path, quick: bool) -> None:
    m = case.model
    rows = []
    for level in ("G14", "R14"):
        ml = dataclasses.replace(m, level=level)
        steady_state(dataclasses.replace(ml, N=100), T_star=case.T_star)   # load the kernels
        for N in SCALING_NS[:3] if quick else SCALING_NS:
            mm = dataclasses.replace(ml, N=N)
            best = math.inf
            try:
                for _ in range(1 if N >= 800 else 3):
                    t0 = time.perf_counter()
                    steady_state(mm, T_star=case.T_star)
                    best = min(best, time.perf_counter() - t0)
            except NotGridConvergedError:
                print(f"  steady {level} N={N:5d}: refused (not grid-converged)", flush=True)
                break
            except GranhydroError as exc:   # e.g. Newton fails on the finest grid
                print(f"  steady {level} N={N:5d}: failed ({str(exc)[:90]})", flush=True)
                break
            rows.append({"solver": f"steady {level}", "N": N, "wall_s": best})
            print(f"  steady {level} N={N:5d}: {best:.3f} s", flush=True)
    for N in (25, 50, 90):
        t0 = time.perf_counter()
        time_march(dataclasses.replace(m, N=N), t_end=5000.0, interval=5.0, tolerance=1e-8,
                   T_star=case.T_star, solver="imex")
        rows.append({"solver": "imex G14", "N": N, "wall_s": time.perf_counter() - t0})
        print(f"  imex G14 N={N:5d}: {rows[-1]['wall_s']:.3f} s", flush=True)
    with open(out / "cost_scaling.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    fig, ax = plt.subplots(figsize=(6, 4.3))
    for solver, mk in (("steady G14", "o-"), ("steady R14", "^-"), ("imex G14", "s--")):
        pts = [r for r in rows if r["solver"] == solver]
        N = np.array([r["N"] for r in pts], dtype=float)
        t = np.array([r["wall_s"] for r in pts])
        sel = N >= (100 if solver.startswith("steady") else 0)
        slope = np.polyfit(np.log(N[sel]), np.log(t[sel]), 1)[0]
        ax.loglog(N, t, mk, label=f"{solver}: slope {slope:.2f}")
        print(f"  {solver}: log-log slope {slope:.2f} over N = {int(N[sel][0])} .. {int(N[sel][-1])}")
    ax.set_xlabel("N (H = 20 lambda)")
    ax.set_ylabel("wall time [s] (warm process)")
    ax.set_title("couette_suspension: cost against grid size")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "cost_scaling.png", dpi=100)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    ap.add_argument("--quick", action="store_true", help="smoke test: fewer grids, short DSMC")
    ap.add_argument("--reuse-dsmc", action="store_true",
                    help="take the DSMC rows of the existing couette_accuracy_cost.csv "
                         "instead of running the DSMC again (moment levels only)")
    ap.add_argument("--no-scaling", action="store_true", help="skip the cost-scaling figure")
    ap.add_argument("--only-scaling", action="store_true",
                    help="only the cost-scaling figure (cost_scaling.{csv,png})")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.only_scaling:
        _scaling(load_case(ROOT / "cases" / CASES["suspension"][0]), out, a.quick)
        return
    old_dsmc = _old_dsmc_rows(out / "couette_accuracy_cost.csv") if a.reuse_dsmc else {}
    all_rows = []
    summary = {}
    for name, (case_file, ref_file) in CASES.items():
        case = load_case(ROOT / "cases" / case_file)
        y_ref, ref, meta = _read_dsmc(ROOT / "docs" / "data" / ref_file)
        steady_state(dataclasses.replace(case.model, N=25), T_star=case.T_star)  # load kernels
        print(f"{name}: moment solvers", flush=True)
        rows = _moment_runs(case, y_ref, ref, a.quick)
        print(f"{name}: DSMC", flush=True)
        rows += old_dsmc.get(name) if a.reuse_dsmc else _dsmc_runs(case, y_ref, ref, meta,
                                                                  a.quick)
        for r in rows:
            r["case"] = name
        all_rows += rows
        summary[name] = _cheapest(rows)
    cols = ["case", "level", "solver", "N", "n_particles", "t_average", "wall_s",
            "N_converged"] + [
        f"err_{k}_vs_{w}" for w in ("dsmc", "converged") for k in ("T", "P_xy", "N1")]
    with open(out / "couette_accuracy_cost.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(all_rows)
    colours = {s.name: f"C{i}" for i, s in enumerate(all_levels())}
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    for i, name in enumerate(CASES):
        rows = [r for r in all_rows if r["case"] == name]
        for j, (key, title) in enumerate((("err_T_vs_dsmc", "against DSMC"),
                                          ("err_T_vs_converged",
                                           "against the finest grid-converged N "
                                           f"({N_CONVERGED}; G13/G14: {N_CONVERGED // 2})"))):
            ax = axes[i, j]
            for lev in colours:
                for solver, mk in MARKERS.items():
                    pts = [r for r in rows if r["level"] == lev and r["solver"] == solver
                           and key in r]
                    if not pts:
                        continue
                    ax.loglog([r["wall_s"] for r in pts], [r[key] for r in pts], mk + "-",
                              color=colours[lev], label=f"{lev} {solver}", ms=5)
                    for r in pts:
                        ax.annotate(str(r["N"]), (r["wall_s"], r[key]), fontsize=6,
                                    textcoords="offset points", xytext=(3, 3))
            if j == 0:
                for n_p in sorted({r["n_particles"] for r in rows if r["level"] == "DSMC"}):
                    pts = [r for r in rows if r["level"] == "DSMC" and r["n_particles"] == n_p]
                    ax.loglog([r["wall_s"] for r in pts], [r[key] for r in pts], "k^:",
                              alpha=0.3 + 0.7 * n_p / max(PARTICLES), ms=5,
                              label=f"DSMC {n_p} particles (t_av 100-800)")
                for thr in (0.01, 0.05, 0.10):
                    ax.axhline(thr, color="grey", lw=0.6, ls="--")
            ax.set_xlabel("wall time [s] (warm process)")
            ax.set_ylabel("relative RMS error of T*(y)")
            ax.set_title(f"{name}: {title}")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=6, ncol=2)
    fig.suptitle("Accuracy against cost of the main Couette job (labels: N)")
    fig.tight_layout()
    fig.savefig(out / "couette_accuracy_cost.png", dpi=100)
    for name, s in summary.items():
        print(f"{name}: cheapest setting within " + "; ".join(
            f"{int(thr * 100)} % of DSMC: {_describe(r)}" for thr, r in s.items()))
    if a.no_scaling:
        return
    print("cost scaling (couette_suspension):")
    _scaling(load_case(ROOT / "cases" / CASES["suspension"][0]), out, a.quick)


if __name__ == "__main__":
    main()
