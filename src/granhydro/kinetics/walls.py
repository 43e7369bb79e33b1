"""Grad-type Maxwell particle-wall conditions for plane Couette flow (docs/walls.md).

    python -m granhydro.derive            # rewrites _walls_generated.py (and the others)
    python -m granhydro.derive --check    # exit 1 if any generated file is out of date

Geometry (docs/walls.md): walls at ``y = -H/2`` (``side = -1``, fluid at ``y > y_w``) and
``y = +H/2`` (``side = +1``, fluid at ``y < y_w``); the wall moves with ``u_w e_x`` and has
temperature ``T_w``.  Fields depend on ``y`` only and ``u_z = P_xz = P_yz = q_z = 0``.

Kinetic wall model (Maxwell): the outgoing half of the distribution is

    f_out(c) = chi f_w(c) + (1 - chi) f_in(c_x, -c_y, c_z),
    f_w = n_w (2 pi T_w)^(-3/2) exp(-(c - u_w e_x)^2 / (2 T_w)),

``n_w`` fixed by zero net mass flux.  Grad's method: insert distribution (12) for the
arriving particles and require, for every moment ``psi`` of the 1-D moment set that is odd
in ``c_y``,

    R[psi] = ∫ psi f dc - ∫_in psi f dc - ∫_out psi f_out dc = 0.

The odd moments are ``c_y`` (no penetration ``u_y = 0``; fixes ``n_w``), ``c_x c_y``
(``P_xy``) and, for G13/G14, ``c^2 c_y`` (``q_y``); ``c^4`` (G14) is even and gives no
condition.  ``R`` is linear in ``psi`` and, with ``u_y = 0``, the wall-frame set
``{c'_y, c'_x c'_y, c'^2 c'_y}`` (``c' = c - u_w e_x``), the peculiar set
``{C_y, C_x C_y, C^2 C_y}`` and the lab-frame set span the same space (they differ by shifts
along ``x`` only), so the three choices give the *same* conditions; the derivation uses the
wall frame, where the Maxwell model is stated, and :func:`frame_independence` proves the
equivalence.  All integrals are Gaussian in ``C_y`` on a half line and full-range in
``C_x, C_z``: exact closed forms in ``sqrt(T)``, ``sqrt(T_w)`` and the slip
``s = u_x - u_w`` (no erf, because the split ``c_y = 0`` is at ``C_y = 0``).

The conditions are linear in the odd unknowns ``(n_w, P_xy, q_y)``; :func:`maxwell_conditions`
returns them solved.  They depend on the even data only through ``rho, T, Pi_yy, s, q_x,
alpha2`` (``Pi_xx`` and ``Pi_zz`` drop out).  ``P`` and ``q`` are defined with the peculiar
velocity, so they are Galilean invariant; the wall velocity enters through ``s`` alone.
The upper wall is the mirror image ``y -> -y`` of the lower one: even data unchanged, odd
results (``u_y, P_xy, q_y``) change sign; :func:`maxwell_conditions` derives both sides
independently and :func:`generate_wall_source` asserts the mirror relation.

R14's regularised moments (docs/regularised.md §3): the fluxes of the moment set that are odd
in ``c_y`` -- ``rho<C_y C_x^2>``, ``rho<C_y^3>``, ``rho<C_y C_z^2>``, ``rho<C^2 C_x C_y>``,
``rho<C^4 C_y>`` -- get a kinetic wall value from the same statement, with G14's
distribution for the arriving particles and the wall Maxwellian (``n_w`` from the conditions
above) for the re-emitted ones.  Their regularised parts, the kinetic value minus the
full-range average over G14's distribution, are ``-R[psi]`` (:func:`regularised_wall_values`);
they vanish on an equilibrium wall.  The Couette scheme does not use them (with them R14
loses positivity at ``chi = 0.2``).

R14's kinetic (R13-type) wall conditions (:func:`kinetic_regularised_conditions`,
``walls.regularised = "kinetic"``): the same statement for all eight odd moments with R14's
29-moment distribution (:func:`regularised_factor`) for the arriving particles, solved for
the odd unknowns given the even data and the face's even regularised moments, as
Torrilhon & Struchtrup (2008) do for R13.  The default of the scheme stays the Grad-type
condition (odd regularised parts zero on the wall face): the kinetic conditions, too, break
R14 at ``chi = 0.2`` (docs/regularised.md §3).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .._codegen import printer
from ..errors import ParameterError
from .closure import grad_bracket

LEVELS = ("G10", "G13", "G14")
SIDES = (-1, 1)
FRAMES = ("wall", "peculiar", "lab")

# --- symbols -----------------------------------------------------------------------------
Cx, Cy, Cz = sp.symbols("C_x C_y C_z", real=True)
rho, T, T_w = sp.symbols("rho T T_w", positive=True)
chi = sp.Symbol("chi", positive=True)
Pi_xx, Pi_yy, s, q_x, alpha2, u_w = sp.symbols("Pi_xx Pi_yy s q_x alpha2 u_w", real=True)
n_w, P_xy, q_y = sp.symbols("n_w P_xy q_y", real=True)

#: arguments of the generated per-level kernels (wall-side even data, wall data)
_KERNEL_ARGS = ("rho", "T", "Pi_yy", "s", "q_x", "alpha2", "T_w", "chi")
_OUTPUTS = ("n_w", "P_xy", "q_y")


def _level(level: str) -> str:
    if level not in LEVELS:
        raise ParameterError(f"level must be one of {LEVELS}, got {level!r}")
    return level


def grad_factor(level: str) -> sp.Expr:
    """Bracket of Grad's distribution (12) at the wall, ``f = f_M (1 + phi)``; returns ``1 + phi``.

    Couette symmetry and ``u_y = 0``: ``Pi`` has ``xx, yy, zz, xy`` components (traceless,
    ``Pi_zz = -Pi_xx - Pi_yy``), ``q = (q_x, q_y, 0)``; G10 has ``q = alpha2 = 0``, G13
    ``alpha2 = 0`` (the one statement of (12) is :func:`granhydro.kinetics.closure.grad_bracket`).
    """
    _level(level)
    z = sp.Integer(0)
    Pi = sp.Matrix([[Pi_xx, P_xy, z], [P_xy, Pi_yy, z], [z, z, -Pi_xx - Pi_yy]])
    q = (q_x, q_y, z) if level in ("G13", "G14") else None
    return grad_bracket((Cx, Cy, Cz), rho, T, Pi, q, alpha2 if level == "G14" else None)


@lru_cache(maxsize=None)
def _gauss_1d(k: int, half: bool) -> sp.Expr:
    """``∫ x^k exp(-x^2/(2t)) / sqrt(2 pi t) dx`` over ``(0, inf)`` (half) or the real line,
    as an expression in the positive symbol ``t`` (integrated by sympy, exactly)."""
    x = sp.Symbol("x", real=True)
    t = sp.Symbol("t", positive=True)
    lo = 0 if half else -sp.oo
    return sp.simplify(sp.integrate(x**k * sp.exp(-x**2 / (2 * t)) / sp.sqrt(2 * sp.pi * t),
                                    (x, lo, sp.oo)))


def _gauss_moment(poly_expr: sp.Expr, temp: sp.Expr, region: int) -> sp.Expr:
    """``∫ poly(v) N(v; 0, temp I) dv`` with ``v_x, v_z`` on the real line and ``v_y`` in
    ``region``: ``0`` all, ``+1`` ``v_y > 0``, ``-1`` ``v_y < 0``; ``poly`` in ``(C_x, C_y, C_z)``."""
    t = sp.Symbol("t", positive=True)
    poly = sp.Poly(sp.expand(poly_expr), Cx, Cy, Cz)
    total = sp.Integer(0)
    for (i, j, k), coeff in poly.terms():
        my = _gauss_1d(j, False) if region == 0 else region**j * _gauss_1d(j, True)
        total += coeff * (_gauss_1d(i, False) * my * _gauss_1d(k, False)).subs(t, temp)
    return total


def odd_moments(level: str, frame: str = "wall") -> list[tuple[str, object]]:
    """The moments ``psi`` odd in ``c_y`` of the level's 1-D moment set (docs/walls.md).

    Returns ``(name, psi)`` pairs, ``psi(v_x, v_y, v_z)`` a function of the velocity in the
    chosen ``frame`` (``"wall"``: ``c' = c - u_w e_x``; ``"peculiar"``: ``C = c - u``;
    ``"lab"``: ``c``).  One condition each: ``c_y`` -> ``n_w`` (with ``u_y = 0``),
    ``c_x c_y`` -> ``P_xy``, ``c^2 c_y`` -> ``q_y`` (G13/G14 only).
    """
    _level(level)
    if frame not in FRAMES:
        raise ParameterError(f"frame must be one of {FRAMES}, got {frame!r}")
    out: list[tuple[str, object]] = [("c_y", lambda a, b, c: b), ("c_x c_y", lambda a, b, c: a * b)]
    if level != "G10":
        out.append(("c^2 c_y", lambda a, b, c: (a * a + b * b + c * c) * b))
    return out


def _to_frame(frame: str) -> tuple[sp.Expr, sp.Expr]:
    """x-shifts ``(a, b)``: frame velocity ``= C + a e_x`` and ``= c' + b e_x``."""
    # C = c' - s e_x (u_y = 0 at the wall), c = c' + u_w e_x
    return {"wall": (s, sp.Integer(0)), "peculiar": (sp.Integer(0), -s),
            "lab": (s + u_w, u_w)}[frame]


