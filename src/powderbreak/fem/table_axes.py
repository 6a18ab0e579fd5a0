"""The axes of the default correction table, defined once: for the table's builder
(:mod:`powderbreak.fem.correction`) and for the stages that validate a scene against them
without importing the finite elements (numpy only here).

A solid sphere is t/a = 1 on the wall axis: its wall is the whole radius. That is the one
convention of the package: every wall thickness is a number, t/a (or t = a in m) for a solid
sphere, in the parameters, the tables and the finite elements alike (:func:`wall_ratio`).
"""

import numpy as np

#: t/a of the walls; 1.0 is the solid sphere
DEFAULT_WALLS = (0.02, 0.05, 0.1, 0.2, 0.4, 1.0)
#: s = σ_f/E* of the pair
DEFAULT_STRENGTHS = tuple(np.geomspace(1e-4, 1e-2, 9))
#: s = σ_f/E* above which C comes from the finite-strain curves: the linear table's top
#: (a_c/a ≈ 0.008 at p0 = σ_f; the finite-strain and linear contacts differ by 0.1–0.15 a_c/a)
LINEAR_LIMIT = DEFAULT_STRENGTHS[-1]
#: the finite-strain part's grid of ``values`` (its curves cover every s from its first)
FINITE_STRENGTHS = tuple(np.geomspace(5e-3, 0.5, 11))
#: t/a at or above which a wall is the solid sphere
SOLID = 1.0


def wall_ratio(value, name: str = "wall_thickness (t/a)") -> float:
    """t/a (–) checked: a number in (0, 1], 1 for a solid sphere; ``None`` (an old spelling of
    "solid") is refused with the number to give."""
    from .._validate import check_real
    from ..errors import ParameterError
    if value is None:
        raise ParameterError(f"{name} = None: a wall thickness is a number; a solid sphere "
                             f"is t/a = {SOLID:g} (its wall is the whole radius)")
    return float(check_real(name, value, lower=0.0, upper=SOLID, lower_open=True,
                            upper_open=False))


def is_solid(wall_thickness_ratio: float) -> bool:
    """Whether t/a is the solid sphere's."""
    return wall_thickness_ratio >= SOLID
