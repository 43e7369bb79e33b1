"""The registry of closure families: ``LevelSpec.family`` -> family class.

:class:`~.grad.GradFamily` (Grad's distribution (12)) and the families that subclass it in
their own modules (:class:`~.anisotropic.AnisotropicFamily`).  A new family is one class in
its own module plus its entry here (docs/architecture.md, "Recipe: add a model level").
"""

from __future__ import annotations

from .anisotropic import AnisotropicFamily
from .grad import GradFamily
from .spec import LevelSpec

FAMILIES = {GradFamily.name: GradFamily, AnisotropicFamily.name: AnisotropicFamily}


def family_of(spec: LevelSpec):
    """The closure family class of a level."""
    try:
        return FAMILIES[spec.family]
    except KeyError:
        raise ValueError(f"level {spec.name}: unknown closure family {spec.family!r}") from None