def balance_residuals(level: str, side: int = -1, frame: str = "wall") -> list[sp.Expr]:
    """Residuals ``R[psi]`` (full-range minus incoming minus outgoing) of the odd moments.

    ``side = -1`` (lower wall): incoming ``C_y < 0``, outgoing ``C_y > 0``; ``side = +1``:
    the reverse.  Both are derived from the same kinetic statement, not by symmetry.
    """
    if side not in SIDES:
        raise ParameterError(f"side must be -1 (lower wall) or +1 (upper wall), got {side!r}")
    f = grad_factor(level)
    a, b = _to_frame(frame)
    inc, out = side, -side  # sign of C_y of the arriving / leaving particles
    return [sp.expand(_wall_balance(psi, f, a, b, inc, out))
            for _, psi in odd_moments(level, frame)]


def _wall_balance(psi, f, a, b, inc: int, out: int) -> sp.Expr:
    """Maxwell's wall balance of ``psi`` (zero at the wall): the gas's full moment minus
    its arriving half, the re-emitted wall Maxwellian's share ``chi`` and the specularly
    reflected share ``1 - chi``; ``f`` the gas distribution's polynomial factor, ``a``/``b``
    the frame shifts of gas and wall velocities (:func:`_to_frame`)."""
    psi_f = psi(Cx + a, Cy, Cz) * f
    # mirrored part: ∫_out psi(c) f(c_x, -c_y, c_z) dc = ∫_in psi(c_x, -c_y, c_z) f(c) dc
    psi_m = psi(Cx + a, -Cy, Cz) * f
    # wall Maxwellian in wall-frame variables c' (there it is centred); psi via c' + b e_x
    psi_w = psi(Cx + b, Cy, Cz)
    return (rho * _gauss_moment(psi_f, T, 0) - rho * _gauss_moment(psi_f, T, inc)
            - chi * n_w * _gauss_moment(psi_w, T_w, out)
            - (1 - chi) * rho * _gauss_moment(psi_m, T, inc))


