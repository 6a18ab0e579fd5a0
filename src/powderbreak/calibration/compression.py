r"""Agglomerate stiffness and strength from single-particle compression tests (docs/model.md §9).

Each particle of radius a is squeezed between rigid platens; the finite-strain curve of a
sphere between platens (:mod:`powderbreak.fem.compression`, neo-Hookean, to δ/a = 0.3) gives
F = E a² Φ(δ/a; t/a, ν). Points beyond δ/a = 0.3 are dropped and points below the table's
first δ/a fitted on its small-strain power law, each with a line naming the file, the
particle and the lines.

* Modulus, wall thickness known: F is linear in E, Ê = Σ F Φ / Σ Φ² over the loading points
  of the particle (Φ = a² Φ(δ/a)), its standard error s/(Σ Φ²)^{1/2} from the residual s.
* Modulus known: t/a from the size of the force (least squares in log F over log t/a).
* Both unknown: (E, t/a) from the shape of the curve — a thin shell is nearly linear, a solid
  sphere goes as δ^{3/2} (Reissner against Hertz) — by ``scipy.optimize.least_squares`` in
  (log E, log t/a) with bounds, the covariance s² (JᵀJ)⁻¹ from the Jacobian. Where the curve
  spans one regime only the two are correlated: the fit says so. A thick wall is nearly a
  solid sphere, so a solid particle's fitted t/a wanders over 0.6–1 with the noise: where
  the solid sphere fits a particle as well as its best hollow fit (an F-test of the extra
  parameter at 95 %), the particle is solid-compatible, and when half of them are, all are
  taken as solid (with a warning; the fragment says so).
* Failure: at each particle's failure displacement δ_f the FE measures over E (peak contact
  pressure, von Mises, principal tension: from the Cauchy stress of the finite-strain
  contact) times Ê give its failure stress under every criterion; a failure beyond the
  table's δ/a is read at its end, a lower bound.

Over the particles: the mean of each parameter, its standard error (spread/√n, combined
with the per-particle errors) and the spread (standard deviation). Input: a CSV of curves
(``particle, diameter_um, displacement_um, force_mN``; or ``diameter_m, displacement_m,
force_N``), the failure point of each particle taken at its peak force; or of failure points
only (``diameter_um, failure_displacement_um, failure_force_mN``), one point per particle;
lines starting with ``#`` are comments.
"""

from __future__ import annotations

import csv
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from .._validate import check_positive, check_real
from ..errors import ParameterError, PowderbreakError, ValidityWarning
from ..fem.energy import CRITERIA
from ..units import DIMENSIONLESS

#: header name → (quantity, factor to SI)
COLUMNS = {"particle": ("particle", None), "diameter_um": ("diameter", 1e-6),
           "diameter_m": ("diameter", 1.0), "displacement_um": ("displacement", 1e-6),
           "displacement_m": ("displacement", 1.0), "force_mn": ("force", 1e-3),
           "force_n": ("force", 1.0), "failure_displacement_um": ("failure_displacement", 1e-6),
           "failure_displacement_m": ("failure_displacement", 1.0),
           "failure_force_mn": ("failure_force", 1e-3), "failure_force_n": ("failure_force", 1.0)}


#: Pa: stiffer than any agglomerate (spray-dried ones 1–100 MPa); a fit above it is warned of
#: as a unit slip of the force or the displacement
STIFFEST_AGGLOMERATE = 1e9


