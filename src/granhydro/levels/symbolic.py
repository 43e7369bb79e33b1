"""Symbolic balance laws of every registered level (derivation time only: sympy).

Rather than hand-copying the terms of the balance laws (7)-(11) (Saha & Alam), a level's
equations are built from the moment hierarchy they come from, with the averages taken over
the level's closure (docs/theory.md §2-§3):

* **1-D plane Couette** (fields depend on ``y`` and ``t``; ``u_z = P_xz = P_yz = q_z = 0`` by
  symmetry): for each moment ``psi(c)`` of the *total* velocity ``c = u + C``,

      d/dt (rho <psi>) + d/dy (rho <c_y psi>) = rho <grad_c psi . (-(c - v)/tau_v)> + aleph[psi],

  which gives conserved variables ``W(U)``, fluxes ``F(U)`` and local sources ``S(U, v_x)``
  (:func:`conservative_system`) and the quasi-linear primitive form
  ``dU/dt = -A(U) dU/dy + S_U(U)`` (:func:`primitive_system`);
* **homogeneous** (uniform fields, uniform shear ``u = gamma_dot y e_x``, no slip): for each
  moment ``psi(C)`` of the peculiar velocity,

      d/dt (rho <psi>) = -gamma_dot rho <C_y d psi/d C_x> - (1/tau_v) rho <C . grad_C psi>
                         + aleph[psi]

  (:func:`homogeneous_system`), the 3-D form of (9)-(11) without gradients.

Collisional productions of any monomial are mapped onto ``aleph_ab``, ``aleph_abb``,
``aleph_aabb`` (:func:`production_map`; an error is raised if a moment needs anything
beyond them).  A level is defined by its registry entry (:mod:`.catalogue`): its family
gives the closure, its field names the moment set.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .families import FAMILIES, family_of
from .grad import C_SYM, PROD_SYMBOLS, GradFamily
from .spec import get_level

__all__ = ["C_SYM", "FAMILIES", "PROD_SYMBOLS", "GradFamily", "average", "conservative_system",
           "family_of", "homogeneous_system", "peculiar_moment", "primitive_system",
           "total_moment"]

_AXIS = {"x": 0, "y": 1, "z": 2}


# ----------------------------------------------------------------------------------------
# moments of the fields
# ----------------------------------------------------------------------------------------
def total_moment(name: str):
    """``psi(c)`` (moment of the total velocity) whose density ``rho <psi>`` a 1-D field
    carries: ``rho -> 1``, ``u_a -> c_a``, ``P_ab -> c_a c_b``, ``q_a -> c^2 c_a``,
    ``alpha2`` (Grad) or ``a2`` (anisotropic Gaussian) ``-> c^4``."""
    return _moment(name)


def peculiar_moment(name: str):
    """``psi(C)`` of a homogeneous field (same map, in the peculiar velocity)."""
    if name == "rho" or name.startswith("u_"):
        raise ValueError(f"{name} is not a homogeneous field")
    return _moment(name)


def _moment(name: str):
    sq = lambda c: c[0] ** 2 + c[1] ** 2 + c[2] ** 2  # noqa: E731
    if name == "rho":
        return lambda c: sp.Integer(1)
    if name.startswith("u_"):
        i = _AXIS[name[2]]
        return lambda c: c[i]
    if name.startswith("P_"):
        i, j = _AXIS[name[2]], _AXIS[name[3]]
        return lambda c: c[i] * c[j]
    if name.startswith("q_"):
        i = _AXIS[name[2]]
        return lambda c: sq(c) * c[i]
    if name in ("alpha2", "a2"):  # the kurtosis field of a level carries rho <C^4>
        return lambda c: sq(c) ** 2
    raise ValueError(f"no moment is known for field {name!r}")


@lru_cache(maxsize=None)
def _c_moment(level: str, homogeneous: bool, ex: tuple[int, int, int]) -> sp.Expr:
    """``<C^ex>`` over the level's closure (average per particle), simplified and cached."""
    spec = get_level(level)
    return sp.simplify(family_of(spec).moment(spec, homogeneous, ex))


def average(level: str, expr_in_C: sp.Expr, homogeneous: bool = False) -> sp.Expr:
    """``<expr(C)>`` over the level's closure, ``expr`` a polynomial in the peculiar velocity."""
    poly = sp.Poly(sp.expand(expr_in_C), *C_SYM)
    return sp.Add(*[coeff * _c_moment(level, homogeneous, mon) for mon, coeff in poly.terms()])