@lru_cache(maxsize=None)
def maxwell_conditions(level: str, side: int = -1, frame: str = "wall") -> dict[str, sp.Expr]:
    """Grad's Maxwell wall conditions of a level, solved for the odd unknowns (docs/walls.md).

    Parameters
    ----------
    level : {"G10", "G13", "G14"}
    side : {-1, +1}
        Lower (``y = -H/2``) or upper (``y = +H/2``) wall.
    frame : {"wall", "peculiar", "lab"}
        Velocity frame of the moments ``psi`` (the result does not depend on it).

    Returns
    -------
    dict
        ``{"u_y": 0, "n_w": ..., "P_xy": ..., "q_y": ...}`` as sympy expressions in
        ``rho, T, Pi_yy, s = u_x - u_w, q_x, alpha2, T_w, chi`` (module symbols);
        ``q_y = 0`` for G10 (not a field of the level, no condition).
    """
    unknowns = [n_w, P_xy] + ([q_y] if level != "G10" else [])
    sol = sp.solve(balance_residuals(level, side, frame), unknowns, dict=True)
    if len(sol) != 1:  # linear system: exactly one solution for chi > 0
        raise RuntimeError(f"wall conditions of {level}: expected one solution, got {sol}")
    sol = sol[0]
    return {"u_y": sp.Integer(0), "n_w": sp.factor(sp.simplify(sol[n_w])),
            "P_xy": sp.factor(sp.simplify(sol[P_xy])),
            "q_y": sp.factor(sp.simplify(sol.get(q_y, sp.Integer(0))))}