@dataclass(frozen=True)
class ParticleTest:
    """One particle: radius (m); loading points δ (m), F (N) up to failure; failure δ_f, F_f;
    where they were read (the file and each point's line, for messages about them).

    Attributes
    ----------
    name : str
        The particle's name (its ``particle`` column, or the line of a failure point).
    radius : float
        Radius a (m).
    displacement : ndarray
        Platen displacements δ (m) of the loading points, ascending.
    force : ndarray
        Forces F (N) there.
    failure_displacement : float
        δ_f (m) at the peak force.
    failure_force : float
        F_f (N).
    source : str
        The file the points came from ("" for synthetic ones made in memory).
    lines : tuple
        The file line of each loading point (empty when not read from a file).
    after_peak : int
        Points the file has after the peak force (0: the curve ends at its peak, read as
        the failure point; a curve stopped before its particle failed would end there too).
    """

    name: str
    radius: float
    displacement: np.ndarray
    force: np.ndarray
    failure_displacement: float
    failure_force: float
    source: str = ""
    lines: tuple = ()
    after_peak: int = 0

    def where(self, mask=None) -> str:
        """'file, particle p, lines 12–30' of the points ``mask`` selects (all by default)."""
        head = f"{self.source}, particle {self.name!r}" if self.source else \
            f"particle {self.name!r}"
        if not self.lines:
            return head
        lines = np.asarray(self.lines)[slice(None) if mask is None else np.asarray(mask)]
        if len(lines) == 0:
            return head
        span = f"line {lines[0]}" if len(lines) == 1 else f"lines {lines.min()}–{lines.max()}"
        return f"{head}, {span}"


def builtin_compression_names():
    """Names of the example compression data shipped with the package (synthetic)."""
    from importlib import resources
    folder = resources.files("powderbreak.calibration") / "examples" / "compression"
    return tuple(sorted(p.name[:-4] for p in folder.iterdir() if p.name.endswith(".csv"))) \
        if folder.is_dir() else ()


def resolve(path) -> Path:
    """A compression file by path, or a built-in example by name."""
    path = Path(path)
    if not path.is_file() and str(path) in builtin_compression_names():
        from importlib import resources
        path = Path(str(resources.files("powderbreak.calibration") / "examples" / "compression"
                        / f"{path}.csv"))
    return path


def comments(path) -> list[str]:
    """The ``#`` comment lines of a compression file (without the ``#``)."""
    try:
        text = resolve(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError):
        return []
    return [line.lstrip()[1:].strip() for line in text.splitlines() if line.lstrip().startswith("#")]


