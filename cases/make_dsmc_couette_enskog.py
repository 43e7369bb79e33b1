"""The main Couette case with and without the Enskog shift in the DSMC (issue 17; docs/enskog.md
§8).

One command::

    nice -n 10 python cases/make_dsmc_couette_enskog.py            # ~12 min on one shared core

runs ``cases/couette_suspension_dsmc.toml`` (e = 0.9, St = 10, phi = 0.01, H = 20 lambda,
N = 200, specular walls, 10000 particles) with ``model.enskog`` false and true, for
``--seeds`` independent seeds each (default 4) and ``--t-average`` (default 2000/gamma_dot),
and writes ``docs/data/dsmc_couette_enskog.csv``: one row per run with the centre T*, mu*,
N1, N2 (kinetic and total stress), the centre collisional/kinetic shear stress ratio, the wall
slip and the wall-cell density, and ``docs/data/dsmc_couette_enskog_profiles.csv``: the
seed-averaged profiles (``y``, ``rho``, ``u_x``, ``T_star``, kinetic ``P_xy``, ``P_yy``,
collisional ``Pc_xy``, ``Pc_yy``, each with ``_err`` from the seed scatter) of both runs.  It
prints the means over the seeds with their standard errors (scatter of the independent seeds
/ sqrt(n)) and the ratios shifted/unshifted.

The centre is the mean of the two central cells, as in ``granhydro inspect``; ``--centre-cells``
widens it.  The wall slip is ``1 - u(wall)/U_w`` with ``u`` extrapolated linearly to the wall
faces (:meth:`granhydro.geometry.PlaneCouette.wall_slip`), averaged over the two walls.
``--esmc`` runs the Enskog simulation Monte Carlo instead (``run_couette(enskog="esmc")``,
partner at ``y_i + sigma k_y``; docs/enskog.md §8.3) for the same seeds and writes
``docs/data/dsmc_couette_esmc.csv`` (per run; also the normal stress on the walls and the
spread of the total ``P_yy + P^c_yy`` across the channel) and
``docs/data/dsmc_couette_esmc_profiles.csv``; its table sets the ESMC beside the Boltzmann and
shifted runs of ``docs/data/dsmc_couette_enskog.csv`` (``--esmc --reuse``: from the stored CSVs).
``--esmc --g0 G`` sets the ESMC's pair correlation at contact (``run_couette`` ``g0``): a
number, ``cs`` (Carnahan–Starling at the case's mean phi, the constant of the moment solvers'
Enskog terms) or ``local`` (Carnahan–Starling at the local density of the contact midpoint);
``--phi`` runs the case at another mean volume fraction (H stays 20 mean free paths).  With
``--g0`` other than 1 or ``--phi`` the output defaults to
``docs/data/dsmc_couette_esmc_g0.csv``, one file collecting the rows of all such runs (a run
replaces the earlier rows of the same phi, g0 and seed), and the table is printed against the
g0 = 1 ESMC rows of the same phi (``--esmc --g0 ... --reuse``: from the CSV).  ``--boltzmann``
with ``--phi`` adds Boltzmann DSMC rows of that phi to the same file (the reference of the
ratios at phi != 0.01).
``--quick`` is a 10x shorter smoke run written to /tmp; ``--reuse`` prints the table of the
existing CSV without running; ``--moments`` the same table from the Couette moment scheme
(G14, Boltzmann level and Enskog terms at ``g0 = 1``, or ``--g0``, at ``--phi``; a few
seconds); ``--levels`` the Enskog changes of G14 and R14 (g0 = 1, constant and local
Carnahan–Starling g0) against the stored particle runs at phi = 0.01 and 0.05;
``--figure`` draws
``docs/figures/dsmc_couette_enskog.png`` from the stored profiles and the moment scheme.

``--case dry_thermal`` takes the dry thermal-wall case instead
(``cases/couette_dry_thermal_dsmc.toml``: e = 0.9, St = inf, phi = 0.01, H = 10 lambda,
N = 100, moving Maxwell walls, chi = 1, T_w* = 1000; docs/enskog.md §8.3, "Thermal walls"):
``--esmc`` (ESMC, ``--g0`` and ``--phi`` as above) and ``--boltzmann`` (Boltzmann DSMC) runs
go to ``docs/data/dsmc_couette_esmc_dry_thermal.csv`` (rows as in the g0 file, plus the
wall-cell temperature ``T_wall_star`` and the heat given to the gas by the walls,
``heat_to_gas``, mean of both walls; a run replaces the earlier rows of the same phi, g0 and
seed), and ``--levels`` compares them with G14 and R14 of ``cases/couette_dry_thermal.toml``.
At another ``--phi`` the case keeps H = 10 mean free paths and scales the wall (and initial)
temperature by ``(0.01/phi)^2``, so that ``T_w/U_w^2`` and the Knudsen number stay those of
the file (the same Boltzmann problem in the units of lambda and U_w).  The default
``--case main`` is the main case above, every command and output unchanged.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
import warnings
from pathlib import Path

import numpy as np

from granhydro import units
from granhydro.case import load_case
from granhydro.dsmc.couette import run_couette

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "couette_suspension_dsmc.toml"
#: ``--case``: (DSMC case file, moment case file, default output of the --esmc/--boltzmann rows)
CASES = {"main": (CASE, ROOT / "cases" / "couette_suspension.toml",
                  "dsmc_couette_esmc_g0.csv"),
         "dry_thermal": (ROOT / "cases" / "couette_dry_thermal_dsmc.toml",
                         ROOT / "cases" / "couette_dry_thermal.toml",
                         "dsmc_couette_esmc_dry_thermal.csv")}
#: extra columns of the thermal-wall rows (:func:`_wall_extra`)
WALL_KEYS = ("T_wall_star", "heat_to_gas")
KEYS = ("T_star", "mu_star", "N1", "N2", "mu_star_total", "N1_total", "N2_total",
        "Pc_over_P_xy", "Pc_yy_over_P_yy", "wall_slip", "rho_wall_over_n")
PROFILE = ("rho", "u_x", "T_star", "P_xy", "P_yy", "Pc_xy", "Pc_yy")


def _run(case, t_av: float, seed: int, dt: float | None = None, **kw):
    """One DSMC run of the case's physics and [dsmc] settings (``dt`` overrides its step);
    a trend in the averaging window is reported in the row, not raised."""
    m, d = case.model, dict(case.dsmc)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return run_couette(m.e, m.St, m.phi, m.H, m.N, walls=m.walls, chi=m.chi,
                           T_w_star=m.T_w_star, T0_star=case.T_star,
                           n_particles=int(d["n_particles"]),
                           dt=float(d["dt"]) if dt is None else dt,
                           t_transient=float(d["t_transient"]), t_average=t_av, seed=seed,
                           on_unsteady="return", **kw)


def _write_rows(out: Path, rows: list[dict]) -> None:
    """One CSV row per run (the keys of the first row are the columns)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out}")


