r"""Single-particle compression between two rigid platens (docs/model.md §7, §9, §10).

A (hollow or solid) sphere of radius a squeezed between two rigid frictionless platens is the
two-opposite-contacts support of §7: the quarter section (u_z = 0 on the equator) against a
rigid plane. A total platen displacement δ moves each pole by δ/2, so the contact problem is
solved at the approach z = δ/2, and for a solid sphere in the small-strain limit::

    F = (4/3) E* a^{1/2} (δ/2)^{3/2},   E* = E/(1 − ν²)                          (5.3)

The curves are the finite-strain contact's (neo-Hookean, :mod:`powderbreak.fem.finite_contact`)
to δ/a = 0.3, where single agglomerates fail (5–30 % strain); they hold the linear model as
their small-strain limit. The material scales out (E is its only modulus), so one
nondimensional curve per wall thickness serves every particle: F/(E a²) = Φ(δ/a; t/a, ν),
with the failure measures from the Cauchy stress (peak contact pressure, largest von Mises
stress and principal tension, over E) along it. The curves are computed on demand, cached on
disk keyed by their inputs and the package code, and interpolated (PCHIP in log Φ over log δ,
then over log t/a, a solid sphere standing at t/a = 1). A wall whose solve stops converging
before δ/a = 0.3 (a thin shell folding) ends there: the table says how far each wall goes.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from .. import hertz as hz
from .._validate import check_real
from ..errors import ParameterError, ValidityWarning
from .energy import CRITERIA

#: t/a of the compression table; 1.0 is the solid sphere.
DEFAULT_WALLS = (0.05, 0.07, 0.1, 0.14, 0.2, 0.28, 0.4, 0.56, 0.8, 1.0)
#: δ/a of the table, 3e-4 (a_c/a ≈ 0.012) to 0.3 (30 % strain, a_c/a ≈ 0.4): below it a
#: curve is Hertz's power law to 0.2 % and is extended as such (:meth:`CompressionTable.force_ratio`)
DEFAULT_DISPLACEMENTS = tuple(np.geomspace(3e-4, 0.3, 14))
#: δ/a above which a solid sphere's a_c/a exceeds 0.1: Hertz's small strain (and the linear
#: model's) ends there; the finite-strain curves go on
SMALL_STRAIN = 0.02
#: the curves' meshes: a_c/4 elements at four design radii from the first contact radius to
#: 0.5 (force within 2e-3, von Mises within 7e-3 of a_c/6 elements on five, measured at
#: t/a = 0.2; a curve to δ/a = 0.3 in 2 s)
CURVE_ELEMENTS = 4.0
CURVE_RADII = 4


def hertz_compression_force(displacement, radius, young_modulus, poisson_ratio):
    """F (N) of a solid sphere of radius a (m) between rigid platens at total displacement δ
    (m): (4/3) E/(1 − ν²) a^{1/2} (δ/2)^{3/2} (5.3).

    Parameters
    ----------
    displacement : float or array_like
        Total platen displacement δ (m).
    radius : float
        Sphere radius a (m).
    young_modulus : float
        Young's modulus E (Pa).
    poisson_ratio : float
        Poisson's ratio ν (–).

    Returns
    -------
    float or ndarray
        Force F (N).
    """
    d = np.asarray(displacement, float)
    return (4.0 / 3.0 * hz.plane_strain_modulus(young_modulus, poisson_ratio) * np.sqrt(radius)
            * (d / 2) ** 1.5)


def tatara_compression_force(displacement, radius, young_modulus, poisson_ratio):
    """F (N) of an elastic sphere between rigid platens at total displacement D (m) by
    Tatara's finite-sphere extension of Hertz (J. Eng. Mater. Technol. 113 (1991) 285, the
    force–approach part of its equations): Hertz's contact radius
    a³ = 3(1 − ν²)FR/(4E), and each platen's approach D/2 = a²/R − (F/πE) g(a) with
    g(a) = 2(1 + ν)R²/(a² + 4R²)^{3/2} + (1 − ν²)/(a² + 4R²)^{1/2}, the Boussinesq
    displacement the opposite contact's load makes at depth 2R (its a → 0 limit is the
    point load's (1 + ν)(3 − 2ν)F/(2πE z) at z = 2R, i.e. (1 + ν)(3 − 2ν)F/(4πER)). Linear elastic with the finite size of the
    sphere: stiffer than Hertz (+14 % at D/2R = 0.05, +27 % at 0.15 for ν = 0.3). Solved for
    a by Brent's method on (0, a_max], a_max where the approach stops rising.

    Parameters
    ----------
    displacement : float or array_like
        Total platen displacement D (m), ≥ 0.
    radius : float
        Sphere radius R (m).
    young_modulus : float
        Young's modulus E (Pa).
    poisson_ratio : float
        Poisson's ratio ν (–).

    Returns
    -------
    float or ndarray
        Force F on each platen (N).
    """
    from scipy.optimize import brentq, minimize_scalar
    R, E, nu = float(radius), float(young_modulus), float(poisson_ratio)

    def approach(a):
        F = 4 * E * a**3 / (3 * (1 - nu**2) * R)
        g = 2 * (1 + nu) * R**2 / (a**2 + 4 * R**2) ** 1.5 + (1 - nu**2) / np.sqrt(a**2 + 4 * R**2)
        return a**2 / R - F * g / (np.pi * E)
    top = minimize_scalar(lambda a: -approach(a), bounds=(1e-6 * R, 2 * R), method="bounded",
                          options={"xatol": 1e-12 * R})
    d = np.atleast_1d(np.asarray(displacement, float)) / 2
    if np.any(d < 0) or np.any(d > approach(top.x)):
        raise ParameterError(f"displacement D/R up to {2 * d.max() / R:.3g}: Tatara's law "
                             f"holds for 0 ≤ D/R ≤ {2 * approach(top.x) / R:.3g}")
    a = np.array([0.0 if x == 0 else brentq(lambda s: approach(s) - x, 1e-12 * R, top.x,
                                            xtol=1e-14 * R) for x in d])
    F = 4 * E * a**3 / (3 * (1 - nu**2) * R)
    return F if np.ndim(displacement) else float(F[0])


@dataclass(frozen=True)
class CompressionTable:
    """Φ[i_wall, i_δ] = F/(E a²) and the failure measures over E at δ/a, per t/a (ν fixed);
    nan beyond where a wall's curve ends.

    Attributes
    ----------
    poisson : float
        Poisson's ratio ν (–).
    walls : tuple
        t/a (–) of the rows; 1.0 is the solid sphere.
    displacements : tuple
        δ/a (–) of the columns.
    force : ndarray
        (walls, displacements) Φ = F/(E a²) (–).
    measures : dict
        Criterion → (walls, displacements) failure measure (nondimensional, units of E).
    contact_radius : ndarray
        (walls, displacements) a_c/a (–).
    stopped : tuple
        Per wall, why its curve ends before the last δ/a (None where it reaches it).
    inversion : tuple
        Per wall, the δ/a (–) at which its contact first turns into a ring (the shell has
        turned inward; the curve follows the axisymmetric inverted dimple beyond it, where a
        real shell may buckle out of symmetry); nan where it never does.
    """

    poisson: float
    walls: tuple
    displacements: tuple
    force: np.ndarray
    measures: dict                               # criterion -> (n_walls, n_δ), over E
    contact_radius: np.ndarray = field(default=None, compare=False)
    stopped: tuple = field(default=(), compare=False)
    inversion: tuple = field(default=(), compare=False)

    def _bracket(self, wall):
        """The rows of the (one or two) tabulated walls that bracket t/a = ``wall``."""
        t = check_real("wall_thickness (t/a)", wall, lower=0.0, upper=1.0, upper_open=False)
        walls = np.asarray(self.walls)
        return {max(int(np.searchsorted(walls, t, "right")) - 1, 0),
                min(int(np.searchsorted(walls, t, "left")), len(walls) - 1)}

    def max_displacement(self, wall) -> float:
        """The largest δ/a (–) the table covers at t/a = ``wall``: the shorter curve of the
        two walls that bracket it."""
        d = np.asarray(self.displacements)
        return float(min(d[np.isfinite(self.force[k])].max() for k in self._bracket(wall)))

    def inversion_displacement(self, wall) -> float:
        """The δ/a (–) beyond which a shell of t/a = ``wall`` has turned inward (the
        earlier of the two walls that bracket it; inf where neither does)."""
        rows = self._bracket(wall)
        if not self.inversion:
            return float("inf")
        onsets = np.asarray(self.inversion, float)
        return float(min(np.inf if np.isnan(onsets[k]) else onsets[k] for k in rows))

    def _check(self, wall, displacement):
        t = check_real("wall_thickness (t/a)", wall, lower=0.0, upper=1.0, upper_open=False)
        d = np.atleast_1d(np.asarray(displacement, float))
        if not self.walls[0] * (1 - 1e-9) <= t <= 1.0:
            raise ParameterError(f"t/a = {t:g} is outside the compression table "
                                 f"[{self.walls[0]:g}, 1]")
        hi = self.max_displacement(t)
        if np.any(d <= 0) or np.any(d > hi * (1 + 1e-6)):
            bad = d[(d <= 0) | (d > hi * (1 + 1e-6))][0]
            raise ParameterError(f"δ/a = {bad:.3g} is outside the compression table "
                                 f"(0, {hi:.3g}] at t/a = {t:g}")
        return t, d

    def _interp(self, data, wall, displacement):
        t, d = self._check(wall, displacement)
        logd_all = np.log(self.displacements)
        rows = []
        for row in data:
            ok = np.isfinite(row) & (row > 0)
            logd, logv = logd_all[ok], np.log(row[ok])
            # a point within the check's tolerance (1e-6: a file's rounding) of the end
            x = np.where(d <= np.exp(logd[-1]) * (1 + 1e-6), np.minimum(np.log(d), logd[-1]),
                         np.log(d))
            values = PchipInterpolator(logd, logv, extrapolate=False)(x)
            below = x < logd[0]
            # below the first δ/a: the power law of the first interval (Hertz's 3/2 there)
            slope = (logv[1] - logv[0]) / (logd[1] - logd[0])
            values[below] = logv[0] + slope * (x[below] - logd[0])
            rows.append(values)
        rows = np.array(rows)
        if len(self.walls) == 1:
            return np.exp(rows[0])
        out = np.empty(len(d))
        logw = np.log(self.walls)
        for k in range(len(d)):
            ok = np.isfinite(rows[:, k])
            out[k] = PchipInterpolator(logw[ok], rows[ok, k])(np.log(t)) if ok.sum() > 1 \
                else rows[ok, k][0]
        return np.exp(out)

    def force_ratio(self, wall, displacement):
        """Φ = F/(E a²) at t/a and δ/a (interpolated; below the table's first δ/a its power
        law, the Hertz regime)."""
        return self._interp(self.force, wall, displacement)

    def measure(self, criterion, wall, displacement):
        """The failure measure of ``criterion`` over E at t/a and δ/a (interpolated)."""
        if criterion not in self.measures:
            raise ParameterError(f"criterion = {criterion!r}: allowed {', '.join(self.measures)}")
        return self._interp(self.measures[criterion], wall, displacement)


def compression_curve(wall_thickness, poisson=0.3, displacements=DEFAULT_DISPLACEMENTS, order=2,
                      fields=True):
    """The finite-strain load curve of one sphere between platens at total displacements δ/a:
    the sphere against a plane at z = δ/2 (:func:`~powderbreak.fem.finite_contact.sphere_against_plane`),
    neo-Hookean; a curve whose solve stops converging ends there (nan after).

    Parameters
    ----------
    wall_thickness : float
        t/a (–); 1 (or more) for a solid sphere.
    poisson : float, optional
        Poisson's ratio ν (–).
    displacements : sequence of float
        Total platen displacements δ/a (–), ascending, at most 0.3 … 1.2.
    order : int, optional
        Element order, 1 or 2.
    fields : bool, optional
        Also record the von Mises and tension measures.

    Returns
    -------
    LoadCurve
        At the approaches z = δ/2 (nondimensional, units of a): force F/(E a²), a_c/a and the
        failure measures (nondimensional, units of E); with ``stopped`` set as an attribute
        of the path it came from (:attr:`ContactPath.stopped`) through :func:`compression_path`.
    """
    return compression_path(wall_thickness, poisson, displacements, order, fields)[0]


def compression_path(wall_thickness, poisson=0.3, displacements=DEFAULT_DISPLACEMENTS,
                     order=2, fields=True):
    """(LoadCurve at the requested δ/a, nan beyond where the solve stopped; why it stopped or
    None; the δ/a where the contact first turns into a ring, or nan) of one sphere between
    platens (:func:`compression_curve`).

    Parameters
    ----------
    wall_thickness : float
        t/a (–); 1 (or more) for a solid sphere.
    poisson : float, optional
        Poisson's ratio ν (–).
    displacements : sequence of float
        Total platen displacements δ/a (–), ascending.
    order : int, optional
        Element order, 1 or 2.
    fields : bool, optional
        Also record the von Mises and tension measures.

    Returns
    -------
    curve : LoadCurve
        The curve (nondimensional: approach z = δ/2 over a, force over E a², stresses over E).
    stopped : str or None
        Why the curve ends early.
    inversion : float
        δ/a (–) of the first level (targets or not) whose contact is a ring: the shell has
        turned inward (nan where it does not).
    """
    from .energy import LoadCurve
    from .finite_contact import sphere_against_plane
    d = np.asarray(displacements, float)
    z = d / 2
    radii = tuple(np.geomspace(0.7 * np.sqrt(z.min()), 0.5, CURVE_RADII))
    wall = min(wall_thickness, 1.0)          # t/a = 1: the solid sphere
    problem = sphere_against_plane(radii, wall, poisson, order=order,
                                   elements_per_contact=CURVE_ELEMENTS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)       # ring contacts: in the docs
        path = problem.solve(z, fields=fields, partial=True)
    reached = path.load_curve(targets_only=True)
    n = len(reached.approach)
    pad = lambda v: np.concatenate([v, np.full(len(z) - n, np.nan)]) if v is not None else None
    curve = LoadCurve(z, *(pad(getattr(reached, k)) for k in
                           ("force", "contact_radius", "peak_pressure", "von_mises", "tension",
                            "iterations", "energy")))
    inversion = next((2 * lv.approach for lv in path.levels if lv.ring), np.nan)
    return curve, path.stopped, float(inversion)


def _wall_curve(args):
    """One wall's curve (module-level, for worker processes), in the caller's run cache."""
    t, poisson, displacements, order, cache = args
    from ..cache import using_cache
    with using_cache(*cache):
        return compression_path(t, poisson, displacements, order)


def build_table(poisson=0.3, walls=DEFAULT_WALLS, displacements=DEFAULT_DISPLACEMENTS, order=2,
                progress=lambda it, **kw: it, workers="auto") -> CompressionTable:
    """Compute the compression curves of every wall thickness, on ``workers`` processes
    ("auto": two on a two-core machine outside a worker process).

    Parameters
    ----------
    poisson : float, optional
        Poisson's ratio ν (–).
    walls : tuple of float, optional
        t/a (–); 1.0 is the solid sphere.
    displacements : tuple of float, optional
        δ/a (–).
    order : int, optional
        Element order, 1 or 2.
    progress : callable, optional
        Wraps the iteration over the walls (a progress bar).
    workers : int or str, optional
        Worker processes, or "auto".

    Returns
    -------
    CompressionTable
        The table (nondimensional).
    """
    from .._memory import small_pages
    from .._threads import auto_workers, process_pool
    from ..cache import run_cache
    here = run_cache()
    jobs = [(float(t), float(poisson), tuple(displacements), order,
             (here.directory, here.enabled)) for t in walls]
    workers = auto_workers(len(jobs)) if workers == "auto" else workers
    with small_pages():
        if workers > 1:
            with process_pool(workers) as pool:
                done = list(progress(pool.map(_wall_curve, jobs), total=len(jobs),
                                     desc="compression table", unit="wall"))
        else:
            done = [_wall_curve(job) for job in progress(jobs, desc="compression table",
                                                         unit="wall")]
    curves = [c for c, _, _ in done]
    return CompressionTable(float(poisson), tuple(float(w) for w in walls),
                            tuple(float(d) for d in displacements),
                            np.array([c.force for c in curves]),
                            {k: np.array([c.measure(k) for c in curves]) for k in CRITERIA},
                            np.array([c.contact_radius for c in curves]),
                            tuple(stop for _, stop, _ in done),
                            tuple(ring for _, _, ring in done))


def compression_table(poisson=0.3, walls=DEFAULT_WALLS, displacements=DEFAULT_DISPLACEMENTS,
                      order=2, cache_dir=None, use_cache=True,
                      progress=lambda it, **kw: it, workers="auto") -> CompressionTable:
    """The table from the disk cache, or built and stored there.

    Parameters
    ----------
    poisson : float, optional
        Poisson's ratio ν (–).
    walls : tuple of float, optional
        t/a (–); 1.0 is the solid sphere.
    displacements : tuple of float, optional
        δ/a (–).
    order : int, optional
        Element order, 1 or 2.
    cache_dir : str or Path, optional
        Cache folder; default ``$POWDERBREAK_CACHE``.
    use_cache : bool, optional
        Read and write the disk cache.
    progress : callable, optional
        Wraps the iteration over the walls (a progress bar).
    workers : int or str, optional
        Worker processes for a table not in the cache, or "auto".

    Returns
    -------
    CompressionTable
        The table (nondimensional).
    """
    from ..cache import ResultCache, code_fingerprint
    cache = ResultCache(cache_dir, enabled=use_cache)
    blob = json.dumps({"nu": float(poisson).hex(), "walls": [float(w).hex() for w in walls],
                       "d": [float(x).hex() for x in displacements], "order": order,
                       "code": code_fingerprint()}, sort_keys=True)
    key = hashlib.sha256(blob.encode()).hexdigest()[:24]
    return cache.load_or_build("compression-table", key, lambda: build_table(
        poisson, walls, displacements, order, progress, workers))
