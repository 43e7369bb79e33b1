"""Well-posedness of the 1-D moment system in shear, continuous and discrete (docs/stability.md).

- :mod:`.speeds`: characteristic speeds of the transport part (complex: not hyperbolic);
- :mod:`.dispersion`: growth rates of the linearised continuous system about uniform shear;
- :mod:`.discrete`: growth rates of the linearised *scheme*, per wavenumber;
- :mod:`.grid`: the finest stable grid of time marching (bisection), :mod:`.table` its
  precomputed values, :mod:`.check` the check that refuses finer grids;
- :mod:`.spectrum`: the rightmost eigenvalues of the scheme about a channel's steady state
  (the non-uniform states that uniform shear does not show).

Everything is evaluated with the generated kernels of each level; nothing symbolic runs.
"""

from .discrete import (DIFFERENTIABLE, DiscreteLinearisation, default_method,
                       discrete_growth_rates, discrete_steady_state, lees_edwards_model,
                       linearise_scheme, max_discrete_growth)
from .dispersion import (PHYSICAL_BAND, dispersion_relation, galilean_defect, linear_operator,
                         max_growth, physical_growth, uniform_shear_primitive)
from .check import COUETTE_SAFETY, check_grid
from .grid import DY_RANGE, DY_RTOL, GROWTH_THRESHOLD, SCAN_POINTS, finest_stable_grid
from .spectrum import SteadySpectrum, check_steady_spectrum, steady_spectrum
from .speeds import (characteristic_speeds, imaginary_speed_profile, max_imag_speed,
                     transport_jacobian)

__all__ = ["COUETTE_SAFETY", "DIFFERENTIABLE", "DY_RANGE", "DY_RTOL", "DiscreteLinearisation",
           "GROWTH_THRESHOLD", "PHYSICAL_BAND", "SCAN_POINTS", "characteristic_speeds",
           "check_grid", "default_method", "discrete_growth_rates", "discrete_steady_state",
           "dispersion_relation", "finest_stable_grid", "galilean_defect",
           "imaginary_speed_profile", "lees_edwards_model", "linear_operator",
           "linearise_scheme", "max_discrete_growth", "max_growth", "max_imag_speed",
           "physical_growth", "SteadySpectrum", "check_steady_spectrum", "steady_spectrum",
           "transport_jacobian", "uniform_shear_primitive"]