def _centre(r, n_c: int) -> dict[str, float]:
    F = r.fields
    n = r.y.size
    idx = np.arange(n // 2 - n_c // 2, n // 2 - n_c // 2 + n_c)
    g = units.GAMMA_DOT_REDUCED
    u2 = units.shear_unit(g)
    rho_p = units.material_density()
    m = {k: float(np.mean(F[k][idx])) for k in F}
    trk = m["P_xx"] + m["P_yy"] + m["P_zz"]
    out = dict(T_star=trk / (3 * m["rho"]) / u2, mu_star=-m["P_xy"] / (rho_p * u2),
               N1=3 * (m["P_xx"] - m["P_yy"]) / trk, N2=3 * (m["P_yy"] - m["P_zz"]) / trk)
    if "Pc_xy" in F:
        tot = {c: m["P_" + c] + m["Pc_" + c] for c in ("xx", "yy", "zz", "xy")}
    else:
        tot = {c: m["P_" + c] for c in ("xx", "yy", "zz", "xy")}
    trt = tot["xx"] + tot["yy"] + tot["zz"]
    out.update(mu_star_total=-tot["xy"] / (rho_p * u2), N1_total=3 * (tot["xx"] - tot["yy"]) / trt,
               N2_total=3 * (tot["yy"] - tot["zz"]) / trt,
               Pc_over_P_xy=(m["Pc_xy"] / m["P_xy"]) if "Pc_xy" in F else 0.0,
               Pc_yy_over_P_yy=(m["Pc_yy"] / m["P_yy"]) if "Pc_yy" in F else 0.0)
    Uw = 0.5 * g * r.params["H"]
    u = F["u_x"]
    lo = 1.5 * u[0] - 0.5 * u[1]
    hi = 1.5 * u[-1] - 0.5 * u[-2]
    out["wall_slip"] = 0.5 * ((Uw - hi) + (lo + Uw)) / Uw
    out["rho_wall_over_n"] = 0.5 * (F["rho"][0] + F["rho"][-1]) / units.number_density(
        r.params["phi"])
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", choices=tuple(CASES), default="main",
                    help="main: couette_suspension_dsmc.toml (specular walls); dry_thermal: "
                         "couette_dry_thermal_dsmc.toml (Maxwell walls), with --esmc, "
                         "--boltzmann or --levels")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--t-average", type=float, default=2000.0)
    ap.add_argument("--centre-cells", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--esmc", action="store_true",
                    help="Enskog simulation Monte Carlo runs, tabled against the stored "
                         "Boltzmann and shifted runs")
    ap.add_argument("--esmc-cell", type=float, default=0.25,
                    help="--esmc: collision-cell width in sigma (run_couette esmc_cell)")
    ap.add_argument("--esmc-walls", default="exclude", choices=("exclude", "mirror"),
                    help="--esmc: partners beyond a wall (run_couette esmc_walls)")
    ap.add_argument("--g0", default="1",
                    help="--esmc: pair correlation at contact: a number, 'cs' (Carnahan-"
                         "Starling at the mean phi) or 'local' (run_couette g0)")
    ap.add_argument("--phi", type=float, default=None,
                    help="--esmc: mean volume fraction (default the case's 0.01; H = 20 "
                         "mean free paths)")
    ap.add_argument("--first-seed", type=int, default=0,
                    help="--esmc --g0/--phi: start at the seed of this index (seed + 1000 i), "
                         "to add seeds to the rows already in the CSV")
    ap.add_argument("--boltzmann", action="store_true",
                    help="--esmc --phi (or --case dry_thermal): Boltzmann DSMC runs instead "
                         "(reference of the ratios)")
    ap.add_argument("--dt", type=float, default=None,
                    help="--esmc: time step (default: the case's dsmc.dt)")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--reuse", action="store_true",
                    help="print the table of the existing CSV (--out) without running")
    ap.add_argument("--moments", action="store_true",
                    help="the same table from the Couette moment scheme (a few seconds)")
    ap.add_argument("--levels", action="store_true",
                    help="G14 and R14 (Boltzmann, Enskog terms at g0 = 1, constant and local "
                         "Carnahan-Starling g0) against the stored particle runs, phi = 0.01 "
                         "and 0.05 (under a minute)")
    ap.add_argument("--cells", type=int, default=None,
                    help="--levels: the moment scheme's number of cells (default 200)")
    ap.add_argument("--enskog-walls", choices=("continue", "contact", "contact_sources",
                                                "continue_sources"),
                    default="continue",
                    help="--levels: the moment scheme's wall treatment of the collisional "
                         "fluxes (model.enskog_walls; docs/enskog.md §6, \"Walls\")")
    ap.add_argument("--figure", action="store_true",
                    help="docs/figures/dsmc_couette_enskog.png from the stored profiles CSV "
                         "and the moment scheme (a few seconds)")
    a = ap.parse_args(argv)
    if a.figure:
        figure(ROOT / "docs" / "data" / "dsmc_couette_enskog_profiles.csv",
               ROOT / "docs" / "figures" / "dsmc_couette_enskog.png")
        return
    if a.levels:
        levels_vs_esmc(N=a.cells, enskog_walls=a.enskog_walls, which=a.case)
        return
    if a.case != "main":
        if not (a.esmc or a.boltzmann):
            ap.error(f"--case {a.case} needs --esmc, --boltzmann or --levels")
        if a.seeds < 1:
            ap.error("--seeds must be at least 1")
        t_av = a.t_average / (10 if a.quick else 1)
        name = CASES[a.case][2]
        esmc_g0(a, t_av, a.out or (Path("/tmp") / name if a.quick
                                   else ROOT / "docs" / "data" / name))
        return
    if a.moments:
        moments(a.phi, _g0_value(a.g0, 0.01 if a.phi is None else a.phi))
        return
    if a.seeds < (1 if a.esmc else 2):
        ap.error("--seeds must be at least 2 (the standard errors come from the seed scatter)")
    case = load_case(CASE)
    d = dict(case.dsmc)
    t_av = a.t_average / (10 if a.quick else 1)
    out = a.out or (Path("/tmp/dsmc_couette_enskog.csv") if a.quick
                    else ROOT / "docs" / "data" / "dsmc_couette_enskog.csv")
    if a.esmc and (a.g0 != "1" or a.phi is not None):
        esmc_g0(a, t_av, a.out or (Path("/tmp/dsmc_couette_esmc_g0.csv") if a.quick else
                                   ROOT / "docs" / "data" / "dsmc_couette_esmc_g0.csv"))
        return
    if a.esmc:
        esmc(a, case, t_av, a.out or (Path("/tmp/dsmc_couette_esmc.csv") if a.quick else
                                      ROOT / "docs" / "data" / "dsmc_couette_esmc.csv"))
        return
    if a.reuse:
        if not out.is_file():
            ap.error(f"--reuse: {out} does not exist")
        summarise(_read(out))
        return
    rows = []
    prof: dict[bool, list] = {False: [], True: []}
    for ens in (False, True):
        for s in range(a.seeds):
            seed = int(d["seed"]) + 1000 * s
            t0 = time.perf_counter()
            r = _run(case, t_av, seed, enskog=ens)
            c = _centre(r, a.centre_cells)
            prof[ens].append(np.array([r.fields.get(k, np.zeros_like(r.y)) for k in PROFILE]))
            row = dict(enskog=ens, seed=seed, t_average=t_av, steady=r.steady,
                       wall_time=time.perf_counter() - t0, **c)
            rows.append(row)
            print(f"enskog={ens!s:5} seed={seed}: " + ", ".join(f"{k}={c[k]:.5g}" for k in KEYS)
                  + f"  ({row['wall_time']:.0f} s, steady={r.steady})", flush=True)
    _write_rows(out, rows)
    pout = out.with_name(out.stem + "_profiles.csv")
    with open(pout, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["enskog", "y"] + [x for k in PROFILE for x in (k, k + "_err")])
        for ens in (False, True):
            A = np.array(prof[ens])                       # (seeds, fields, N)
            mean, err = A.mean(0), A.std(0, ddof=1) / math.sqrt(A.shape[0])
            for i, yv in enumerate(r.y):
                w.writerow([ens, f"{yv:.6g}"] + [f"{x:.7g}" for j in range(len(PROFILE))
                                                for x in (mean[j, i], err[j, i])])
    print(f"wrote {pout}")
    summarise(rows)


