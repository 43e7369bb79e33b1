"""R14 beside G14: dispersion figure and growth table (docs/regularised.md §4).

Usage::

    PYTHONPATH=src python cases/make_regularised_figures.py [--out docs/figures]

Writes ``dispersion_R14.png`` / ``.csv`` (largest continuous growth rate ``Re s/gamma_dot``
against ``k lambda`` for G14, R14 and two variants of R14 that docs/regularised.md §4 shows
to be ill-posed or worse: the full first-order residual with the rho and T gradients, and
R14 with the product terms ``m d u``, ``R d u``; e = 0.9, St = inf and 10) and prints the
table of docs/regularised.md §4 (about 1 min), with five more variants at k lambda = 1e4:
R14 without its kurtosis flux (eq. (R10)) and with it but without its temperature term,
m's density-gradient term split by ``theta d ln rho = d p/rho - d theta`` into its pressure
and its temperature part, and the production coupling ``kappa_PR`` of R into the stresses
(eq. (R5)) with R's consistent rate ``kappa_R + 7 kappa_PR``.
"""

from __future__ import annotations

import argparse
import csv
import math
from functools import lru_cache
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granhydro import units  # noqa: E402
from granhydro.couette import stability as S  # noqa: E402
from granhydro.couette.model import CouetteModel  # noqa: E402
from granhydro.couette.stability import dispersion as D  # noqa: E402
from granhydro.levels._regularised_generated import (  # noqa: E402
    kurtosis_flux_nonequilibrium, rates, regularised_flux_full)

PHI = 0.01


@lru_cache(maxsize=1)
def _r_tensor():
    """(R_xx, R_yy, R_zz, R_xy) of R14's rule (R3) as a numpy function of (u, du, nu_R):
    the derivation of levels/regularised.py, lambdified (sympy, a few seconds)."""
    import sympy as sp

    from granhydro.levels import regularised as REG

    spec, U, dU = REG.fields_and_gradients()
    nu_R = sp.Symbol("nu_R", positive=True)
    exprs = [-REG.grad_residual(REG.psi_w(i, j), True) / nu_R
             for i, j in ((0, 0), (1, 1), (2, 2), (0, 1))]
    return sp.lambdify((U, dU, nu_R), exprs, "numpy")


def variant_growth(e, St, ks, variant):
    """Largest Re s/gamma_dot of R14's linearisation with ``variant`` = "full" (rho and T
    gradients kept in m and R: ``regularised_flux_full``), "products" (R14 plus the
    product terms ``i k gamma C_x N`` of eq. (R9)), "m dp" / "m dtheta" (R14 plus the
    pressure / temperature part of m's term ``-3 theta Pi_<ij d_k> ln rho``) or "kappa_PR"
    (R14 plus ``dP_ab/dt += kappa_PR g0 sigma^2 n sqrt(T) R_ab/T``, R with the rate
    ``kappa_R + 7 kappa_PR``: ``+ i k C R(k)`` in eq. (R9)) or "no Y" (R14 without its
    kurtosis flux, eq. (R10)) or "Y no T" (its kurtosis flux without the temperature-gradient
    term of eq. (R10): ``kurtosis_flux_nonequilibrium``)."""
    m = CouetteModel(level="R14", e=e, St=St, phi=PHI)
    J0, A0, U0, K2 = D._linear_operator(*D._model_params(m), 0.0)
    B, Cx, N = D._regularisation("R14", U0, e, 1.0)
    A = A0
    nf = len(U0)
    if variant in ("full", "m dp", "m dtheta"):
        Nf = N.copy()
        out = np.empty(6)
        for j in range(nf):
            du = np.zeros(nf)
            du[j] = 1.0
            regularised_flux_full(U0, du, e, 1.0, 1.0, 1.0, out)
            Nf[:6, j] = out
        if variant == "full":
            N = Nf
        else:
            # m's extra term is E d rho = E (rho/theta)(theta d ln rho), theta d ln rho =
            # d p/rho - d theta, d p = d tr P/3, d theta = (d p - theta d rho)/rho
            rho, th = U0[0], (U0[3] + U0[4] + U0[5]) / (3 * U0[0])
            E = (Nf - N)[:4, 0] * rho / th
            g = np.zeros(nf)
            if variant == "m dp":
                g[3:6] = 1 / (3 * rho)
            else:
                g[0], g[3:6] = th / rho, -1 / (3 * rho)
            N = N.copy()
            N[:4] += np.outer(E, g)
        K2 = B @ N
    elif variant == "kappa_PR":
        km, kR = rates(e)
        kPR = -math.sqrt(math.pi) * (1 + e) * (3 - e) / 35
        rho, T = U0[0], (U0[3] + U0[4] + U0[5]) / (3 * U0[0])
        base = rho * math.sqrt(T)
        N = N.copy()
        N[4:6] *= kR / (kR + 7 * kPR)
        K2 = B @ N
        NR = np.zeros((4, nf))
        for j in range(nf):
            du = np.zeros(nf)
            du[j] = 1.0
            NR[:, j] = _r_tensor()(U0, du, (kR + 7 * kPR) * base)
        C = np.zeros((nf, 4))
        for c in range(4):
            C[3 + c, c] = kPR * base / T
        A = A0 - C @ NR                     # -i k A gains + i k C N_R
    elif variant in ("no Y", "Y no T"):
        N = N.copy()
        N[6] = 0.0
        if variant == "Y no T":
            for j in range(nf):
                du = np.zeros(nf)
                du[j] = 1.0
                N[6, j] = kurtosis_flux_nonequilibrium(U0, du, e, 1.0, 1.0, 1.0)
        K2 = B @ N
    elif variant == "products":
        A = A0 - units.GAMMA_DOT_REDUCED * (Cx @ N)
    kk = np.asarray(ks) / m.mean_free_path
    L = J0[None] - 1j * kk[:, None, None] * A[None] - (kk * kk)[:, None, None] * K2[None]
    return np.linalg.eigvals(L).real.max(axis=1) / m.gamma_dot


