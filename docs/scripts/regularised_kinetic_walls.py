"""R14's two wall conditions of its regularised moments on Maxwell walls (docs/regularised.md
§3, §6): the grid convergence of the wall slip between thermal walls and the low-accommodation
channels.

    PYTHONPATH=src python docs/scripts/regularised_kinetic_walls.py [--part slip|chi|dsmc|all]

``slip``: cases/couette_dry_thermal.toml at R14 (H = 10 lambda, Kn = 0.1, chi = 1), steady
pipeline without the refinement check on N = 96 ... 3072 for ``walls.regularised = "grad"``
and ``"kinetic"``: the upper-wall slip ``u_w - u_x(wall)`` (u_x extrapolated linearly from the
two wall cells), the ratio of successive changes and the centre T*; then the centre T*, mu*,
N1, N2 at N = 100 and 1536 against the DSMC twin (docs/data/dsmc_couette_dry_thermal.csv),
as docs/scripts/regularised_main_case.py does for the Grad-type condition.  ``chi``: the same dry
problem (e = 0.9, phi = 0.01, T_w* = 1000, dy = lambda/8) at chi = 0.3, 0.25, 0.2 and
H = 5, 10 lambda for G14, R14 with the Grad-type and R14 with the kinetic condition: slip as
a fraction of the wall speed, temperature jump, wall shear stress, centre T*, or the
solver's failure (a few seconds once the kernels are compiled).  ``dsmc``: the DSMC of the
same low-accommodation channels, as the DSMC rows of cases/make_slip_vs_knudsen.py (N = 8
H/lambda cells, 6000 particles, transient 200, average 800/gamma_dot), with standard errors
(about 20-40 s a run; not part of ``all``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "cases"))

from granhydro.case import load_case  # noqa: E402
from granhydro.couette.drivers import steady_state  # noqa: E402
from granhydro.couette.model import CouetteModel  # noqa: E402
from granhydro.errors import GranhydroError  # noqa: E402
from make_slip_vs_knudsen import E, PHI, TW, _wall_values  # noqa: E402


def slip_convergence() -> None:
    case = load_case(ROOT / "cases" / "couette_dry_thermal.toml")
    print("walls.regularised | N | slip | ratio of changes | centre T*")
    for walls in ("grad", "kinetic"):
        slips = []
        for N in (96, 192, 384, 768, 1536, 3072):
            m = dataclasses.replace(case.model, level="R14", N=N, wall_regularised=walls)
            U = steady_state(m, T_star=case.T_star, refinement_check=False).state
            T = (U[3] + U[4] + U[5]) / (3 * U[0])
            slips.append(m.wall_velocity - (1.5 * U[1, -1] - 0.5 * U[1, -2]))
            r = ((slips[-1] - slips[-2]) / (slips[-2] - slips[-3]) if len(slips) > 2
                 else float("nan"))
            print(f"{walls} | {N} | {slips[-1]:.6f} | {r:.3f} | "
                  f"{T[N // 2 - 1: N // 2 + 1].mean():.2f}", flush=True)


def centre_values() -> None:
    sys.path.insert(0, str(ROOT / "docs" / "scripts"))
    from regularised_main_case import centre_of, dsmc

    case = load_case(ROOT / "cases" / "couette_dry_thermal.toml")
    c, err, _, _ = dsmc("couette_dry_thermal")
    print(f"DSMC centre T* {c['T_star']:.1f} +- {err:.1f}, mu* {c['mu_star']:.4f}, "
          f"N1 {c['N1']:.4f}, N2 {c['N2']:.4f}")
    for walls in ("grad", "kinetic"):
        for N in (100, 1536):
            m = dataclasses.replace(case.model, level="R14", N=N, wall_regularised=walls)
            U = steady_state(m, T_star=case.T_star, refinement_check=False).state
            cc = centre_of(U, m.fields, m.H)
            print(f"R14 {walls} N = {N}: " + ", ".join(
                f"{k} {cc[k]:.6g} ({cc[k] / c[k] - 1:+.1%})"
                for k in ("T_star", "mu_star", "N1", "N2")), flush=True)


def low_accommodation() -> None:
    lam = CouetteModel(phi=PHI).mean_free_path
    print("H/lambda | chi | level, walls.regularised | slip/U_w | T jump | wall -P_xy | centre T*")
    for Hl in (5.0, 10.0):
        for chi in (0.3, 0.25, 0.2):
            for level, walls in (("G14", "grad"), ("R14", "grad"), ("R14", "kinetic")):
                m = CouetteModel(level=level, sources="second", e=E, St=math.inf, phi=PHI,
                                 H=Hl * lam, N=int(8 * Hl), walls="maxwell", chi=chi,
                                 T_w_star=TW, wall_regularised=walls)
                tag = f"{Hl:g} | {chi:g} | {level}, {walls}"
                try:
                    U = steady_state(m, T_star=TW, t_relax=600.0, refinement_check=False).state
                except GranhydroError as exc:
                    print(f"{tag} | failed: {str(exc)[:160]}", flush=True)
                    continue
                T = (U[3] + U[4] + U[5]) / (3 * U[0])
                slip, jump, tau = _wall_values(None, U[1], T, U[6], m.wall_velocity)
                N = m.N
                print(f"{tag} | {slip:.4f} | {jump:+.4f} | {tau:.4f} | "
                      f"{T[N // 2 - 1: N // 2 + 1].mean():.1f}", flush=True)


def low_accommodation_dsmc() -> None:
    from granhydro.dsmc.couette import run_couette

    lam = CouetteModel(phi=PHI).mean_free_path
    print("H/lambda | chi | DSMC slip/U_w | T jump | wall -P_xy | centre T*")
    for Hl in (5.0, 10.0):
        for chi in (0.3, 0.25, 0.2):
            N = int(8 * Hl)
            r = run_couette(E, math.inf, PHI, Hl * lam, N, walls="maxwell", chi=chi,
                            T_w_star=TW, T0_star=TW, n_particles=6000, dt=0.02,
                            t_transient=200.0, t_average=800.0,
                            seed=900 + int(Hl * 10) + int(chi * 100))
            f, err = r.fields, r.errors
            Uw = Hl * lam  # U/2 = gamma_dot H / 2 with gamma_dot = 2
            slip, jump, _ = _wall_values(None, f["u_x"], f["T_star"], f["P_xy"], Uw)
            e_slip = math.hypot(1.5 * err["u_x"][-1], 0.5 * err["u_x"][-2]) / Uw
            e_jump = math.hypot(1.5 * err["T_star"][-1], 0.5 * err["T_star"][-2]) / TW
            w = r.wall["upper"]
            Tc = f["T_star"][N // 2 - 1: N // 2 + 1].mean()
            eTc = err["T_star"][N // 2 - 1: N // 2 + 1].mean()
            print(f"{Hl:g} | {chi:g} | {slip:.4f} ± {e_slip:.4f} | {jump:+.4f} ± {e_jump:.4f} | "
                  f"{abs(w['shear_stress']):.4f} ± {w.get('shear_stress_err', 0.0):.4f} | "
                  f"{Tc:.1f} ± {eTc:.1f}", flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("slip", "chi", "dsmc", "all"), default="all")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    if args.part in ("slip", "all"):
        slip_convergence()
        centre_values()
    if args.part in ("chi", "all"):
        low_accommodation()
    if args.part == "dsmc":
        low_accommodation_dsmc()


if __name__ == "__main__":
    main()