#: R14's odd regularised moments on a wall face (docs/regularised.md §3), in the order of
#: ``couette.kernels.REGULARISED_ODD``: psi(C) of the flux each one corrects
REGULARISED_ODD_MOMENTS = (
    ("m_yxx", lambda a, b, c: b * a * a),
    ("m_yyy", lambda a, b, c: b ** 3),
    ("m_yzz", lambda a, b, c: b * c * c),
    ("R_xy", lambda a, b, c: (a * a + b * b + c * c) * a * b),
    ("Y_y", lambda a, b, c: (a * a + b * b + c * c) ** 2 * b),
)
_REG_ARGS = ("rho", "T", "Pi_xx", "Pi_yy", "s", "q_x", "alpha2", "T_w", "chi")


@lru_cache(maxsize=None)
def regularised_wall_values(side: int = -1) -> dict[str, sp.Expr]:
    """Regularised parts of R14's odd fluxes on a Maxwell wall face (module docstring).

    For each ``psi`` of :data:`REGULARISED_ODD_MOMENTS` (peculiar velocity ``C``) the kinetic
    value ``∫_in psi f + ∫_out psi f_out`` with ``f`` G14's distribution (12) minus the
    full-range ``∫ psi f``, i.e. ``-R[psi]`` of :func:`balance_residuals`, with ``n_w, P_xy,
    q_y`` from :func:`maxwell_conditions` (G14).  Expressions in ``rho, T, Pi_xx, Pi_yy, s,
    q_x, alpha2, T_w, chi``.
    """
    if side not in SIDES:
        raise ParameterError(f"side must be -1 (lower wall) or +1 (upper wall), got {side!r}")
    f = grad_factor("G14")
    a, b = _to_frame("peculiar")
    inc, out = side, -side
    cond = maxwell_conditions("G14", side, "wall")
    sol = {n_w: cond["n_w"], P_xy: cond["P_xy"], q_y: cond["q_y"]}
    res = {}
    for name, psi in REGULARISED_ODD_MOMENTS:
        res[name] = sp.expand(-_wall_balance(psi, f, a, b, inc, out).subs(sol))
    return res


#: R14's even regularised moments on a wall face that enter its kinetic (R13-type) wall
#: conditions: m_xyy (= m_yxy), R_xx, R_yy, Y_x (m_xxx drops out by tracelessness)
KINETIC_EVEN = sp.symbols("m_xyy R_xx R_yy Y_x", real=True)
#: the odd regularised unknowns of those conditions (m_yzz = -m_yxx - m_yyy)
KINETIC_ODD = sp.symbols("m_yxx m_yyy R_xy Y_y", real=True)
_KIN_ARGS = _REG_ARGS + ("m_xyy", "R_xx", "R_yy", "Y_x")
_KIN_OUTPUTS = ("n_w", "P_xy", "q_y", "m_yxx", "m_yyy", "m_yzz", "R_xy", "Y_y")


def regularised_factor() -> sp.Expr:
    """Bracket ``1 + phi`` of R14's 29-moment distribution at a wall (docs/regularised.md §2):
    G14's (12) (:func:`grad_factor`) plus ``Phi_m + Phi_R + Phi_Y`` with the regularised
    moments of plane Couette symmetry (z-odd components zero):

        Phi_m = m_ijk C_i C_j C_k / (6 rho T^3),  Phi_R = R_ij C_i C_j (C^2 - 7T) / (28 rho T^4),
        Phi_Y = Y_i C_i (C^4 - 14 T C^2 + 35 T^2) / (280 rho T^5),

    ``m`` traceless (``m_xzz = -m_xxx - m_xyy``, ``m_yzz = -m_yxx - m_yyy``), ``R`` traceless
    (``R_zz = -R_xx - R_yy``).  ``m_xxx`` is a symbol of its own; it drops out of every
    odd wall balance."""
    m_xyy, R_xx, R_yy, Y_x = KINETIC_EVEN
    m_yxx, m_yyy, R_xy, Y_y = KINETIC_ODD
    m_xxx = sp.Symbol("m_xxx", real=True)
    m_xzz, m_yzz, R_zz = -m_xxx - m_xyy, -m_yxx - m_yyy, -R_xx - R_yy
    C2 = Cx**2 + Cy**2 + Cz**2
    mc = (m_xxx * Cx**3 + 3 * m_yxx * Cx**2 * Cy + 3 * m_xyy * Cx * Cy**2 + m_yyy * Cy**3
          + 3 * m_xzz * Cx * Cz**2 + 3 * m_yzz * Cy * Cz**2)
    Rc = R_xx * Cx**2 + R_yy * Cy**2 + R_zz * Cz**2 + 2 * R_xy * Cx * Cy
    return (grad_factor("G14") + mc / (6 * rho * T**3) + Rc * (C2 - 7 * T) / (28 * rho * T**4)
            + (Y_x * Cx + Y_y * Cy) * (C2**2 - 14 * T * C2 + 35 * T**2) / (280 * rho * T**5))


