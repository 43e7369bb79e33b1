"""Derived alternatives to the alpha2 d theta term of R14's kurtosis flux (analysis only).

docs/regularised.md §5, "Derived alternatives to the alpha2 d theta term".  Used by
``regularised_damping_homotopy.py`` and ``regularised_frozen.py``; nothing here is used by a
solver of the package.  The variants:

* ``homogeneous_alpha2`` (candidate (d)): Y's first-order correction is linear in the
  gradients; a Chapman-Enskog expansion about the homogeneous (uniform-shear) state
  evaluates the coefficient of each gradient with the zeroth-order (homogeneous) state, so
  the ``alpha2`` of the ``alpha2 d theta`` term is the uniform-shear value ``alpha2_0`` of
  the case's (e, St, phi), not the local one; the local deviation ``alpha2 - alpha2_0``
  times ``d theta`` is a product of two first-order quantities (second order, dropped);
* ``homogeneous`` (candidate (d), every coefficient): the same for every non-equilibrium
  coefficient of (R10): ``alpha2 -> alpha2_0`` (in both of its terms), ``Pi_yy -> p
  (Pi_yy/p)_0``, and ``q_y d q_y`` dropped (``q_0 = 0``: second order);
* ``couplings`` (candidate (a)): R14 plus the production couplings of ``R`` into the stress
  production (``kappa_PR``) and of ``Y`` into the heat-flux production (``kappa_qY``), with
  the rates of ``R = w - 7 T Pi`` and ``Y = rho<C^4 C_i> - 28 theta q_i`` made consistent
  with them (``kappa_R + 7 kappa_PR``, ``kappa_Y + 14 kappa_qY``: the time derivatives of
  the Grad values ``7 T Pi`` and ``28 theta q`` now carry the couplings);
  ``couplings_qY``/``couplings_PR``: one of the two only;
  ``couplings_homogeneous_alpha2``, ``couplings_PR_homogeneous_alpha2`` (``..._homogeneous``):
  both couplings, or ``kappa_PR`` only, with the kurtosis flux of ``homogeneous_alpha2``
  (``homogeneous``); ``couplings_none``: neither (a check of the swapped kernels: it
  must give R14).

The ``couplings`` variants need ``R_xx, R_zz`` and ``Y_x``, which the shipped kernels do not
have; :func:`coupling_kernels` derives them (sympy, about 20 s) into a module in the numba
cache directory.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
from pathlib import Path

import numpy as np
from numba import njit

import granhydro.levels._regularised_generated as RG

COUPLINGS = ("couplings", "couplings_qY", "couplings_PR", "couplings_homogeneous_alpha2",
             "couplings_PR_homogeneous_alpha2", "couplings_homogeneous",
             "couplings_PR_homogeneous", "couplings_none", "couplings_Rrate_homogeneous_alpha2")
HOMOGENEOUS = ("homogeneous_alpha2", "homogeneous")
NAMES = HOMOGENEOUS + COUPLINGS


def uniform_shear_reference(model):
    """``(alpha2_0, (Pi_yy/p)_0)`` of the steady uniform-shear state of ``model``'s (e, St, phi)."""
    from granhydro.couette.stability.dispersion import uniform_shear_primitive

    U0 = uniform_shear_primitive("R14", model.sources, model.e, model.St, model.phi, model.g0)
    p = (U0[3] + U0[4] + U0[5]) / 3.0
    return float(U0[9]), float((U0[4] - p) / p)


def homogeneous_alpha2_flux(a2_0: float):
    """R14's Y_y with the alpha2 of its alpha2 d theta term set to ``a2_0`` (the part is
    exactly linear in alpha2, so it is the kernels' difference at the state with alpha2 =
    a2_0)."""
    full, rest = RG.kurtosis_flux, RG.kurtosis_flux_no_alpha2_dT

    @njit
    def flux(u, du, e, sigma, m, g0):
        v = u.copy()
        v[9] = a2_0
        return (rest(u, du, e, sigma, m, g0) + full(v, du, e, sigma, m, g0)
                - rest(v, du, e, sigma, m, g0))
    return flux


