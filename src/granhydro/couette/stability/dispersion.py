"""Continuous linearisation of the 1-D system about uniform shear: the dispersion relation.

In primitive form the 1-D system is ``dU/dt = G(U, dU/dy) = (dW/dU)^-1 [-(dF/dU) dU/dy +
S(U, v_x)]``.  The uniform-shear state ``U0(y)`` has ``u_x = gamma_dot y``, ``u_y = q = 0``
and uniform ``rho, P, alpha2`` (the homogeneous state of
:func:`granhydro.homogeneous.steady_shear`); a perturbation ``dU exp(i k y + s t)`` obeys
``s dU = L(k) dU`` with ``L(k) = dG/dU |_(U0, dU0/dy) - i k A(U0)``.  ``dG/dU`` is taken at
fixed ``dU/dy = gamma_dot e_(u_x)`` by complex-step differentiation of the generated kernels
(their Python code rebound to complex arithmetic), exact to rounding.  ``A`` has no ``u_x``
and ``S_U`` depends on ``u_x`` only through ``u_x - v_x`` (Galilean invariance), so ``L(k)``
is the same at every ``y`` (:func:`galilean_defect`).  For large ``k``, ``s = -i k c + O(1)``:
complex characteristic speeds ``c`` give ``Re s ~ k |Im c|`` -- Hadamard ill-posedness
(docs/stability.md).
"""

from __future__ import annotations

import cmath
import math
import types
from functools import lru_cache

import numpy as np

from ... import units
from ...levels import field_info, get_level
from ...levels import _generated as gen
from .speeds import transport_jacobian

#: k lambda up to which the continuous relation is taken as the physical long-wave band
PHYSICAL_BAND = 1.0


def _complex(func, **globals_):
    """A generated numba kernel's Python code, with ``sqrt`` (and any given global)
    rebound so that it runs on complex numbers (complex-step derivatives)."""
    f = func.py_func
    g = dict(f.__globals__)
    g["sqrt"] = cmath.sqrt
    g.update(globals_)
    return types.FunctionType(f.__code__, g, f.__name__, f.__defaults__, f.__closure__)


@lru_cache(maxsize=None)
def _complex_kernels(level: str):
    from ...kinetics._generated import production_kernel

    prod = _complex(production_kernel)
    return (_complex(getattr(gen, f"jac_W_{level}")), _complex(getattr(gen, f"jac_F_{level}")),
            _complex(getattr(gen, f"source_{level}"), production_kernel=prod))


def _G(level: str, u, uy, v_x: float, inv_tau: float, e: float, second: bool, g0: float):
    """Primitive rate ``(dW/dU)^-1 (-(dF/dU) U_y + S)`` at one point (complex-safe)."""
    jw, jf, src = _complex_kernels(level)
    nf = len(u)
    M = np.zeros((nf, nf), dtype=complex)
    D = np.zeros((nf, nf), dtype=complex)
    S = np.zeros(nf, dtype=complex)
    jw(u, M)
    jf(u, D)
    src(u, v_x, inv_tau, e, 1.0, 1.0, g0, second, np.zeros(10, dtype=complex), S)
    return np.linalg.solve(M, -D @ uy + S)


def _complex_steppable(level: str) -> bool:
    """Whether the level's source kernel can run on complex numbers: its productions are
    the generated polynomial ``production_kernel`` (rebound by :func:`_complex_kernels`),
    not a compiled quadrature (the A-levels' ``anisotropic_kernel``)."""
    names = getattr(gen, f"source_{level}").py_func.__code__.co_names
    return "production_kernel" in names or "anisotropic_kernel" not in names


def _G_real(level: str, u, uy, v_x: float, inv_tau: float, e: float, second: bool, g0: float):
    """:func:`_G` on the compiled kernels (real arithmetic)."""
    code = get_level(level).tag
    nf = len(u)
    M, D, S = np.zeros((nf, nf)), np.zeros((nf, nf)), np.zeros(nf)
    gen.jac_W(code, u, M)
    gen.jac_F(code, u, D)
    gen.source(code, u, v_x, inv_tau, e, 1.0, 1.0, g0, second, np.zeros(10), S)
    return np.linalg.solve(M, -D @ uy + S)


def uniform_shear_primitive(level: str, sources: str, e: float, St: float, phi: float,
                            g0: float = 1.0, y: float = 0.0) -> np.ndarray:
    """Primitive fields of the homogeneous steady shear state at height ``y`` (reduced units).

    ``u_x = gamma_dot y`` (gamma_dot = 2), ``P = rho (gamma_dot sigma/2)^2 P*`` of
    :func:`granhydro.homogeneous.steady_shear` (or, for a level without a generic
    homogeneous kernel, of its ``LevelSpec.homogeneous_solver``), ``q = 0``, the kurtosis
    field (``alpha2`` or ``a2``) of the state.
    """
    spec = get_level(level)
    st = uniform_shear_state(level, sources, e, St, phi, g0)
    rho = units.number_density(phi)
    P = st.P(rho, units.GAMMA_DOT_REDUCED)
    U = np.zeros(spec.nf)
    U[0] = rho
    U[1] = units.GAMMA_DOT_REDUCED * y
    U[3], U[4], U[5], U[6] = P[0, 0], P[1, 1], P[2, 2], P[0, 1]
    for f in ("alpha2", "a2"):
        if spec.has(f):
            U[spec.index(f)] = getattr(st, f)
    return U


