"""Damping homotopy of R14's steady main case on 0.04 lambda (docs/regularised.md §5).

    NUMBA_CACHE_DIR=/tmp/nb_VARIANT PYTHONPATH=src python docs/scripts/regularised_damping_homotopy.py VARIANT

VARIANT: ``R14`` (the level as shipped), ``noneq`` (the kurtosis flux without its rho and T
gradient terms: ``kurtosis_flux_nonequilibrium``), ``zero`` (no kurtosis flux), ``no_alpha2_dT``
or ``no_Pi_dT`` (R14's flux without one of the two parts of its temperature term, last term
of (R10): ``kurtosis_flux_no_alpha2_dT``, ``kurtosis_flux_no_Pi_dT``; it has no density
term), ``alpha2_dT_x<c>`` (R14's flux with its alpha2 d T term scaled by c, e.g.
``alpha2_dT_x0.5``), or a derived alternative of docs/scripts/_yform_variants.py
(``homogeneous_alpha2``, ``homogeneous``, ``couplings``, ``couplings_qY``, ``couplings_PR``
and the combinations listed there;
docs/regularised.md §5, "Derived alternatives to the alpha2 d theta term").  ``--N n`` sets
the grid (default 500), ``--damped-only`` prints only the damped steady state's centre T*
(the N = 200 comparison with DSMC), its centre mu*, N1, N2 and wall values.  ``--frozen`` also prints the
largest frozen-coefficient growth ``Re s/gamma_dot`` of the variant's principal part
(docs/scripts/regularised_frozen.py) at ``k lambda`` = 1e3 and 1e5 about the variant's own
damped state and its last converged state.  From the
damped steady state on N (500: dy = 0.04 lambda) the steady scheme's damping factor is
lowered step by step to 0, each Newton solve starting from the last; prints the centre T*,
the change per step and where Newton fails.  The variants swap a global of the compiled
kernels, so each needs its own numba cache directory (first run compiles, ~1 min).
"""
import sys, dataclasses, time, numpy as np
import granhydro.couette.kernels as K
import granhydro.levels._regularised_generated as RG
from pathlib import Path
import _yform_variants as YV
args = sys.argv[1:]
variant = args[0] if args and not args[0].startswith("--") else "R14"
N = int(args[args.index("--N") + 1]) if "--N" in args else 500
if YV.install_flux_part(K, RG, variant):
    pass
elif variant in YV.HOMOGENEOUS:
    from granhydro.case import load_case as _load
    _case = _load(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
    K.kurtosis_flux = YV.kurtosis_variant(variant, _case.model)
    print(variant, "uniform-shear alpha2_0, (Pi_yy/p)_0:",
          " ".join(f"{x:.5f}" for x in YV.uniform_shear_reference(_case.model)), flush=True)
elif variant in YV.COUPLINGS:
    from granhydro.case import load_case as _load
    _case = _load(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
    YV.install_couplings(K, variant, _case.model.e, _case.model)
    print(variant, "kappa_PR, kappa_qY, rate factors of R, Y:",
          " ".join(f"{x:.5f}" for x in YV.coupling_coefficients(_case.model.e, variant)),
          flush=True)
else:
    raise SystemExit(f"unknown variant {variant!r}; expected one of {sorted(YV.FLUX_PARTS)}, "
                     "alpha2_dT_x<c> or a derived alternative of _yform_variants.py")
from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.couette.newton import newton_steady
from pathlib import Path
case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
m = dataclasses.replace(case.model, level="R14", N=N, limiter="central")
U = steady_state(m, T_star=case.T_star).state
T=(U[3]+U[4]+U[5])/(3*U[0]); n=U.shape[1]
print(variant, "N", N, "damped T*", T[n//2-1:n//2+1].mean(), flush=True)


def frozen(U, label):
    """Largest Re s/gamma_dot of the variant's frozen principal part over the cells."""
    from granhydro.couette.stability import dispersion as D
    from granhydro.couette.stability.speeds import transport_jacobian
    worst = []
    for kl in (1e3, 1e5):
        k = kl / m.mean_free_path
        best, cell = -np.inf, -1
        for i in range(U.shape[1]):
            u = np.ascontiguousarray(U[:, i])
            A = transport_jacobian("R14", u)
            if variant in YV.COUPLINGS:
                B, _, _ = D._regularisation("R14", u, m.e, m.g0)
                S, Nm = YV.coupling_principal_part(
                    u, m.e, variant, m.g0,
                    kflux=K.kurtosis_variant_flux if hasattr(K, "kurtosis_variant_flux") else None)
                A, Km = A - S @ Nm, B @ Nm[:7]
            else:
                B, _, Nm = D._regularisation("R14", u, m.e, m.g0,
                                             kernels=(RG.regularised_flux, K.kurtosis_flux))
                Km = B @ Nm
            g = np.linalg.eigvals(-1j * k * A - k * k * Km).real.max() / m.gamma_dot
            if g > best:
                best, cell = g, i
        worst.append(f"{best:+.3f} (cell {cell})")
    print(f"  frozen growth about the {label}: k lambda 1e3 {worst[0]}, 1e5 {worst[1]}",
          flush=True)


if "--frozen" in args:
    import warnings
    warnings.simplefilter("ignore", RuntimeWarning)
    frozen(U, "damped state")
if "--damped-only" in args:
    from granhydro import inspection, units
    prof = {f: U[i] for i, f in enumerate(m.fields)}
    prof["y"] = (np.arange(n) + 0.5) * m.H / n - m.H / 2
    c = inspection.centre(prof)
    print(f"  centre mu* {c['mu_star']:.4f}, N1 {c['N1']:.4f}, N2 {c['N2']:.4f}; "
          f"wall-cell alpha2 {U[9, 0]:.3f}, largest alpha2 {U[9].max():.3f}, "
          f"wall-cell rho/n {U[0, 0] / units.number_density(m.phi):.2f}", flush=True)
    raise SystemExit(0)
for f in (2.0, 1.0, 0.5, 0.25, 0.1, 0.03, 0.0):
    t0 = time.time()
    try:
        r = newton_steady(m, U, tolerance=1e-10, dtau0=1e8, damping=(f, 4.0))
        d = max(np.max(np.abs(r.state[k]-U[k]))/np.max(np.abs(U[k])) for k in range(3, 9))
        U = r.state
        T=(U[3]+U[4]+U[5])/(3*U[0])
        print(f"  damping {f}: its {r.iterations} step-change {d:.2e} T* {T[n//2-1:n//2+1].mean():.3f}", flush=True)
    except Exception as exc:
        print(f"  damping {f}: fail {str(exc)[:100]}", flush=True); break
# the last converged state: alpha2 (largest, wall cell) and its grid-scale content
a2 = U[9]
rough = lambda f: np.max(np.abs(f[2:] - 2 * f[1:-1] + f[:-2])) / np.max(np.abs(f))  # noqa: E731
if "--frozen" in args:
    frozen(U, "last converged state")
print(f"  last state: largest alpha2 {a2.max():.3f}, wall-cell alpha2 {a2[0]:.3f}, "
      f"grid-scale |second difference|/max: alpha2 {rough(a2):.2e}, T {rough(T):.2e}",
      flush=True)
