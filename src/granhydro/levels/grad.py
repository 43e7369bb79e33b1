"""Grad's closure family: the distribution (12) truncated to a level's fields.

The base class of every closure family (docs/architecture.md, "Recipe: add a model level"):
:class:`GradFamily` says, for a level, what its state is, the velocity moments of its
distribution and the lines of generated code that evaluate its productions and its Maxwell
wall values.  The registry of families is :mod:`.families`; the balance laws built from them
are :mod:`.symbolic`'s.
"""

from __future__ import annotations

import sympy as sp

from ..kinetics.closure import gaussian_average, grad_bracket
from .spec import LevelSpec

C_SYM = sp.symbols("Cx Cy Cz", real=True)
#: production symbols in the output order of ``kinetics._generated.production_kernel``
PROD_SYMBOLS = sp.symbols("A_xx A_xy A_xz A_yy A_yz A_zz B_x B_y B_z Cc", real=True)


class GradFamily:
    """Grad's distribution (12) truncated to the level's fields (docs/theory.md §2).

    A closure family answers, for a level: its state (:meth:`state`), the velocity moments of
    its distribution (:meth:`moment`), and -- for the code generator -- the lines that
    evaluate its collisional productions (:meth:`production_lines`, filling the symbols
    :data:`PROD_SYMBOLS`), its Maxwell wall face values (:meth:`wall_face_lines`) and the
    imports those lines need (:data:`imports`).  A new family subclasses this one and
    overrides what differs; it is entered in :data:`granhydro.levels.families.FAMILIES`.
    """

    name = "grad"
    #: import lines of the generated module that the production and wall lines need
    imports = ("from ..kinetics._generated import production_kernel",
               "from ..kinetics._walls_generated import maxwell_wall")

    @staticmethod
    def state(spec: LevelSpec, homogeneous: bool = False) -> dict:
        """Symbols and derived quantities ``rho, u, P, T, Pi, q, a2`` of a level's state.

        ``homogeneous``: the fields of the 3-D homogeneous layout, ``rho`` a parameter and
        ``u = 0``; else the 1-D layout with its Couette symmetry.
        """
        z = sp.Integer(0)
        names = spec.homogeneous_fields if homogeneous else spec.fields
        s = dict(zip(names, sp.symbols(names, real=True)))
        rho = sp.Symbol("rho", real=True) if homogeneous else s["rho"]
        u = (z, z, z) if homogeneous else (s["u_x"], s["u_y"], z)
        g = lambda k: s.get(k, z)  # noqa: E731
        P = sp.Matrix([[g("P_xx"), g("P_xy"), g("P_xz")], [g("P_xy"), g("P_yy"), g("P_yz")],
                       [g("P_xz"), g("P_yz"), g("P_zz")]])
        T = (P[0, 0] + P[1, 1] + P[2, 2]) / (3 * rho)
        Pi = P - rho * T * sp.eye(3)
        q = (g("q_x"), g("q_y"), g("q_z")) if spec.options.get("heat_flux") else None
        a2 = s.get("alpha2", s.get("a2")) if spec.options.get("kurtosis") else None
        return {"symbols": tuple(s[n] for n in names), "rho": rho, "u": u, "P": P, "T": T,
                "Pi": Pi, "q": q, "a2": a2}

    @staticmethod
    def bracket(st: dict):
        return grad_bracket(C_SYM, st["rho"], st["T"], st["Pi"], st["q"], st["a2"])

    @classmethod
    def moment(cls, spec: LevelSpec, homogeneous: bool, ex: tuple[int, int, int]) -> sp.Expr:
        """``<C^ex>`` (average per particle) over the level's distribution."""
        st = cls.state(spec, homogeneous)
        c = C_SYM
        mono = c[0] ** ex[0] * c[1] ** ex[1] * c[2] ** ex[2]
        return gaussian_average(mono * cls.bracket(st), c, st["T"])

    @staticmethod
    def production_lines(spec: LevelSpec, names, indent: str = "    ") -> list[str]:
        """Lines computing ``T``, ``p`` and the production symbols from the local fields."""
        g = lambda k: k if k in names else "0.0"  # noqa: E731
        lines = [f"{indent}T = (P_xx + P_yy + P_zz) / (3.0 * rho)", f"{indent}p = rho * T",
                 f"{indent}production_kernel(rho, T, P_xx - p, P_xy, {g('P_xz')}, P_yy - p, "
                 f"{g('P_yz')}, P_zz - p, {g('q_x')}, {g('q_y')}, {g('q_z')}, {g('alpha2')}, "
                 "e, sigma, m, g0, second, prod)"]
        lines += [f"{indent}{sym} = prod[{i}]" for i, sym in enumerate(PROD_SYMBOLS)]
        return lines

    @staticmethod
    def wall_face_lines(spec: LevelSpec) -> list[str]:
        """Body of ``wall_face_L(u, side, u_w, T_w, chi) -> (u_y, P_xy, q_y)`` on a Maxwell
        wall: Grad's conditions of the matching truncation (kinetics.walls)."""
        kernel = {(False, False): "10", (True, False): "13",
                  (True, True): "14"}[(bool(spec.options.get("heat_flux")),
                                       bool(spec.options.get("kurtosis")))]
        qx = f"u[{spec.index('q_x')}]" if spec.has("q_x") else "0.0"
        a2 = f"u[{spec.index('alpha2')}]" if spec.has("alpha2") else "0.0"
        return [f"    return maxwell_wall({kernel}, side, u[0], u[1], u[3], u[4], u[5], {qx}, "
                f"{a2}, u_w, T_w, chi)"]
