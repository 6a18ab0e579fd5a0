"""Sphere geometry shared by the core: one place for the volume of a sphere."""

from __future__ import annotations

import numpy as np


def sphere_volume(radius):
    """V = (4/3)π a³ (m³) of a sphere of radius ``radius`` (m).

    Parameters
    ----------
    radius : float or array_like
        Sphere radius a (m).

    Returns
    -------
    float or ndarray
        Volume V (m³).
    """
    return 4.0 / 3.0 * np.pi * np.asarray(radius, float) ** 3