@lru_cache(maxsize=None)
def kinetic_regularised_conditions(side: int = -1) -> dict[str, sp.Expr]:
    """R13-type kinetic wall conditions of R14 (Torrilhon & Struchtrup 2008 style;
    docs/regularised.md §3).

    Grad's rule ``R[psi] = 0`` for all eight moments odd in ``c_y`` that R14 carries
    (``c_y, c_x c_y, c^2 c_y`` and the five of :data:`REGULARISED_ODD_MOMENTS`; the
    ``C_y C_z^2`` balance follows from the others), with R14's 29-moment distribution
    (:func:`regularised_factor`) for the arriving particles.  The odd regularised moments
    enter only the full-range moments, the even ones only the half-range integrals, so the
    seven balances are linear in the seven odd unknowns ``n_w, P_xy, q_y, m_yxx, m_yyy,
    R_xy, Y_y`` and give them in the even data, now including the face's ``m_xyy, R_xx,
    R_yy, Y_x``.  At zero even regularised moments ``n_w, P_xy, q_y`` are G14's and the odd
    regularised moments are ``2/(2 - chi)`` times :func:`regularised_wall_values` (a single
    pass with (12) leaves the odd moment out of the arriving distribution and returns
    ``(2 - chi)/2`` of the value that reproduces itself through the wall).

    Returns ``{name: expr}`` for :data:`_KIN_OUTPUTS` (``m_yzz = -m_yxx - m_yyy``), in
    ``rho, T, Pi_xx, Pi_yy, s, q_x, alpha2, T_w, chi`` and :data:`KINETIC_EVEN`.
    """
    if side not in SIDES:
        raise ParameterError(f"side must be -1 (lower wall) or +1 (upper wall), got {side!r}")
    f = regularised_factor()
    a, b = _to_frame("peculiar")
    psis = [p for _, p in odd_moments("G14", "peculiar")]
    psis += [p for name, p in REGULARISED_ODD_MOMENTS if name != "m_yzz"]
    eqs = [sp.expand(_wall_balance(p, f, a, b, side, -side)) for p in psis]
    unknowns = [n_w, P_xy, q_y, *KINETIC_ODD]
    sol = sp.solve(eqs, unknowns, dict=True)
    if len(sol) != 1:
        raise RuntimeError(f"kinetic regularised wall conditions: expected one solution, got {sol}")
    sol = sol[0]
    psi_zz = dict(REGULARISED_ODD_MOMENTS)["m_yzz"]
    if sp.simplify(sp.expand(_wall_balance(psi_zz, f, a, b, side, -side)).subs(sol)) != 0:
        raise RuntimeError("kinetic regularised wall conditions: the C_y C_z^2 balance fails")
    out = {str(k): sp.factor(sp.simplify(sol[k])) for k in unknowns}
    out["m_yzz"] = sp.factor(sp.simplify(-sol[KINETIC_ODD[0]] - sol[KINETIC_ODD[1]]))
    return {k: out[k] for k in _KIN_OUTPUTS}


def frame_independence(level: str) -> dict[str, sp.Expr]:
    """Differences between the conditions derived with peculiar/lab-frame moments and the
    wall-frame ones, and between the upper wall and the mirrored lower wall (all zero)."""
    ref = maxwell_conditions(level, -1, "wall")
    diffs = {}
    for frame in ("peculiar", "lab"):
        other = maxwell_conditions(level, -1, frame)
        for k in _OUTPUTS:
            diffs[f"{frame}:{k}"] = sp.simplify(other[k] - ref[k])
    up = maxwell_conditions(level, 1, "wall")
    diffs["upper:n_w"] = sp.simplify(up["n_w"] - ref["n_w"])  # even: unchanged
    for k in ("P_xy", "q_y"):  # odd in c_y: change sign
        diffs[f"upper:{k}"] = sp.simplify(up[k] + ref[k])
    return diffs


