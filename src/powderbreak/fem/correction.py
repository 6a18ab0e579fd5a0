r"""The corrected critical energy of (hollow) particles: a cached, interpolated table.

Linear elasticity scales, so the correction C = E_c / E_r(5.8) of a collision between two
particles of one material and one structure (wall t/a of each) depends only on ν, t/a,
s = σ_f/E* (E* of the pair), a/α and the failure criterion (met in particle 1, of radius a).
One load curve per (wall, a/α) gives C at every s. Equal particles press each other as each
presses a rigid frictionless plane (the contact plane stays flat by symmetry), so a/α = 1 uses
the cheaper sphere-on-plane model: with E' = E/(1 − ν²), E* = E'/2, the threshold is
σ_f = s E'/2, the pair's energy is twice the sphere's, and E_r = (π⁵/60) a*³ σ_f⁵/E*⁴ with
a* = a/2. Other ratios solve the two coaxial spheres.

The table is computed on demand and stored on disk keyed by its inputs and the package code,
with its load curves. At any s, C of each tabulated (t/a, a/α) is evaluated from its load
curve directly (a crossing and an exact power-law integral, no interpolation in s, so the
jump of the tension criterion where σ_f passes the edge tension's local maximum on a thin
shell is where the curve puts it); then monotone cubics (PCHIP) interpolate log C over
log(a/α) and log(t/a), a solid sphere standing at t/a = 1. The grid ``values`` (at the
tabulated strengths) is kept for maps and reports. Outside the table: a clear error, never an
extrapolation.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from .. import hertz as hz
from .._validate import check_choice, check_real
from ..errors import ParameterError, ValidityWarning
from .contact import sphere_on_plane, two_spheres
from .energy import CRITERIA, LoadCurve, crossing, energy_to, load_curve

DEFAULT_WALLS = (0.02, 0.05, 0.1, 0.2, 0.4, 1.0)       # t/a; 1.0 is the solid sphere
DEFAULT_STRENGTHS = tuple(np.geomspace(1e-4, 1e-2, 9))  # s = σ_f/E* of the pair
#: Candidate contact zone over the largest design radius: the ladder's last contact radius
#: is about that radius, and each surface dof there costs one solve of the compliance.
CANDIDATE_FACTOR = 1.25


@dataclass(frozen=True)
class CorrectionTable:
    """C[criterion][i_wall, i_ratio, i_strength] (nan where the criterion was not reached).

    Attributes
    ----------
    poisson : float
        Poisson's ratio ν (–).
    walls : tuple
        t/a (–) of the rows; 1.0 is the solid sphere.
    ratios : tuple
        Radius ratios a/α (–).
    strengths : tuple
        s = σ_f/E* (–) of the tabulated values.
    values : dict
        Criterion → array of C (–), shape (walls, ratios, strengths).
    curves : dict
        (t/a, a/α) → the load curve's arrays (nondimensional), from which C is evaluated.
    """

    poisson: float
    walls: tuple
    ratios: tuple
    strengths: tuple
    values: dict
    curves: dict = field(default_factory=dict, compare=False)   # (wall, ratio) -> curve arrays

    def correction(self, wall_thickness, strength, criterion="pressure", radius_ratio=1.0) -> float:
        """C at t/a = ``wall_thickness`` (1 for solid), s = σ_f/E*, a/α, interpolated.

        Parameters
        ----------
        wall_thickness : float
            t/a (–); 1 for a solid sphere.
        strength : float
            s = σ_f/E* (–) of the pair.
        criterion : str, optional
            "pressure", "von_mises" or "tension".
        radius_ratio : float, optional
            a/α (–).

        Returns
        -------
        float
            Correction C = E_c/E_r(5.8) (–).

        Raises
        ------
        ParameterError
            Outside the table, or where the criterion is not reached.
        """
        check_choice("criterion", criterion, tuple(self.values))
        t = check_real("wall_thickness (t/a)", wall_thickness, lower=0.0, upper=1.0,
                       upper_open=False)
        s = check_real("strength ratio σ_f/E*", strength, lower=0.0)
        q = check_real("radius ratio a/α", radius_ratio, lower=0.0)
        for name, x, axis, fmt in (("t/a", t, self.walls, "g"), ("σ_f/E*", s, self.strengths, ".3g"),
                                   ("a/α", q, self.ratios, "g")):
            if not axis[0] * (1 - 1e-9) <= x <= axis[-1] * (1 + 1e-9):
                raise ParameterError(f"{name} = {x:{fmt}} is outside the correction table "
                                     f"[{axis[0]:{fmt}}, {axis[-1]:{fmt}}]")
        if self.curves:
            data = np.log([[correction_from_curve(self.curves[(w, r)], criterion, s, r,
                                                  self.poisson) for r in self.ratios]
                           for w in self.walls])
            axes = ((self.ratios, q), (self.walls, t))
        else:
            data = np.log(np.asarray(self.values[criterion]))
            axes = ((self.strengths, s), (self.ratios, q), (self.walls, t))
        for axis, x in axes:
            data = _interpolate_last(data, np.log(axis), np.log(x))
        if not np.isfinite(data):
            raise ParameterError(f"criterion {criterion!r} is not reached in the table at "
                                 f"t/a = {t:g}, σ_f/E* = {s:g}, a/α = {q:g}")
        return float(np.exp(data))

    def deviation_limit(self, wall_thickness, criterion="pressure", tolerance=0.05) -> float:
        """Smallest tabulated σ_f/E* (–) at which the equal pair's C for the wall t/a departs
        from the solid sphere's by more than ``tolerance`` (relative); nan if nowhere."""
        i, solid = self.walls.index(wall_thickness), self.walls.index(1.0)
        equal = self.ratios.index(1.0)
        v = np.asarray(self.values[criterion])[:, equal]
        c, ref = v[i], v[solid]
        off = np.nonzero(np.isfinite(c) & (np.abs(c / ref - 1) > tolerance))[0]
        return float(self.strengths[off[0]]) if off.size else float("nan")

    def provider(self):
        """This table as the correction C(t/a, s, criterion, ν, a/α) that
        :func:`powderbreak.hertz.critical_energy` takes (``correction=``); a Poisson's ratio
        other than the table's is an error."""
        def correction(wall_thickness, strength, criterion="pressure", poisson=None,
                       radius_ratio=1.0):
            if poisson is not None and abs(poisson - self.poisson) > 1e-12:
                raise ParameterError(f"poisson_ratio = {poisson:g}: the correction table was "
                                     f"computed for ν = {self.poisson:g}")
            return self.correction(wall_thickness, strength, criterion, radius_ratio)
        return correction