ESMC_KEYS = KEYS + ("P_yy_wall", "Ptot_yy_spread", "Ptot_yy_mean")


def _esmc_extra(r) -> dict[str, float]:
    """Normal stress on the walls (mean of both) and the total ``P_yy + P^c_yy`` across the
    channel: its mean and relative spread ``(max - min)/mean`` over the cells."""
    F = r.fields
    tot = F["P_yy"] + F["Pc_yy"]
    pw = 0.5 * (r.wall["lower"]["normal_stress"] + r.wall["upper"]["normal_stress"])
    return dict(P_yy_wall=float(pw), Ptot_yy_mean=float(tot.mean()),
                Ptot_yy_spread=float((tot.max() - tot.min()) / tot.mean()))


def esmc(a, case, t_av: float, out: Path) -> None:
    """``--esmc``: the ESMC runs of the main case (seeds as the other runs) and the table."""
    d = dict(case.dsmc)
    if not a.reuse:
        rows, prof = [], []
        for s in range(a.seeds):
            seed = int(d["seed"]) + 1000 * s
            t0 = time.perf_counter()
            r = _run(case, t_av, seed, dt=a.dt, enskog="esmc", esmc_cell=a.esmc_cell,
                     esmc_walls=a.esmc_walls)
            c = dict(_centre(r, a.centre_cells), **_esmc_extra(r))
            prof.append(np.array([r.fields[k] for k in PROFILE]))
            row = dict(enskog="esmc", seed=seed, t_average=t_av, esmc_cell=a.esmc_cell,
                       esmc_walls=a.esmc_walls,
                       dt=r.params["dt"], steady=r.steady,
                       wall_time=time.perf_counter() - t0,
                       bound_violations=r.diagnostics["esmc_bound_violations"], **c)
            rows.append(row)
            print(f"esmc seed={seed}: " + ", ".join(f"{k}={c[k]:.5g}" for k in ESMC_KEYS)
                  + f"  ({row['wall_time']:.0f} s, steady={r.steady})", flush=True)
        _write_rows(out, rows)
        pout = out.with_name(out.stem + "_profiles.csv")
        A = np.array(prof)
        mean, err = A.mean(0), A.std(0, ddof=1) / math.sqrt(A.shape[0])
        with open(pout, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["y"] + [x for k in PROFILE for x in (k, k + "_err")])
            for i, yv in enumerate(r.y):
                w.writerow([f"{yv:.6g}"] + [f"{x:.7g}" for j in range(len(PROFILE))
                                            for x in (mean[j, i], err[j, i])])
        print(f"wrote {pout}")
    with open(out, newline="") as f:
        E = [{k: float(v) for k, v in r.items() if k not in ("enskog", "steady", "esmc_walls")}
             for r in csv.DictReader(f)]
    base = ROOT / "docs" / "data" / "dsmc_couette_enskog.csv"
    B = _read(base)

    def ms(vals):
        x = np.asarray(vals, dtype=float)
        return x.mean(), (x.std(ddof=1) / math.sqrt(x.size) if x.size > 1 else math.nan)

    print(f"\n| quantity | DSMC Boltzmann | DSMC Enskog shift | ESMC | ESMC/Boltzmann |\n"
          "|---|---|---|---|---|")
    for k in ESMC_KEYS:
        me, ee = ms([r[k] for r in E])
        if k in KEYS:
            ma, ea = ms([r[k] for r in B if not r["enskog"]])
            mb, eb = ms([r[k] for r in B if r["enskog"]])
            q = me / ma if ma else math.nan
            eq = abs(q) * math.hypot(ea / ma, ee / me) if ma and me else math.nan
            rat = f"{q:.4f} ± {eq:.4f}" if ma else "—"
            print(f"| {k} | {ma:.5g} ± {ea:.2g} | {mb:.5g} ± {eb:.2g} | {me:.5g} ± {ee:.2g} "
                  f"| {rat} |")
        else:
            print(f"| {k} | | | {me:.5g} ± {ee:.2g} | |")


