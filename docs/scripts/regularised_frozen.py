"""Frozen-coefficient principal part of R14 about the steady Couette states (docs/regularised.md §4).

    PYTHONPATH=src python docs/scripts/regularised_frozen.py

The analysis of docs/regularised.md §4 linearises about uniform shear, where q = 0. The
steady Couette states carry a heat flux, and the products q x grad(rho, T) of R's residual
(eq. (R8)) enter the linearisation only there. Per cell of the steady states of G14 and R14
(cases/couette_suspension.toml, N = 200), this prints the largest
``Re s / gamma_dot`` of the principal part ``-i k A(U) - k^2 B N(U)`` (eq. (R9) without the
bounded source Jacobian) at ``k lambda = 10 ... 1e5``, for R14's kernels, for R14 without
its kurtosis flux (eq. (R10)), and for its first version (gradients of Pi, q, alpha2 only in
m and R, no kurtosis flux: ``regularised_flux_nonequilibrium``).
Then the same with the source Jacobian (the full ``L(k)`` of eq. (R9)) about uniform shear
(e = 0.9, St = 10, reduced units) with a heat flux added, ``q = (a_x, a_y) rho T^(3/2)``.
Above ``k lambda ~ 3e5`` the double-precision eigenvalues lose the bounded part to
round-off (checked with 60-digit mpmath: R14 at e = 0.9, St = 10 gives -0.0801 at 1e4, 1e6
and 3e6, where numpy gives -0.080, +0.19 and +2.6), so the scan stops at 1e5.
A few seconds once compiled.  ``--y-parts``: the same for R14 with its kurtosis flux
without its temperature term, without one of its two parts (alpha2 d theta, Pi_yy
d theta) or with the alpha2 d theta part times 0.75 (docs/regularised.md §5).
``--derived``: the derived alternatives of docs/scripts/_yform_variants.py (docs/regularised.md
§5, "Derived alternatives to the alpha2 d theta term"), beside R14.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np

from granhydro import units
from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.couette.model import CouetteModel
from granhydro.couette.stability import dispersion as D
from granhydro.couette.stability.speeds import transport_jacobian
from granhydro.levels import _regularised_generated as RG

ROOT = Path(__file__).resolve().parents[2]
KS = np.array([1e1, 1e2, 1e3, 1e4, 1e5])


VARIANTS = {"R14": (RG.regularised_flux, RG.kurtosis_flux),
            "R14 without Y": (RG.regularised_flux, None),
            "first version": (RG.regularised_flux_nonequilibrium, None)}
#: analysis only (docs/regularised.md §5): R14 with one part of Y's d theta term dropped,
#: ``--y-parts`` (the steady states stay R14's)
Y_PARTS = {"Y without d theta": (RG.regularised_flux, RG.kurtosis_flux_nonequilibrium),
           "Y without alpha2 d theta": (RG.regularised_flux, RG.kurtosis_flux_no_alpha2_dT),
           "Y without Pi_yy d theta": (RG.regularised_flux, RG.kurtosis_flux_no_Pi_dT)}


def _alpha2_dT_scaled(c):
    """R14's Y with its alpha2 d theta term times c (the kernels are linear in it)."""
    from numba import njit
    full, rest = RG.kurtosis_flux, RG.kurtosis_flux_no_alpha2_dT

    @njit
    def scaled(u, du, e, sigma, m, g0):
        y0 = rest(u, du, e, sigma, m, g0)
        return y0 + c * (full(u, du, e, sigma, m, g0) - y0)
    return scaled


Y_PARTS["Y with alpha2 d theta x 0.75"] = (RG.regularised_flux, _alpha2_dT_scaled(0.75))


def diffusion(u, e, variant, g0=1.0):
    """``B N(u)`` of eq. (R9) for a variant of :data:`VARIANTS` (reduced units)."""
    B, _, N = D._regularisation("R14", u, e, g0, kernels=VARIANTS[variant])
    return B @ N


#: the kurtosis flux of the coupling variants that take the homogeneous alpha2 (``--derived``)
HOMOGENEOUS_KFLUX: dict = {}