def _interpolate_last(data, axis, x):
    """PCHIP along the last axis of ``data`` at x (nan where fewer than two finite values
    bracket x); one point on the axis needs x to be that point."""
    data = np.asarray(data, float)
    flat = data.reshape(-1, data.shape[-1])
    out = np.full(flat.shape[0], np.nan)
    for i, row in enumerate(flat):
        ok = np.isfinite(row)
        if len(axis) == 1:
            out[i] = row[0] if abs(x - axis[0]) < 1e-9 else np.nan
        elif ok.sum() >= 2 and axis[ok][0] - 1e-12 <= x <= axis[ok][-1] + 1e-12:
            out[i] = float(PchipInterpolator(axis[ok], row[ok])(x))
    return out.reshape(data.shape[:-1]) if data.ndim > 1 else out[0]


def _ladder(strengths, a_star):
    """Hertz contact radii at failure and approaches z/a covering them (mutual approach of the
    pair; for a/α = 1 the plane problem's, half of it)."""
    ac = np.pi * np.asarray(strengths) * a_star / 2      # a_c = π σ_f a*/(2E*), σ_f = s E*
    return ac, np.geomspace((0.6 * ac.min()) ** 2 / a_star, (2.0 * ac.max()) ** 2 / a_star, 40)


def _curve(args):
    """One load curve of the table (module-level, so that worker processes can run it). An
    optional seventh item, (directory, enabled), is the caller's run cache
    (:func:`~powderbreak.cache.run_cache`), for workers that do not inherit it (spawn and
    forkserver start their processes afresh)."""
    t, q, strengths, poisson, order, fields, *cache = args
    if cache:
        from ..cache import using_cache
        with using_cache(*cache[0]):
            return _curve((t, q, strengths, poisson, order, fields))
    a_star = 1.0 / (1.0 + q)
    ac, z = _ladder(strengths, a_star)
    radii = tuple(np.geomspace(0.6 * ac.min(), 2.0 * ac.max(), 6))
    wall = None if t >= 1.0 else t
    if abs(q - 1.0) < 1e-12:
        problem = sphere_on_plane(radii, wall, poisson, order, candidate_factor=CANDIDATE_FACTOR)
        z = z * a_star           # the plane problem's approach is half the mutual one
    else:
        problem = two_spheres(radii, 1.0 / q, 1.0, (poisson, poisson), (wall, wall), order,
                              candidate_factor=CANDIDATE_FACTOR)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        curve = _curve_within_zone(problem, z, fields)
    return curve


