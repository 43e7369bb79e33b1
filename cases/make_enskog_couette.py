"""Enskog terms in plane Couette: the main case with and without them (docs/enskog.md §6).

Runs ``cases/couette_suspension.toml`` (G14/second, e = 0.9, St = 10, phi = 0.01, H = 20
lambda, specular walls, N = 200) and the same at phi = 0.05 (H = 20 lambda) with the steady
solver: the Boltzmann level (``model.enskog = false``), the Enskog terms at ``g0 = 1`` and at
the Carnahan–Starling ``g0`` (the default with ``enskog = true``).  Prints a markdown table of
the centre T*, mu* (kinetic and kinetic + collisional, the xy row of P^c from the Couette
flux), N1, N2 (kinetic stress: the flux gives only the y row of P^c), the collisional share
P^c_yy/P_yy at the centre and at the wall cell, and the wall time.

    PYTHONPATH=src python cases/make_enskog_couette.py [--wall-sensitivity]

``--wall-sensitivity``: the Enskog rows again with the other wall treatments of the
collisional terms -- theta_y of the ghost cells set to that of the wall cell (zero gradient),
and ``model.enskog_walls = "contact"``, ``"contact_sources"``, ``"continue_sources"``
(docs/enskog.md §6, "Walls") -- as relative changes against the default continuation of the
centre T*, the centre total shear stress, the wall cell's density and the walls' normal
stress.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from granhydro import units
from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.couette.enskog import cell_terms, cell_terms_g0, g0_local
from granhydro.couette.kernels import fill_ghosts
from granhydro.kinetics.enskog_sources import couette_coefficients, g0_carnahan_starling

ROOT = Path(__file__).resolve().parents[1]


def collisional_flux(model, U):
    """P^c_xy, P^c_yy on the cells of a primitive state (nf, N)."""
    nf, N = U.shape
    Up = np.empty((nf, N + 4))
    Up[:, 2:-2] = U
    lo, hi = model.wall_data()
    fill_ghosts(Up, model.tag, model.bc[0], model.bc[1], model.shear_shift, lo, hi)
    chi = np.zeros((7, N + 4))
    th = np.zeros((9, N + 4))
    if model.g0_local:
        # the local g0 of every padded cell, and its gradient in the flux (docs/enskog.md §6.2)
        G = np.array([g0_local(model.phi / model.rho * r) for r in Up[0]])
        cell_terms_g0(Up, model.dy, couette_coefficients(model.e), G,
                      model.sources == "second", True, chi, th)
    else:
        cell_terms(Up, model.dy, couette_coefficients(model.e), model.g0,
                   model.sources == "second", chi, th)
    return th[0, 2:-2], th[1, 2:-2]


def _zero_gradient_enskog(self, W, out):
    """``CouetteScheme.add_enskog`` with theta_y of the ghost cells = that of the wall cells
    (numpy transcription of :func:`granhydro.couette.enskog.add_enskog_rate`)."""
    m = self.model
    nf, N = W.shape
    U = np.empty((nf, N + 4))
    U[:, 2:-2] = W
    U[1:3, 2:-2] /= W[0]
    fill_ghosts(U, m.tag, m.bc[0], m.bc[1], m.shear_shift, self._lo, self._hi)
    chi = np.zeros((7, N + 4))
    th = np.zeros((9, N + 4))
    cell_terms(U, m.dy, *self.enskog_args[:2], self.enskog_args[2], chi, th)
    th[:, 1], th[:, N + 2] = th[:, 2], th[:, N + 1]
    a = np.arange(2, N + 2)
    d = lambda f: (f[a + 1] - f[a - 1]) / (2 * m.dy)   # noqa: E731
    dux, duy = d(U[1]), d(U[2])
    dth = np.array([d(t) for t in th])
    T = th[:, a]
    C = chi[:, a]
    out[1] -= dth[0]
    out[2] -= dth[1]
    dpxx = C[0] - dth[2] - 2 * T[0] * dux
    dpxy = C[1] - dth[3] - T[1] * dux - T[0] * duy
    dpyy = C[2] - dth[4] - 2 * T[1] * duy
    dpzz = C[3] - dth[5]
    out[3] += dpxx
    out[4] += dpyy
    out[5] += dpzz
    out[6] += dpxy
    Ua = U[:, a]
    rho, p = Ua[0], (Ua[3] + Ua[4] + Ua[5]) / 3
    tbb = T[2] + T[4] + T[5]
    out[7] += 0.5 * (C[4] - dth[6] - (2 * T[2] + tbb) * dux - 2 * T[3] * duy
                     + ((2 * Ua[3] + 3 * p) * dth[0] + 2 * Ua[6] * dth[1]) / rho)
    out[8] += 0.5 * (C[5] - dth[7] - 2 * T[3] * dux - (2 * T[4] + tbb) * duy
                     + (2 * Ua[6] * dth[0] + (2 * Ua[4] + 3 * p) * dth[1]) / rho)
    dM4 = (C[6] - dth[8] - 4 * (T[6] * dux + T[7] * duy)
           + 8 * (Ua[7] * dth[0] + Ua[8] * dth[1]) / rho)
    out[9] += rho * dM4 / (15 * p * p) - 2 * (1 + Ua[9]) * (dpxx + dpyy + dpzz) / 3 / p
    return out


def wall_sensitivity() -> None:
    """Centre T*, total shear stress, the wall cell's density and the walls' normal stress
    (the momentum flux through the wall faces) of every wall treatment against the default
    continuation."""
    from granhydro.couette.scheme import CouetteScheme

    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    print("| phi | g0 | walls | dT*/T* centre | d(P_xy + P^c_xy) centre | d rho wall cell | "
          "d wall normal stress |")
    print("|---|---|---|---|---|---|---|")
    original = CouetteScheme.add_enskog
    for phi in (0.01, 0.05):
        lam = units.mean_free_path(units.number_density(phi))
        for g0 in (1.0, g0_carnahan_starling(phi)):
            m0 = dataclasses.replace(case.model, phi=phi, H=20.0 * lam, enskog=True, g0=g0)
            T0 = case.T_star * (0.01 / phi) ** 2
            out = {}
            for label in ("continue", "zero gradient", "contact", "contact_sources",
                          "continue_sources"):
                m = m0 if label == "zero gradient" else dataclasses.replace(
                    m0, enskog_walls=label)
                if label == "zero gradient":
                    CouetteScheme.add_enskog = _zero_gradient_enskog
                try:
                    U = steady_state(m, T_star=T0).state
                finally:
                    CouetteScheme.add_enskog = original
                pcxy, pcyy = collisional_flux(m, U)
                c = [m.N // 2 - 1, m.N // 2]
                T = U[3:6].sum(axis=0) / 3 / U[0]
                # specular walls: the wall's normal stress is the wall cell's P_yy, plus its
                # P^c_yy where the fluxes continue into the (mirrored) ghost cells
                wall = U[4, 0] + (0.0 if label.startswith("contact") else pcyy[0])
                out[label] = (T[c].mean(), U[6, c].mean() + pcxy[c].mean(), U[0, 0], wall)
            ref = out["continue"]
            for label, v in out.items():
                if label == "continue":
                    continue
                print(f"| {phi:g} | {g0:.4f} | {label} | "
                      + " | ".join(f"{a / b - 1:+.2e}" for a, b in zip(v, ref)) + " |",
                      flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall-sensitivity", action="store_true")
    if ap.parse_args().wall_sensitivity:
        wall_sensitivity()
        return
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    base = case.model
    print("| phi | terms | g0 | T* centre | mu* kinetic | mu* total | N1 | N2 | "
          "P^c_yy/P_yy centre | wall cell | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for phi in (0.01, 0.05):
        lam = units.mean_free_path(units.number_density(phi))
        m0 = dataclasses.replace(base, phi=phi, H=20.0 * lam)
        T0 = case.T_star * (0.01 / phi) ** 2
        for label, ens, g0 in (("Boltzmann", False, 1.0), ("Enskog", True, 1.0),
                               ("Enskog", True, g0_carnahan_starling(phi))):
            m = dataclasses.replace(m0, enskog=ens, g0=g0)
            t = time.perf_counter()
            U = steady_state(m, T_star=T0).state
            wall = time.perf_counter() - t
            pcxy, pcyy = collisional_flux(m, U) if ens else (np.zeros(m.N), np.zeros(m.N))
            c = [m.N // 2 - 1, m.N // 2]
            vals = []
            for i in c:   # as granhydro.inspection.centre: local phi, mean of the two cells
                P = np.array([[U[3, i], U[6, i], 0.0], [U[6, i], U[4, i], 0.0],
                              [0.0, 0.0, U[5, i]]])
                rq = units.reduced_quantities(P, U[0, i], U[0, i] / units.material_density())
                vals.append((rq["T_star"], rq["mu_star"], rq["mu_star"] * (1 + pcxy[i] / U[6, i]),
                             rq["N1"], rq["N2"]))
            T_star, mu_k, mu_tot, N1, N2 = np.mean(vals, axis=0)
            rq = dict(T_star=T_star, mu_star=mu_k, N1=N1, N2=N2)
            P = np.diag([0.0, U[4, c].mean(), 0.0])
            print(f"| {phi:g} | {label} | {g0:.4f} | {rq['T_star']:.5g} | {rq['mu_star']:.5g} | "
                  f"{mu_tot:.5g} | {rq['N1']:.4f} | {rq['N2']:.5f} | "
                  f"{pcyy[c].mean() / P[1, 1]:.4f} | {pcyy[0] / U[4, 0]:.4f} | {wall:.1f} |",
                  flush=True)


if __name__ == "__main__":
    main()