def growth(level, e, St, ks):
    return S.max_growth(CouetteModel(level=level, e=e, St=St, phi=PHI), ks)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures")
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    ks = np.geomspace(0.05, 1e4, 200)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    table = {"k_lambda": ks}
    for ax, St in zip(axes, (math.inf, 10.0)):
        tag = "inf" if math.isinf(St) else f"{St:g}"
        curves = {"G14": growth("G14", 0.9, St, ks), "R14": growth("R14", 0.9, St, ks),
                  "R14 with rho, T gradients": variant_growth(0.9, St, ks, "full"),
                  "R14 with m du, R du": variant_growth(0.9, St, ks, "products")}
        for (name, g), style, col in zip(curves.items(), ("-", "-", "--", ":"),
                                         ("C3", "C0", "C1", "C2")):
            table[f"{name}_St{tag}"] = g
            ax.plot(ks, np.where(g > 0, g, np.nan), style, color=col, label=f"{name}")
            ax.plot(ks, np.where(g <= 0, -g, np.nan), style, color=col, alpha=0.35)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("k lambda")
        ax.set_title(f"e = 0.9, St = {tag}: growth (dark), decay |Re s| (faint)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("largest Re s / gamma_dot")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "dispersion_R14.png", dpi=120)
    with open(out / "dispersion_R14.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(table))
        for row in zip(*table.values()):
            w.writerow([f"{v:.6g}" for v in row])
    print(f"wrote {out / 'dispersion_R14.png'} and .csv")
    kt = [10.0, 1e3, 1e4]
    print("| e | St | G14 k lambda = 10 | G14 1e4 | R14 10 | R14 1e3 | R14 1e4 | "
          "R14 + rho,T gradients 1e4 | R14 + m du, R du 1e4 |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows2 = []
    for e in (0.9, 0.7, 0.5):
        for St in (math.inf, 10.0):
            g = growth("G14", e, St, [10.0, 1e4])
            r = growth("R14", e, St, kt)
            f = variant_growth(e, St, [1e4], "full")
            p = variant_growth(e, St, [1e4], "products")
            print(f"| {e} | {St:g} | {g[0]:+.3f} | {g[1]:+.1f} | {r[0]:+.3f} | {r[1]:+.3f} | "
                  f"{r[2]:+.3f} | {f[0]:+.1f} | {p[0]:+.3f} |")
            v = [variant_growth(e, St, [1e4], name)[0]
                 for name in ("no Y", "Y no T", "m dp", "m dtheta", "kappa_PR")]
            rows2.append(f"| {e} | {St:g} | {v[0]:+.3f} | {v[1]:+.3f} | {v[2]:+.3f} | "
                         f"{v[3]:+.1f} | {v[4]:+.3f} |")
    print("\n| e | St | R14 without Y, 1e4 | R14, Y without its d theta term, 1e4 | "
          "R14 + m's d p part, 1e4 | R14 + m's d theta part, 1e4 | R14 + kappa_PR, 1e4 |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
