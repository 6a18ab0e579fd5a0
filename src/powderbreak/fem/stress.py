"""Reading a recovered stress field: peak fits, depth crossings, the largest tension."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..hertz import AxisymmetricStress

MEASURES = ("von_mises", "sigma_z", "max_principal")


def measure(stress: AxisymmetricStress, name: str) -> np.ndarray:
    r"""\|measure\| of a stress field: von Mises, \|σ_z\| or \|σ1\| (over p0).

    Parameters
    ----------
    stress : AxisymmetricStress
        The field, in any stress unit (over p0 in the finite-element models).
    name : str
        "von_mises", "sigma_z" or "max_principal".

    Returns
    -------
    ndarray
        The measure, in the unit of ``stress``.
    """
    if name == "von_mises":
        return stress.von_mises()
    if name == "sigma_z":
        return np.abs(stress.sigma_z)
    if name == "max_principal":
        return np.abs(stress.principal()[..., 0])
    raise KeyError(name)


def smooth_peak(x, y, half_width, degree=4):
    """(value, location) of the maximum of samples y(x), from a least-squares polynomial of
    ``degree`` on ``half_width`` either side of the largest sample.

    A pointwise argmax of a finite-element field sits on element nodes; the fit recovers the
    peak of a flat maximum between them (on the Huber field it is exact to 3e-4 in location).

    Parameters
    ----------
    x : array_like
        Sample positions (any length unit, e.g. units of a).
    y : array_like
        Sample values (any unit, e.g. units of p0).
    half_width : float
        Half-width of the fit window, in the unit of ``x``.
    degree : int, optional
        Degree of the polynomial.

    Returns
    -------
    value : float
        The peak value, in the unit of ``y``.
    location : float
        Its position, in the unit of ``x``.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    i = int(np.argmax(y))
    window = np.abs(x - x[i]) <= half_width
    poly = np.polynomial.Polynomial.fit(x[window], y[window], degree)
    fine = np.linspace(x[window].min(), x[window].max(), 2001)
    j = int(np.argmax(poly(fine)))
    return float(poly(fine[j])), float(fine[j])


def first_crossing(x, y, threshold, *, log_y=True):
    """(x where y first reaches ``threshold``, its step index k): interpolated linearly in
    (log x, log y), or in (log x, y) with ``log_y=False``, between steps k − 1 and k; steps
    where y is nan are skipped. (nan, None) when y stays below; (x[0], 0) when the first step
    is already at or above the threshold (the caller decides what that means).

    Parameters
    ----------
    x : array_like
        Steps, > 0, ascending (any unit).
    y : array_like
        Values at the steps (any unit); nan where not computed.
    threshold : float
        The level, in the unit of ``y``.
    log_y : bool, optional
        Interpolate in log y (else in y).

    Returns
    -------
    x_cross : float
        The crossing, in the unit of ``x``; nan when never reached.
    k : int or None
        Index of the first step at or above the threshold; ``None`` when never reached.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(y)
    x, y = x[ok], y[ok]
    above = np.nonzero(y >= threshold)[0]
    if above.size == 0:
        return float("nan"), None
    k = int(above[0])
    if k == 0:
        return float(x[0]), 0
    f = np.log if log_y else (lambda v: v)
    x0, x1, y0, y1 = np.log(x[k - 1]), np.log(x[k]), f(y[k - 1]), f(y[k])
    return float(np.exp(x0 + (f(threshold) - y0) / (y1 - y0) * (x1 - x0))), k


def fall_depth(depth, values, threshold):
    """The depth beyond which ``values`` stay below ``threshold`` (linear interpolation at the
    last crossing); ``inf`` when they do not fall below it within the sampled range.

    Parameters
    ----------
    depth : array_like
        Depths, ascending (any length unit, e.g. units of a).
    values : array_like
        Values at the depths (any unit, e.g. units of p0).
    threshold : float
        The level, in the unit of ``values``.

    Returns
    -------
    float
        The depth, in the unit of ``depth``; inf as above.
    """
    depth, values = np.asarray(depth, float), np.asarray(values, float)
    above = np.nonzero(values >= threshold)[0]
    if above.size == 0:
        return float(depth[0])
    k = above[-1]
    if k == len(depth) - 1:
        return float("inf")
    d0, d1, v0, v1 = depth[k], depth[k + 1], values[k], values[k + 1]
    return float(d0 + (v0 - threshold) / (v0 - v1) * (d1 - d0))


@dataclass(frozen=True)
class Tension:
    """Largest principal stress σ1 (over p0) of a field, where it sits and what that place is.

    Attributes
    ----------
    value : float
        σ1 (nondimensional, units of p0).
    r : float
        Its radius (nondimensional, units of a).
    z : float
        Its height (nondimensional, units of a).
    place : str
        'contact edge', 'inner wall', 'outer surface' or 'interior'.
    """

    value: float
    r: float
    z: float
    place: str


def largest_tension(solution) -> Tension:
    """σ1 at the recovery nodes; the place is 'contact edge' (outer surface within 3 a_c of
    the pole), 'inner wall' (inner surface) or 'interior'.

    Parameters
    ----------
    solution : ElasticSolution
        A Hertz load case (nondimensional).

    Returns
    -------
    Tension
        σ1 (units of p0) and its place (units of a).
    """
    s1 = solution.nodal_field().principal()[:, 0]
    x = solution.problem.scalar_basis.doflocs
    k = int(np.argmax(s1))
    r, z = x[:, k]
    rho = np.hypot(r, z)
    ac = solution.contact_radius
    inner = solution.problem.sphere.inner_radius
    if abs(rho - 1.0) < 1e-6 and np.hypot(r, z - 1.0) < 3 * ac:
        place = "contact edge"
    elif inner > 0 and abs(rho - inner) < 1e-6:
        place = "inner wall"
    elif abs(rho - 1.0) < 1e-6:
        place = "outer surface"
    else:
        place = "interior"
    return Tension(float(s1[k]), float(r), float(z), place)


def failure_starts(solution, state, contact_radius) -> dict:
    """Where each failure criterion's measure peaks in one contact solution: criterion →
    (r, depth below the pole, place), lengths in units of the sphere radius a.

    ``pressure`` at the largest contact pressure (on the surface); ``von_mises`` at the
    largest nodal von Mises stress ('inner wall', 'below the surface' when deeper than
    0.05 a_c, else 'surface'); ``tension`` at :func:`largest_tension`.

    Parameters
    ----------
    solution : ElasticSolution
        The stress of ``state`` (``ContactProblem.stress(state)``).
    state : ContactState
        The contact solution (pressure and contact radius).
    contact_radius : float
        a_c/a (nondimensional, units of a).

    Returns
    -------
    dict
        Criterion → (r, depth below the pole, place), lengths in units of a.
    """
    field = solution.nodal_field()
    x = solution.problem.scalar_basis.doflocs
    k = int(np.argmax(field.von_mises()))
    tension = largest_tension(solution)
    inner = solution.problem.sphere.inner_radius
    vm_place = ("inner wall" if inner > 0 and abs(np.hypot(*x[:, k]) - inner) < 1e-6
                else "below the surface" if 1 - x[1, k] > 0.05 * contact_radius else "surface")
    return {"pressure": (float(state.radii[int(np.argmax(state.pressure))]), 0.0, "surface"),
            "von_mises": (float(x[0, k]), float(1 - x[1, k]), vm_place),
            "tension": (tension.r, 1 - tension.z, tension.place)}
