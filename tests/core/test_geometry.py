"""The volume of a sphere: (4/3)π a³, the π d³/6 of a diameter, cubic in the radius."""

import numpy as np
import pytest

from powderbreak.geometry import sphere_volume
from powderbreak.hertz import sphere_mass


def test_sphere_volume_closed_form_and_scaling():
    assert sphere_volume(1.0) == pytest.approx(4 * np.pi / 3, rel=1e-15)
    d = np.array([1e-5, 2e-4])
    np.testing.assert_allclose(sphere_volume(d / 2), np.pi / 6 * d**3, rtol=1e-14)
    np.testing.assert_allclose(sphere_volume(3 * d) / sphere_volume(d), 27.0, rtol=1e-14)
    assert sphere_mass(1e-4, 1200.0) == pytest.approx(sphere_volume(1e-4) * 1200.0, rel=1e-15)