def _case_at(phi: float | None, which: str = "main"):
    """The DSMC case ``which`` (:data:`CASES`) at mean volume fraction ``phi`` (H in mean free
    paths as the file; Maxwell walls: the wall and initial temperatures scaled by
    ``(phi_file/phi)^2``, so that ``T_w/U_w^2`` stays that of the file)."""
    import tomllib

    from granhydro.case import case_from_dict

    path = CASES[which][0]
    raw = tomllib.loads(path.read_text())
    if phi is not None:
        f = (float(raw["model"]["phi"]) / float(phi)) ** 2
        raw["model"]["phi"] = float(phi)
        if raw["walls"]["kind"] == "maxwell" and f != 1.0:
            raw["walls"]["T_w_star"] = float(raw["walls"]["T_w_star"]) * f
            raw["initial"]["T_star"] = float(raw["initial"]["T_star"]) * f
    return case_from_dict(raw, path)


def _wall_extra(r) -> dict[str, float]:
    """Thermal walls: the wall-cell temperature ``T*`` and the heat the walls give to the gas
    per area and time (``r.wall[...]["heat_to_gas"]``, the work of the wall shear included),
    each the mean of the two walls."""
    T = r.fields["T_star"]
    return dict(T_wall_star=float(0.5 * (T[0] + T[-1])),
                heat_to_gas=float(0.5 * (r.wall["lower"]["heat_to_gas"]
                                         + r.wall["upper"]["heat_to_gas"])))


def _g0_value(g0: str, phi: float):
    """``--g0``: a number, ``cs`` (Carnahan–Starling at ``phi``) or ``local``."""
    from granhydro.kinetics.enskog_sources import g0_carnahan_starling

    if g0 == "local":
        return "local"
    if g0 == "cs":
        return g0_carnahan_starling(phi)
    return float(g0)


G0_COLS = ("phi", "enskog", "g0", "seed", "t_average", "steady", "wall_time",
           "bound_violations") + ESMC_KEYS + ("g0_wall", "g0_centre")


