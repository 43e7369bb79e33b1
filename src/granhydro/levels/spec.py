"""The level registry: one :class:`LevelSpec` per model level, looked up by name.

A level is everything a scene needs to know about a closure without doing any symbolic
work: its fields (in the 1-D plane-Couette layout and in the homogeneous 3-D layout), their
parity, the allowed source orders, whether its time-dependent 1-D system is hyperbolic in
shear, and the integer code under which its generated kernels are dispatched
(:mod:`granhydro.levels._generated`).  The symbolic definition that produces those kernels
lives in :mod:`granhydro.levels.symbolic` (derivation time only); both are keyed by the
level's name and its ``family``.  Registering a level (``levels/catalogue.py``) and
regenerating (``python -m granhydro.derive``) is all it takes to make it usable by case
files, the CLI, the Couette solvers, the homogeneous solvers and the tests
(docs/architecture.md, "Add a level").
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ParameterError
from .fields import field_info

#: the fields every level has, at these indices (the scheme's mass/momentum rows and the
#: stress block that validity checks and Rusanov speeds read)
COMMON_FIELDS = ("rho", "u_x", "u_y", "P_xx", "P_yy", "P_zz", "P_xy")


@dataclass(frozen=True)
class LevelSpec:
    """A registered model level.

    Parameters
    ----------
    name : str
        Registry key and the user's name (``"G14"``).
    family : str
        Closure family that generates the level's equations (``"grad"``).
    fields : tuple of str
        Primitive fields of the 1-D plane-Couette system, in kernel order; starts with
        :data:`COMMON_FIELDS`.
    homogeneous_fields : tuple of str
        Fields of the spatially homogeneous 3-D system (full stress tensor, heat flux, ...);
        empty for a level whose uniform shear is solved by its own module
        (``homogeneous_solver``), whose generic homogeneous kernel then refuses to run.
    sources : tuple of str
        Allowed production orders (``"linear"``, ``"second"``; ``"exact"`` for a level whose
        productions are exact for its distribution); the last is the level's default
        (:attr:`default_sources`).
    hyperbolic_in_shear : bool
        Whether the time-dependent 1-D system stays hyperbolic in shear; if not, time
        marching is refused below the finest stable grid (docs/stability.md).
    speed_factor : float
        Bound on ``|Re c| / sqrt(max(P_yy/rho, T))`` of the transport Jacobian, used by the
        Rusanov flux and the CFL step (measured by sampling, docs/couette.md).
    speed_scale : {"max", "P_yy"}
        Thermal speed the bound multiplies: ``sqrt(max(P_yy/rho, T))``, or ``sqrt(P_yy/rho)``
        for a level whose speeds are those of P_yy alone (G10).
    homogeneous_solver : str
        With empty ``homogeneous_fields``: the function that solves the level's uniform
        shear (``"module:function"``, ``f(e, St, phi, *, level, g0, branch)``), called by
        :func:`granhydro.homogeneous.steady_shear`.
    critical_solver : str
        With empty ``homogeneous_fields``: its critical Stokes number (``"module:function"``,
        ``f(e, *, level)``), called by :func:`granhydro.homogeneous.critical_stokes`.
    description : str
        One line for ``--help`` and the docs.
    options : dict
        Family-specific options (e.g. ``heat_flux``, ``kurtosis`` for the Grad family).
    """

    name: str
    family: str
    fields: tuple[str, ...]
    homogeneous_fields: tuple[str, ...]
    sources: tuple[str, ...] = ("linear", "second")
    hyperbolic_in_shear: bool = False
    speed_factor: float = 3.3
    speed_scale: str = "max"
    homogeneous_solver: str = ""
    critical_solver: str = ""
    description: str = ""
    options: dict = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        if self.fields[:len(COMMON_FIELDS)] != COMMON_FIELDS:
            raise ValueError(f"level {self.name}: fields must start with {COMMON_FIELDS}")
        for f in self.fields + self.homogeneous_fields:
            field_info(f)
        if not self.homogeneous_fields and not (self.homogeneous_solver
                                                and self.critical_solver):
            raise ValueError(f"level {self.name}: without homogeneous_fields it needs a "
                             "homogeneous_solver and a critical_solver")

    # lookup -------------------------------------------------------------------------
    @classmethod
    def from_name(cls, name: str) -> "LevelSpec":
        """The registered level ``name``; :class:`ParameterError` lists the registered ones."""
        return get_level(name)

    @property
    def nf(self) -> int:
        """Number of 1-D fields."""
        return len(self.fields)

    def index(self, name: str) -> int:
        """Index of field ``name`` in the 1-D layout (``-1`` if the level lacks it)."""
        return self.fields.index(name) if name in self.fields else -1

    def has(self, name: str) -> bool:
        return name in self.fields

    @property
    def odd_fields(self) -> tuple[int, ...]:
        """Indices of the fields that change sign under ``y -> -y``."""
        return tuple(i for i, f in enumerate(self.fields) if field_info(f).odd_y)

    @property
    def code(self) -> int:
        """Dispatch code of the generated kernels (:mod:`granhydro.levels._generated`)."""
        from ._generated import LEVEL_CODES  # generated data, no symbolic work

        try:
            return LEVEL_CODES[self.name]
        except KeyError:
            raise ParameterError(f"level {self.name} has no generated kernels; run "
                                 "python -m granhydro.derive") from None

    @property
    def tag(self) -> tuple[int, ...]:
        """Level tag of the compiled kernels (:mod:`granhydro.levels.tags`): they compile
        and load this level's equations only."""
        from .tags import level_tag

        return level_tag(self.code)

    def own_solver(self, which: str = "homogeneous"):
        """The function named by ``homogeneous_solver`` or ``critical_solver``."""
        import importlib

        mod, fun = getattr(self, f"{which}_solver").split(":")
        return getattr(importlib.import_module(mod), fun)

    @property
    def default_sources(self) -> str:
        """The production order a model of this level uses unless told otherwise: the last
        (highest) of ``sources`` ("second" for the Grad levels, "exact" for the A-levels)."""
        return self.sources[-1]

    def check_sources(self, sources: str) -> str:
        if sources not in self.sources:
            raise ParameterError(f"sources must be one of {self.sources} for level "
                                 f"{self.name}, got {sources!r}")
        return sources


_REGISTRY: dict[str, LevelSpec] = {}


def register_level(spec: LevelSpec) -> LevelSpec:
    """Add ``spec`` to the registry (its name must be new)."""
    if spec.name in _REGISTRY:
        raise ValueError(f"level {spec.name!r} is registered twice")
    _REGISTRY[spec.name] = spec
    return spec


def get_level(name: str) -> LevelSpec:
    """The registered level ``name``."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ParameterError(f"level must be one of {level_names()}, got {name!r}") from None


def level_names() -> tuple[str, ...]:
    """Names of the registered levels, in registration order (= dispatch code order)."""
    return tuple(_REGISTRY)


def all_levels() -> tuple[LevelSpec, ...]:
    return tuple(_REGISTRY.values())
