"""Damping homotopy of R14's steady main case on 0.04 lambda (docs/regularised.md §5).

    NUMBA_CACHE_DIR=/tmp/nb_VARIANT PYTHONPATH=src python docs/scripts/regularised_damping_homotopy.py VARIANT

VARIANT: ``R14`` (the level as shipped), ``noneq`` (the kurtosis flux without its rho and T
gradient terms: ``kurtosis_flux_nonequilibrium``) or ``zero`` (no kurtosis flux).  From the
damped steady state on N = 500 (dy = 0.04 lambda) the steady scheme's damping factor is
lowered step by step to 0, each Newton solve starting from the last; prints the centre T*,
the change per step and where Newton fails.  The variants swap a global of the compiled
kernels, so each needs its own numba cache directory (first run compiles, ~1 min).
"""
import sys, dataclasses, time, numpy as np
import granhydro.couette.kernels as K
import granhydro.levels._regularised_generated as RG
variant = sys.argv[1] if len(sys.argv) > 1 else "R14"
if variant == "noneq":
    K.kurtosis_flux = RG.kurtosis_flux_nonequilibrium
elif variant == "zero":
    from numba import njit
    @njit
    def _zero(u, du, e, sigma, m, g0):
        return 0.0
    K.kurtosis_flux = _zero
from granhydro.case import load_case
from granhydro.couette.drivers import steady_state
from granhydro.couette.newton import newton_steady
from pathlib import Path
case = load_case(Path(__file__).resolve().parents[2] / "cases" / "couette_suspension.toml")
m = dataclasses.replace(case.model, level="R14", N=500, limiter="central")
U = steady_state(m, T_star=case.T_star).state
T=(U[3]+U[4]+U[5])/(3*U[0]); n=U.shape[1]
print(variant, "damped T*", T[n//2-1:n//2+1].mean(), flush=True)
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
