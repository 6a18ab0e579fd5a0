r"""The corrected critical energy of (hollow) particles: a cached, interpolated table.

Linear elasticity scales, so the correction C = E_c / E_r(5.8) of a collision between two
equal particles depends only on ν, t/a, s = σ_f/E* (E* of the pair) and the failure
criterion. Two equal particles press each other as each presses a rigid frictionless plane
(the contact plane stays flat by symmetry), so one sphere-on-plane load curve per wall gives C
at every s: with E' = E/(1 − ν²), E* = E'/2, the threshold is σ_f = s E'/2, the pair's energy
is twice the sphere's, and E_r = (π⁵/60)(a/2)³σ_f⁵/E*⁴.

The table is computed on demand, stored on disk keyed by its inputs and the package code, and
interpolated by monotone cubics (PCHIP) in log C over log s, then over log(t/a), a solid
sphere standing at t/a = 1. Outside the table: a clear error, never an extrapolation.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from .._validate import check_choice, check_real
from ..errors import ParameterError, ValidityWarning
from .contact import sphere_on_plane
from .energy import CRITERIA, crossing, energy_to, load_curve

DEFAULT_WALLS = (0.02, 0.05, 0.1, 0.2, 0.4, 1.0)       # t/a; 1.0 is the solid sphere
DEFAULT_STRENGTHS = tuple(np.geomspace(1e-4, 1e-2, 9))  # s = σ_f/E* of the pair


@dataclass(frozen=True)
class CorrectionTable:
    """C[criterion][i_wall, i_strength] (nan where the criterion was not reached)."""

    poisson: float
    walls: tuple
    strengths: tuple
    values: dict
    curves: dict = field(default_factory=dict, compare=False)   # wall -> LoadCurve arrays

    def correction(self, wall_thickness, strength, criterion="pressure") -> float:
        """C at t/a = ``wall_thickness`` (1 for solid), s = σ_f/E*, interpolated."""
        check_choice("criterion", criterion, tuple(self.values))
        t = check_real("wall_thickness (t/a)", wall_thickness, lower=0.0, upper=1.0,
                       upper_open=False)
        s = check_real("strength ratio σ_f/E*", strength, lower=0.0)
        if not self.walls[0] <= t <= self.walls[-1]:
            raise ParameterError(f"t/a = {t:g} is outside the correction table "
                                 f"[{self.walls[0]:g}, {self.walls[-1]:g}]")
        if not self.strengths[0] * (1 - 1e-9) <= s <= self.strengths[-1] * (1 + 1e-9):
            raise ParameterError(f"σ_f/E* = {s:g} is outside the correction table "
                                 f"[{self.strengths[0]:.3g}, {self.strengths[-1]:.3g}]")
        table = np.asarray(self.values[criterion])
        logs = np.log(self.strengths)
        along_s = []
        for row in table:
            ok = np.isfinite(row)
            if ok.sum() < 2 or not (logs[ok][0] <= np.log(s) <= logs[ok][-1]):
                along_s.append(np.nan)
            else:
                along_s.append(float(PchipInterpolator(logs[ok], np.log(row[ok]))(np.log(s))))
        along_s = np.array(along_s)
        ok = np.isfinite(along_s)
        logt = np.log(self.walls)
        if ok.sum() < 2 or not (logt[ok][0] <= np.log(t) <= logt[ok][-1]):
            raise ParameterError(f"criterion {criterion!r} is not reached in the table at "
                                 f"t/a = {t:g}, σ_f/E* = {s:g}")
        return float(np.exp(PchipInterpolator(logt[ok], along_s[ok])(np.log(t))))


def _ladder(strengths, poisson):
    """Approaches z/a covering Hertz's failure approaches of the strengths (plane problem)."""
    e_prime = 1.0 / (1 - poisson**2)
    # pair: σ_f = s E'/2 is the plane problem's p0 at failure: a_c = π σ_f/(2E'), z = a_c²
    ac = np.pi * np.asarray(strengths) / 4
    return ac, np.geomspace((0.6 * ac.min()) ** 2, (2.0 * ac.max()) ** 2, 40), e_prime