def homogeneous_flux(a2_0: float, pi0: float):
    """Y_y of (R10) with every non-equilibrium coefficient at the homogeneous state:
    alpha2 -> a2_0, Pi_yy -> pi0 p (P_xx, P_zz shifted to keep p), q_y -> 0."""
    full = RG.kurtosis_flux

    @njit
    def flux(u, du, e, sigma, m, g0):
        v = u.copy()
        p = (u[3] + u[4] + u[5]) / 3.0
        shift = p * (1.0 + pi0) - u[4]
        v[4] = u[4] + shift
        v[3] = u[3] - 0.5 * shift
        v[5] = u[5] - 0.5 * shift
        v[8] = 0.0
        v[9] = a2_0
        return full(v, du, e, sigma, m, g0)
    return flux


def kurtosis_variant(name: str, model):
    """The ``kurtosis_flux`` kernel of a homogeneous-coefficient variant for ``model``."""
    a2_0, pi0 = uniform_shear_reference(model)
    if name == "homogeneous_alpha2":
        return homogeneous_alpha2_flux(a2_0)
    if name == "homogeneous":
        return homogeneous_flux(a2_0, pi0)
    raise ValueError(f"unknown variant {name!r}")


# ---------------------------------------------------------------------------------------
# candidate (a): the production couplings kappa_PR, kappa_qY
# ---------------------------------------------------------------------------------------
def _coupling_source() -> str:
    import sympy as sp

    from granhydro._codegen import assign, unpack
    from granhydro.levels import regularised as R

    spec, U, dU = R.fields_and_gradients()
    nu_R, nu_Y = sp.symbols("nu_R nu_Y", positive=True)
    exprs = [("out[0]", -R.grad_residual(R.psi_w(0, 0), True) / nu_R),
             ("out[1]", -R.grad_residual(R.psi_w(2, 2), True) / nu_R),
             ("out[2]", -R.grad_residual(R.psi_y(0), True) / nu_Y)]
    lines = ['"""R_xx, R_zz, Y_x of R14 (analysis only, docs/scripts/_yform_variants.py)."""',
             "from math import pi, sqrt", "from numba import njit",
             "from granhydro.levels._regularised_generated import rates, kurtosis_rate", "", "",
             "@njit(cache=True, nogil=True)",
             "def extra_moments(u, du, e, sigma, m, g0, out):"]
    lines += unpack([str(x) for x in U], "u")
    lines += unpack([str(x) for x in dU], "du")
    lines += ["    T = (P_xx + P_yy + P_zz) / (3.0 * rho)",
              "    km, kR = rates(e)",
              "    base = g0 * sigma * sigma * (rho / m) * sqrt(T)",
              "    nu_R = kR * base",
              "    nu_Y = kurtosis_rate(e) * base"]
    lines += assign(exprs, prefix="r")
    return "\n".join(lines) + "\n"


def coupling_kernels():
    """The compiled ``extra_moments(u, du, e, sigma, m, g0, out)``: out = (R_xx, R_zz, Y_x)
    of R14's closure (R4) with R14's rule (R3) (rho, T gradients kept in R and Y)."""
    d = Path(os.environ.get("NUMBA_CACHE_DIR", "/tmp")) / "yform_gen"
    d.mkdir(parents=True, exist_ok=True)
    path = d / "yform_extra_moments.py"
    if not path.exists():
        path.write_text(_coupling_source())
    if str(d) not in sys.path:
        sys.path.insert(0, str(d))
    return importlib.import_module("yform_extra_moments").extra_moments