def uniform_shear_state(level: str, sources: str, e: float, St: float, phi: float,
                        g0: float = 1.0):
    """The level's steady uniform-shear state (a :class:`granhydro.homogeneous.ShearState`):
    :func:`granhydro.homogeneous.steady_shear` on its generated homogeneous kernel, or the
    level's own ``homogeneous_solver`` (``f(e, St, phi, *, level, g0)``)."""
    spec = get_level(level)
    spec.check_sources(sources)
    if spec.homogeneous_fields:
        from ...homogeneous import steady_shear

        return steady_shear(e, St, phi, model=level, sources=sources, g0=g0)
    return spec.own_solver("homogeneous")(e, St, phi, level=level, g0=g0)


def _model_params(model):
    return (model.level, model.sources, model.e, model.St, model.phi, model.g0)


@lru_cache(maxsize=64)
def _linear_operator(level, sources, e, St, phi, g0, y=0.0):
    """(J0, A0, U0) of ``L(k) = J0 - i k A0`` at height ``y`` (reduced units)."""
    gamma = units.GAMMA_DOT_REDUCED
    inv_tau = 0.0 if math.isinf(St) else gamma / St
    U0 = uniform_shear_primitive(level, sources, e, St, phi, g0, y)
    J0 = source_jacobian(level, U0, gamma * y, inv_tau, e, sources == "second", g0)
    A0 = transport_jacobian(level, U0)
    if _regularised(level):
        # R14 (docs/regularised.md eq. (R9)): L(k) = J0 - i k A0 - k^2 B N
        B, _, N = _regularisation(level, U0, e, g0)
        K2 = B @ N
    else:
        K2 = np.zeros_like(A0)
    return J0, A0, U0, K2


def source_jacobian(level: str, U0, v_x: float, inv_tau: float, e: float, second: bool,
                    g0: float) -> np.ndarray:
    """``dG/dU`` of the local rates under uniform shear at the state ``U0`` (reduced units;
    gas velocity ``v_x`` at the base point): complex step, or central differences for
    levels whose productions are compiled (A-levels' sphere rule)."""
    gamma = units.GAMMA_DOT_REDUCED
    nf = len(U0)
    uy = np.zeros(nf)
    uy[1] = gamma
    J0 = np.empty((nf, nf))
    if _complex_steppable(level):
        for j in range(nf):
            h = 1e-20 * max(1.0, abs(U0[j]), abs(U0[4]) if 3 <= j else 0.0)
            up = U0.astype(complex)
            up[j] += 1j * h
            J0[:, j] = _G(level, up, uy, v_x, inv_tau, e, second, g0).imag / h
    else:  # compiled productions (A-levels' sphere rule): central differences
        rho, T = U0[0], (U0[3] + U0[4] + U0[5]) / (3 * U0[0])
        dims = [field_info(f).dimension for f in get_level(level).fields]
        for j in range(nf):
            h = 1e-6 * (rho ** dims[j][0] * T ** (0.5 * dims[j][1]) if j != 1 else math.sqrt(T))
            up, um = U0.copy(), U0.copy()
            up[j] += h
            um[j] -= h
            J0[:, j] = (_G_real(level, up, uy, v_x, inv_tau, e, second, g0)
                        - _G_real(level, um, uy, v_x, inv_tau, e, second, g0)).real / (2 * h)
    return J0


def _regularised(level: str) -> bool:
    from ...levels._regularised_generated import REGULARISED

    return bool(REGULARISED[get_level(level).code])