def read_compression(path) -> list[ParticleTest]:
    """Particles from a CSV of curves or of failure points (module docstring); every problem
    is a :class:`ParameterError` naming the file and line."""
    path = resolve(path)
    if not path.is_file():
        raise ParameterError(f"compression file {str(path)!r} does not exist (built-in "
                             f"examples: {', '.join(builtin_compression_names())})")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ParameterError(f"{path}: not a UTF-8 text file") from None
    lines = [line for line in text.splitlines() if not line.lstrip().startswith("#")]
    head = next((line for line in lines if line.strip()), "")
    # comma-separated as written; a header with no comma but a semicolon or a tab (a European
    # spreadsheet's export) gives that separator
    delimiter = next((d for d in ",;\t" if d in head), ",")
    rows = [r for r in csv.reader(lines, delimiter=delimiter) if any(c.strip() for c in r)]
    if not rows:
        raise ParameterError(f"{path}: empty file")
    header = [h.strip().lower() for h in rows[0]]
    unknown = [h for h in header if h not in COLUMNS]
    if unknown:
        raise ParameterError(f"{path}, line 1: unknown columns {unknown}; allowed "
                             f"{', '.join(sorted(COLUMNS))}")
    kind = {COLUMNS[h][0] for h in header}
    curves = {"diameter", "displacement", "force"} <= kind
    points = {"diameter", "failure_displacement", "failure_force"} <= kind
    if not (curves or points):
        wanted = ({"diameter", "failure_displacement", "failure_force"}
                  if kind & {"failure_displacement", "failure_force"}
                  else {"diameter", "displacement", "force"})
        raise ParameterError(f"{path}, line 1: no {', '.join(sorted(wanted - kind))} column; "
                             "expected diameter, displacement and force columns (curves) or "
                             "diameter, failure_displacement and failure_force (failure "
                             "points), with units in their names")
    data = {}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ParameterError(f"{path}, line {line}: expected {len(header)} fields, got {row}")
        rec = {}
        for h, cell in zip(header, row):
            q, factor = COLUMNS[h]
            if factor is None:
                rec[q] = cell.strip()
                continue
            try:
                value = float(cell) * factor
            except ValueError:
                raise ParameterError(f"{path}, line {line}: {h} = {cell!r} is not a number") from None
            if not np.isfinite(value) or value < 0 or (q == "diameter" and value == 0):
                raise ParameterError(f"{path}, line {line}: {h} = {cell!r} must be "
                                     f"{'> 0' if q == 'diameter' else '≥ 0'}")
            rec[q] = value
        key = rec.get("particle", str(line) if points else "1")
        data.setdefault(key, []).append((line, rec))
    tests = []
    for name, recs in data.items():
        d = {r["diameter"] for _, r in recs}
        if len(d) > 1:
            raise ParameterError(f"{path}, line {recs[0][0]}: particle {name!r} has several "
                                 "diameters")
        a = d.pop() / 2
        if points:
            for line, r in recs:
                tests.append(ParticleTest(name if len(recs) == 1 else f"{name}:{line}", a,
                                          np.array([r["failure_displacement"]]),
                                          np.array([r["failure_force"]]),
                                          r["failure_displacement"], r["failure_force"],
                                          str(path), (line,)))
            continue
        delta = np.array([r["displacement"] for _, r in recs])
        force = np.array([r["force"] for _, r in recs])
        numbers = np.array([line for line, _ in recs])
        back = np.nonzero(np.diff(delta) <= 0)[0]
        if back.size:
            # in the order the instrument wrote them: a displacement that does not grow is
            # an unloading branch or points out of order, which sorting would mix in
            i = int(back[0]) + 1
            raise ParameterError(
                f"{path}, line {numbers[i]}: particle {name!r}'s displacement "
                f"{recs[i][1]['displacement'] * 1e6:g} µm does not exceed the one before it "
                f"({recs[i - 1][1]['displacement'] * 1e6:g} µm, line {numbers[i - 1]}): a "
                "particle's loading points must come in increasing displacement (leave out "
                "an unloading branch)")
        peak = int(np.argmax(force))
        load = slice(0, peak + 1)
        keep = delta[load] > 0
        if keep.sum() < 2:
            raise ParameterError(f"{path}: particle {name!r} needs at least two loading points "
                                 "with δ > 0 before its peak force")
        tests.append(ParticleTest(name, a, delta[load][keep], force[load][keep],
                                  float(delta[peak]), float(force[peak]), str(path),
                                  tuple(int(x) for x in numbers[load][keep]),
                                  len(delta) - 1 - peak))
    return tests


@dataclass(frozen=True)
class Estimate:
    """A parameter over the particles: mean, the standard error of the mean, spread
    (standard deviation over particles), number of particles, unit, and ``reading``: the
    part of the error a failure read at the curves' last points leaves whatever the number
    of particles (0 but for failure stresses; :func:`_reading_error`)."""

    mean: float
    standard_error: float
    spread: float
    count: int
    unit: str
    reading: float = 0.0

    @property
    def error(self) -> float:
        """The mean's error: the standard error and the failure reading's in quadrature."""
        return float(np.hypot(self.standard_error, self.reading))

    def describe(self, fmt=".4g") -> str:
        unit = "" if self.unit == DIMENSIONLESS else f" {self.unit}"
        kind = ("standard error" if not self.reading else
                f"standard error {self.standard_error:{fmt}} and the failure reading's "
                f"{self.reading:{fmt}}")
        return (f"{self.mean:{fmt}} ± {self.error:{fmt}}{unit} ({kind}; spread "
                f"{self.spread:{fmt}} over {self.count} particles)")


def _estimate(values, errors, unit, reading=0.0) -> Estimate:
    v = np.asarray(values, float)
    e = np.asarray(errors, float)
    n = len(v)
    spread = float(np.std(v, ddof=1)) if n > 1 else 0.0
    # the scatter over the particles holds their fit errors already; the particles' own
    # errors are the floor where a few particles agree by chance
    se = float(max(spread, np.sqrt(np.mean(e**2))) / np.sqrt(n))
    return Estimate(float(np.mean(v)), se, spread, n, unit, float(reading))


