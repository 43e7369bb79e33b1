"""The semi-discrete 1-D scheme of a :class:`CouetteModel` without py-pde: grid, rate, conversions.

:class:`CouetteScheme` is what every solver of the steady problem needs -- cell centres, the
hybrid <-> primitive conversions and ``rate_data`` (the module-level kernel
:func:`granhydro.couette.kernels.rhs`) -- and nothing of py-pde, so the steady pipeline and
the stability analysis do not pay for importing it (about 1 s of start-up).
:class:`granhydro.couette.pde.CouettePDE` is the same object with py-pde's ``PDEBase`` face
for time marching.
"""

from __future__ import annotations

import numpy as np

from ._startup import init_numba_target
from .kernels import rhs, scheme_damping, stencil_radius
from .model import LIMITERS, CouetteModel

init_numba_target()   # before the first compiled call: ~0.3 s less start-up (._startup)


def cell_centres(H: float, N: int) -> np.ndarray:
    """Centres of ``N`` equal cells on ``[-H/2, H/2]``."""
    return (np.arange(N) + 0.5) * (H / N) - 0.5 * H


class CouetteScheme:
    """Semi-discrete balance laws (7)-(11) of ``model`` (docs/couette.md): ``dV/dt = R(V)``.

    Attributes
    ----------
    model : CouetteModel
    y : ndarray (N,)
        Cell centres.
    radius : int
        Stencil half-width: ``R_i`` depends on the cells ``i - radius .. i + radius``
        (:func:`granhydro.couette.kernels.stencil_radius`).
    damping : (float, float)
        Grid-scale damping ``(C, K)`` of the scheme: with ``steady=True`` the steady
        discretisation's (:func:`granhydro.couette.kernels.scheme_damping`: the central
        scheme is damped on grids finer than lambda/K), else none -- time marching never
        reaches those grids for G13/G14 (their finest stable grid is coarser) and the
        damping would only stiffen its explicit transport.  ``damping`` overrides both.
    n_evaluations : int
        Number of rate evaluations so far (each Jacobian counts its own).
    """

    def __init__(self, model: CouetteModel, damping: tuple[float, float] | None = None, *,
                 steady: bool = False):
        self.model = model
        self.y = np.ascontiguousarray(cell_centres(model.H, model.N))
        self._lo, self._hi = model.wall_data()
        self._lim = LIMITERS[model.limiter]
        self.radius = stencil_radius(model.code, self._lim)
        if damping is None:
            damping = scheme_damping(self._lim) if steady else (0.0, 0.0)
        self.damping = (float(damping[0]), float(damping[1]))
        self.n_evaluations = 0
        #: the Enskog terms (model.enskog; docs/enskog.md §6): arguments of
        #: :func:`granhydro.couette.enskog.add_enskog_rate` after ``(V, dy, level, bc_lo,
        #: bc_hi, shift, wall_lo, wall_hi)``, or None
        self.enskog_args = None
        if model.enskog:
            from ..kinetics.enskog_sources import couette_coefficients
            from .enskog import check_enskog_level
            from .model import ENSKOG_WALLS

            check_enskog_level(model.fields, model.level)
            # phi per unit density for the local g0 (0: the constant model.g0), and the
            # Boltzmann rate's e and limiter for its local-g0 correction
            phi_rho = model.phi / model.rho if model.g0_local else 0.0
            self.enskog_args = (couette_coefficients(model.e), float(model.g0),
                                model.sources == "second", float(phi_rho), float(model.e),
                                self._lim, ENSKOG_WALLS.index(model.enskog_walls))

    @property
    def kernel_args(self) -> tuple:
        """Arguments of :func:`granhydro.couette.kernels.rhs` after ``(V, y)``."""
        m = self.model
        return (m.dy, m.tag, m.bc[0], m.bc[1], m.shear_shift, self._lo, self._hi,
                m.gamma_dot, m.inv_tau, m.e, 1.0, 1.0, m.g0, m.sources == "second", self._lim,
                self.damping[0], self.damping[1])

    @staticmethod
    def hybrid(U: np.ndarray) -> np.ndarray:
        """Evolved (hybrid) data (nf, N) of primitive fields: rho, rho u_x, rho u_y, P, q, ...
        (numpy: no compiled kernel to load for two products)."""
        V = np.array(U, dtype=float, order="C")
        V[1:3] *= V[0]
        return V

    @staticmethod
    def primitive(state_data: np.ndarray) -> np.ndarray:
        """Primitive fields (nf, N) of the evolved data."""
        U = np.array(state_data, dtype=float, order="C")
        U[1:3] /= U[0]
        return U

    def rate_data(self, W: np.ndarray, t: float = 0.0, out: np.ndarray | None = None) -> np.ndarray:
        """dV/dt for raw data (nf, N); the hot path shared by every solver."""
        W = np.ascontiguousarray(W)
        if out is None:
            out = np.empty_like(W)
        rhs(W, self.y, *self.kernel_args, out)
        if self.enskog_args is not None:
            self.add_enskog(W, out)
        self.n_evaluations += 1
        return out

    def add_enskog(self, W: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Add the Enskog terms of ``W`` to ``out`` (:mod:`granhydro.couette.enskog`)."""
        from .enskog import add_enskog_rate

        m = self.model
        add_enskog_rate(np.ascontiguousarray(W), m.dy, m.tag, m.bc[0], m.bc[1], m.shear_shift,
                        self._lo, self._hi, *self.enskog_args, out)
        return out