def _regularisation(level: str, U0, e: float, g0: float, kernels=None):
    """``(B, C_x, N)`` of R14's extra rates linearised about uniform shear (eq. (R9)).

    The regularised moments ``Phi = (m_yxx, m_yyy, m_yzz, m_yxy, R_xy, R_yy, Y_y)`` are
    linear in the gradients, ``Phi = N(U) dU/dy`` (no ``d u_x``, ``d u_y``), and vanish at
    ``U0``; R14's extra rates ``B d_y Phi`` linearise to ``-k^2 B N``.  ``C_x`` holds the
    coefficients of ``d_y u_x`` of the product terms ``-m_yab d_y u_b`` (q rows) and ``-4 R_yb d_y u_b/(15 rho
    T^2)`` (alpha2 row) of the exact balance laws, which R14 leaves out (with them the
    linearisation would add ``i k gamma C_x N``; docs/regularised.md §4 shows that this
    variant is ill-posed again).  ``kernels``: ``(flux, kurtosis flux or None)`` of another
    variant of the level (default R14's generated ``regularised_flux``, ``kurtosis_flux``).
    """
    from ...levels._regularised_generated import kurtosis_flux, regularised_flux

    flux, kflux = (regularised_flux, kurtosis_flux) if kernels is None else kernels
    nf = len(U0)
    N = np.zeros((7, nf))
    out = np.empty(6)
    for j in range(nf):
        du = np.zeros(nf)
        du[j] = 1.0
        flux(U0, du, e, 1.0, 1.0, g0, out)
        N[:6, j] = out
        if kflux is not None:
            N[6, j] = kflux(U0, du, e, 1.0, 1.0, g0)
    rho, T = U0[0], (U0[3] + U0[4] + U0[5]) / (3.0 * U0[0])
    B = np.zeros((nf, 7))
    for c in range(4):
        B[3 + c, c] = -1.0                    # dP_ab/dt -= d_y m_yab
    B[7, 4] = B[8, 5] = -0.5                  # dq_a/dt -= (1/2) d_y R_ya
    B[9, 6] = -1.0 / (15.0 * rho * T * T)     # dalpha2/dt -= d_y Y_y / (15 rho T^2)
    Cx = np.zeros((nf, 7))                    # coefficients of d_y u_x in the product terms
    Cx[7, 0] = -1.0                           # q_x: - m_yxx d_y u_x
    Cx[8, 3] = -1.0                           # q_y: - m_yxy d_y u_x
    Cx[9, 4] = -4.0 / (15.0 * rho * T * T)    # alpha2: - 4 R_xy d_y u_x / (15 rho T^2)
    return B, Cx, N


def linear_operator(model, k_lambda: float, y: float = 0.0) -> np.ndarray:
    """``L(k) = dG/dU - i k A(U0)`` of the continuous linearised system.

    Parameters
    ----------
    model : CouetteModel
        Only level, sources, e, St, phi, g0 are used.
    k_lambda : float
        Wavenumber in units of ``1/lambda``.
    y : float
        Height (reduced units) of the base point; ``L`` is y-independent (Galilean
        invariance, :func:`galilean_defect`).

    Returns
    -------
    ndarray (complex), shape (nf, nf), in reduced units (time 1/gamma_dot with gamma_dot = 2).
    """
    J0, A0, _, K2 = _linear_operator(*_model_params(model), y)
    k = k_lambda / model.mean_free_path
    return J0 - 1j * k * A0 - k * k * K2


def galilean_defect(model, y: float = 10.0) -> float:
    """``max |L(y) - L(0)| / max |L(0)|`` at ``k lambda = 1``: 0 up to rounding if the linearised
    coefficients are y-independent (Galilean invariance of A and of the sources)."""
    L0 = linear_operator(model, 1.0, 0.0)
    L1 = linear_operator(model, 1.0, y)
    return float(np.max(np.abs(L1 - L0)) / np.max(np.abs(L0)))


def dispersion_relation(model, k) -> np.ndarray:
    """Growth rates of perturbations ``exp(i k y)`` of the continuous uniform-shear state.

    Parameters
    ----------
    model : CouetteModel
        Physical parameters (level, sources, e, St, phi, g0); the grid is not used.
    k : float or array_like
        Wavenumber(s) in units of ``1/lambda`` (``lambda = model.mean_free_path``).

    Returns
    -------
    ndarray (complex), shape (nk, nf)
        Eigenvalues ``s`` of ``L(k)`` in units of ``gamma_dot`` (``Re s > 0``: growth), each
        row sorted by decreasing real part.
    """
    ks = np.atleast_1d(np.asarray(k, dtype=float))
    J0, A0, _, K2 = _linear_operator(*_model_params(model), 0.0)
    kk = ks / model.mean_free_path
    L = J0[None] - 1j * kk[:, None, None] * A0[None] - (kk * kk)[:, None, None] * K2[None]
    s = np.linalg.eigvals(L) / model.gamma_dot
    idx = np.argsort(-s.real, axis=1)
    return np.take_along_axis(s, idx, axis=1)


def max_growth(model, k) -> np.ndarray:
    """Largest ``Re s / gamma_dot`` of :func:`dispersion_relation` at each ``k lambda``."""
    return dispersion_relation(model, k)[:, 0].real


def physical_growth(model, band: float = PHYSICAL_BAND) -> float:
    """Largest growth (units of gamma_dot) of the continuous relation at ``0 < k lambda <= band``
    (the physical long-wave growth, if any), 0 if all long waves decay."""
    ks = np.linspace(0.0, band, 41)[1:]
    return max(0.0, float(np.max(max_growth(model, ks))))