def coupling_coefficients(e: float, which: str = "couplings"):
    """``(kappa_PR, kappa_qY, rate factor of R, rate factor of Y)``: the couplings kept by
    ``which`` and the factors ``kappa_R/(kappa_R + 7 kappa_PR)``,
    ``kappa_Y/(kappa_Y + 14 kappa_qY)`` that make R's and Y's rates consistent with them."""
    sp_ = math.sqrt(math.pi)
    kPR = sp_ * (e - 3) * (e + 1) / 35
    kqY = sp_ * (e + 1) * (51 * e - 83) / 840
    if which == "couplings_qY":
        kPR = 0.0
    elif which.startswith("couplings_PR"):
        kqY = 0.0
    elif which == "couplings_none":
        kPR = kqY = 0.0
    elif which not in ("couplings", "couplings_homogeneous_alpha2", "couplings_homogeneous",
                       "couplings_Rrate_homogeneous_alpha2"):
        raise ValueError(f"unknown variant {which!r}")
    elif which == "couplings_Rrate_homogeneous_alpha2":
        kqY = 0.0
    _, kR = RG.rates(e)
    kY = RG.kurtosis_rate(e)
    fR, fY = kR / (kR + 7 * kPR), kY / (kY + 14 * kqY)
    if which == "couplings_Rrate_homogeneous_alpha2":
        kPR = 0.0
    return kPR, kqY, fR, fY


def coupling_kurtosis_flux(which: str, model):
    """The kurtosis flux a coupling variant takes: R14's, or a homogeneous variant's."""
    for name in ("homogeneous_alpha2", "homogeneous"):
        if which.endswith("_" + name):
            return kurtosis_variant(name, model)
    return RG.kurtosis_flux


def install_couplings(K, which: str, e: float, model=None):
    """Swap ``regularised_faces`` and ``regularised_rate`` of ``couette.kernels`` (module
    ``K``, before anything is compiled) for the coupling variant ``which``: the faces carry,
    besides R14's seven moments (R and Y at the consistent rates), the production terms
    ``kappa_PR base R_ab/T`` (rows 7-10: xx, yy, zz, xy) and ``kappa_qY base Y_a/(2T)``
    (rows 11, 12: x, y); the cell adds their face average to the P and q rows.  Specular
    walls only (the main case)."""
    kPR, kqY, fR, fY = coupling_coefficients(e, which)
    extra = coupling_kernels()
    flux = RG.regularised_flux
    kflux = coupling_kurtosis_flux(which, model)

    @njit
    def faces(U, Ub, dy, level, maxwell_lo, maxwell_hi, e, sigma, m, g0):
        nf = U.shape[0]
        nfaces = Ub.shape[1]
        Fr = np.empty((13, nfaces))
        grad = np.empty(nf)
        val = np.empty(6)
        ex = np.empty(3)
        for j in range(nfaces):
            a = j + 1
            for k in range(nf):
                grad[k] = (U[k, a + 1] - U[k, a]) / dy
            u = Ub[:, j]
            flux(u, grad, e, sigma, m, g0, val)
            extra(u, grad, e, sigma, m, g0, ex)
            for c in range(4):
                Fr[c, j] = val[c]
            Rxy, Ryy = fR * val[4], fR * val[5]
            Yy = fY * kflux(u, grad, e, sigma, m, g0)
            Rxx, Rzz, Yx = fR * ex[0], fR * ex[1], fY * ex[2]
            Fr[4, j], Fr[5, j], Fr[6, j] = Rxy, Ryy, Yy
            T = (u[3] + u[4] + u[5]) / (3.0 * u[0])
            base = g0 * sigma * sigma * (u[0] / m) * math.sqrt(T)
            Fr[7, j] = kPR * base * Rxx / T
            Fr[8, j] = kPR * base * Ryy / T
            Fr[9, j] = kPR * base * Rzz / T
            Fr[10, j] = kPR * base * Rxy / T
            Fr[11, j] = 0.5 * kqY * base * Yx / T
            Fr[12, j] = 0.5 * kqY * base * Yy / T
        return Fr

    shipped_rate = K.regularised_rate   # the divergence of rows 0-6, as shipped

    @njit
    def rate(Fr, i, ui, dy, out):
        shipped_rate(Fr, i, ui, dy, out)
        for c in range(6):  # productions: P_xx, P_yy, P_zz, P_xy, q_x, q_y
            out[3 + c, i] += 0.5 * (Fr[7 + c, i] + Fr[7 + c, i + 1])

    K.regularised_faces = faces
    K.regularised_rate = rate
    K.kurtosis_variant_flux = kflux  # for the frozen analysis of the homotopy script