def production_map(expr_in_C: sp.Expr, A: sp.Matrix, B, Cc) -> sp.Expr:
    """``aleph[expr(C)]`` in terms of ``A = aleph_ab``, ``B = aleph_abb``, ``Cc = aleph_aabb``.

    Degrees 0 and 1 vanish (mass and momentum are collision invariants); degree 3 must be of
    the form ``C^2 C_a`` and degree 4 ``C^4`` (else ``ValueError``: the level needs a
    production beyond the 14-moment set).
    """
    c = C_SYM
    C2 = c[0] ** 2 + c[1] ** 2 + c[2] ** 2
    poly = sp.Poly(sp.expand(expr_in_C), *c)
    by_degree: dict[int, sp.Expr] = {}
    for mon, coeff in poly.terms():
        d = sum(mon)
        by_degree[d] = by_degree.get(d, 0) + coeff * c[0] ** mon[0] * c[1] ** mon[1] * c[2] ** mon[2]
    out = sp.Integer(0)
    for d, part in by_degree.items():
        part = sp.expand(part)
        pp = sp.Poly(part, *c)
        if d <= 1:
            continue
        if d == 2:
            for i in range(3):
                for j in range(i, 3):
                    ex = [0, 0, 0]
                    ex[i] += 1
                    ex[j] += 1
                    out += pp.coeff_monomial(tuple(ex)) * A[i, j]
            continue
        if d == 3:
            b = [pp.coeff_monomial(tuple(3 if k == i else 0 for k in range(3))) for i in range(3)]
            if sp.expand(part - C2 * sum(b[i] * c[i] for i in range(3))) != 0:
                raise ValueError(f"third-order production of {part} is not of the form C^2 C_a")
            out += sum(b[i] * B[i] for i in range(3))
            continue
        if d == 4:
            k = pp.coeff_monomial((4, 0, 0))
            if sp.expand(part - k * C2**2) != 0:
                raise ValueError(f"fourth-order production of {part} is not of the form C^4")
            out += k * Cc
            continue
        raise ValueError(f"moment of degree {d} needs a production beyond the 14-moment set")
    return out


def _production_symbols():
    Axx, Axy, Axz, Ayy, Ayz, Azz, Bx, By, Bz, Cc = PROD_SYMBOLS
    A = sp.Matrix([[Axx, Axy, Axz], [Axy, Ayy, Ayz], [Axz, Ayz, Azz]])
    return A, (Bx, By, Bz), Cc


def _triangular_inverse(U, W, Wsym):
    """``U`` as functions of the ``W`` symbols, for ``W_k`` affine in ``U_k`` given earlier ones."""
    out = []
    for k, (Uk, Wk) in enumerate(zip(U, W)):
        if Wk.free_symbols & set(U[k + 1:]):
            raise ValueError(f"W_{k} depends on later fields: the inverse is not triangular")
        root = sp.solve(sp.expand(Wk - Wsym[k]), Uk)
        if len(root) != 1:
            raise ValueError(f"cannot invert W_{k} for {Uk}")
        out.append(sp.factor_terms(sp.expand(root[0])))
    return out


# ----------------------------------------------------------------------------------------
# the 1-D plane-Couette system
# ----------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def conservative_system(level: str) -> dict[str, object]:
    """Symbolic ``W(U)``, ``F(U)``, ``S(U)`` and the inverse map ``U(W)`` of a level (1-D).

    Returns
    -------
    dict with keys
        ``U`` (field symbols), ``W``, ``F``, ``S_drag`` (lists of sympy expressions; the drag
        source is per unit ``1/tau_v`` and uses the gas velocity symbol ``v_x``),
        ``S_coll`` (in the production symbols :data:`PROD_SYMBOLS`), ``Winv`` (U as
        functions of the W symbols), ``Wsym``, ``v_x``.
    """
    spec = get_level(level)
    st = family_of(spec).state(spec)
    U = st["symbols"]
    rho, u = st["rho"], st["u"]
    vx = sp.Symbol("v_x", real=True)
    A, B, Cc = _production_symbols()
    cvec = tuple(u[i] + C_SYM[i] for i in range(3))
    cs = sp.symbols("c0:3", real=True)
    W, F, Sd, Sc = [], [], [], []
    for name in spec.fields:
        psi = total_moment(name)
        ps = sp.expand(psi(cvec))
        W.append(sp.factor_terms(sp.expand(rho * average(level, ps))))
        F.append(sp.factor_terms(sp.expand(rho * average(level, cvec[1] * ps))))
        force = (-(cvec[0] - vx), -cvec[1], -cvec[2])  # times 1/tau_v
        grad = [sp.diff(psi(cs), cs[i]).subs(dict(zip(cs, cvec))) for i in range(3)]
        Sd.append(sp.expand(rho * average(level, sum(grad[i] * force[i] for i in range(3)))))
        Sc.append(sp.expand(production_map(ps, A, B, Cc)))
    Wsym = sp.symbols(f"W0:{len(U)}", real=True)
    return {"U": U, "W": W, "F": F, "S_drag": Sd, "S_coll": Sc,
            "Winv": _triangular_inverse(U, W, Wsym), "Wsym": Wsym, "v_x": vx}