def build_table(poisson=0.3, walls=DEFAULT_WALLS, strengths=DEFAULT_STRENGTHS,
                criteria=CRITERIA, order=2, progress=lambda it, **kw: it,
                radius_ratios=(1.0,), workers="auto") -> CorrectionTable:
    """Compute C on the (walls × a/α × strengths) grid for every criterion; the load curves
    run on ``workers`` processes: "auto" takes two where the machine has two cores and this
    is not already a worker process (a sweep's), one otherwise (measured in
    reports/benchmarks/contact.md), on small pages (:mod:`powderbreak._memory`).

    Parameters
    ----------
    poisson : float, optional
        Poisson's ratio ν (–) of the particles.
    walls : tuple of float, optional
        Wall thicknesses t/a (–) of the table; 1.0 is the solid sphere.
    strengths : tuple of float, optional
        Strengths s = σ_f/E* (–) of the table's ``values``.
    criteria : tuple of str, optional
        Failure criteria: "pressure", "von_mises", "tension".
    order : int, optional
        Element order, 1 or 2.
    progress : callable, optional
        Wraps the iteration over the load curves (a progress bar).
    radius_ratios : tuple of float, optional
        Radius ratios a/α (–).
    workers : int or str, optional
        Worker processes, or "auto".

    Returns
    -------
    CorrectionTable
        The table with its load curves.
    """
    from .._memory import small_pages
    with small_pages():
        return _build_table(poisson, walls, strengths, criteria, order, progress,
                            radius_ratios, workers)


def _build_table(poisson, walls, strengths, criteria, order, progress, radius_ratios, workers):
    from .._threads import auto_workers, process_pool
    if workers == "auto":
        workers = auto_workers(len(walls) * len(radius_ratios))
    fields = any(c != "pressure" for c in criteria)
    values = {c: np.full((len(walls), len(radius_ratios), len(strengths)), np.nan) for c in criteria}
    cases = [(i, t, j, q) for i, t in enumerate(walls) for j, q in enumerate(radius_ratios)]
    from ..cache import run_cache
    here = run_cache()
    jobs = [(t, q, tuple(strengths), poisson, order, fields, (here.directory, here.enabled))
            for _, t, _, q in cases]
    if workers > 1:
        with process_pool(workers) as pool:
            curves_list = list(progress(pool.map(_curve, jobs), total=len(jobs),
                                        desc="correction table", unit="curve"))
    else:
        curves_list = [_curve(job) for job in progress(jobs, desc="correction table", unit="curve")]
    curves = {}
    for (i, t, j, q), curve in zip(cases, curves_list):
        curves[(float(t), float(q))] = dataclasses.asdict(curve)
        for crit in criteria:
            values[crit][i, j] = [correction_from_curve(curves[(float(t), float(q))], crit, s, q,
                                                        poisson) for s in strengths]
    return CorrectionTable(float(poisson), tuple(float(w) for w in walls),
                           tuple(float(q) for q in radius_ratios),
                           tuple(float(s) for s in strengths), values, curves)


def correction_from_curve(curve, criterion, strength, radius_ratio, poisson) -> float:
    """C = E_c/E_r(5.8) at s = σ_f/E* from one load curve (a dict of its arrays, as stored in
    the table) of particle 1 against a particle of radius ratio a/α; nan where the criterion
    is not reached on the curve or is exceeded at its first step (below the resolved range).

    Parameters
    ----------
    curve : dict
        The arrays of a :class:`~powderbreak.fem.energy.LoadCurve` (nondimensional).
    criterion : str
        "pressure", "von_mises" or "tension".
    strength : float
        s = σ_f/E* (–) of the pair.
    radius_ratio : float
        a/α (–).
    poisson : float
        Poisson's ratio ν (–).

    Returns
    -------
    float
        Correction C (–); nan where not defined.
    """
    a_star = 1.0 / (1.0 + radius_ratio)
    e_star = float(hz.effective_modulus(1.0, poisson))   # the pair's E* over E (one material)
    sigma = strength * e_star
    m = LoadCurve(**curve).measure(criterion)
    try:
        z_f = crossing(curve["approach"], m, sigma)
    except ParameterError:
        return float("nan")
    if not np.isfinite(z_f):
        return float("nan")
    # equal particles: the plane problem's energy is one sphere's, the pair's is twice it
    scale = 2.0 if abs(radius_ratio - 1.0) < 1e-12 else 1.0
    e_r = float(hz.critical_energy_from_effective(a_star, e_star, sigma))
    return scale * energy_to(curve["approach"], curve["force"], z_f) / e_r


