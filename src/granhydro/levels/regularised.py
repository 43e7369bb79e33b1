"""Regularised 14-moment closure R14 (derivation time only: sympy).  docs/regularised.md.

G14 sets the moments beyond its 14 fields to the values of Grad's distribution (12): the
traceless third moment ``m_ijk = rho <C_<i C_j C_k>>`` to 0, the traceless fourth moment
``w_ij = rho <C^2 C_<i C_j>>`` to ``7 T Pi_ij`` and the kurtosis flux ``rho <C^4 C_i>`` to
its Grad value.  R14 corrects all three from their own balance laws, by order of magnitude
as in Struchtrup & Torrilhon's R13 (docs/regularised.md, eqs. (R1)-(R10)):

* the balance law of a peculiar moment ``psi(C)`` (docs/regularised.md eq. (R1))

      d_t(rho<psi>) + d_k(rho u_k <psi> + rho <C_k psi>) - <d psi/d C_a> d_b P_ab
          + rho <C_k d psi/d C_a> d_k u_a = -(1/tau_v) rho <C . grad_C psi> + aleph[psi]

  is evaluated with G14's distribution; the time derivative of the Grad value of
  ``rho<psi>`` is taken from G14's own equations (:func:`granhydro.levels.symbolic.
  primitive_system`).  What is left is the *Grad residual* ``Res[psi]``;
* its linear production in the regularised moment, ``-nu_psi (rho<psi> - Grad value)``, is
  derived with the exact collision integrator (:func:`production_rates`), and the balance
  ``nu_psi (rho<psi> - Grad value) = -Res[psi]`` gives the correction (eq. (R4));
* only the part of ``Res`` that is linear in the field gradients is kept (eq. (R3)): the
  terms with the velocity gradient and the local production and drag terms are dropped, so
  the correction vanishes in every homogeneous state (uniform fields, any uniform shear) and
  R14's homogeneous equations are G14's.  In ``m`` the gradients of ``rho`` and ``T`` are
  dropped as well (its term ``-3 theta Pi_<ij d_k> ln rho`` makes the system ill-posed about
  uniform shear); in ``R`` they are kept (eq. (R8): ``q_<i d_j> theta - theta q_<i d_j> ln
  rho``, products with ``q``, which vanish in the linearisation about any homogeneous state)
  and in the kurtosis flux ``Y_y`` (eq. (R10): a ``d theta`` term, bounded growth about
  uniform shear, docs/regularised.md §4).

Everything is 1-D plane Couette (fields depend on ``y``), in the field symbols of
:func:`granhydro.levels.symbolic.conservative_system` (G14) and gradient symbols ``d_<field>``.
:func:`generate_source` prints ``levels/_regularised_generated.py``.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .._codegen import assign, printer, unpack
from .spec import all_levels, get_level
from .symbolic import C_SYM, average, primitive_system

#: the Grad level whose fields and homogeneous equations R14 keeps
BASE = "G14"
#: regularised moments the 1-D fluxes need, in kernel output order
FLUX_NAMES = ("m_yxx", "m_yyy", "m_yzz", "m_yxy", "R_xy", "R_yy")
#: the regularised fifth moment of the kurtosis flux (its own kernel)
KURTOSIS_FLUX_NAME = "Y_y"
_AX = {"x": 0, "y": 1, "z": 2}


def fields_and_gradients():
    """Field symbols of the base level (1-D layout) and their gradient symbols ``d_<f>``."""
    spec = get_level(BASE)
    U = sp.symbols(spec.fields, real=True)
    dU = sp.symbols([f"d_{f}" for f in spec.fields], real=True)
    return spec, U, dU


def psi_m(i: int, j: int, k: int):
    """``C_<i C_j C_k>``: the symmetric traceless part of ``C_i C_j C_k``."""
    C = C_SYM
    C2 = sum(c * c for c in C)
    d = lambda a, b: 1 if a == b else 0  # noqa: E731
    return sp.expand(C[i] * C[j] * C[k]
                     - C2 * (C[i] * d(j, k) + C[j] * d(i, k) + C[k] * d(i, j)) / 5)


def psi_y(i: int):
    """``C^4 C_i``: the moment whose flux enters the kurtosis (rho <C^4>) balance."""
    C = C_SYM
    C2 = sum(c * c for c in C)
    return sp.expand(C2 * C2 * C[i])


def psi_w(i: int, j: int):
    """``C^2 C_<i C_j>``: the traceless part of ``C^2 C_i C_j``."""
    C = C_SYM
    C2 = sum(c * c for c in C)
    return sp.expand(C2 * C[i] * C[j] - (C2 * C2 / 3 if i == j else 0))


@lru_cache(maxsize=None)
def _transport_rates():
    """``d_t U`` of the base level without its local sources: ``-A(U) dU/dy``."""
    spec, U, dU = fields_and_gradients()
    A = primitive_system(BASE)["A"]
    return [-sum(A[k, j] * dU[j] for j in range(len(U))) for k in range(len(U))]


def grad_residual(psi, hydrodynamic: bool = False) -> sp.Expr:
    """Gradient part of the Grad residual ``Res[psi]`` in 1-D (docs/regularised.md eq. (R2)).

    ``psi`` is a polynomial in the peculiar velocity :data:`C_SYM`.  Returns the left-hand
    side of eq. (R1) over G14's distribution, the time derivative of ``rho<psi>`` from G14's
    transport terms, with the velocity gradients ``d_u_x, d_u_y`` set to zero (the local
    production and drag terms are not included).  ``hydrodynamic=False`` (R14) also drops
    the gradients of ``rho`` and ``T`` (eq. (R3)): only the gradients of the non-equilibrium
    fields ``Pi, q, alpha2`` are kept (``d P_aa`` enters as ``d Pi_aa = d P_aa - d tr P/3``);
    ``True`` keeps them (the full first-order residual, ill-posed in shear:
    docs/regularised.md §4).
    """
    spec, U, dU = fields_and_gradients()
    s = dict(zip(spec.fields, U))
    rho, uy = s["rho"], s["u_y"]
    dd = lambda expr: sum(sp.diff(expr, U[k]) * dU[k] for k in range(len(U)))  # noqa: E731
    dsym = dict(zip(spec.fields, dU))
    C = C_SYM
    dens = rho * average(BASE, psi)
    flux = rho * average(BASE, C[1] * psi) + uy * dens
    rates = _transport_rates()
    res = sum(sp.diff(dens, U[k]) * rates[k] for k in range(len(U)))
    res += dd(flux)
    # - <d psi/dC_a> d_y P_ay  (the momentum balance: Du/Dt = -(1/rho) d_b P_ab + drag)
    res -= average(BASE, sp.diff(psi, C[0])) * dsym["P_xy"]
    res -= average(BASE, sp.diff(psi, C[1])) * dsym["P_yy"]
    # + rho <C_y d psi/dC_a> d_y u_a
    res += rho * average(BASE, C[1] * sp.diff(psi, C[0])) * dsym["u_x"]
    res += rho * average(BASE, C[1] * sp.diff(psi, C[1])) * dsym["u_y"]
    res = res.subs({dsym["u_x"]: 0, dsym["u_y"]: 0})
    if hydrodynamic:
        return sp.factor_terms(sp.expand(sp.simplify(res)))
    # keep the gradients of Pi, q, alpha2 only: d rho = d T = 0, i.e. d P_aa -> d Pi_aa
    tr = (dsym["P_xx"] + dsym["P_yy"] + dsym["P_zz"]) / 3
    res = res.subs({dsym["rho"]: 0, dsym["P_xx"]: dsym["P_xx"] - tr,
                    dsym["P_yy"]: dsym["P_yy"] - tr, dsym["P_zz"]: dsym["P_zz"] - tr},
                   simultaneous=True)
    return sp.factor_terms(sp.expand(sp.simplify(res)))


# ----------------------------------------------------------------------------------------
# linear production rates of m and R (exact collision integrator)
# ----------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def production_rates(esym: sp.Symbol | None = None) -> dict[str, sp.Expr]:
    """Linear production rates of the regularised moments, ``nu = kappa g0 sigma^2 n sqrt(T)``.

    With the 26-moment extension of (12) (docs/regularised.md eq. (R5))

        Phi_m = m_ijk c_i c_j c_k / (6 rho T^(3/2)),
        Phi_R = R_ij c_i c_j (c^2 - 7) / (28 rho T^2),

    which reproduce ``m`` and ``R = w - 7 T Pi`` and leave the 14 fields unchanged, the
    productions are ``aleph[m C_<i C_j C_k>] = -nu_m m_ijk`` and
    ``aleph[m C^2 C_<i C_j>] = -nu_R R_ij + ...`` (plus a coupling of ``R`` into the stress
    production, ``aleph[m C_<i C_j>] = kappa_PR g0 sigma^2 n sqrt(T) R_ij/T``, reported, not
    used: R14 keeps G14's productions).  The kurtosis flux's fifth moment
    ``Y_i = rho <C^4 C_i> - (its value under (12))`` has the extension

        Phi_Y = Y_i c_i (c^4 - 14 c^2 + 35) / (280 rho T^(5/2))

    (orthogonal to every field of (12)), the rate ``aleph[m C^4 C_i] = -nu_Y Y_i + ...`` and a
    coupling ``kappa_qY`` into the heat-flux production (reported, not used).

    Returns
    -------
    dict
        ``kappa_m``, ``kappa_R``, ``kappa_Y``, ``kappa_PR``, ``kappa_qY`` (sqrt(pi) times
        polynomials in e) and, for
        reference, ``kappa_P`` and ``kappa_q`` of the same integrator (stress and heat-flux
        relaxation rates of (12), ``nu = kappa g0 sigma^2 n sqrt(T)``).
    """
    from ..kinetics.collision import _one, basis_q, collision_moment, dot, to_sympy

    es = esym if esym is not None else sp.Symbol("e")

    def lin(psi, h):
        # linear part of aleph = K T^.. (1/2) sum_AB c_A c_B I, cross terms twice
        return to_sympy(collision_moment(psi, _one, h), es)

    xyz = lambda c: c[0] * c[1] * c[2]  # noqa: E731
    c2xy = lambda c: dot(c, c) * c[0] * c[1]  # noqa: E731
    xy = lambda c: c[0] * c[1]  # noqa: E731
    hR = lambda c: c[0] * c[1] * (dot(c, c) - 7) / 14  # noqa: E731  (R_xy = R_yx = 1)
    c2x = lambda c: dot(c, c) * c[0]  # noqa: E731
    c4x = lambda c: dot(c, c) ** 2 * c[0]  # noqa: E731
    hY = lambda c: c[0] * (dot(c, c) ** 2 - 14 * dot(c, c) + 35) / 280  # noqa: E731  (Y_x = 1)
    out = {
        "kappa_m": -lin(xyz, xyz),          # m_xyz = 1: Phi_m = c_x c_y c_z
        "kappa_R": -lin(c2xy, hR),
        "kappa_Y": -lin(c4x, hY),
        "kappa_PR": lin(xy, hR),
        "kappa_qY": lin(c2x, hY),
        "kappa_P": -lin(xy, xy),             # pi_xy = 1: Phi = c_x c_y
        "kappa_q": -lin(c2x, basis_q(0)) / 2,
    }
    return {k: sp.factor(sp.expand(v)) for k, v in out.items()}


# ----------------------------------------------------------------------------------------
# the regularised moments and the extra rates they give
# ----------------------------------------------------------------------------------------
#: which residuals keep the gradients of rho and T (``grad_residual(..., hydrodynamic)``),
#: per variant: (in m, in R)
VARIANTS = {
    "R14": (False, True),              # the level (docs/regularised.md eq. (R3))
    "full": (True, True),              # analysis only: ill-posed about uniform shear (§4)
    "nonequilibrium": (False, False),  # analysis only: Pi, q, alpha2 gradients in m and R
}


@lru_cache(maxsize=None)
def regularised_moments(variant: str = "R14") -> dict[str, sp.Expr]:
    """``m_yxx, m_yyy, m_yzz, m_yxy, R_xy, R_yy`` (docs/regularised.md eq. (R4)).

    Parameters
    ----------
    variant : {"R14", "full", "nonequilibrium"}
        Which residuals keep the gradients of ``rho`` and ``T`` (:data:`VARIANTS`).  R14
        (eq. (R3)) keeps them in ``R`` (eq. (R8)) and drops them in ``m`` (eq. (R7));
        ``"full"`` keeps them in both (the full first-order residual, ill-posed about
        uniform shear, docs/regularised.md §4); ``"nonequilibrium"`` drops them in both
        (the gradients of ``Pi, q, alpha2`` only: R14's first version, kept for the
        comparisons of docs/regularised.md §4 and §6).

    Returns
    -------
    dict
        Expressions in the field and gradient symbols and ``nu_m``, ``nu_R`` (symbols of
        the two rates).
    """
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; expected one of {sorted(VARIANTS)}")
    hydro_m, hydro_R = VARIANTS[variant]
    nu_m, nu_R = sp.symbols("nu_m nu_R", positive=True)
    out = {}
    for name in FLUX_NAMES:
        idx = [_AX[c] for c in name[2:]]
        if name[0] == "m":
            out[name] = -grad_residual(psi_m(*idx), hydro_m) / nu_m
        else:
            out[name] = -grad_residual(psi_w(*idx), hydro_R) / nu_R
    return out


@lru_cache(maxsize=None)
def kurtosis_flux(hydrodynamic: bool = True) -> sp.Expr:
    """``Y_y = -Res[C^4 C_y] / nu_Y`` (docs/regularised.md eqs. (R4), (R10)): the first-order
    correction of the fifth moment ``rho <C^4 C_y>`` in the flux of the kurtosis balance.

    ``hydrodynamic=True`` (R14) keeps the gradients of ``rho`` and ``T``; ``False`` drops
    them (analysis only).  Returns an expression in the field and gradient symbols and
    ``nu_Y``.
    """
    nu_Y = sp.Symbol("nu_Y", positive=True)
    return -grad_residual(psi_y(1), hydrodynamic) / nu_Y


@lru_cache(maxsize=None)
def kurtosis_flux_gradient_parts() -> dict[str, sp.Expr]:
    """R14's kurtosis flux split by its rho and T gradient terms (analysis only, §5).

    ``Y_y`` (:func:`kurtosis_flux`) is linear in the gradients.  Written in the gradients of
    ``rho`` and ``T`` (``d P_aa = d Pi_aa + T d rho + rho d T``, ``dT = (d tr P/3 - T d rho)
    / rho``) it is ``Y_y = Y_noneq + a_rho d rho + a_T d T`` with ``Y_noneq`` the flux without
    them (``kurtosis_flux(False)``).  ``a_rho`` is zero; ``a_T`` is linear in ``alpha2`` and
    is split into its ``alpha2`` part and the rest (a ``Pi_yy`` term).

    Returns
    -------
    dict
        ``rho``: ``a_rho d rho``; ``T_alpha2`` and ``T_Pi``: the two parts of ``a_T d T``, in
        the field and gradient symbols and ``nu_Y``; they sum with ``kurtosis_flux(False)``
        to ``kurtosis_flux(True)``.
    """
    spec, U, dU = fields_and_gradients()
    s = dict(zip(spec.fields, U))
    d = dict(zip(spec.fields, dU))
    Y = kurtosis_flux(True)
    rho, a2 = s["rho"], s["alpha2"]
    T = (s["P_xx"] + s["P_yy"] + s["P_zz"]) / (3 * rho)
    sum_dP = sum(sp.diff(Y, d[f]) for f in ("P_xx", "P_yy", "P_zz"))
    a_rho = sp.simplify(sp.diff(Y, d["rho"]) + T * sum_dP)
    a_T = sp.expand(sp.simplify(rho * sum_dP))
    dT = ((d["P_xx"] + d["P_yy"] + d["P_zz"]) / 3 - T * d["rho"]) / rho
    a_T_alpha2 = sp.factor(a2 * sp.diff(a_T, a2))
    a_T_Pi = sp.factor(a_T - a2 * sp.diff(a_T, a2))
    return {"rho": a_rho * d["rho"], "T_alpha2": a_T_alpha2 * dT, "T_Pi": a_T_Pi * dT}


#: even regularised moments a Maxwell wall's kinetic conditions need beyond FLUX_NAMES
#: (docs/regularised.md §3): they enter no flux of the 1-D balance laws
WALL_EVEN_NAMES = ("R_xx", "Y_x")


@lru_cache(maxsize=None)
def wall_even_moments() -> dict[str, sp.Expr]:
    """``R_xx = -Res[C^2 C_<x C_x>]/nu_R`` and ``Y_x = -Res[C^4 C_x]/nu_Y`` with R14's rules
    (eq. (R3): the rho, T gradients kept, as in R_yy and Y_y).  Used only on the faces of
    Maxwell walls, by R14's kinetic wall conditions (``kinetics.walls.
    kinetic_regularised_conditions``); expressions in the field and gradient symbols and
    ``nu_R``, ``nu_Y``."""
    nu_R, nu_Y = sp.symbols("nu_R nu_Y", positive=True)
    return {"R_xx": -grad_residual(psi_w(0, 0), True) / nu_R,
            "Y_x": -grad_residual(psi_y(0), True) / nu_Y}


def extra_rate_formulas() -> str:
    """The extra primitive rates (docs/regularised.md eq. (R6)), as the kernel applies them."""
    return ("dP_ab/dt += -d_y m_yab;  dq_a/dt += -(1/2) d_y R_ya;  "
            "dalpha2/dt += -d_y Y_y / (15 rho T^2)")


def _kernel_head(signature: str, doc: list[str], rate_lines: list[str], U, dU) -> list[str]:
    """The first lines of a generated flux kernel ``signature``: decorator, docstring
    ``doc``, the state ``u`` and gradient ``du`` unpacked (G14 layout), ``T`` and the
    ``rate_lines`` (the collision rates the kernel's expressions use)."""
    out = ["", "", "@njit(cache=True, nogil=True)", f"def {signature}:", *doc]
    out += unpack([str(x) for x in U], "u")
    out += unpack([str(x) for x in dU], "du")
    return out + ["    T = (P_xx + P_yy + P_zz) / (3.0 * rho)", *rate_lines]


def generate_source() -> str:
    """Source text of ``levels/_regularised_generated.py``."""
    spec, U, dU = fields_and_gradients()
    rates = production_rates()
    reg_levels = [bool(s.options.get("regularised")) for s in all_levels()]
    for s in all_levels():
        if s.options.get("regularised") and s.fields != spec.fields:
            raise ValueError(f"{s.name}: a regularised level must have the fields of {BASE}")
    out = ['"""GENERATED by ``python -m granhydro.derive`` -- do not edit.', "",
           "Regularised moments of R14 (granhydro.levels.regularised, docs/regularised.md):",
           "first-order corrections of m_<ijk> and R_<ij> = rho<C^2 C_<i C_j>> - 7 T Pi_ij",
           "from their balance laws, for the 1-D plane-Couette fields of G14.",
           '"""', "", "from math import pi, sqrt", "", "import numpy as np",
           "from numba import njit", "",
           "#: per dispatch code of levels._generated: the level is regularised",
           f"REGULARISED = np.array({reg_levels!r})",
           f"FLUX_NAMES = {FLUX_NAMES!r}",
           "#: linear production rates nu = kappa(e) g0 sigma^2 n sqrt(T) (exact integrator)",
           ]
    pr = printer()
    for k, v in rates.items():
        out.append(f"#: {k} = {v}")
    out += ["", "", "@njit(cache=True, nogil=True)",
            "def rates(e):",
            '    """(kappa_m, kappa_R): nu = kappa g0 sigma^2 n sqrt(T) (docs/regularised.md (R5))."""',
            f"    return {pr.doprint(rates['kappa_m'])}, {pr.doprint(rates['kappa_R'])}",
            "", "", "@njit(cache=True, nogil=True)",
            "def kurtosis_rate(e):",
            '    """kappa_Y: nu_Y = kappa_Y g0 sigma^2 n sqrt(T) (docs/regularised.md (R5))."""',
            f"    return {pr.doprint(rates['kappa_Y'])}"]
    for fname, variant, doc in (
            ("regularised_flux", "R14", "R14: rho, T gradients in R, not in m"),
            ("regularised_flux_full", "full", "analysis only: + the rho and T gradients in m, "
                                              "ill-posed in shear (docs/regularised.md §4)"),
            ("regularised_flux_nonequilibrium", "nonequilibrium",
             "analysis only: gradients of Pi, q, alpha2 in m and R (R14's first version, "
             "docs/regularised.md §4, §6)")):
        moms = regularised_moments(variant)
        out += _kernel_head(
            f"{fname}(u, du, e, sigma, m, g0, out)",
            ['    """out = (m_yxx, m_yyy, m_yzz, m_yxy, R_xy, R_yy) at the state u with gradient',
             f'    du (G14 layout), eq. (R4) of docs/regularised.md; {doc}."""'],
            ["    km, kR = rates(e)", "    base = g0 * sigma * sigma * (rho / m) * sqrt(T)",
             "    nu_m = km * base", "    nu_R = kR * base"], U, dU)
        out += assign([(f"out[{k}]", moms[n]) for k, n in enumerate(FLUX_NAMES)], prefix="r")
    parts = kurtosis_flux_gradient_parts()
    head = '    """Y_y = rho <C^4 C_y> - (value under (12)) at the state u with gradient du (G14'
    with_eqs = "layout), eqs. (R4), (R10) of docs/regularised.md; "
    for fname, expr, doc in (
            ("kurtosis_flux", kurtosis_flux(True),
             with_eqs + "R14: with the rho and T gradients"),
            ("kurtosis_flux_nonequilibrium", kurtosis_flux(False),
             with_eqs + "analysis only: gradients of Pi, q, alpha2"),
            ("kurtosis_flux_no_alpha2_dT", kurtosis_flux(True) - parts["T_alpha2"],
             "layout); analysis only: R14's Y_y without its alpha2 d T term "
             "(docs/regularised.md §5)"),
            ("kurtosis_flux_no_Pi_dT", kurtosis_flux(True) - parts["T_Pi"],
             "layout); analysis only: R14's Y_y without its Pi_yy d T term "
             "(docs/regularised.md §5)")):
        out += _kernel_head(
            f"{fname}(u, du, e, sigma, m, g0)", [head, f'    {doc}."""'],
            ["    nu_Y = kurtosis_rate(e) * g0 * sigma * sigma * (rho / m) * sqrt(T)"], U, dU)
        out += assign([("val", expr)], prefix="r")
        out += ["    return val"]
    even = wall_even_moments()
    out += _kernel_head(
        "regularised_wall_even(u, du, e, sigma, m, g0, out)",
        ['    """out = (R_xx, Y_x) at the state u with gradient du (G14 layout): the even',
         "    regularised moments that only the kinetic wall conditions of a Maxwell wall face",
         '    need (docs/regularised.md §3); R14\'s rules (rho, T gradients kept)."""'],
        ["    km, kR = rates(e)", "    base = g0 * sigma * sigma * (rho / m) * sqrt(T)",
         "    nu_R = kR * base", "    nu_Y = kurtosis_rate(e) * base"], U, dU)
    out += assign([(f"out[{k}]", even[n]) for k, n in enumerate(WALL_EVEN_NAMES)], prefix="w")
    return "\n".join(out) + "\n"