def _reading_error(steps) -> float:
    """The failure reading's error (Pa) of a mean failure stress: a particle that fails
    between two recorded points is read at one of them, the last before the drop (it held
    there: the stress is above the reading) or the first past it (below), which a record
    does not tell. So its failure stress lies within one step of the measure of the reading,
    on either side: a uniform law over ± the step between the last point and the one before,
    σ = step/√3. Curves recorded on one ladder share the step, so it does not average out
    over the particles: the median step's σ. Dense instrument records make it small (a
    ladder over two decades of δ/a: a step of about 6 % of the peak pressure at 30 points,
    5 % at 40)."""
    steps = [s for s in steps if s is not None]
    return float(np.median(steps) / np.sqrt(3.0)) if steps else 0.0


@dataclass(frozen=True)
class ParticleFit:
    """Per particle: modulus (Pa) and t/a with their standard errors, failure stresses (Pa)
    per criterion, δ_f/a, the rms log residual of the curve, the fitted force (N), the
    points fitted (δ (m), F (N); those the table holds), the failure stresses' standard
    errors (Pa; from E's, t/a's and their correlation, :func:`_strength_errors`) and their
    steps (Pa) between the failure point and the point before (None for a failure point
    alone)."""

    name: str
    radius: float
    modulus: float
    modulus_error: float
    wall: float
    wall_error: float
    correlation: float
    strengths: dict
    failure_ratio: float
    residual: float
    fitted_force: np.ndarray
    displacement: np.ndarray = None
    force: np.ndarray = None
    strength_errors: dict = None       # criterion -> standard error (Pa), E's and t/a's
    failure_steps: dict = None         # criterion -> the stress's step to the point before


def _strength_errors(table, strengths, modulus, modulus_error, wall, wall_error, correlation,
                     failure_ratio) -> dict:
    """Each criterion's failure-stress standard error (Pa) of one particle, whose failure
    stresses (Pa, criterion → σ_f) are ``strengths``: σ_f = E m(t/a, δ_f/a), m the table's
    failure measure over E, to first order in the errors of E and t/a
    with their correlation ρ: var = (m σ_E)² + (E m' σ_t)² + 2ρ (m σ_E)(E m' σ_t), m' the
    secant of m over t/a ± σ_t (one-sided at the table's walls). The slope is taken at the
    δ_f/a read, held within both walls' curves."""
    if not all(np.isfinite(v) for v in (modulus_error, wall_error, correlation)):
        return dict.fromkeys(CRITERIA, np.inf)       # a singular fit: unknown, not zero
    lo, hi = float(table.walls[0]), float(table.walls[-1])
    below, above = max(wall - wall_error, lo), min(wall + wall_error, hi)
    errors = {}
    for c in CRITERIA:
        m = strengths[c] / modulus
        slope = 0.0
        if wall_error > 0 and above > below:
            x = min(failure_ratio, table.max_displacement(below), table.max_displacement(above))
            slope = (float(table.measure(c, above, x)[0])
                     - float(table.measure(c, below, x)[0])) / (above - below)
        e_part, t_part = m * modulus_error, modulus * slope * wall_error
        errors[c] = float(np.sqrt(max(e_part**2 + t_part**2
                                      + 2.0 * correlation * e_part * t_part, 0.0)))
    return errors


@dataclass(frozen=True)
class CompressionFit:
    """The agglomerate parameters from a set of particles, with what was assumed."""

    modulus: Estimate
    wall: Estimate | None
    strengths: dict                    # criterion -> Estimate (Pa)
    particles: tuple
    poisson: float
    mode: str
    warnings: tuple = field(default=())

    def fragment(self, criterion="pressure") -> str:
        """A parameter-set fragment (scene TOML) with the fitted values and their uncertainty."""
        lines = ["# from single-particle compression (powderbreak compression): "
                 f"{len(self.particles)} particles, ν = {self.poisson:g}, {self.mode}",
                 "[parameters]",
                 f"material.agglomerate_modulus = {self.modulus.mean:.6g}   # "
                 + self.modulus.describe(),
                 f"material.fracture_strength = {self.strengths[criterion].mean:.6g}   # "
                 f"criterion {criterion}: " + self.strengths[criterion].describe()]
        if self.wall is not None and self.wall.mean < 1.0:
            lines += ['structure.kind = "hollow"',
                      f"structure.wall_thickness_ratio = {self.wall.mean:.4g}   # "
                      + self.wall.describe(".3g")]
        elif self.wall is not None:
            lines.append('structure.kind = "solid"   # ' + (
                "t/a indistinguishable from a solid sphere" if "solid" in self.mode
                else "t/a = 1 given"))
        for crit, est in self.strengths.items():
            if crit != criterion:
                lines.append(f"# fracture strength under {crit}: {est.describe()}")
        return "\n".join(lines) + "\n"


