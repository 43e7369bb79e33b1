"""What a Couette (or Lees–Edwards uniform-shear) scene computes: the model selection.

Reduced units (granhydro.units): ``sigma = m = 1``, velocity ``gamma_dot sigma/2``, hence
the time unit ``2/gamma_dot``, ``gamma_dot = 2`` and the walls move with ``-/+ U/2 = -/+ H``.
User-facing times (case files, HDF5) are strains, in units of ``1/gamma_dot``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import cached_property

import numpy as np

from .. import units
from ..errors import ParameterError, check_range
from ..geometry import Geometry, get_geometry
from ..levels import LevelSpec, get_level

LIMITERS = {"none": 0, "minmod": 1, "mc": 2, "central": 3}
#: wall treatments of the Enskog collisional fluxes (docs/enskog.md §6, "Walls")
ENSKOG_WALLS = ("continue", "contact", "contact_sources", "continue_sources")
#: wall conditions of the regularised moments (m, R, Y) of R14 on Maxwell walls
#: (docs/regularised.md §3): "grad" their odd regularised parts zero on the wall face,
#: "kinetic" R13-type kinetic conditions (the 29-moment distribution arriving)
WALL_REGULARISED = ("grad", "kinetic")
#: solvers of a 1-D run (granhydro.couette.drivers): "auto" picks by the level
SOLVERS = ("auto", "rk45", "rk4", "imex", "implicit", "steady")


@dataclass(frozen=True)
class CouetteModel:
    """Physical and discretisation parameters of a 1-D run (reduced units).

    Parameters
    ----------
    level : str
        A registered level (:func:`granhydro.levels.level_names`); its fields are
        ``LevelSpec.fields``.
    sources : str or None
        Order of the collisional productions, one of the level's ``sources``; ``None``: the
        level's default (``LevelSpec.default_sources``: "second" for G10-G14, "exact" for
        A10/A14).
    e, St, phi, g0 :
        Restitution (0, 1], Stokes number (> 0, ``inf`` = dry), solid fraction (0, 0.5),
        contact pair correlation (> 0).
    geometry : {"couette", "uniform_shear"}
        A registered geometry (:mod:`granhydro.geometry`): walls at ``y = -/+ H/2`` moving
        with ``-/+ U/2``, or a periodic cell of height H with the Lees–Edwards shift.
    H : float
        Channel width (or period) in particle diameters.
    N : int
        Number of cells.
    walls : {"specular", "maxwell"}
    chi, T_w_star : float
        Maxwell accommodation in (0, 1] and wall temperature ``T_w/(gamma_dot sigma/2)^2``.
    enskog : bool
        Finite-size (Enskog) collisional terms: the shift ``sigma k`` between colliding
        centres in the productions and the collisional-transfer fluxes (docs/enskog.md).
    g0_local : bool
        With ``enskog``: the pair correlation at contact is Carnahan–Starling at each cell's
        local volume fraction ``phi rho_cell / rho_mean`` (``g0`` then only sets the constant
        the Boltzmann kernel is called with; docs/enskog.md §6.2).  Needs ``enskog``.
    wall_regularised : {"grad", "kinetic"}
        R14 between Maxwell walls: the wall condition of the regularised moments m, R, Y
        (docs/regularised.md §3).  ``"grad"`` (default): their odd regularised parts vanish
        on the wall face; ``"kinetic"``: Maxwell's balances of all odd moments with R14's
        29-moment distribution for the arriving particles (R13-type, Torrilhon & Struchtrup
        2008), which also add the face's even regularised moments to G14's ``P_xy`` and
        ``q_y`` conditions.  No effect at levels without regularised moments; ``"kinetic"``
        needs ``walls = "maxwell"`` and no ``enskog``.
    enskog_walls : {"continue", "contact", "contact_sources", "continue_sources"}
        With ``enskog`` between walls, the wall treatment of the collisional terms
        (docs/enskog.md §6, "Walls"): ``"continue"`` (default) the fluxes ``theta_y`` continue
        into the ghost cells (mirror for specular walls, extrapolation for Maxwell walls);
        ``"contact"`` the hard-wall contact, no pair of centres straddles a wall face, the face
        fluxes times the share of their pairs no wall cuts off (0 on the wall faces);
        ``"contact_sources"`` that and the deficit of the Boltzmann production from the pairs
        the wall cuts off (isotropic share); ``"continue_sources"`` the continued fluxes with
        that deficit.  No effect in a Lees–Edwards cell.
    limiter : {"none", "minmod", "mc", "central"}
        Reconstruction (``none``: first-order Rusanov; ``central``: unlimited slopes,
        second order and differentiable, used by the steady Newton solver).
    """

    level: str = "G14"
    sources: str | None = None
    e: float = 0.9
    St: float = math.inf
    phi: float = 0.01
    g0: float = 1.0
    geometry: str = "couette"
    H: float = 100.0
    N: int = 100
    walls: str = "specular"
    chi: float = 1.0
    T_w_star: float = 1.0
    limiter: str = "mc"
    enskog: bool = False
    g0_local: bool = False
    enskog_walls: str = "continue"
    wall_regularised: str = "grad"

    def __post_init__(self) -> None:
        spec = get_level(self.level)
        if self.sources is None:
            object.__setattr__(self, "sources", spec.default_sources)
        spec.check_sources(self.sources)
        self.scene  # validates geometry, walls, chi, T_w_star
        if self.limiter not in LIMITERS:
            raise ParameterError(f"limiter must be one of {tuple(LIMITERS)}, got {self.limiter!r}")
        check_range("e", self.e, 0.0, 1.0, hi_open=False)
        check_range("St", self.St, 0.0, None)
        check_range("phi", self.phi, 0.0, 0.5)
        check_range("g0", self.g0, 0.0)
        if self.g0_local and not self.enskog:
            raise ParameterError("g0_local (Carnahan-Starling g0 at the local density) acts "
                                 "through the Enskog terms: it needs enskog = True")
        if self.enskog_walls not in ENSKOG_WALLS:
            raise ParameterError(f"enskog_walls must be one of {ENSKOG_WALLS}, got "
                                 f"{self.enskog_walls!r}")
        if self.wall_regularised not in WALL_REGULARISED:
            raise ParameterError(f"wall_regularised must be one of {WALL_REGULARISED}, got "
                                 f"{self.wall_regularised!r}")
        if self.wall_regularised == "kinetic" and (self.walls != "maxwell" or self.enskog):
            raise ParameterError("wall_regularised = 'kinetic' is a condition of Maxwell walls "
                                 "(walls = 'maxwell') without the Enskog terms (their ghost "
                                 "cells keep G14's wall values)")
        check_range("H", self.H, 0.0)
        if int(self.N) != self.N or self.N < 4:
            raise ParameterError(f"N = {self.N} must be an integer >= 4")

    # derived quantities ------------------------------------------------------------
    @cached_property
    def spec(self) -> LevelSpec:
        """The registered level."""
        return get_level(self.level)

    @cached_property
    def scene(self) -> Geometry:
        """The geometry object: boundary conditions, gas profile, invariants, wall data."""
        return get_geometry(self.geometry, walls=self.walls, chi=self.chi,
                            T_w_star=self.T_w_star)

    @property
    def fields(self) -> tuple[str, ...]:
        return self.spec.fields

    @property
    def code(self) -> int:
        return self.spec.code

    @property
    def tag(self) -> tuple[int, ...]:
        """The level tag the compiled kernels take (:mod:`granhydro.levels.tags`)."""
        return self.spec.tag

    @property
    def periodic(self) -> bool:
        return self.scene.periodic

    @property
    def gamma_dot(self) -> float:
        return units.GAMMA_DOT_REDUCED

    @property
    def rho(self) -> float:
        """Mean bulk density ``m n`` (m = 1)."""
        return units.number_density(self.phi)

    @property
    def mean_free_path(self) -> float:
        return units.mean_free_path(units.number_density(self.phi))

    @property
    def knudsen(self) -> float:
        return self.mean_free_path / self.H

    @property
    def inv_tau(self) -> float:
        """``1/tau_v = gamma_dot / St`` (0 for dry granular flow)."""
        return 0.0 if math.isinf(self.St) else self.gamma_dot / self.St

    @property
    def dy(self) -> float:
        return self.H / self.N

    @property
    def bc(self) -> tuple[int, int]:
        return self.scene.bc

    @property
    def shear_shift(self) -> float:
        return self.scene.shear_shift(self.gamma_dot, self.H)

    @property
    def wall_velocity(self) -> float:
        """Upper wall velocity ``U/2 = gamma_dot H/2`` (the lower one moves with -U/2)."""
        return 0.5 * self.gamma_dot * self.H

    def wall_data(self) -> tuple[np.ndarray, np.ndarray]:
        """(u_w, T_w, chi) of the lower and upper wall (reduced units); with
        ``wall_regularised = "kinetic"`` a fourth entry 1 (the mode read by
        :func:`granhydro.couette.kernels.kinetic_walls`)."""
        lo, hi = self.scene.wall_data(self.gamma_dot, self.H)
        if self.wall_regularised == "kinetic":
            lo, hi = np.append(lo, 1.0), np.append(hi, 1.0)
        return lo, hi

    def as_dict(self) -> dict:
        return asdict(self)