def esmc_g0(a, t_av: float, out: Path) -> None:
    """``--esmc --g0 / --phi``: ESMC runs with a pair correlation at contact (or, with
    ``--boltzmann``, Boltzmann DSMC runs) appended to ``out`` (rows of the same phi, g0 and
    seed replaced), and the table of every g0 of that phi against its g0 = 1 ESMC rows (at
    phi = 0.01 the stored ``docs/data/dsmc_couette_esmc.csv``)."""
    which = getattr(a, "case", "main")
    case = _case_at(a.phi, which)
    cols = G0_COLS + (WALL_KEYS if case.model.walls == "maxwell" else ())
    phi = case.model.phi
    d = dict(case.dsmc)
    old = []
    if out.is_file():
        with open(out, newline="") as f:
            old = list(csv.DictReader(f))
    if not a.reuse:
        g0 = _g0_value(a.g0, phi)
        new = []
        for s in range(a.first_seed, a.first_seed + a.seeds):
            seed = int(d["seed"]) + 1000 * s
            t0 = time.perf_counter()
            if a.boltzmann:
                r = _run(case, t_av, seed, dt=a.dt)
                c = dict(_centre(r, a.centre_cells), P_yy_wall=0.5 * (
                    r.wall["lower"]["normal_stress"] + r.wall["upper"]["normal_stress"]),
                    Ptot_yy_spread=math.nan, Ptot_yy_mean=math.nan)
                ens, gl, bv = "boltzmann", [math.nan] * 2, 0
                g0 = 1.0
            else:
                r = _run(case, t_av, seed, dt=a.dt, enskog="esmc", esmc_cell=a.esmc_cell,
                         esmc_walls=a.esmc_walls, g0=g0)
                c = dict(_centre(r, a.centre_cells), **_esmc_extra(r))
                ens, bv = "esmc", r.diagnostics["esmc_bound_violations"]
                prof = r.diagnostics.get("esmc_g0_profile")
                gl = ([0.5 * (prof[0] + prof[-1]), float(np.mean(
                    [prof[i] for i in (len(prof) // 2 - 1, len(prof) // 2)]))]
                      if prof else [g0, g0])
            row = dict(phi=phi, enskog=ens, g0=g0, seed=seed, t_average=t_av,
                       steady=r.steady, wall_time=time.perf_counter() - t0,
                       bound_violations=bv, **c, g0_wall=gl[0], g0_centre=gl[1],
                       **_wall_extra(r))
            new.append({k: row[k] for k in cols})
            print(f"{ens} phi={phi:g} g0={g0} seed={seed}: "
                  + ", ".join(f"{k}={c[k]:.5g}" for k in ESMC_KEYS)
                  + f"  ({row['wall_time']:.0f} s, steady={r.steady})", flush=True)
        keyf = lambda r: (f"{float(r['phi']):g}", str(r["enskog"]), str(r["g0"]),
                          int(float(r["seed"])))
        seen = {keyf(r) for r in new}
        rows = [r for r in old if keyf(r) not in seen] + new
        _write_rows(out, rows)
        old = [{k: str(v) for k, v in r.items()} for r in rows]
    R = [r for r in old if abs(float(r["phi"]) - phi) < 1e-12]
    if which == "main" and abs(phi - 0.01) < 1e-12:
        with open(ROOT / "docs" / "data" / "dsmc_couette_esmc.csv", newline="") as f:
            R += [dict(r, phi=str(phi), g0="1.0") for r in csv.DictReader(f)]

    def ms(vals):
        x = np.asarray(vals, dtype=float)
        return x.mean(), (x.std(ddof=1) / math.sqrt(x.size) if x.size > 1 else math.nan)

    groups: dict[tuple, list] = {}
    for r in R:
        groups.setdefault((r["enskog"], r["g0"]), []).append(r)
    names = list(groups)
    refs = [(nm, lab) for nm, lab in ((("esmc", "1.0"), "ESMC g0 = 1"),
                                      (("boltzmann", "1.0"), "Boltzmann DSMC")) if nm in groups]
    print(f"\nphi = {phi:g}; errors: seed scatter/sqrt(n) (n = 1: none); ratios of the means "
          "(errors combined)")
    print("| quantity | " + " | ".join(f"{e} g0 = {g} (n = {len(groups[(e, g)])})"
                                       for e, g in names) + " | "
          + " | ".join(f"ratios to {lab}" for _, lab in refs) + " |")
    print("|---" * (len(names) + 1 + len(refs)) + "|")
    for k in cols[cols.index("bound_violations") + 1:]:
        stats = {nm: ms([r.get(k, "nan") or "nan" for r in groups[nm]]) for nm in names}
        cells = [f"{m:.5g} ± {e:.2g}" if math.isfinite(e) else f"{m:.5g}"
                 for m, e in stats.values()]
        cols = []
        for ref, _ in refs:
            mr, er = stats[ref]
            rats = []
            for nm in names:
                m, e = stats[nm]
                if nm == ref or not (mr and math.isfinite(mr) and math.isfinite(m)):
                    continue
                q = m / mr
                eq = abs(q) * math.hypot(e / m if m else math.nan, er / mr)
                rats.append(f"{nm[0]} {nm[1][:6]}: " + (f"{q:.4f} ± {eq:.4f}"
                                                        if math.isfinite(eq) else f"{q:.4f}"))
            cols.append(", ".join(rats))
        print(f"| {k} | " + " | ".join(cells) + " | " + " | ".join(cols) + " |")


def summarise(rows: list[dict]) -> None:
    """Print the markdown table: mean ± standard error over the seeds, and the ratio."""
    print("\n| quantity | Boltzmann DSMC | Enskog-shift DSMC | ratio |\n|---|---|---|---|")
    for k in KEYS:
        A = np.array([r[k] for r in rows if not r["enskog"]])
        B = np.array([r[k] for r in rows if r["enskog"]])
        ma, ea = A.mean(), A.std(ddof=1) / math.sqrt(A.size)
        mb, eb = B.mean(), B.std(ddof=1) / math.sqrt(B.size)
        if ma != 0.0:
            q = mb / ma
            eq = abs(q) * math.hypot(ea / ma, eb / mb) if mb != 0 else math.nan
            rat = f"{q:.4f} ± {eq:.4f}"
        else:
            rat = "—"
        print(f"| {k} | {ma:.5g} ± {ea:.2g} | {mb:.5g} ± {eb:.2g} | {rat} |")


def _moment_states(phi: float | None = None, g0: float = 1.0) -> dict:
    """Steady states of the Couette moment scheme (``cases/couette_suspension.toml``, G14,
    second-order sources; at mean volume fraction ``phi`` with H = 20 mean free paths if
    given) at the Boltzmann level and with the Enskog terms at ``g0`` (default 1):
    ``{enskog: (model, primitive state (nf, N), P^c_xy, P^c_yy)}``."""
    import dataclasses
    import importlib.util

    from granhydro.couette.drivers import steady_state

    spec = importlib.util.spec_from_file_location("mec", ROOT / "cases" / "make_enskog_couette.py")
    mec = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mec)
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    m0 = case.model
    if phi is not None:
        m0 = dataclasses.replace(m0, phi=phi, H=20.0 * units.mean_free_path(
            units.number_density(phi)))
    out = {}
    for ens in (False, True):
        m = dataclasses.replace(m0, enskog=ens, g0=g0 if ens else 1.0)
        U = steady_state(m, T_star=case.T_star).state
        pc = mec.collisional_flux(m, U) if ens else (np.zeros(m.N), np.zeros(m.N))
        out[ens] = (m, U, *pc)
    return out


def moments(phi: float | None = None, g0: float = 1.0) -> None:
    """The same table from the Couette moment scheme (:func:`_moment_states`), centre and walls
    evaluated as for the DSMC.  The scheme's collisional flux gives only the y row of ``P^c``:
    ``N1``, ``N2`` are kinetic."""
    from types import SimpleNamespace

    res = {}
    for ens, (m, U, pcxy, pcyy) in _moment_states(phi, g0).items():
        F = dict(rho=U[0], u_x=U[1], P_xx=U[3], P_yy=U[4], P_zz=U[5], P_xy=U[6])
        if ens:
            z = np.zeros_like(pcxy)
            F.update(Pc_xx=z, Pc_yy=pcyy, Pc_zz=z, Pc_xy=pcxy)   # x and z rows not available
        c = _centre(SimpleNamespace(fields=F, y=np.arange(m.N), params=dict(H=m.H, phi=m.phi)), 2)
        res[ens] = {k: c[k] for k in KEYS if k not in ("N1_total", "N2_total")}
    print(f"\nphi = {m.phi:g}, H = {m.H:.4g} sigma\n"
          f"| quantity | Boltzmann G14 | Enskog G14 (g0 = {g0:.6g}) | ratio |\n|---|---|---|---|")
    for k, a in res[False].items():
        b = res[True][k]
        print(f"| {k} | {a:.5g} | {b:.5g} | " + (f"{b / a:.4f} |" if a != 0 else "— |"))


#: the ratios of :func:`levels_vs_esmc`: (label, numerator, denominator)
LEVEL_RATIOS = (("Enskog g0 = 1 / Boltzmann", "g0=1", "boltzmann"),
                ("CS g0 / g0 = 1", "cs", "g0=1"),
                ("local g0 / CS g0", "local", "cs"))
LEVEL_KEYS = ("T_star", "mu_star", "mu_star_total", "N1", "wall_slip", "rho_wall_over_n",
              "P_yy_wall")


def _esmc_groups(phi: float, which: str = "main") -> dict[str, list[dict]]:
    """The stored particle runs of the case ``which`` at ``phi`` by collision model: Boltzmann
    DSMC, ESMC at g0 = 1, at the constant Carnahan–Starling g0 and at the local one (main
    case: ``docs/data/dsmc_couette_esmc_g0.csv``, at phi = 0.01 the Boltzmann runs of §8.2 and
    the g0 = 1 runs of §8.3 from their own CSVs; ``dry_thermal``:
    ``docs/data/dsmc_couette_esmc_dry_thermal.csv``)."""
    from granhydro.kinetics.enskog_sources import g0_carnahan_starling

    def raw(name):
        with open(ROOT / "docs" / "data" / name, newline="") as f:
            return list(csv.DictReader(f))

    rows = [r for r in raw(CASES[which][2]) if abs(float(r["phi"]) - phi) < 1e-12]
    if which == "main" and abs(phi - 0.01) < 1e-12:
        rows += [dict(r, enskog="boltzmann", g0="1.0")
                 for r in raw("dsmc_couette_enskog.csv") if r["enskog"] == "False"]
        rows += [dict(r, g0="1.0") for r in raw("dsmc_couette_esmc.csv")]
    cs = g0_carnahan_starling(phi)
    out: dict[str, list[dict]] = {"boltzmann": [], "g0=1": [], "cs": [], "local": []}
    for r in rows:
        if r["enskog"] == "boltzmann":
            out["boltzmann"].append(r)
        elif r["g0"] == "local":
            out["local"].append(r)
        elif abs(float(r["g0"]) - 1.0) < 1e-12:
            out["g0=1"].append(r)
        elif abs(float(r["g0"]) - cs) < 1e-9:
            out["cs"].append(r)
    return out


def _level_values(level: str, phi: float, N: int | None = None,
                  enskog_walls: str = "continue", which: str = "main",
                  names: tuple[str, ...] = ("boltzmann", "g0=1", "cs", "local")
                  ) -> dict[str, dict[str, float]]:
    """Centre and wall values (:func:`_centre`, as for the particles) of the Couette moment
    scheme at ``level``: Boltzmann, Enskog terms at g0 = 1, at the constant Carnahan–Starling
    g0, at the local Carnahan–Starling g0 (``model.g0 = "local"``); ``enskog_walls`` the
    wall treatment of the collisional fluxes (``model.enskog_walls``).  ``P_yy_wall``: the
    normal stress on the walls, the momentum flux through the wall faces (kinetic ``P_yy`` of
    the wall cell, plus its ``P^c_yy`` with the continued fluxes).  ``which``: the moment twin
    of the :data:`CASES` entry, at ``phi`` as :func:`_case_at` (H in mean free paths as the
    file, Maxwell wall temperature scaled by ``(0.01/phi)^2``); ``names``: the models
    computed."""
    import dataclasses
    import importlib.util
    from types import SimpleNamespace

    from granhydro.couette.drivers import steady_state
    from granhydro.couette.refinement import NotGridConvergedError
    from granhydro.kinetics.enskog_sources import g0_carnahan_starling

    spec = importlib.util.spec_from_file_location("mec", ROOT / "cases" / "make_enskog_couette.py")
    mec = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mec)
    case = load_case(CASES[which][1])
    f = (case.model.phi / phi) ** 2
    H_lambda = round(case.model.H / case.model.mean_free_path, 9)      # 20 or 10
    m0 = dataclasses.replace(case.model, level=level, phi=phi, N=N or case.model.N,
                             H=H_lambda * units.mean_free_path(units.number_density(phi)),
                             enskog_walls=enskog_walls)
    if m0.walls == "maxwell":
        m0 = dataclasses.replace(m0, T_w_star=m0.T_w_star * f)
    cs = g0_carnahan_starling(phi)
    out = {}
    for name, kw in (("boltzmann", dict(enskog=False, g0=1.0)),
                     ("g0=1", dict(enskog=True, g0=1.0)), ("cs", dict(enskog=True, g0=cs)),
                     ("local", dict(enskog=True, g0=cs, g0_local=True))):
        if name not in names:
            continue
        m = dataclasses.replace(m0, **kw)
        try:
            U = steady_state(m, T_star=case.T_star * f).state
        except NotGridConvergedError as exc:
            # reported as nan in the tables (the ill-posed level's standing waves)
            print(f"{level} {name} phi = {phi:g}, enskog_walls = {enskog_walls!r}: no "
                  f"grid-converged steady state ({str(exc).split(';')[0]})")
            U = np.full((7, m.N), math.nan)
        F = dict(rho=U[0], u_x=U[1], P_xx=U[3], P_yy=U[4], P_zz=U[5], P_xy=U[6])
        wall = 0.5 * (U[4, 0] + U[4, -1])
        if m.enskog:
            pcxy, pcyy = (mec.collisional_flux(m, U) if np.isfinite(U).all()
                          else (U[0], U[0]))
            z = np.zeros_like(pcxy)
            F.update(Pc_xx=z, Pc_yy=pcyy, Pc_zz=z, Pc_xy=pcxy)   # x and z rows not available
            if enskog_walls.startswith("continue"):
                wall += 0.5 * (pcyy[0] + pcyy[-1])
        out[name] = _centre(SimpleNamespace(fields=F, y=np.arange(m.N),
                                            params=dict(H=m.H, phi=m.phi)), 2)
        out[name]["P_yy_wall"] = float(wall)
        T = (U[3] + U[4] + U[5]) / (3.0 * U[0]) / units.shear_unit(units.GAMMA_DOT_REDUCED)
        out[name]["T_wall_star"] = float(0.5 * (T[0] + T[-1]))
        out[name]["rho_centre_over_n"] = float(U[0, m.N // 2 - 1:m.N // 2 + 1].mean() / m.rho)
    return out


def levels_vs_esmc(levels=("G14", "R14"), N: int | None = None,
                   enskog_walls: str = "continue", which: str = "main") -> None:
    """``--levels``: the ratios of the Enskog changes (g0 = 1 against Boltzmann, constant
    Carnahan–Starling g0 against g0 = 1, local against constant g0) of the particles (stored
    runs; errors combined from the seed scatter) and of the moment levels, at phi = 0.01 and
    0.05 (docs/enskog.md §8.3, "G14 and R14 against the ESMC"); ``N`` cells (default the
    case's 200).  ``which = "dry_thermal"``: the thermal-wall case (:data:`CASES`), the
    models and volume fractions of its stored rows only, and the wall-cell temperature."""
    def ms(rows, k):
        x = np.array([float(r[k]) if r.get(k) not in (None, "") else math.nan for r in rows])
        return x.mean(), x.std(ddof=1) / math.sqrt(x.size)

    print(f"{which} case; moment scheme: model.enskog_walls = {enskog_walls!r}")
    keys = LEVEL_KEYS + (("T_wall_star",) if which != "main" else ())
    for phi in (0.01, 0.05):
        part = _esmc_groups(phi, which)
        names = tuple(nm for nm in ("boltzmann", "g0=1", "cs", "local")
                      if which == "main" or part[nm])
        ratios = tuple(x for x in LEVEL_RATIOS if x[1] in names and x[2] in names)
        if not ratios:
            continue
        lev = {L: _level_values(L, phi, N, enskog_walls, which, names) for L in levels}
        print(f"\nphi = {phi:g}: centre values (ESMC: mean ± standard error of the seeds)")
        print("| quantity | model | particles | " + " | ".join(levels) + " |")
        print("|---|---|---|" + "---|" * len(levels))
        for k in keys:
            for name in names:
                m, e = ms(part[name], k)
                print(f"| {k} | {name} | {m:.5g} ± {e:.2g} (n = {len(part[name])}) | "
                      + " | ".join(f"{lev[L][name][k]:.5g}" for L in levels) + " |")
        print(f"\nphi = {phi:g}: ratios")
        print("| quantity | ratio | particles | " + " | ".join(levels) + " |")
        print("|---|---|---|" + "---|" * len(levels))
        for k in keys:
            for lab, a, b in ratios:
                (ma, ea), (mb, eb) = ms(part[a], k), ms(part[b], k)
                q = ma / mb
                eq = abs(q) * math.hypot(ea / ma, eb / mb)
                print(f"| {k} | {lab} | {q:.4f} ± {eq:.4f} | "
                      + " | ".join(f"{lev[L][a][k] / lev[L][b][k]:.4f}" for L in levels)
                      + " |", flush=True)
        print("centre density / n of the moment levels (Boltzmann, g0 = 1, CS, local): "
              + "; ".join(f"{L} " + ", ".join(f"{lev[L][nm]['rho_centre_over_n']:.4f}"
                                                for nm in names)
                          for L in levels))


def figure(profiles: Path, path: Path) -> None:
    """Profiles of the stored DSMC runs (both ways) with the moment scheme's: density, T*,
    velocity, and the kinetic and total normal stress."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(profiles, newline="") as f:
        rows = list(csv.DictReader(f))
    n0 = units.number_density(load_case(CASE).model.phi)
    u2 = units.shear_unit(units.GAMMA_DOT_REDUCED)
    mom = _moment_states()
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.4))
    for ens, col in ((False, "C0"), (True, "C3")):
        R = [r for r in rows if r["enskog"] == str(ens)]
        g = {k: np.array([float(r[k]) for r in R]) for k in R[0] if k != "enskog"}
        m, U, _, pcyy = mom[ens]
        H = m.H
        x = g["y"] / H
        xm = (np.arange(m.N) + 0.5) / m.N - 0.5
        lab = "Enskog" if ens else "Boltzmann"
        axes[0].plot(x, g["rho"] / n0, col, label=f"DSMC {lab}")
        axes[0].plot(xm, U[0] / n0, col + "--", label=f"G14 {lab}")
        axes[1].plot(x, g["T_star"], col)
        axes[1].plot(xm, (U[3] + U[4] + U[5]) / (3 * U[0]) / u2, col + "--")
        Uw = 0.5 * units.GAMMA_DOT_REDUCED * H
        axes[2].plot(x, g["u_x"] / Uw, col)
        axes[2].plot(xm, U[1] / Uw, col + "--")
        axes[3].plot(x, g["P_yy"], col, lw=1, label=f"DSMC {lab} kinetic")
        axes[3].plot(xm, U[4], col + "--", lw=1, label=f"G14 {lab} kinetic")
        if ens:
            axes[3].plot(x, g["P_yy"] + g["Pc_yy"], "k", lw=1.5, label="DSMC Enskog total")
            axes[3].plot(xm, U[4] + pcyy, "k--", lw=1.5, label="G14 Enskog total")
    for ax, t in zip(axes, ("density / n", "T*", "u_x / U_w", "P_yy (kinetic, total)")):
        ax.set_title(t, fontsize=9)
        ax.set_xlabel("y / H")
    axes[1].set_yscale("log")
    axes[0].legend(fontsize=7)
    lo, hi = axes[3].get_ylim()
    axes[3].set_ylim(lo, hi + 0.45 * (hi - lo))
    axes[3].legend(fontsize=6, ncol=2, loc="upper center")
    fig.suptitle("Main Couette case (e = 0.9, St = 10, phi = 0.01, H = 20 lambda): DSMC with "
                 "and without the Enskog shift, G14 at the Boltzmann level and with the Enskog "
                 "terms (g0 = 1)", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")


def _read(path: Path) -> list[dict]:
    """The rows of a CSV written by this script (numbers as floats, ``enskog`` as bool)."""
    with open(path, newline="") as f:
        return [{k: (v == "True") if k in ("enskog", "steady") else float(v)
                 for k, v in r.items()} for r in csv.DictReader(f)]


if __name__ == "__main__":
    main()