def coupling_principal_part(u, e, which: str, g0: float = 1.0, kflux=None):
    """``(S, N)`` of the coupling variant at the state ``u`` (reduced units): the extended
    regularised moments ``Phi = (m_yxx, m_yyy, m_yzz, m_yxy, R_xy, R_yy, Y_y, R_xx, R_zz,
    Y_x) = N dU/dy`` (R and Y at the consistent rates) and the production matrix ``S`` (rows
    of the fields) with ``dU/dt += S Phi``; the frozen principal part gains ``+ i k S N``."""
    kPR, kqY, fR, fY = coupling_coefficients(e, which)
    extra = coupling_kernels()
    nf = len(u)
    N = np.zeros((10, nf))
    val, ex = np.empty(6), np.empty(3)
    for j in range(nf):
        du = np.zeros(nf)
        du[j] = 1.0
        RG.regularised_flux(u, du, e, 1.0, 1.0, g0, val)
        extra(u, du, e, 1.0, 1.0, g0, ex)
        N[:6, j] = val
        N[6, j] = (RG.kurtosis_flux if kflux is None else kflux)(u, du, e, 1.0, 1.0, g0)
        N[7:, j] = ex
    N[4:6] *= fR
    N[7:9] *= fR
    N[6] *= fY
    N[9] *= fY
    rho, T = u[0], (u[3] + u[4] + u[5]) / (3.0 * u[0])
    base = g0 * rho * math.sqrt(T)
    S = np.zeros((nf, 10))
    S[3, 7] = S[4, 5] = S[5, 8] = S[6, 4] = kPR * base / T   # P_xx, P_yy, P_zz, P_xy
    S[7, 9] = S[8, 6] = 0.5 * kqY * base / T                 # q_x, q_y
    return S, N


#: the split variants of R14's kurtosis flux (analysis kernels of levels/regularised.py):
#: name -> generated kernel, or None for the two built here ("zero", "alpha2_dT_x<c>")
FLUX_PARTS = {"R14": None, "noneq": "kurtosis_flux_nonequilibrium", "zero": None,
              "no_alpha2_dT": "kurtosis_flux_no_alpha2_dT", "no_Pi_dT": "kurtosis_flux_no_Pi_dT"}


def install_flux_part(K, RG, variant: str) -> bool:
    """Swap ``K.kurtosis_flux`` (``granhydro.couette.kernels``) for a split variant of R14's
    kurtosis flux (:data:`FLUX_PARTS`, or ``alpha2_dT_x<c>``: its alpha2 d theta term times
    c), before anything is compiled; returns False if ``variant`` is not one of them.  Each
    variant needs its own ``NUMBA_CACHE_DIR``."""
    from numba import njit

    if variant.startswith("alpha2_dT_x"):
        c = float(variant[len("alpha2_dT_x"):])
        full, rest = RG.kurtosis_flux, RG.kurtosis_flux_no_alpha2_dT

        @njit
        def _scaled(u, du, e, sigma, m, g0):
            y0 = rest(u, du, e, sigma, m, g0)
            return y0 + c * (full(u, du, e, sigma, m, g0) - y0)

        K.kurtosis_flux = _scaled
        return True
    if variant not in FLUX_PARTS:
        return False
    if FLUX_PARTS[variant]:
        K.kurtosis_flux = getattr(RG, FLUX_PARTS[variant])
    elif variant == "zero":
        @njit
        def _zero(u, du, e, sigma, m, g0):
            return 0.0

        K.kurtosis_flux = _zero
    return True