def _design(table, wall, tests):
    return [table.force_ratio(wall, t.displacement / t.radius) * t.radius**2 for t in tests]


def _fit_particle(test, table, wall=None, modulus=None):
    """(E, σ_E, t, σ_t, correlation, rms log residual, fitted F, log residuals) for one
    particle."""
    x = test.displacement / test.radius
    F = test.force
    a2 = test.radius**2
    lo_w = table.walls[0]
    if wall is not None and modulus is None:
        phi = table.force_ratio(wall, x) * a2
        E = float(F @ phi / (phi @ phi))
        r = np.log(F / (E * phi))
        s = float(np.sqrt(np.sum(r**2) / max(len(F) - 1, 1))) if len(F) > 1 else 0.0
        return (E, E * s / np.sqrt(len(F)), wall, 0.0, 0.0, float(np.sqrt(np.mean(r**2))),
                E * phi, r)

    def resid(p):
        E = np.exp(p[0]) if modulus is None else modulus
        t = np.exp(p[-1])
        return np.log(F) - np.log(E * table.force_ratio(t, x) * a2)

    if modulus is None:
        start = [float(np.log(F[-1] / (table.force_ratio(0.4, x[-1])[0] * a2))), np.log(0.4)]
        bounds = ([-np.inf, np.log(lo_w)], [np.inf, 0.0])
    else:
        start, bounds = [np.log(0.4)], ([np.log(lo_w)], [0.0])
    sol = least_squares(resid, start, bounds=bounds, x_scale=1.0, xtol=1e-12, ftol=1e-12)
    dof = max(len(F) - len(start), 1)
    s2 = float(np.sum(sol.fun**2) / dof)
    J = sol.jac
    try:
        cov = np.linalg.inv(J.T @ J) * s2
    except np.linalg.LinAlgError:
        cov = np.full((len(start), len(start)), np.inf)
    t = float(np.exp(sol.x[-1]))
    if modulus is None:
        E = float(np.exp(sol.x[0]))
        sE, st = E * np.sqrt(max(cov[0, 0], 0)), t * np.sqrt(max(cov[1, 1], 0))
        corr = float(cov[0, 1] / np.sqrt(cov[0, 0] * cov[1, 1])) if np.all(np.diag(cov) > 0) else 1.0
    else:
        E, sE, corr = modulus, 0.0, 0.0
        st = t * np.sqrt(max(cov[0, 0], 0))
    fitted = E * table.force_ratio(t, x) * a2
    return E, sE, t, st, corr, float(np.sqrt(np.mean(sol.fun**2))), fitted, sol.fun


#: Confidence of the F-test that keeps a particle solid: the best hollow fit must beat the
#: solid sphere's by more than chance at this level to call the particle hollow
SOLID_CONFIDENCE = 0.95


