"""The axes of the default correction table, defined once: for the table's builder
(:mod:`powderbreak.fem.correction`) and for the stages that validate a scene against them
without importing the finite elements (numpy only here).

A solid sphere is t/a = 1 on the wall axis: its wall is the whole radius. That is the one
convention of the package wherever a wall thickness is a number (t/a, or t = a in m); the
finite-element builders take ``wall_thickness=None`` for "no cavity", the same sphere.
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


def cavity(wall_thickness_ratio: float) -> float | None:
    """The finite-element builders' wall argument for t/a: ``None`` (no cavity) for the solid
    sphere (t/a ≥ 1), else t/a."""
    return None if wall_thickness_ratio >= SOLID else float(wall_thickness_ratio)
