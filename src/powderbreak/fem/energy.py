r"""Failure along a computed load curve and the energy it takes (docs/model.md §7).

A contact problem is solved at a ladder of approaches z; along the curve three failure
measures m(z) are recorded: (i) ``pressure`` — the peak contact pressure (the report's σ_f);
(ii) ``von_mises`` — the largest von Mises stress; (iii) ``tension`` — the largest principal
tension. The first two rise monotonically with the load. The largest tension need not: on a
thin shell (t/a ≤ 0.1) the contact-edge tension falls once membrane compression builds up,
before the inner wall's bending tension takes over and rises. A brittle particle fails when a
measure first reaches the threshold, so the failure approach z_f is the first crossing of
m(z) = threshold (log–log interpolation between steps, refined by extra solves inside the
bracket); :meth:`LoadCurve.reached`, the largest value reached so far, is the monotone view
of the same. Where the threshold passes a local maximum of the tension, z_f (and the energy)
jump to the later branch. The energy to failure is::

    E_c = ∫0^{z_f} P dz

integrated exactly on power-law pieces P ∝ z^α between steps (exact for Hertz's z^{3/2}).
The correction C = E_c / E_r(5.8) compares it with Hertz for the same pair and stress.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .stress import first_crossing

CRITERIA = ("pressure", "von_mises", "tension")


@dataclass(frozen=True)
class LoadCurve:
    """Per load step: approach, force, contact radius, peak pressure, and the largest von
    Mises stress and principal tension (nan where not computed); nondimensional.

    Attributes
    ----------
    approach : ndarray
        Mutual approach z (nondimensional, units of a).
    force : ndarray
        Contact force P (nondimensional, units of E1 a²).
    contact_radius : ndarray
        a_c (nondimensional, units of a).
    peak_pressure : ndarray
        p0 (nondimensional, units of E1).
    von_mises : ndarray
        Largest von Mises stress (nondimensional, units of E1).
    tension : ndarray
        Largest principal tension (nondimensional, units of E1).
    iterations : ndarray
        Active-set (linear) or Newton (finite strain) iterations per step.
    energy : ndarray or None
        Stored energy Π at each step (nondimensional, units of E1 a³) where the model gives it
        (the finite-strain curves: Π = ∫ P dz exactly, :func:`energy_at` reads it); ``None``
        for the linear curves, whose energy is integrated from the force (:func:`energy_to`).
    """

    approach: np.ndarray
    force: np.ndarray
    contact_radius: np.ndarray
    peak_pressure: np.ndarray
    von_mises: np.ndarray
    tension: np.ndarray
    iterations: np.ndarray
    energy: np.ndarray | None = None

    def measure(self, criterion) -> np.ndarray:
        """The failure measure of ``criterion`` at each step (nan where not computed)."""
        if criterion not in CRITERIA:
            raise ParameterError(f"criterion = {criterion!r}: allowed {', '.join(CRITERIA)}")
        return {"pressure": self.peak_pressure, "von_mises": self.von_mises,
                "tension": self.tension}[criterion]

    def reached(self, criterion) -> np.ndarray:
        """The largest value of the measure reached up to each step (monotone; nan where not
        computed): the particle fails where this first meets the threshold."""
        m = self.measure(criterion)
        ok = np.isfinite(m)
        out = np.full_like(m, np.nan)
        out[ok] = np.maximum.accumulate(m[ok])
        return out


#: Window of the contact-edge tension fit, in units of a_c: outside the edge zone that the
#: recovered field smears, inside the zone graded with the contact (meshes.py, k = 3).
EDGE_WINDOW = (1.5, 3.0)

#: Radius, in units of a_c, of the zone about the contact-edge ring (r = a_c on the surface)
#: whose nodal σ1 is left to the edge fit: the cusp's smear spans about two elements (a_c/8
#: to a_c/4 each), and no more is cut so that a shell's inner wall under the load, within
#: a_c of the pole, always counts.
EDGE_ZONE = 0.5


def outside_edge_zone(points, contact_radius, top):
    """Which points lie farther than :data:`EDGE_ZONE` a_c from the contact-edge ring
    (r, z) = (a_c, ``top``): where the recovered σ1 is read as it is.

    Parameters
    ----------
    points : ndarray
        (2, n) positions (r, z), nondimensional (units of the sphere radius a).
    contact_radius : float
        a_c, nondimensional (units of a).
    top : float
        z of the contact plane, nondimensional (units of a).

    Returns
    -------
    ndarray of bool
        (n,) True outside the edge zone (–).
    """
    return np.hypot(points[0] - contact_radius, points[1] - top) > EDGE_ZONE * contact_radius


def edge_tension(solution, contact_radius, body):
    """Principal tension at the contact edge, from the surface field outside it.

    The tension peaks in a cusp at r = a_c on the surface, which a recovered field smears. On
    a half-space the surface tension outside any axisymmetric pressure is Boussinesq's
    σ_r = (1 − 2ν) P/(2π r²) (for Hertz (1 − 2ν)/3 p0 (a_c/r)² with its value at the edge);
    a finite sphere or shell adds a slower term. So σ1 is fitted by A/r² + B/r on 33 surface
    points over 1.5–3 a_c and evaluated at a_c. On a solid sphere the result scatters by
    0.3 % (standard deviation over a load curve, a_c/8 elements) about the half-space value;
    at a_c/a = 0.01 it is 9 % below it, the finite sphere's own effect (converged in n).

    Parameters
    ----------
    solution : ElasticSolution
        The recovered field of the body (nondimensional, units of E1).
    contact_radius : float
        a_c (nondimensional, units of a).
    body : ContactBody
        The body, for its outer surface.

    Returns
    -------
    float
        σ1 at the contact edge (nondimensional, units of E1).
    """
    r = contact_radius * np.linspace(*EDGE_WINDOW, 33)
    height = body.outer_surface.height(r)
    s1 = solution.stress_at(r, height - 1e-9 * contact_radius).principal()[:, 0]
    (a, b), *_ = np.linalg.lstsq(np.column_stack([1 / r**2, 1 / r]), s1, rcond=None)
    return float(a / contact_radius**2 + b / contact_radius)


def _field_maxima(problem, states, bodies=(1,)):
    """Largest von Mises and principal tension over the given bodies at each load step (body 1
    by default: the particle whose failure is sought). The tension is the larger of the
    contact-edge value (:func:`edge_tension`) and the largest nodal σ1 outside the edge
    zone (:func:`outside_edge_zone`: inner wall, interior, the contact's centre). The steps' fields come from one block solve."""
    vm, s1 = np.zeros(len(states)), np.full(len(states), -np.inf)
    for body in bodies:
        contact_body = problem.body1 if body == 1 else problem.body2
        for k, (state, sol) in enumerate(zip(states, problem.stresses(states, body))):
            s = sol.nodal_field()
            vm[k] = max(vm[k], float(s.von_mises().max()))
            x = sol.problem.scalar_basis.doflocs
            away = outside_edge_zone(x, state.contact_radius, 1.0)
            s1[k] = max(s1[k], float(s.principal()[away, 0].max()),
                        edge_tension(sol, state.contact_radius, contact_body))
    return vm, s1


def load_curve(problem, approaches, fields=True) -> LoadCurve:
    """Solve the contact at each approach (ascending), warm-starting the active set; then
    the fields of all steps at once.

    Parameters
    ----------
    problem : ContactProblem
        The contact problem.
    approaches : array_like
        Mutual approaches z (nondimensional, units of a); sorted ascending.
    fields : bool, optional
        Also record the largest von Mises stress and principal tension (slower).

    Returns
    -------
    LoadCurve
        One row per approach (nondimensional).
    """
    z = np.sort(np.asarray(approaches, float))
    states, active = [], None
    for zk in z:
        st = problem.solve(zk, active)
        active = st.active_set
        states.append(st)
    vm, s1 = _field_maxima(problem, states) if fields else (np.full(len(z), np.nan),) * 2
    f, ac, p0, it = (np.array([getattr(s, k) for s in states])
                     for k in ("force", "contact_radius", "peak_pressure", "iterations"))
    return LoadCurve(z, f, ac, p0, vm, s1, it)


def _merge(a: LoadCurve, b: LoadCurve) -> LoadCurve:
    cat = {k: np.concatenate([getattr(a, k), getattr(b, k)]) for k in LoadCurve.__dataclass_fields__
           if getattr(a, k) is not None and getattr(b, k) is not None}
    order = np.argsort(cat["approach"])
    return LoadCurve(**{k: v[order] for k, v in cat.items()})


def crossing(z, m, threshold) -> float:
    """First z where m(z) reaches ``threshold``, by log–log interpolation; nan if never.
    Steps where m was not computed (nan) are skipped.

    Parameters
    ----------
    z : array_like
        Approaches (nondimensional, units of a), ascending.
    m : array_like
        Failure measure at each step (nondimensional, units of E1).
    threshold : float
        The failure stress (nondimensional, units of E1).

    Returns
    -------
    float
        Failure approach z_f (nondimensional, units of a); nan if never reached.

    Raises
    ------
    ParameterError
        When the threshold is already exceeded at the first step.
    """
    z_f, k = first_crossing(z, m, threshold)
    if k == 0:
        raise ParameterError(f"threshold {threshold:g} is already exceeded at the smallest "
                             f"approach z/a = {z_f:g}; start the load ladder lower")
    return z_f


def energy_to(z, force, z_f) -> float:
    """∫0^{z_f} P dz on power-law pieces through the load steps (P(0) = 0).

    Parameters
    ----------
    z : array_like
        Approaches (nondimensional, units of a), ascending.
    force : array_like
        Contact force at each step (nondimensional, units of E1 a²).
    z_f : float
        Upper limit, the failure approach (nondimensional, units of a).

    Returns
    -------
    float
        Energy to failure (nondimensional, units of E1 a³).
    """
    z, force = np.asarray(z, float), np.asarray(force, float)
    keep = z <= z_f
    zs, ps = z[keep], force[keep]
    k = int(keep.sum())
    if k < 2:
        raise ParameterError("need two load steps below the failure approach")
    if z_f > zs[-1]:
        # extend with the power law of the bracketing interval
        alpha = np.log(force[k] / force[k - 1]) / np.log(z[k] / z[k - 1])
        zs = np.append(zs, z_f)
        ps = np.append(ps, ps[-1] * (z_f / zs[-2]) ** alpha)
    alpha = np.log(ps[1:] / ps[:-1]) / np.log(zs[1:] / zs[:-1])
    pieces = ps[:-1] * zs[:-1] / (alpha + 1) * ((zs[1:] / zs[:-1]) ** (alpha + 1) - 1)
    first = ps[0] * zs[0] / (alpha[0] + 1)        # from 0 to the first step, same power law
    return float(first + pieces.sum())


def energy_at(z, energy, force, z_f) -> float:
    """Π(z_f) from the stored energies Π_k and their derivatives dΠ/dz = P_k at the steps
    z_k: cubic Hermite between the bracketing steps (the equilibrium path's energy is C¹
    with slope P, so the interpolant is third-order accurate in the step); below the first
    step the power law Π ∝ z^α with α = P₀z₀/Π₀ (5/2 for Hertz).

    Parameters
    ----------
    z : array_like
        Approaches (nondimensional, units of a), ascending.
    energy : array_like
        Stored energy at each step (nondimensional, units of E1 a³).
    force : array_like
        Contact force at each step (nondimensional, units of E1 a²), dΠ/dz.
    z_f : float
        Where to read it (nondimensional, units of a), at most z[-1].

    Returns
    -------
    float
        Π(z_f) (nondimensional, units of E1 a³).
    """
    z, E, P = (np.asarray(v, float) for v in (z, energy, force))
    if z_f <= z[0]:
        return float(E[0] * (z_f / z[0]) ** (P[0] * z[0] / E[0]))
    if z_f > z[-1] * (1 + 1e-12):
        raise ParameterError(f"z = {z_f:g} lies beyond the curve's last step {z[-1]:g}")
    k = int(np.clip(np.searchsorted(z, z_f) - 1, 0, len(z) - 2))
    h = z[k + 1] - z[k]
    t = (z_f - z[k]) / h
    h00, h10, h01, h11 = (2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2,
                          t**3 - t**2)
    return float(h00 * E[k] + h10 * h * P[k] + h01 * E[k + 1] + h11 * h * P[k + 1])


@dataclass(frozen=True)
class Failure:
    """Where a criterion is first met on a load curve: z_f, P_f, E_c (nondimensional).

    Attributes
    ----------
    criterion : str
        "pressure", "von_mises" or "tension".
    threshold : float
        Failure stress (nondimensional, units of E1).
    approach : float
        Failure approach z_f (nondimensional, units of a).
    force : float
        Force at failure P_f (nondimensional, units of E1 a²).
    energy : float
        Energy to failure E_c (nondimensional, units of E1 a³).
    contact_radius : float
        a_c at failure (nondimensional, units of a).
    """

    criterion: str
    threshold: float
    approach: float
    force: float
    energy: float
    contact_radius: float


def failure(problem, curve: LoadCurve, criterion, threshold, refine=2, points=4):
    """Failure on ``curve`` for ``criterion`` at ``threshold``; ``refine`` rounds of extra
    solves inside the bracket sharpen z_f. Returns (Failure, the refined curve).

    Parameters
    ----------
    problem : ContactProblem
        The contact problem the curve was computed on.
    curve : LoadCurve
        The load curve (nondimensional).
    criterion : str
        "pressure", "von_mises" or "tension".
    threshold : float
        Failure stress (nondimensional, units of E1).
    refine : int, optional
        Rounds of extra solves inside the bracket.
    points : int, optional
        Extra solves per round.

    Returns
    -------
    failure : Failure or None
        Where the criterion is first met; ``None`` if never on the curve.
    curve : LoadCurve
        The curve with the extra steps.
    """
    fields = criterion != "pressure" or bool(np.isfinite(curve.von_mises).any())
    for _ in range(refine):
        z_f = crossing(curve.approach, curve.measure(criterion), threshold)
        if np.isnan(z_f):
            break
        z_ok = curve.approach[np.isfinite(curve.measure(criterion))]
        k = np.searchsorted(z_ok, z_f)
        lo, hi = z_ok[k - 1], z_ok[k]
        extra = np.geomspace(lo, hi, points + 2)[1:-1]
        curve = _merge(curve, load_curve(problem, extra, fields=fields))
    z_f = crossing(curve.approach, curve.measure(criterion), threshold)
    if np.isnan(z_f):
        return None, curve
    force = float(np.exp(np.interp(np.log(z_f), np.log(curve.approach), np.log(curve.force))))
    ac = float(np.interp(z_f, curve.approach, curve.contact_radius))
    return Failure(criterion, threshold, z_f, force, energy_to(curve.approach, curve.force, z_f),
                   ac), curve