# --- code generation ---------------------------------------------------------------------
def _kernel_source(level: str) -> list[str]:
    cond = maxwell_conditions(level, -1, "wall")
    exprs = [cond[k] for k in _OUTPUTS]
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    pr = printer()
    name = f"maxwell_{level.lower()}"
    lines = ["", "", "@njit(cache=True, nogil=True)",
             f"def {name}({', '.join(_KERNEL_ARGS)}):",
             f'    """Lower-wall {level} Maxwell conditions: ``(n_w, P_xy, q_y)`` from the even data',
             '    (``s = u_x - u_w``, ``Pi_yy = P_yy - rho T``); see walls.maxwell_conditions."""']
    lines += [f"    {sym} = {pr.doprint(v)}" for sym, v in subs]
    # float literals for zeros: all branches of maxwell_wall must return float tuples
    lines.append(f"    return ({', '.join('0.0' if x == 0 else pr.doprint(x) for x in reduced)})")
    return lines


def generate_wall_source() -> str:
    """Source text of ``_walls_generated.py`` from a fresh derivation.

    Raises ``RuntimeError`` if the wall-frame, peculiar- and lab-frame derivations disagree
    or the upper wall is not the mirror image of the lower one (docs/walls.md).
    """
    for level in LEVELS:
        bad = {k: v for k, v in frame_independence(level).items() if v != 0}
        if bad:
            raise RuntimeError(f"{level} wall conditions are inconsistent: {bad}")
        # maxwell_wall_density relies on n_w being independent of the slip, q_x and chi
        free = maxwell_conditions(level, -1, "wall")["n_w"].free_symbols
        if not free <= {rho, T, Pi_yy, alpha2, T_w}:
            raise RuntimeError(f"{level}: n_w depends on {free}")
    header = [
        '"""GENERATED by ``python -m granhydro.derive`` -- do not edit.',
        "",
        "Grad-type Maxwell particle-wall conditions of plane Couette flow (docs/walls.md),",
        "from :func:`granhydro.kinetics.walls.maxwell_conditions`.",
        "",
        "Entry point for the solver::",
        "",
        "    u_y, P_xy, q_y = maxwell_wall(level, side, rho, u_x, P_xx, P_yy, P_zz, q_x, alpha2,",
        "                                  u_w, T_w, chi)",
        "",
        "level: 10, 13 or 14 (G10/G13/G14); side: -1 lower wall (fluid at y > y_w), +1 upper",
        "wall.  Inputs are the wall-side even moments in the LAB frame and the wall velocity,",
        "temperature and accommodation; outputs the odd moments at the wall (lab frame; P and q",
        "are Galilean invariant).  G10 ignores q_x, alpha2 and returns q_y = 0; G13 ignores",
        "alpha2.  chi = 0 returns the specular values (0, 0, 0).",
        "",
        "R14's odd regularised fluxes on a Maxwell wall face (docs/regularised.md §3)::",
        "",
        "    m_yxx, m_yyy, m_yzz, R_xy, Y_y = maxwell_regularised_wall(side, rho, u_x, P_xx, P_yy,",
        "                                                             P_zz, q_x, alpha2, u_w, T_w, chi)",
        "",
        "(their regularised parts: kinetic value minus G14's full-range average), and R14's",
        "kinetic (R13-type) wall conditions, with the face's even regularised moments::",
        "",
        "    P_xy, q_y, m_yxx, m_yyy, m_yzz, R_xy, Y_y = maxwell_kinetic_wall(side, rho, u_x, P_xx,",
        "        P_yy, P_zz, q_x, alpha2, u_w, T_w, chi, m_xyy, R_xx, R_yy, Y_x)",
        '"""',
        "",
        "from math import pi, sqrt",
        "",
        "from numba import njit",
    ]
    body: list[str] = []
    for level in LEVELS:
        body += _kernel_source(level)
    body += [
        "", "",
        "@njit(cache=True, nogil=True)",
        "def _even_data(rho, u_x, P_xx, P_yy, P_zz, u_w):",
        '    """``T``, ``Pi_yy`` and the slip ``s = u_x - u_w`` from lab-frame wall-side data."""',
        "    T = (P_xx + P_yy + P_zz) / (3.0 * rho)",
        "    return T, P_yy - rho * T, u_x - u_w",
        "", "",
        "@njit(cache=True, nogil=True)",
        "def maxwell_wall(level, side, rho, u_x, P_xx, P_yy, P_zz, q_x, alpha2, u_w, T_w, chi):",
        '    """``(u_y, P_xy, q_y)`` at a Maxwell wall (see module docstring)."""',
        "    if side != -1 and side != 1:",
        '        raise ValueError("side must be -1 (lower wall) or +1 (upper wall)")',
        "    T, Pi_yy, s = _even_data(rho, u_x, P_xx, P_yy, P_zz, u_w)",
        "    if level == 10:",
        "        n_w, P_xy, q_y = maxwell_g10(rho, T, Pi_yy, s, 0.0, 0.0, T_w, chi)",
        "    elif level == 13:",
        "        n_w, P_xy, q_y = maxwell_g13(rho, T, Pi_yy, s, q_x, 0.0, T_w, chi)",
        "    elif level == 14:",
        "        n_w, P_xy, q_y = maxwell_g14(rho, T, Pi_yy, s, q_x, alpha2, T_w, chi)",
        "    else:",
        '        raise ValueError("level must be 10, 13 or 14")',
        "    # mirror y -> -y: the odd moments change sign at the upper wall",
        "    sgn = -1.0 * side",
        "    return 0.0, sgn * P_xy, sgn * q_y",
        "", "",
        "@njit(cache=True, nogil=True)",
        "def maxwell_wall_density(level, rho, P_xx, P_yy, P_zz, alpha2, T_w):",
        '    """Density ``n_w`` of the re-emitting wall Maxwellian (same for both walls)."""',
        "    T, Pi_yy, s = _even_data(rho, 0.0, P_xx, P_yy, P_zz, 0.0)",
        "    a2 = alpha2 if level == 14 else 0.0",
        "    return maxwell_g14(rho, T, Pi_yy, 0.0, 0.0, a2, T_w, 1.0)[0]",
    ]
    body += _regularised_kernel_source()
    body += _kinetic_kernel_source()
    return "\n".join(header + body) + "\n"