def build_table(poisson=0.3, walls=DEFAULT_WALLS, strengths=DEFAULT_STRENGTHS,
                criteria=CRITERIA, order=2, progress=lambda it, **kw: it) -> CorrectionTable:
    """Compute C for equal pairs on the (walls × strengths) grid, every criterion."""
    ac, z, e_prime = _ladder(strengths, poisson)
    fields = any(c != "pressure" for c in criteria)
    values = {c: np.full((len(walls), len(strengths)), np.nan) for c in criteria}
    curves = {}
    sigma = np.asarray(strengths) * e_prime / 2
    e_r = np.pi**5 / 60 * 0.5**3 * sigma**5 / (e_prime / 2) ** 4
    for i, t in enumerate(progress(walls, desc="correction table", unit="wall")):
        problem = sphere_on_plane(tuple(np.geomspace(0.6 * ac.min(), 2.0 * ac.max(), 6)),
                                  None if t >= 1.0 else t, poisson, order, candidate_factor=2.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            curve = _curve_within_zone(problem, z, fields)
        curves[t] = {k: np.asarray(getattr(curve, k)) for k in ("approach", "force",
                                                               "contact_radius", "peak_pressure",
                                                               "von_mises", "tension")}
        for c in criteria:
            for j, threshold in enumerate(sigma):
                try:
                    z_f = crossing(curve.approach, curve.measure(c), threshold)
                except ParameterError:
                    continue          # exceeded at the first step: below the resolved range
                if np.isfinite(z_f):
                    values[c][i, j] = 2.0 * energy_to(curve.approach, curve.force, z_f) / e_r[j]
    return CorrectionTable(float(poisson), tuple(float(w) for w in walls),
                           tuple(float(s) for s in strengths), values, curves)


def _curve_within_zone(problem, z, fields):
    """The load curve up to the largest approach whose contact stays in the candidate zone."""
    for n in range(len(z), 1, -1):
        try:
            return load_curve(problem, z[:n], fields=fields)
        except ParameterError:
            continue
    raise ParameterError("the contact leaves the candidate zone at the first load steps")


def table_key(poisson, walls, strengths, criteria, order) -> str:
    from ..pipeline.cache import code_fingerprint
    blob = json.dumps({"nu": float(poisson).hex(), "walls": [float(w).hex() for w in walls],
                       "s": [float(s).hex() for s in strengths], "criteria": list(criteria),
                       "order": order, "code": code_fingerprint()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def correction_table(poisson=0.3, walls=DEFAULT_WALLS, strengths=DEFAULT_STRENGTHS,
                     criteria=CRITERIA, order=2, cache_dir=None, progress=lambda it, **kw: it,
                     use_cache=True) -> CorrectionTable:
    """The table from the disk cache, or built and stored there."""
    from ..pipeline.cache import ResultCache
    cache = ResultCache(cache_dir, enabled=use_cache)
    key = table_key(poisson, walls, strengths, criteria, order)
    table = cache.load("correction-table", key)
    if table is None:
        table = build_table(poisson, walls, strengths, criteria, order, progress)
        cache.store("correction-table", key, table)
    return table


_TABLES: dict = {}


def correction(wall_thickness, strength, criterion="pressure", poisson=0.3,
               radius_ratio=1.0) -> float:
    """The provider used by :func:`powderbreak.hertz.critical_energy` (method "fem"): C for
    an equal pair of particles with wall t/a (1 for solid) at s = σ_f/E*."""
    if abs(radius_ratio - 1.0) > 1e-9:
        raise ParameterError(f"a/α = {radius_ratio:g} is outside the correction table, which "
                             "holds equal pairs (a/α = 1) only")
    key = round(float(poisson), 12)
    if key not in _TABLES:
        _TABLES[key] = correction_table(poisson)
    return _TABLES[key].correction(wall_thickness, strength, criterion)
