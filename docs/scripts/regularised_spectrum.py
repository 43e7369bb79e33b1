"""The spectrum of R14's steady channel state against the grid (docs/regularised.md §5).

    PYTHONPATH=src python docs/scripts/regularised_spectrum.py [--N 150 250 300 400 500 700
        1000 1500] [--limiters central mc] [--frozen] [--figure docs/figures/spectrum_R14.png]
        [--figure-frozen docs/figures/frozen_R14_channel.png] [--refusal 500]
    NUMBA_CACHE_DIR=/tmp/nb_VARIANT PYTHONPATH=src python docs/scripts/regularised_spectrum.py \
        --variant VARIANT --N 200 300 500 --limiters central

For the main case (cases/couette_suspension.toml) at R14 (``--level`` another level) on each
grid: the steady solver's
state, then the rightmost eigenvalues of the *marching* scheme linearised about it
(:func:`granhydro.couette.stability.spectrum.steady_spectrum`), printed as the slowest mode
and the channel-centre mode (rate, e-folding strain, cells, wavelength in cells and in
lambda).  ``--variant`` swaps R14's kurtosis flux for one of the split or derived variants of
``_yform_variants.py`` (analysis only, own numba cache; the coupling variants also swap the
regularised faces).  ``--refusal N`` runs the check a march makes
before it starts (``drivers.check_march_spectrum``) on N cells and prints its message and
time.  ``--frozen`` prints the
frozen-coefficient dispersion relation *with the local sources* about single cells of the
N = 500 state: ``L(k) = dG/dU - i k A - k^2 B N`` at the cell's primitive state and local
shear rate (the uniform-shear linearisation of :mod:`granhydro.couette.stability.dispersion`
evaluated at a channel state), beside the same at the homogeneous shear state, and its
short-wave limit with R14's kurtosis flux, with it minus its alpha2 d theta term, and
without it, and the growth if m, R, Y were fields relaxing to R14's closure (no fluxes of
their own).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def _install_variant() -> str:
    if "--variant" not in sys.argv:
        return "R14"
    import granhydro.couette.kernels as K
    import granhydro.levels._regularised_generated as RG

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _yform_variants as YV

    v = sys.argv[sys.argv.index("--variant") + 1]
    if YV.install_flux_part(K, RG, v):
        return v
    if v in YV.HOMOGENEOUS:
        K.kurtosis_flux = YV.kurtosis_variant(v, _case().model)
    elif v in YV.COUPLINGS:
        YV.install_couplings(K, v, _case().model.e, _case().model)
    else:
        raise SystemExit(f"unknown variant {v!r}: {sorted(YV.FLUX_PARTS)}, alpha2_dT_x<c>, "
                         f"{sorted(YV.HOMOGENEOUS)} or {sorted(YV.COUPLINGS)}")
    return v


def _case():
    from granhydro.case import load_case

    return load_case(ROOT / "cases" / "couette_suspension.toml")


def centre_T(m, U) -> float:
    N = m.N
    c = U[3:6, N // 2 - 1:N // 2 + 1].sum(axis=0) / (3 * U[0, N // 2 - 1:N // 2 + 1])
    return float(np.mean(c)) / (m.gamma_dot ** 2 / 4.0)


def spectra(Ns, limiters, variant, level="R14"):
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.stability.spectrum import steady_spectrum

    case = _case()
    rows = []
    print(f"{level if level != 'R14' else variant}, main case; rightmost eigenvalues of the marching scheme about the "
          "steady solver's state (units gamma_dot)")
    for lim in limiters:
        for N in Ns:
            m = dataclasses.replace(case.model, level=level, N=N, limiter=lim)
            t0 = time.time()
            U = steady_state(m, T_star=case.T_star).state
            sp = steady_spectrum(m, U)
            dyl = m.dy / m.mean_free_path
            # the channel-centre mode: the rightmost one not spread over the whole channel
            centre = next((i for i in range(sp.eigenvalues.size)
                           if sp.where(i)[1] - sp.where(i)[0] < 0.6 * N), None)
            line = (f"  {lim:7s} N = {N:5d} (dy = {dyl:.4f} lambda), centre T* "
                    f"{centre_T(m, U):.2f}: rightmost {sp.describe(0)}")
            if centre is not None and centre != 0:
                line += f"; centre mode {sp.describe(centre)}"
            if centre is not None:
                lam = sp.wavelength_cells(centre) * dyl
                line += f" (wavelength {lam:.2f} lambda)"
            print(line + f"  [{time.time() - t0:.1f} s]", flush=True)
            rows.append((lim, N, dyl, sp.growth,
                         sp.eigenvalues[centre].real if centre is not None else math.nan))
    return rows


def _frozen_parts(m, U0, shear, kernels=None):
    """``(J0, A0, B, N)`` of the frozen linearisation at the primitive state ``U0`` with the
    local shear rate ``shear``: the source Jacobian by complex step (as
    ``dispersion.source_jacobian``, at this shear rate), the transport Jacobian and R14's
    regularisation ``B``, ``N`` (``kernels`` as ``dispersion._regularisation`` takes them)."""
    from granhydro.couette.stability import dispersion as D
    from granhydro.couette.stability.speeds import transport_jacobian

    nf = len(U0)
    uy = np.zeros(nf)
    uy[1] = shear
    J0 = np.empty((nf, nf))
    for j in range(nf):
        h = 1e-20 * max(1.0, abs(U0[j]), abs(U0[4]) if j >= 3 else 0.0)
        up = U0.astype(complex)
        up[j] += 1j * h
        J0[:, j] = D._G("R14", up, uy, U0[1], m.inv_tau, m.e, True, m.g0).imag / h
    B, _, Nn = D._regularisation("R14", U0, m.e, m.g0, kernels=kernels)
    return J0, transport_jacobian("R14", U0), B, Nn


def frozen(N: int = 500, figure_path: Path | None = None) -> None:
    """Frozen-coefficient growth with the local sources at cells of the N = 500 state."""
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.pde import CouettePDE
    from granhydro.couette.stability import dispersion as D

    case = _case()
    m = dataclasses.replace(case.model, level="R14", N=N, limiter="central")
    U = steady_state(m, T_star=case.T_star).state
    y = CouettePDE(m).y
    ks = np.array([0.5, 1, 2, 3, 5, 10, 20, 50, 1e3])

    def growth(U0, shear, ks=ks):
        J0, A0, B, Nn = _frozen_parts(m, U0, shear)
        K2 = B @ Nn
        out = []
        for k in ks:
            kk = k / m.mean_free_path
            out.append(np.linalg.eigvals(J0 - 1j * kk * A0 - kk * kk * K2).real.max())
        return np.array(out) / m.gamma_dot

    Uh = D.uniform_shear_primitive("R14", "second", m.e, m.St, m.phi, m.g0)
    if figure_path is not None:
        _frozen_figure(m, U, y, growth, figure_path)
    print(f"\nfrozen-coefficient growth with the local sources (units gamma_dot), R14 N = {N}")
    print("  k lambda                        " + " ".join(f"{k:7.4g}" for k in ks))
    print("  homogeneous shear state          " + " ".join(f"{g:+7.3f}" for g in
                                                        growth(Uh, m.gamma_dot)))
    rho = U[0]
    T = (U[3] + U[4] + U[5]) / (3 * rho)
    dux = np.gradient(U[1], y)
    for i in (N // 2, int(0.4 * N), int(0.3 * N), int(0.2 * N), int(0.1 * N)):
        lab = (f"cell {i:3d}, y/H {y[i] / m.H:+.2f}, a2 {U[-1][i]:.2f}, "
               f"P_xx/p {U[3][i] / (rho[i] * T[i]):.2f}")
        print(f"  {lab:32s} " + " ".join(f"{g:+7.3f}" for g in growth(U[:, i], dux[i])))


def frozen_y_forms(N: int = 500) -> None:
    """The frozen growth (with sources) at very short waves about the R14 state, with R14's
    kurtosis flux, with it minus its alpha2 d theta term, and without it."""
    import granhydro.levels._regularised_generated as RG
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.pde import CouettePDE

    case = _case()
    m = dataclasses.replace(case.model, level="R14", N=N, limiter="central")
    U = steady_state(m, T_star=case.T_star).state
    y = CouettePDE(m).y
    dux = np.gradient(U[1], y)
    ks = np.array([3, 10, 30, 100, 1e3, 1e4, 1e5])
    forms = {"R14's Y": None,
             "Y without alpha2 d theta": (RG.regularised_flux, RG.kurtosis_flux_no_alpha2_dT),
             "without Y": (RG.regularised_flux, None)}
    print(f"\nfrozen growth with the local sources at short waves (units gamma_dot), about "
          f"R14's N = {N} state")
    print("  k lambda                              " + " ".join(f"{k:7.0e}" for k in ks))
    for name, kern in forms.items():
        for i in (N // 2, int(0.4 * N), int(0.3 * N), int(0.1 * N)):
            J0, A0, B, Nn = _frozen_parts(m, U[:, i], dux[i], kern)
            K2 = B @ Nn
            g = [np.linalg.eigvals(J0 - 1j * (k / m.mean_free_path) * A0
                                   - (k / m.mean_free_path) ** 2 * K2).real.max()
                 / m.gamma_dot for k in ks]
            lab = f"{name}, y/H {y[i] / m.H:+.2f}"
            print(f"  {lab:37s} " + " ".join(f"{x:+7.3f}" for x in g))


def frozen_relaxation(N: int = 500) -> None:
    """The same frozen growth if the regularised moments Phi = (m_yab, R_ya, Y_y) were fields
    relaxing to R14's closure at their production rates, without fluxes of their own:
    ``dPhi/dt = -nu (Phi - N dU/dy)``, ``dU/dt = ... + B dPhi/dy`` (an extended linear
    system; for ``|s| << nu`` it is R14's)."""
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.imex import kurtosis_rate, regularised_rates
    from granhydro.couette.pde import CouettePDE
    from granhydro.couette.stability import dispersion as D

    case = _case()
    m = dataclasses.replace(case.model, level="R14", N=N, limiter="central")
    U = steady_state(m, T_star=case.T_star).state
    y = CouettePDE(m).y
    dux = np.gradient(U[1], y)
    km, kR = regularised_rates(m.e)
    rates = np.array([km] * 4 + [kR] * 2 + [kurtosis_rate(m.e)])
    ks = np.array([1, 3, 10, 30, 100, 1e3, 1e4])
    Uh = D.uniform_shear_primitive("R14", "second", m.e, m.St, m.phi, m.g0)
    print("\nfrozen growth if m, R, Y relaxed to R14's closure as fields (no fluxes of their "
          "own), units gamma_dot")
    print("  k lambda                  " + " ".join(f"{k:8.0e}" for k in ks))
    for lab, U0, shear in (("homogeneous shear", Uh, m.gamma_dot),
                           ("channel centre", U[:, N // 2], dux[N // 2]),
                           ("y/H -0.40", U[:, int(0.1 * N)], dux[int(0.1 * N)])):
        J0, A0, B, Nn = _frozen_parts(m, U0, shear)
        nf = len(U0)
        rho = U0[0]
        nu = rates * m.g0 * rho * math.sqrt((U0[3] + U0[4] + U0[5]) / (3 * rho))
        g = []
        for k in ks:
            kk = k / m.mean_free_path
            L = np.zeros((nf + 7, nf + 7), dtype=complex)
            L[:nf, :nf] = J0 - 1j * kk * A0
            L[:nf, nf:] = 1j * kk * B
            L[nf:, :nf] = np.diag(nu) @ (1j * kk * Nn)
            L[nf:, nf:] = -np.diag(nu)
            g.append(np.linalg.eigvals(L).real.max() / m.gamma_dot)
        print(f"  {lab:25s} " + " ".join(f"{x:+8.3f}" for x in g))


def _frozen_figure(m, U, y, growth, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ks = np.geomspace(0.3, 1e3, 60)
    dux = np.gradient(U[1], y)
    N = m.N
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(ks, growth(D_uniform(m), m.gamma_dot, ks), "k--", label="homogeneous shear")
    for f in (0.5, 0.4, 0.3, 0.2, 0.1):
        i = int(f * N)
        ax.plot(ks, growth(U[:, i], dux[i], ks), label=f"y/H = {y[i] / m.H:+.2f}, "
                f"alpha2 {U[-1][i]:.2f}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_ylim(-0.3, 0.45)
    ax.set_xlabel("k lambda")
    ax.set_ylabel("largest Re s / gamma_dot")
    ax.set_title("R14, main case: frozen growth with the local sources", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def D_uniform(m):
    from granhydro.couette.stability import dispersion as D

    return D.uniform_shear_primitive("R14", "second", m.e, m.St, m.phi, m.g0)


def refusal(N: int = 500) -> None:
    """The check a march makes before it starts (``drivers.check_march_spectrum``) on the
    main case at R14 with the central scheme: its message (the mode, the largest stable grid
    from ``drivers.stable_cells``) and its time."""
    from granhydro.couette.drivers import check_march_spectrum
    from granhydro.errors import ParameterError

    case = _case()
    m = dataclasses.replace(case.model, level="R14", N=N, limiter="central")
    t0 = time.time()
    try:
        r = check_march_spectrum(m, case.T_star)
        print(f"\nN = {N}: passes ({r['slowest']})", end="")
    except ParameterError as exc:
        print(f"\nN = {N}: refused: {exc}", end="")
    print(f" [{time.time() - t0:.1f} s]")


def figure(rows, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for lim, mark in (("central", "o-"), ("mc", "s--")):
        r = [x for x in rows if x[0] == lim]
        if r:
            ax.plot([x[2] for x in r], [x[4] for x in r], mark, label=f"centre mode, {lim}")
    ax.axhline(0.0, color="k", lw=0.6)
    off = [x for x in rows if x[0] == "mc" and x[4] > 0.06]
    for x in off:   # the limiter's kink at the centre extremum: not a mode of the march
        ax.annotate(f"mc {x[4]:+.2f}\n(limiter kink)", (x[2], 0.058), fontsize=7,
                    ha="center", va="top")
    ax.set_ylim(-0.05, 0.065)
    ax.set_xscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("dy / lambda")
    ax.set_ylabel("Re s / gamma_dot")
    ax.set_title("R14, main case: growth of the channel-centre mode")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def main() -> None:
    warnings.simplefilter("ignore", RuntimeWarning)
    variant = _install_variant()
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, nargs="+", default=[150, 250, 300, 400, 500, 700, 1000,
                                                         1500])
    ap.add_argument("--limiters", nargs="+", default=["central", "mc"])
    ap.add_argument("--variant", default="R14")
    ap.add_argument("--level", default="R14", help="the level of the spectra (variants: R14)")
    ap.add_argument("--frozen", action="store_true")
    ap.add_argument("--figure", type=Path)
    ap.add_argument("--figure-frozen", type=Path)
    ap.add_argument("--refusal", type=int, metavar="N",
                    help="also run the march check on N cells (central scheme)")
    a = ap.parse_args()
    rows = spectra(a.N, a.limiters, variant, a.level)
    if a.frozen or a.figure_frozen:
        frozen(figure_path=a.figure_frozen)
        frozen_y_forms()
        frozen_relaxation()
    if a.figure:
        figure(rows, a.figure)
    if a.refusal:
        refusal(a.refusal)


if __name__ == "__main__":
    main()