def _within_table(test, table, wall=None):
    """(the particle with the points the table holds, notes): points beyond the table's
    largest δ/a (at t/a = ``wall`` when it is given, else over every wall the fit may try)
    are dropped, those below its first are fitted on its small-strain power law (the Hertz
    regime), each with a line naming the file, the particle and the lines."""
    import dataclasses
    x = test.displacement / test.radius
    top = (min(table.max_displacement(w) for w in table.walls) if wall is None
           else table.max_displacement(wall))
    over = x > top * (1 + ROUNDING)
    under = x < table.displacements[0]
    notes = []
    if under.any():
        notes.append(f"{test.where(under)}: δ/a = {_span(x[under], '.2g')} below the "
                     f"compression table's first {table.displacements[0]:.2g}: fitted on its "
                     "small-strain power law (Hertz's regime)")
    if not over.any():
        return test, notes
    keep = ~over
    count = int(over.sum())
    notes.append(f"{test.where(over)}: δ/a = {_span(x[over], '.3g')} beyond the compression "
                 f"table's {top:.3g}: {count} point{'s' if count > 1 else ''} dropped")
    need = 1 if len(x) == 1 else 2
    if keep.sum() < need:
        raise ParameterError(f"{test.where()}: every point lies beyond the compression "
                             f"table's δ/a = {top:.3g} (30 % strain); nothing left to fit")
    lines = tuple(np.asarray(test.lines)[keep]) if test.lines else ()
    return dataclasses.replace(test, displacement=test.displacement[keep],
                               force=test.force[keep], lines=lines), notes


#: relative tolerance of a point at the table's end: a file's rounding (6 digits in µm)
ROUNDING = 1e-6


def _span(values, fmt) -> str:
    lo, hi = float(np.min(values)), float(np.max(values))
    return f"{lo:{fmt}}" if f"{lo:{fmt}}" == f"{hi:{fmt}}" else f"{lo:{fmt}}–{hi:{fmt}}"


def _solid_compatible(test, table, modulus, hollow_residual, free):
    """Whether the solid sphere fits the particle's curve as well as its best hollow fit:
    an F-test of the one extra parameter (t/a) at :data:`SOLID_CONFIDENCE`."""
    from scipy.stats import f as fisher
    x = test.displacement / test.radius
    log_phi = np.log(table.force_ratio(1.0, x) * test.radius**2)
    r = np.log(test.force) - log_phi
    r = r - (np.mean(r) if modulus is None else np.log(modulus))
    ssr_solid = float(np.sum(r**2))
    ssr_hollow = float(np.sum(np.asarray(hollow_residual) ** 2))
    dof = len(x) - free
    if dof < 1:
        return True
    if ssr_hollow <= 1e-300:
        return ssr_solid <= 1e-300
    statistic = (ssr_solid - ssr_hollow) / (ssr_hollow / dof)
    return bool(statistic <= fisher.ppf(SOLID_CONFIDENCE, 1, dof))