@lru_cache(maxsize=None)
def primitive_system(level: str) -> dict[str, object]:
    """Quasi-linear primitive form ``dU/dt = -A(U) dU/dy + S_U(U)`` of the 1-D system.

    ``A = (dW/dU)^-1 dF/dU`` and ``S_U = (dW/dU)^-1 S``.  Both are Galilean invariant (no
    ``u_x`` in ``A``; ``u_x`` enters the sources only through the drag on momentum), which is
    what lets the scheme keep the uniform-shear state exactly (``couette.kernels.rhs``).

    Returns
    -------
    dict with ``A`` (sympy Matrix), ``S`` (list: rows 0-2 are the *conservative* sources of
    rho, rho u_x, rho u_y; rows 3.. the primitive sources of P, q, alpha2), ``U``, ``JW``,
    ``JF`` (the Jacobians dW/dU and dF/dU).
    """
    cs = conservative_system(level)
    U = cs["U"]
    JW = sp.Matrix(cs["W"]).jacobian(U)
    JF = sp.Matrix(cs["F"]).jacobian(U)
    Ji = JW.inv(method="LU")
    A = (Ji * JF).applyfunc(lambda x: sp.simplify(sp.factor(x)))
    inv_tau = sp.Symbol("inv_tau")
    S = sp.Matrix(cs["S_coll"]) + inv_tau * sp.Matrix(cs["S_drag"])
    SU = (Ji * S).applyfunc(sp.simplify)
    if any(a.has(U[1]) for a in A) or any(x.has(U[1]) for x in SU[3:]):
        raise ValueError("the primitive system is not Galilean invariant: check the closure")
    rows = [sp.expand(S[k]) for k in range(3)] + [SU[k] for k in range(3, len(U))]
    return {"A": A, "S": rows, "U": U, "v_x": cs["v_x"], "JW": JW, "JF": JF}


# ----------------------------------------------------------------------------------------
# the homogeneous system
# ----------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def homogeneous_system(level: str) -> dict[str, object]:
    """Rates ``dU_h/dt`` of the homogeneous 3-D fields under uniform shear and drag.

    Returns
    -------
    dict with ``U`` (symbols of ``spec.homogeneous_fields``), ``rate`` (list of sympy
    expressions in ``U``, ``rho``, ``gd`` (shear rate), ``inv_tau`` and
    :data:`PROD_SYMBOLS`), ``rho``, ``gd``, ``inv_tau``.
    """
    spec = get_level(level)
    st = family_of(spec).state(spec, homogeneous=True)
    U = st["symbols"]
    rho = st["rho"]
    gd, inv_tau = sp.symbols("gd inv_tau", real=True)
    A, B, Cc = _production_symbols()
    c = C_SYM
    W, dW = [], []
    for name in spec.homogeneous_fields:
        ps = sp.expand(peculiar_moment(name)(c))
        W.append(sp.expand(rho * average(level, ps, True)))
        shear = -gd * c[1] * sp.diff(ps, c[0])
        drag = -inv_tau * sum(c[i] * sp.diff(ps, c[i]) for i in range(3))
        dW.append(sp.expand(rho * average(level, shear + drag, True)
                            + production_map(ps, A, B, Cc)))
    JW = sp.Matrix(W).jacobian(U)
    rate = JW.LUsolve(sp.Matrix(dW)).applyfunc(lambda x: sp.factor_terms(sp.simplify(x)))
    return {"U": U, "rate": list(rate), "rho": rho, "gd": gd, "inv_tau": inv_tau}