def _curve_within_zone(problem, z, fields):
    """The load curve up to the largest approach whose contact stays in the candidate zone."""
    for n in range(len(z), 1, -1):
        try:
            return load_curve(problem, z[:n], fields=fields)
        except ParameterError:
            continue
    raise ParameterError("the contact leaves the candidate zone at the first load steps")


def table_key(poisson, walls, strengths, criteria, order, radius_ratios=(1.0,)) -> str:
    """The disk-cache key of a correction table: a hash of its inputs and the package code.

    Parameters
    ----------
    poisson : float
        Poisson's ratio ν (–) of the particles.
    walls : tuple of float
        Wall thicknesses t/a (–) of the table; 1.0 is the solid sphere.
    strengths : tuple of float
        Strengths s = σ_f/E* (–) of the table's ``values``.
    criteria : tuple of str
        Failure criteria: "pressure", "von_mises", "tension".
    order : int
        Element order, 1 or 2.
    radius_ratios : tuple of float, optional
        Radius ratios a/α (–).

    Returns
    -------
    str
        24 hexadecimal digits.
    """
    from ..cache import code_fingerprint
    blob = json.dumps({"nu": float(poisson).hex(), "walls": [float(w).hex() for w in walls],
                       "s": [float(s).hex() for s in strengths], "criteria": list(criteria),
                       "ratios": [float(q).hex() for q in radius_ratios],
                       "order": order, "code": code_fingerprint()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def correction_table(poisson=0.3, walls=DEFAULT_WALLS, strengths=DEFAULT_STRENGTHS,
                     criteria=CRITERIA, order=2, cache_dir=None, progress=lambda it, **kw: it,
                     use_cache=True, radius_ratios=(1.0,), workers="auto") -> CorrectionTable:
    """The table from the disk cache, or built and stored there (on ``workers`` processes,
    see :func:`build_table`).

    Parameters
    ----------
    poisson : float, optional
        Poisson's ratio ν (–) of the particles.
    walls : tuple of float, optional
        Wall thicknesses t/a (–) of the table; 1.0 is the solid sphere.
    strengths : tuple of float, optional
        Strengths s = σ_f/E* (–) of the table's ``values``.
    criteria : tuple of str, optional
        Failure criteria: "pressure", "von_mises", "tension".
    order : int, optional
        Element order, 1 or 2.
    cache_dir : str or Path, optional
        Cache folder; default ``$POWDERBREAK_CACHE``.
    progress : callable, optional
        Wraps the iteration over the load curves (a progress bar).
    use_cache : bool, optional
        Read and write the disk cache.
    radius_ratios : tuple of float, optional
        Radius ratios a/α (–).
    workers : int or str, optional
        Worker processes for a table that is not in the cache, or "auto".

    Returns
    -------
    CorrectionTable
        The table.
    """
    from ..cache import ResultCache
    cache = ResultCache(cache_dir, enabled=use_cache)
    key = table_key(poisson, walls, strengths, criteria, order, radius_ratios)
    table = cache.load("correction-table", key)
    if table is None:
        table = build_table(poisson, walls, strengths, criteria, order, progress, radius_ratios,
                            workers)
        cache.store("correction-table", key, table)
    return table


_TABLES: dict = {}


def correction(wall_thickness, strength, criterion="pressure", poisson=0.3,
               radius_ratio=1.0) -> float:
    """The default provider of :func:`powderbreak.hertz.critical_energy` (method "fem", no
    ``correction`` given): C from the default table for ``poisson`` (equal pairs, built once
    and kept in the disk cache, so every call sees the same deterministic table). A scene
    passes its own table explicitly instead.

    Parameters
    ----------
    wall_thickness : float
        t/a (–); 1 for a solid sphere.
    strength : float
        s = σ_f/E* (–) of the pair.
    criterion : str, optional
        "pressure", "von_mises" or "tension".
    poisson : float, optional
        Poisson's ratio ν (–).
    radius_ratio : float, optional
        a/α (–); the default table holds 1 only.

    Returns
    -------
    float
        Correction C = E_c/E_r(5.8) (–).
    """
    key = round(float(poisson), 12)
    if key not in _TABLES:
        _TABLES[key] = correction_table(poisson)
    return _TABLES[key].correction(wall_thickness, strength, criterion, radius_ratio)


hz.CORRECTION_PROVIDERS.register("fem", correction)