def identify(tests, poisson=0.3, wall=None, modulus=None, table=None, cache_dir=None,
             use_cache=True) -> CompressionFit:
    """Fit the particles (module docstring) on the finite-strain compression curves.

    wall : t/a (1 for solid) when known; modulus : E (Pa) when known; neither: both are fitted
    from the curve shapes (needs curves, not failure points only). Points beyond the table's
    δ/a = 0.3 are dropped and those below its first δ/a fitted on its power law, each with a
    note naming the file, particle and lines. Where t/a is fitted, a particle whose curve
    the solid sphere fits as well as any hollow one (F-test, :data:`SOLID_CONFIDENCE`) is
    solid-compatible, and when at least half of them are, the particles are taken as solid
    (t/a = 1, a warning; the fragment says ``kind = "solid"``). Warns
    :class:`~powderbreak.errors.ValidityWarning` for these notes, for a failure beyond the
    table (its strengths are lower bounds) and where E and t/a are strongly correlated
    (> 0.95).
    """
    from ..fem import compression as fc
    check_real("poisson", poisson, lower=-1.0, upper=0.5)
    if wall is not None:
        check_real("wall (t/a)", wall, lower=0.0, upper=1.0, upper_open=False)
    if modulus is not None:
        check_positive("modulus", modulus)
    if wall is not None and modulus is not None:
        raise ParameterError("give the wall thickness or the modulus (or neither), not both: "
                             "with both known nothing is left to fit from the curve")
    tests = list(tests)
    if not tests:
        raise ParameterError("no particles to fit")
    single = all(len(t.force) == 1 for t in tests)
    if single and wall is None:
        raise ParameterError("failure points alone (one point per particle) determine E only "
                             "for a known wall thickness: give wall = t/a (1 for solid)")
    table = fc.compression_table(poisson, cache_dir=cache_dir, use_cache=use_cache) \
        if table is None else table
    notes = []
    kept = []
    for t in tests:
        t, more = _within_table(t, table, wall)
        kept.append(t)
        notes += more
    tests = kept
    mode = ("E from the curves, t/a given" if wall is not None and modulus is None else
            "t/a from the curves, E given" if modulus is not None else
            "E and t/a from the curve shapes")
    fits = [_fit_particle(t, table, wall, modulus) for t in tests]
    if wall is None:
        free = 1 if modulus is not None else 2
        solid = [_solid_compatible(t, table, modulus, fit[-1], free)
                 for t, fit in zip(tests, fits)]
        if sum(solid) >= len(solid) / 2:
            notes.append(f"t/a is indistinguishable from a solid sphere for {sum(solid)} of "
                         f"{len(solid)} particles (F-test, {SOLID_CONFIDENCE:.0%}): the "
                         "particles are taken as solid (t/a = 1)")
            wall = 1.0
            mode += "; solid (t/a indistinguishable from 1)"
            fits = [_fit_particle(t, table, wall, modulus) for t in tests]
    particles = []
    lower_bounds = []
    for t, (E, sE, tw, st, corr, res, fitted, _) in zip(tests, fits):
        top = table.max_displacement(tw)
        xf = t.failure_displacement / t.radius
        if xf > top * (1 + ROUNDING):
            lower_bounds.append(top)
        x_read = min(xf, top)
        turned = table.inversion_displacement(tw)
        x = t.displacement / t.radius
        inverted = x > turned * (1 + ROUNDING)
        if inverted.any():
            notes.append(f"{t.where(inverted)}: δ/a = {_span(x[inverted], '.3g')} beyond "
                         f"{turned:.3g}, where a shell of the fitted t/a = {tw:.3g} has turned "
                         "inward (a ring contact): fitted on the axisymmetric inverted dimple, "
                         "which a real shell may leave by buckling out of symmetry")
        strengths = {c: float(E * table.measure(c, tw, x_read)[0]) for c in CRITERIA}
        before = x[x < xf * (1 - ROUNDING)]
        steps = ({c: abs(strengths[c] - float(E * table.measure(c, tw, min(before.max(),
                                                                          top))[0]))
                  for c in CRITERIA} if before.size else None)
        particles.append(ParticleFit(t.name, t.radius, E, sE, tw, st, corr, strengths, xf, res,
                                     fitted, t.displacement, t.force,
                                     _strength_errors(table, strengths, E, sE, tw, st, corr,
                                                      x_read),
                                     steps))
    if lower_bounds:
        notes.append(f"{len(lower_bounds)} particles fail beyond the compression table's "
                     f"δ/a = {_span(lower_bounds, '.3g')}: their failure stresses are read "
                     "there, lower bounds")
    stiff = [f.name for f in particles if f.modulus > STIFFEST_AGGLOMERATE]
    if stiff:
        notes.append(f"E above {STIFFEST_AGGLOMERATE:.0e} Pa for {len(stiff)} particles (up to "
                     f"{max(f.modulus for f in particles):.3g} Pa), stiffer than an agglomerate "
                     "(spray-dried ones are 1–100 MPa; their solid, lactose, 3 GPa): forces in N "
                     "where mN was meant, or displacements in mm where µm was, give 1000× E")
    strong = [f.name for f in particles if abs(f.correlation) > 0.95]
    if strong:
        notes.append(f"E and t/a are correlated above 0.95 for {len(strong)} particles: their "
                     "curves span one regime only; give the modulus or t/a, or load further")
    for n in notes:
        warnings.warn(n, ValidityWarning, stacklevel=2)
    modulus_est = _estimate([f.modulus for f in particles],
                            [f.modulus_error for f in particles], "Pa")
    if wall is not None:
        wall_est = Estimate(float(wall), 0.0, 0.0, len(particles),
                            "– (solid)" if wall >= 1.0 and "solid" in mode else "– (given)")
    else:
        wall_est = _estimate([f.wall for f in particles], [f.wall_error for f in particles],
                         DIMENSIONLESS)
    strengths = {c: _estimate([f.strengths[c] for f in particles],
                              [f.strength_errors[c] for f in particles], "Pa",
                              _reading_error([f.failure_steps[c] if f.failure_steps else None
                                              for f in particles]))
                 for c in CRITERIA}
    return CompressionFit(modulus_est, wall_est, strengths, tuple(particles), float(poisson),
                          mode, tuple(notes))


