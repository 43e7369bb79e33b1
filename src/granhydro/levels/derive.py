"""Source generator of ``levels/_generated.py``: every registered level's kernels.

Run through the package's one regeneration command ``python -m granhydro.derive``.  For each
level of the registry (:mod:`.catalogue`) the generator prints, from the symbolic systems of
:mod:`.symbolic`, numba kernels of

- the 1-D plane-Couette system: ``cons_L`` (W(U)), ``prim_L`` (U(W)), ``flux_L`` (F(U)),
  ``source_L`` (conservative sources), ``transport_L`` (A(U) dU/dy), ``hybrid_source_L``
  (sources of the hybrid variables), the Jacobians ``jac_W_L``, ``jac_F_L`` and the kinetic
  wall face values ``wall_face_L``;
- the homogeneous 3-D system: ``homogeneous_rate_L``;

and, once for all levels, the dispatchers (``cons(level, ...)`` etc., taking a level tag of
:mod:`.tags` and choosing the level's kernel at typing time, so a kernel compiles only the
levels it is run with) and the constants the scheme needs (``LEVEL_CODES``,
``FIELDS``, ``NFIELDS``, ``ODD_INDEX``, ``SPEED_FACTOR``, ...).  The solvers import only the
dispatchers, so a new level reaches them by regeneration alone.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from .._codegen import assign, printer, unpack
from .spec import COMMON_FIELDS, LevelSpec, all_levels
from .symbolic import conservative_system, family_of, homogeneous_system, primitive_system

TARGET = Path(__file__).with_name("_generated.py")

_SOURCE_ARGS = "u, v_x, inv_tau, e, sigma, m, g0, second, prod, s"
_HOM_ARGS = "y, rho, gd, inv_tau, e, sigma, m, g0, second, prod, dy"


def _couette_kernels(spec: LevelSpec) -> list[str]:
    L = spec.name
    s = conservative_system(L)
    ps = primitive_system(L)
    names = list(spec.fields)
    n = len(names)
    out: list[str] = []
    out += ["", "", "@njit(cache=True, nogil=True, inline='always')", f"def cons_{L}(u, w):"]
    out += unpack(names, "u")
    out += assign([(f"w[{k}]", s["W"][k]) for k in range(n)])
    out += ["", "", "@njit(cache=True, nogil=True, inline='always')", f"def prim_{L}(w, u):"]
    out += unpack([str(x) for x in s["Wsym"]], "w")
    pr = printer()
    for k in range(n):
        out.append(f"    {names[k]} = {pr.doprint(s['Winv'][k])}")
        out.append(f"    u[{k}] = {names[k]}")
    out += ["", "", "@njit(cache=True, nogil=True, inline='always')", f"def flux_{L}(u, f):"]
    out += unpack(names, "u")
    out += assign([(f"f[{k}]", s["F"][k]) for k in range(n)])
    inv_tau = sp.Symbol("inv_tau")
    out += ["", "", "@njit(cache=True, nogil=True)", f"def source_{L}({_SOURCE_ARGS}):",
            '    """Drag + collisional sources of the conserved moments W."""']
    out += unpack(names, "u")
    out += family_of(spec).production_lines(spec, names)
    out += assign([(f"s[{k}]", s["S_coll"][k] + inv_tau * s["S_drag"][k]) for k in range(n)])
    dus = sp.symbols(f"d0:{n}", real=True)
    A = ps["A"]
    out += ["", "", "@njit(cache=True, nogil=True)", f"def transport_{L}(u, du, out):",
            '    """out[k] = sum_j A_kj(u) du_j for the rows k >= 3 (P, q, ...)."""']
    out += unpack(names, "u")
    out += unpack([str(d) for d in dus], "du")
    out += assign([(f"out[{k}]", sum(A[k, j] * dus[j] for j in range(n))) for k in range(3, n)],
                  prefix="a")
    out += ["", "", "@njit(cache=True, nogil=True)", f"def hybrid_source_{L}({_SOURCE_ARGS}):",
            '    """Sources of (rho, rho u_x, rho u_y, P.., q.., ...) in the hybrid form."""']
    out += unpack(names, "u")
    out += family_of(spec).production_lines(spec, names)
    out += assign([(f"s[{k}]", ps["S"][k]) for k in range(n)], prefix="r")
    for tag, J in (("W", ps["JW"]), ("F", ps["JF"])):
        out += ["", "", "@njit(cache=True, nogil=True)", f"def jac_{tag}_{L}(u, M):",
                f'    """M = d{tag}/dU at the primitive state u."""']
        out += unpack(names, "u")
        out += assign([(f"M[{i}, {j}]", J[i, j]) for i in range(n) for j in range(n)],
                      prefix="j")
    out += _wall_face(spec)
    return out


def _wall_face(spec: LevelSpec) -> list[str]:
    """``wall_face_L(u, side, u_w, T_w, chi) -> (u_y, P_xy, q_y)`` on a Maxwell wall."""
    return (["", "", "@njit(cache=True, nogil=True)",
             f"def wall_face_{spec.name}(u, side, u_w, T_w, chi):",
             '    """Odd moments (u_y, P_xy, q_y) on a Maxwell wall (the family\'s conditions)."""']
            + family_of(spec).wall_face_lines(spec))


