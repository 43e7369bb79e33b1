"""The anisotropic-Gaussian closure family of the levels A10 and A14 (derivation time: sympy).

The distribution (docs/anisotropic.md §1, Saha & Alam 2016, 2017) is a Gaussian with the full
second-moment tensor ``M = P/rho``, and for A14 a Grad-type expansion about it,

    A10:  f = n G_M(C)
    A14:  f = n G_M(C) [1 + a2 L(xi) + (xi - 5) C.M^-1.w],   xi = C.M^-1.C,
          L(xi) = (xi^2 - 10 xi + 15)/8,   w = (tr M I + 2 M)^-1 q / rho.

Its velocity moments are the exact closed forms of :func:`granhydro.kinetics.anisotropic_closure.c_moment`
(generating function of the Gaussian, ``tau``-derivative for the kurtosis mode, third
mean-derivative for the heat-flux mode; checked there against quadrature).  The productions
are the exact anisotropic ones of :func:`granhydro.kinetics.anisotropic.anisotropic_kernel`
(no production order: ``sources = ("exact",)``), the Maxwell wall conditions the half-range
closed forms of :mod:`granhydro.kinetics.anisotropic_walls`.

Only the 1-D plane-Couette layout is derived here: the uniform-shear problem of the A-levels
is solved by :mod:`granhydro.homogeneous.anisotropic` (``homogeneous_fields = ()``), so
the generic homogeneous kernel of these levels refuses to run.
"""

from __future__ import annotations

import sympy as sp

from .spec import LevelSpec
from .grad import PROD_SYMBOLS, GradFamily


class AnisotropicFamily(GradFamily):
    """Closure family ``"anisotropic"``: A10 (``rho, u, P``) and A14 (``+ q_x, q_y, a2``).

    ``options``: ``heat_flux`` and ``kurtosis`` (both true for A14, both false for A10).
    """

    name = "anisotropic"
    imports = ("from ..kinetics.anisotropic import anisotropic_kernel",
               "from ..kinetics.anisotropic_walls import solve_wall_a10, solve_wall_a14")

    @staticmethod
    def state(spec: LevelSpec, homogeneous: bool = False) -> dict:
        if homogeneous:
            raise ValueError(f"level {spec.name}: the anisotropic family has no generic "
                             "homogeneous system (homogeneous.anisotropic solves it)")
        return GradFamily.state(spec)

    @classmethod
    def moment(cls, spec: LevelSpec, homogeneous: bool, ex: tuple[int, int, int]) -> sp.Expr:
        """``<C^ex>`` of the level's distribution (exact; Couette symmetry)."""
        from ..kinetics.anisotropic_closure import c_moment, field_symbols

        cls.state(spec, homogeneous)
        out = c_moment(tuple(ex))
        names = {str(x): x for x in field_symbols()}
        zero = {names[f]: 0 for f in ("q_x", "q_y", "a2") if not spec.has(f)}
        return out.subs(zero) if zero else out

    @staticmethod
    def production_lines(spec: LevelSpec, names, indent: str = "    ") -> list[str]:
        """The exact anisotropic productions (``anisotropic_kernel``; NaN if ``P`` leaves the
        sphere rule's range, which the solvers' validity check reports)."""
        g = lambda k: k if k in names else "0.0"  # noqa: E731
        flag = 14 if spec.options.get("kurtosis") else 10
        lines = [f"{indent}T = (P_xx + P_yy + P_zz) / (3.0 * rho)", f"{indent}p = rho * T",
                 f"{indent}anisotropic_kernel(rho, T, P_xx - p, P_xy, {g('P_xz')}, P_yy - p, "
                 f"{g('P_yz')}, P_zz - p, {g('q_x')}, {g('q_y')}, {g('q_z')}, {g('a2')}, "
                 f"e, sigma, m, g0, {flag}, prod)"]
        lines += [f"{indent}{sym} = prod[{i}]" for i, sym in enumerate(PROD_SYMBOLS)]
        return lines

    @staticmethod
    def wall_face_lines(spec: LevelSpec) -> list[str]:
        """Maxwell wall face values from the A-level half-range conditions
        (``solve_wall_a14``: ``C_y, C_x C_y, C^2 C_y``; ``solve_wall_a10``: the first two);
        NaN if their Newton fails (the validity check names the field)."""
        if spec.options.get("kurtosis"):
            call = (f"solve_wall_a14(u[0], u[3], u[4], u[5], u[{spec.index('q_x')}], "
                    f"u[{spec.index('a2')}], u[1] - u_w, T_w, chi)")
        else:
            call = "solve_wall_a10(u[0], u[3], u[4], u[5], u[1] - u_w, T_w, chi)"
        return [f"    n_w, pxy, qy, status = {call}",
                "    if status != 0:",
                "        return 0.0, np.nan, np.nan",
                "    sgn = -1.0 * side",
                "    return 0.0, sgn * pxy, sgn * qy"]