def _check_mirror(lo: dict, up: dict, syms: list, points, what: str,
                  even: tuple[str, ...] = ()) -> None:
    """Refuse to generate unless the upper wall's conditions ``up`` are the mirror image of
    the lower wall's ``lo`` at ``points`` (values of ``syms``): odd outputs change sign, the
    ``even`` ones (``n_w``) do not."""
    for point in points:
        at = dict(zip(syms, point))
        for k in lo:
            a, b = float(lo[k].evalf(subs=at)), float(up[k].evalf(subs=at))
            if (abs(a - b) if k in even else abs(a + b)) > 1e-12 * max(1.0, abs(a)):
                raise RuntimeError(f"{what} {k}: upper wall is not the mirror image of the "
                                   f"lower one ({a} vs {b})")


def _lower_wall_kernel(name: str, args, exprs: list, doc: list[str]) -> list[str]:
    """Source of the numba kernel ``name(args)`` returning the tuple ``exprs`` (common
    subexpressions shared), with the docstring lines ``doc``."""
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    pr = printer()
    lines = ["", "", "@njit(cache=True, nogil=True)", f"def {name}({', '.join(args)}):", *doc]
    lines += [f"    {sym} = {pr.doprint(v)}" for sym, v in subs]
    lines.append(f"    return ({', '.join('0.0' if x == 0 else pr.doprint(x) for x in reduced)})")
    return lines


#: two generic states (rho, T, Pi_xx, Pi_yy, s, q_x, alpha2, T_w, chi) for the mirror checks
_MIRROR_POINTS = ((1.0, 1.3, 0.2, -0.15, 0.4, 0.3, 0.05, 0.9, 0.7),
                  (0.7, 0.8, -0.1, 0.25, -0.6, -0.2, -0.03, 1.2, 1.0))