def implied_critical_energy(fit: CompressionFit, base_material, wall_material, radius,
                            criterion="pressure", cache_dir=None, use_cache=True):
    """The critical energies (J) the fit implies for two particles of ``radius`` (m) and for
    one against the wall: Hertz (5.8) and finite-element corrected through the provider of the
    core (:func:`powderbreak.hertz.critical_energy`, method "fem", with the scenes' correction
    table for the fit's ν, read at the fitted t/a (clipped to the table's thinnest wall) and
    strength, its finite-strain part where σ_f/E* exceeds the linear one). Returns a dict;
    the corrected entries are None with a reason (``fem_note``) where they cannot be computed,
    and the note says where C is a lower bound."""
    import dataclasses
    from .. import hertz as hz
    from ..fem.correction import (DEFAULT_STRENGTHS, DEFAULT_WALLS, FINITE_STRENGTHS,
                                  LINEAR_LIMIT, correction_table)
    table_range = (DEFAULT_STRENGTHS[0], FINITE_STRENGTHS[-1])
    from ..parameters import ParticleStructure
    mat = dataclasses.replace(base_material, agglomerate_modulus=fit.modulus.mean,
                              fracture_strength=fit.strengths[criterion].mean,
                              poisson_ratio=fit.poisson)
    t = 1.0 if fit.wall is None else min(fit.wall.mean, 1.0)
    t = max(t, DEFAULT_WALLS[0])
    structure = ParticleStructure() if t >= 1.0 else ParticleStructure("hollow", t)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        out = {"radius": float(radius),
               "hertz_pair": float(hz.critical_energy(radius, radius, mat)),
               "hertz_wall": float(hz.critical_energy(radius, np.inf, mat, wall_material)),
               "material": mat, "structure": structure}
    s_pair = mat.failure_stress / float(hz.effective_modulus_from_pair(mat))
    s_wall = 2 * mat.failure_stress / float(hz.effective_modulus_from_pair(mat, wall_material))
    strengths = sorted({s_pair, s_wall})
    out["fem_pair"] = out["fem_wall"] = None
    if not table_range[0] <= min(strengths) <= max(strengths) <= table_range[1]:
        out["fem_note"] = (f"σ_f/E* = {min(strengths):.3g}–{max(strengths):.3g} lies outside the "
                           f"correction table [{table_range[0]:g}, {table_range[1]:g}]; Hertz only")
        return out
    try:
        # the scenes' table (its walls interpolated at the fitted t/a, shared through the
        # cache), with its finite-strain part where the strengths need it
        table = correction_table(fit.poisson, cache_dir=cache_dir, use_cache=use_cache,
                                 finite=max(strengths) > LINEAR_LIMIT)
        kw = dict(structure=structure, method="fem", criterion=criterion,
                  correction=table.provider())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            out["fem_pair"] = float(hz.critical_energy(radius, radius, mat, **kw))
            out["fem_wall"] = float(hz.critical_energy(radius, np.inf, mat, wall_material, **kw))
    except PowderbreakError as exc:
        # the critical energy is an optional step: what cannot be computed is said
        out["fem_pair"] = out["fem_wall"] = None
        out["fem_note"] = f"the corrected critical energy could not be computed: {exc}"
        return out
    bound = table.is_bound(t, s_pair, criterion)
    out["fem_note"] = ("" if not bound else
                       f"criterion {criterion!r} not met on the finite-strain curve at "
                       f"σ_f/E* = {s_pair:.3g}: the corrected energy is the energy at the "
                       "curve's end, a lower bound")
    return out
