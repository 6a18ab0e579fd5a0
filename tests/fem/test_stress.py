"""Where each failure criterion starts in a contact solution (fem.stress.failure_starts)."""

import numpy as np

from powderbreak.fem.contact import sphere_on_plane
from powderbreak.fem.stress import failure_starts


def test_failure_starts_on_a_solid_and_a_thin_walled_sphere():
    ac = 0.01
    solid = sphere_on_plane((ac,))
    st = solid.solve(ac**2)
    points = failure_starts(solid.stress(st), st, ac)
    # Hertz: the peak pressure at the pole; von Mises peaks on the axis at 0.481 a_c below
    # it (Huber, ν = 0.3; within one P2 node spacing, a_c/16); the tension at the edge
    r, depth, place = points["pressure"]
    assert (r, depth, place) == (0.0, 0.0, "surface")
    r, depth, place = points["von_mises"]
    assert r == 0.0 and place == "below the surface"
    assert abs(depth / ac - 0.481) < 1 / 16
    r, depth, place = points["tension"]
    assert place == "contact edge" and abs(r / ac - 1) < 0.1 and depth < 0.01 * ac
    # a wall t/a = 0.02 at a_c/t = 0.5: the bending tension sits at the inner wall
    # (docs/model.md §7, the depth check)
    shell = sphere_on_plane((ac,), 0.02)
    st = shell.solve(ac**2)
    r, depth, place = failure_starts(shell.stress(st), st, ac)["tension"]
    assert place == "inner wall" and abs(np.hypot(r, 1 - depth) - 0.98) < 1e-6