def principal(u, e, variant, g0=1.0):
    """``(A, K)``: the frozen principal part is ``-i k A - k^2 K``.  A variant given as a
    string (``_yform_variants.COUPLINGS``) adds production couplings, ``A -> A - S N``."""
    A = transport_jacobian("R14", u)
    spec = VARIANTS[variant]
    if isinstance(spec, str):
        import _yform_variants as YV
        B, _, _ = D._regularisation("R14", u, e, g0)
        S, N = YV.coupling_principal_part(u, e, spec, g0, kflux=HOMOGENEOUS_KFLUX.get(spec))
        return A - S @ N, B @ N[:7]
    return A, diffusion(u, e, variant, g0)


def worst_growth(U, m, variant):
    """Largest Re s/gamma_dot of -i k A - k^2 B N over the cells, per k; and its cell."""
    k = KS / m.mean_free_path
    worst = np.full(len(k), -np.inf)
    cell = np.zeros(len(k), dtype=int)
    for i in range(U.shape[1]):
        u = np.ascontiguousarray(U[:, i])
        A, K = principal(u, m.e, variant, m.g0)
        for n, kk in enumerate(k):
            s = np.linalg.eigvals(-1j * kk * A - kk * kk * K).real.max() / m.gamma_dot
            if s > worst[n]:
                worst[n], cell[n] = s, i
    return worst, cell


def source_jacobian(u, e, St):
    """``dG/dU`` at the state ``u`` under uniform shear (reduced units)."""
    return D.source_jacobian("R14", u, 0.0, units.GAMMA_DOT_REDUCED / St, e, True, 1.0)


def with_heat_flux(e=0.9, St=10.0, fluxes=((0.0, 0.0), (0.02, 0.0), (0.1, 0.0), (0.0, 0.1),
                                              (0.1, 0.05), (0.3, -0.1))):
    """Largest Re s/gamma_dot of the full L(k) about uniform shear plus a heat flux."""
    m = CouetteModel(level="R14", e=e, St=St, phi=0.01)
    U0 = D.uniform_shear_primitive("R14", "second", e, St, 0.01, 1.0, 0.0)
    rho, T = U0[0], (U0[3] + U0[4] + U0[5]) / (3 * U0[0])
    k = np.array([1e2, 1e3, 1e4, 1e5]) / m.mean_free_path
    print(f"uniform shear e = {e}, St = {St:g} with q = (a_x, a_y) rho T^1.5; "
          "largest Re s/gamma_dot at k lambda = 1e2, 1e3, 1e4, 1e5")
    for ax, ay in fluxes:
        u = U0.copy()
        u[7], u[8] = ax * rho * T**1.5, ay * rho * T**1.5
        J = source_jacobian(u, e, St)
        row = []
        for name in VARIANTS:
            A, K = principal(u, e, name)
            row.append(name + " " + " ".join(
                f"{np.linalg.eigvals(J - 1j * kk * A - kk * kk * K).real.max() / m.gamma_dot:+.3f}"
                for kk in k))
        print(f"  a = ({ax:g}, {ay:g}): " + "; ".join(row))


def main() -> None:
    import sys
    warnings.simplefilter("ignore", RuntimeWarning)
    if "--y-parts" in sys.argv[1:]:
        VARIANTS.clear()
        VARIANTS.update(Y_PARTS)
    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    if "--derived" in sys.argv[1:]:
        import _yform_variants as YV
        VARIANTS.clear()
        VARIANTS["R14"] = (RG.regularised_flux, RG.kurtosis_flux)
        VARIANTS["Y without alpha2 d theta"] = (RG.regularised_flux,
                                                RG.kurtosis_flux_no_alpha2_dT)
        for name in YV.HOMOGENEOUS:
            VARIANTS[name] = (RG.regularised_flux, YV.kurtosis_variant(name, case.model))
        for name in YV.COUPLINGS:
            VARIANTS[name] = name
            HOMOGENEOUS_KFLUX[name] = YV.coupling_kurtosis_flux(name, case.model)
    print("k lambda:", " ".join(f"{k:g}" for k in KS))
    for state_level in ("G14", "R14"):
        m = dataclasses.replace(case.model, level=state_level, N=200)
        U = steady_state(m, T_star=case.T_star).state
        for name in VARIANTS:
            g, c = worst_growth(U, m, name)
            print(f"{state_level} steady state, {name}: largest Re s/gamma_dot "
                  + " ".join(f"{x:+.3f}" for x in g) + f"  (cells {c.tolist()} of {m.N})")
    with_heat_flux()


if __name__ == "__main__":
    main()