def _regularised_kernel_source() -> list[str]:
    """``maxwell_regularised_g14`` (lower wall) and the entry ``maxwell_regularised_wall``;
    checks numerically that the upper wall is the mirror image (odd: sign change)."""
    lo, up = regularised_wall_values(-1), regularised_wall_values(1)
    _check_mirror(lo, up, [rho, T, Pi_xx, Pi_yy, s, q_x, alpha2, T_w, chi], _MIRROR_POINTS,
                  "regularised wall value")
    names = ", ".join(k for k, _ in REGULARISED_ODD_MOMENTS)
    lines = _lower_wall_kernel(
        "maxwell_regularised_g14", _REG_ARGS, [lo[k] for k, _ in REGULARISED_ODD_MOMENTS],
        [f'    """Lower wall: regularised parts of the odd fluxes of R14, ``({names})``',
         '    on a Maxwell wall face; see walls.regularised_wall_values."""'])
    lines += [
        "", "",
        "@njit(cache=True, nogil=True)",
        "def maxwell_regularised_wall(side, rho, u_x, P_xx, P_yy, P_zz, q_x, alpha2, u_w, T_w, chi):",
        f'    """``({names})`` (regularised parts) on the face of a Maxwell wall',
        '    from lab-frame wall-side data; odd in y: the upper wall\'s change sign."""',
        "    if side != -1 and side != 1:",
        '        raise ValueError("side must be -1 (lower wall) or +1 (upper wall)")',
        "    T, Pi_yy, s = _even_data(rho, u_x, P_xx, P_yy, P_zz, u_w)",
        "    v = maxwell_regularised_g14(rho, T, P_xx - rho * T, Pi_yy, s, q_x, alpha2, T_w, chi)",
        "    sgn = -1.0 * side",
        "    return sgn * v[0], sgn * v[1], sgn * v[2], sgn * v[3], sgn * v[4]",
    ]
    return lines


def _kinetic_kernel_source() -> list[str]:
    """``maxwell_kinetic_g14`` (lower wall) and the entry ``maxwell_kinetic_wall``
    (:func:`kinetic_regularised_conditions`); checks numerically that the upper wall is the
    mirror image (odd outputs change sign, ``n_w`` unchanged)."""
    lo, up = kinetic_regularised_conditions(-1), kinetic_regularised_conditions(1)
    _check_mirror(lo, up, [rho, T, Pi_xx, Pi_yy, s, q_x, alpha2, T_w, chi, *KINETIC_EVEN],
                  [(*_MIRROR_POINTS[0], 0.1, -0.2, 0.15, 0.3),
                   (*_MIRROR_POINTS[1], -0.3, 0.1, -0.05, -0.4)],
                  "kinetic wall condition", even=("n_w",))
    lines = _lower_wall_kernel(
        "maxwell_kinetic_g14", _KIN_ARGS, [lo[k] for k in _KIN_OUTPUTS],
        [f'    """Lower wall: R14\'s kinetic (R13-type) wall conditions, ``({", ".join(_KIN_OUTPUTS)})``',
         '    (regularised parts for the m, R, Y outputs); see walls.kinetic_regularised_conditions."""'])
    lines += [
        "", "",
        "@njit(cache=True, nogil=True)",
        "def maxwell_kinetic_wall(side, rho, u_x, P_xx, P_yy, P_zz, q_x, alpha2, u_w, T_w, chi,",
        "                         m_xyy, R_xx, R_yy, Y_x):",
        '    """``(P_xy, q_y, m_yxx, m_yyy, m_yzz, R_xy, Y_y)`` on the face of a Maxwell wall by',
        "    R14's kinetic wall conditions, from lab-frame wall-side even data and the face's even",
        '    regularised moments; odd in y: the upper wall\'s change sign."""',
        "    if side != -1 and side != 1:",
        '        raise ValueError("side must be -1 (lower wall) or +1 (upper wall)")',
        "    T, Pi_yy, s = _even_data(rho, u_x, P_xx, P_yy, P_zz, u_w)",
        "    v = maxwell_kinetic_g14(rho, T, P_xx - rho * T, Pi_yy, s, q_x, alpha2, T_w, chi,",
        "                            m_xyy, R_xx, R_yy, Y_x)",
        "    sgn = -1.0 * side",
        "    return (sgn * v[1], sgn * v[2], sgn * v[3], sgn * v[4], sgn * v[5], sgn * v[6],",
        "            sgn * v[7])",
    ]
    return lines