def _homogeneous_kernel(spec: LevelSpec) -> list[str]:
    head = ["", "", "@njit(cache=True, nogil=True)", f"def homogeneous_rate_{spec.name}({_HOM_ARGS}):"]
    if not spec.homogeneous_fields:  # the level's uniform shear is solved elsewhere
        return head + [f'    """{spec.name} has no generic homogeneous kernel."""',
                       f'    raise ValueError("level {spec.name} has no generic homogeneous kernel '
                       f'({spec.homogeneous_solver})")']
    h = homogeneous_system(spec.name)
    names = list(spec.homogeneous_fields)
    out = head + [f'    """dy/dt of the homogeneous fields {", ".join(names)}."""']
    out += unpack(names, "y")
    out += family_of(spec).production_lines(spec, names)
    out += assign([(f"dy[{k}]", h["rate"][k]) for k in range(len(names))], prefix="h")
    return out


def _dispatch(name: str, args: str, levels, returns: bool = False) -> list[str]:
    """``name(level, ...)``: the level's own kernel, chosen while the caller is typed.

    An ``overload`` of a stub picks ``name_L`` from the tag's type (levels.tags), so a kernel
    compiled for one level contains only that level's equations; ``name`` itself is a
    compiled wrapper of the stub, callable from Python too.
    """
    stub = f"_{name}_of_tag"
    ret = "return " if returns else ""
    out = ["", "", f"def {stub}(level, {args}):",
           f'    """Typing-time stub of :func:`{name}`."""',
           f'    raise TypeError("{stub} exists in compiled code only (call {name})")',
           "", "", f"@overload({stub})", f"def _{name}_overload(level, {args}):",
           "    code = typed_level_code(level)"]
    for k, spec in enumerate(levels):
        out += [f"    if code == {k}:",
                f"        return lambda level, {args}: {name}_{spec.name}({args})"]
    out += ["    raise TypingError(f\"no level has dispatch code {code}\")",
            "", "", "@njit(cache=True, nogil=True)", f"def {name}(level, {args}):",
            f'    """``{name}_L`` of the level whose tag is ``level`` (compiled per level)."""',
            f"    {ret}{stub}(level, {args})"]
    return out


def generate_source() -> str:
    """Source text of ``levels/_generated.py`` from a fresh derivation of every level."""
    levels = all_levels()
    for spec in levels:
        if spec.fields[:len(COMMON_FIELDS)] != COMMON_FIELDS:
            raise ValueError(f"{spec.name}: the common fields must come first")
    nmax = max(s.nf for s in levels)
    odd = [list(s.odd_fields) for s in levels]
    width = max(len(o) for o in odd)
    odd = [o + [-1] * (width - len(o)) for o in odd]
    out = ['"""GENERATED by ``python -m granhydro.derive`` -- do not edit.',
           "",
           "Kernels of every registered level (granhydro.levels.catalogue), from the symbolic",
           "systems of granhydro.levels.symbolic; see granhydro.levels.derive for what each is.",
           '"""', "", "from math import sqrt", "", "import numpy as np",
           "from numba import njit",
           "from numba.core.errors import TypingError",
           "from numba.extending import overload", "",
           *sorted({line for s in levels for line in family_of(s).imports}
                   | {"from .tags import typed_level_code"}), "",
           "LEVEL_CODES = {" + ", ".join(f"{s.name!r}: {k}" for k, s in enumerate(levels)) + "}",
           "FIELDS = {"]
    out += [f"    {s.name!r}: {s.fields!r}," for s in levels]
    out += ["}", "HOMOGENEOUS_FIELDS = {"]
    out += [f"    {s.name!r}: {s.homogeneous_fields!r}," for s in levels]
    out += ["}",
            f"NFIELDS = np.array({[s.nf for s in levels]!r})",
            f"NFIELDS_MAX = {nmax}",
            f"NHOMOGENEOUS = np.array({[len(s.homogeneous_fields) for s in levels]!r})",
            "#: indices of the 1-D fields odd under y -> -y, padded with -1",
            f"ODD_INDEX = np.array({odd!r})",
            "#: bound on |Re c| / sqrt(max(P_yy/rho, T)) of each level's transport Jacobian",
            f"SPEED_FACTOR = np.array({[float(s.speed_factor) for s in levels]!r})",
            "#: the speed bound scales with sqrt(P_yy/rho) alone (else sqrt(max(P_yy/rho, T)))",
            f"SPEED_PYY_ONLY = np.array({[s.speed_scale == 'P_yy' for s in levels]!r})",
            "#: index of alpha2 in the homogeneous layout (-1: the level has none)",
            "HOMOGENEOUS_ALPHA2 = np.array("
            f"{[s.homogeneous_fields.index('alpha2') if 'alpha2' in s.homogeneous_fields else -1 for s in levels]!r})",
            "HOMOGENEOUS_HEAT_FLUX = np.array("
            f"{[s.homogeneous_fields.index('q_x') if 'q_x' in s.homogeneous_fields else -1 for s in levels]!r})",
            ]
    for spec in levels:
        out += _couette_kernels(spec)
        out += _homogeneous_kernel(spec)
    out += _dispatch("cons", "u, w", levels)
    out += _dispatch("prim", "w, u", levels)
    out += _dispatch("flux", "u, f", levels)
    out += _dispatch("source", _SOURCE_ARGS, levels)
    out += _dispatch("transport", "u, du, out", levels)
    out += _dispatch("hybrid_source", _SOURCE_ARGS, levels)
    out += _dispatch("jac_W", "u, M", levels)
    out += _dispatch("jac_F", "u, M", levels)
    out += _dispatch("wall_face", "u, side, u_w, T_w, chi", levels, returns=True)
    out += _dispatch("homogeneous_rate", _HOM_ARGS, levels)
    return "\n".join(out) + "\n"
