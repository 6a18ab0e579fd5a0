r"""Newton's method for the finite-strain bodies: prescribed dofs, unilateral bounds (contact
with a rigid plane), a line search, and load stepping with automatic step control.

One load level asks for the minimum of the stored energy Π(u) under

    u_D = ū_D  (prescribed),      u_c ≤ b_c  (bounded: the plane at the surface nodes),

whose KKT conditions are f_int(u) + μ = 0 on the bounded dofs with μ ≥ 0, μ (u − b) = 0, and
f_int = 0 on the free ones (μ_c = −f_int,c is the contact force at node c, pushing along −u_c).

Each iteration linearises at u with the consistent tangent K (``body.linearise``) and factors
it once, the prescribed dofs held and the bounded ones ordered last, so that the trailing
block of the factor is their compliance S = (K⁻¹)_cc (:meth:`_Factorizer.condensed`). The
linearised contact is then a small dense complementarity problem on S, solved exactly
(:func:`~powderbreak.fem.complementarity.solve_lcp`): the step's active set is the
linearisation's own, and no iteration is spent on nodes entering or leaving contact. Where
the released contact leaves a near-soft mode (a folding thin shell: S ill-conditioned) or
the solve fails, the iteration holds the active bounds instead (a factor of K with them
prescribed) and updates the active set from the new state by the primal–dual rule
{c : μ_c + (u_c − b_c) k > 0}. Converged: ‖residual‖∞ ≤ ``rtol`` × the largest reaction, the
residual being f_int on the free dofs and min(μ, k(b − u)) on the bounded ones (zero exactly
at a complementary solution; k = 1/mean diag S, the contact's own stiffness). A full step
that leaves the residual within 100× the tolerance without halving it is round-off (the
solves' own floor on graded meshes), accepted.

Chord steps: once a full iteration has cut the residual a hundredfold (Newton's quadratic
phase), the next step reuses its factor — the consistent tangent one iterate back — for the
cost of a solve and a residual, and goes on doing so while each such step cuts the residual
tenfold; otherwise a full iteration follows from the same state (``chord_steps=False``: a new
tangent every iteration).

Line search: backtracking (Armijo, halving or the quadratic model's minimiser, at most 12 cuts)
on the merit ‖residual‖² + ‖k (u_D − ū_D)‖² (k the mean diagonal of K, so both parts are
forces); a trial point with an element turned inside out (J ≤ 0) has infinite merit.

Load stepping (:func:`continuation`): the load parameter t (an approach, a stretch) goes from 0
through the requested values; each step starts from the secant predictor of the last two
converged states; a step that fails (no convergence in ``max_iterations``, a failed line search)
is retried at a quarter of its size, one that converged in ≤ 3 (4) iterations lets the next
grow by 2× (1.5×), one that took ≥ 10 halves it. Below ``min_step`` × the target the solve gives
up with a :class:`~powderbreak.errors.ConvergenceError` naming the load level.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import ConvergenceError

_EMPTY_INT = np.zeros(0, dtype=np.int64)
_EMPTY = np.zeros(0)


@dataclass(frozen=True)
class Constraints:
    """Prescribed dofs and unilateral upper bounds at one load level (nondimensional).

    Attributes
    ----------
    fixed : ndarray
        Indices of the prescribed dofs.
    values : ndarray
        Their values (units of length).
    bounded : ndarray
        Indices of the dofs with an upper bound (e.g. the surface z-dofs under a plane).
    upper : ndarray
        The bounds (units of length).
    """

    fixed: np.ndarray = field(default_factory=lambda: _EMPTY_INT)
    values: np.ndarray = field(default_factory=lambda: _EMPTY)
    bounded: np.ndarray = field(default_factory=lambda: _EMPTY_INT)
    upper: np.ndarray = field(default_factory=lambda: _EMPTY)


@dataclass(frozen=True)
class NewtonResult:
    """A converged (or abandoned) load level.

    Attributes
    ----------
    u : ndarray
        Displacement dofs (units of length).
    active : ndarray
        Bool per bounded dof: the bound holds (in contact).
    force : ndarray
        The internal force f_int(u) (units of force): the reactions on the prescribed and
        active dofs, ≈ 0 (the residual) on the others.
    iterations : int
        Newton iterations.
    residual : float
        ‖f_int‖∞ on the free dofs at the end (units of force).
    converged : bool
        Whether the tolerance was met.
    compliance : CondensedInverse or None
        The last iteration's factor with the bounded dofs' compliance (their surface
        compliance at the level, for the edge-resolved contact step).
    """

    u: np.ndarray
    active: np.ndarray
    force: np.ndarray
    iterations: int
    residual: float
    converged: bool
    compliance: object = field(default=None, repr=False, compare=False)

    def contact_forces(self, constraints: Constraints) -> np.ndarray:
        """μ = −f_int on the bounded dofs (0 where not active), units of force."""
        mu = np.zeros(len(constraints.bounded))
        mu[self.active] = -self.force[constraints.bounded[self.active]]
        return mu


class _Factorizer:
    """Factors the Newton matrices of one body: the unknowns eliminated in the mesh's
    fill-reducing order (:func:`~powderbreak.fem.linsolve.vertex_elimination_keys`, found
    once), diagonal pivots first, threshold pivoting should a pivot vanish (past a limit
    point the tangent is indefinite); with bounded dofs, those last, so that the trailing
    block of the factor gives their compliance
    (:func:`~powderbreak.fem.linsolve.condensed_inverse`). The tangents of a body share one
    pattern, so each order's permuted structure is found once
    (:class:`~powderbreak.fem.linsolve.FactorPattern`) and a factor costs SuperLU's own time."""

    def __init__(self, body):
        from .linsolve import vertex_elimination_keys
        # a body made of several (fem.finite_pair.CoupledBodies) has its own keys
        self.keys = (body.elimination_keys() if hasattr(body, "elimination_keys")
                     else vertex_elimination_keys(body.basis))
        self.order = np.argsort(self.keys, kind="stable")
        self.factorizations = 0
        self._patterns = {}

    def _pattern(self, matrix, key, order):
        from .linsolve import FactorPattern
        pattern = self._patterns.get(key)
        if pattern is None or not pattern.matches(matrix):
            pattern = self._patterns[key] = FactorPattern(matrix, order())
        return pattern

    def __call__(self, matrix) -> Callable:
        self.factorizations += 1
        pattern = self._pattern(matrix, "plain", lambda: self.order)
        try:
            return pattern.factor(matrix)[1]
        except RuntimeError:                       # an exactly singular pivot
            return pattern.factor(matrix, pivot_threshold=0.5)[1]

    def condensed(self, matrix, dofs):
        """(A⁻¹)[dofs][:, dofs] and b ↦ A⁻¹b from one factor."""
        from .linsolve import condensed_order
        self.factorizations += 1
        dofs = np.asarray(dofs, dtype=np.int64)
        pattern = self._pattern(matrix, ("condensed", dofs.tobytes()),
                                lambda: condensed_order(matrix.shape[0], dofs, self.keys))
        return pattern.condensed(matrix, len(dofs))


def _constrained(K, held):
    """K with the rows and columns of the ``held`` dofs replaced by the identity, in K's own
    CSR pattern and entry order (which the factorizer's cached permutation relies on; every
    diagonal entry is in the pattern of an assembled stiffness)."""
    K = K.tocsr(copy=True)
    rows = np.repeat(np.arange(K.shape[0]), np.diff(K.indptr))
    on_held = held[rows] | held[K.indices]
    K.data[on_held] = 0.0
    K.data[on_held & (rows == K.indices) & held[rows]] = 1.0
    return K


#: Newton's default tolerance: the residual (the largest out-of-balance force, or the
#: complementarity defect, on the free dofs) over the largest reaction
RTOL = 1e-8
#: A level whose residual stalls (a full step that does not halve it, or a line search that
#: finds no decrease) is accepted when the residual is within this factor of the tolerance:
#: round-off of the linear solves, not a failure (on graded meshes the floor is 1e-9 to
#: 1e-8 of the reaction)
ROUNDOFF_FACTOR = 100.0


def newton(body, u0, constraints: Constraints, active=None, *, rtol=RTOL, max_iterations=30,
           line_search=True, factorize=None, stats=None, chord_steps=True) -> NewtonResult:
    """Solve one load level from ``u0`` (module docstring).

    Parameters
    ----------
    body : FiniteStrainBody
        The body (its ``linearise`` and ``residual``).
    u0 : ndarray
        Start (units of length); prescribed values need not hold in it.
    constraints : Constraints
        Prescribed dofs and bounds of this level.
    active : ndarray, optional
        Bool per bounded dof to start the first complementarity solve from (–).
    rtol : float, optional
        Converged when the residual (module docstring) ≤ rtol × the largest reaction (–).
    max_iterations : int, optional
        Newton iterations before the level is abandoned (``converged = False``).
    line_search : bool, optional
        Backtrack on the merit (module docstring).
    factorize : _Factorizer, optional
        The body's factorizer (one per body, reused across calls).
    stats : dict, optional
        Counters to add to: "iterations", "assemblies", "residuals", "cuts", "chord_steps".
    chord_steps : bool, optional
        After a full iteration that cut the residual a hundredfold, try the next step on the
        same factor (module docstring); False: a new tangent every iteration.

    Returns
    -------
    NewtonResult
        The level (converged or not).
    """
    n = body.n_dofs
    factorize = _Factorizer(body) if factorize is None else factorize
    stats = {} if stats is None else stats
    c = constraints
    u = np.array(u0, float, copy=True)
    bounded = np.asarray(c.bounded, dtype=np.int64)
    active = (np.zeros(len(bounded), bool) if active is None
              else np.asarray(active, bool).copy())
    held = np.zeros(n, bool)
    held[c.fixed] = True
    if held[bounded].any():
        raise ValueError("a dof cannot be both prescribed and bounded")
    target = np.zeros(n)
    target[c.fixed] = c.values
    f = None
    compliance = None
    residual = reaction = np.inf
    chord = None              # the last full iteration's factor, for a chord step
    gap_scale = 1.0
    for it in range(1, max_iterations + 1):
        if chord is not None and f is not None and np.all(np.isfinite(f)):
            # Newton's own convergence is already quadratic: the step from the last factor
            # (the consistent tangent one iterate back, the prescribed values in place)
            # costs a solve instead of an assembly and a factor; kept only if it cuts the
            # residual tenfold, else a full iteration follows from the same state
            rhs = -f
            rhs[held] = 0.0
            try:
                step, new_active = chord(rhs, u, active)
                trial = u + step
                f_trial = body.residual(trial)
                stats["residuals"] = stats.get("residuals", 0) + 1
            except (RuntimeError, np.linalg.LinAlgError):
                f_trial = None
            if f_trial is not None and np.all(np.isfinite(f_trial)):
                res_trial, reac_trial = _residual(f_trial, trial, held, c, gap_scale)
                if res_trial < 0.1 * residual:      # the factor stays for the next step
                    stats["chord_steps"] = stats.get("chord_steps", 0) + 1
                    stats["iterations"] = stats.get("iterations", 0) + 1
                    u, f, active, residual, reaction = trial, f_trial, new_active, res_trial, \
                        reac_trial
                    if residual <= rtol * max(reaction, 1e-300):
                        return NewtonResult(u, active, f, it, residual, True, compliance)
                    continue
            chord = None
        K, f = body.linearise(u)
        stats["assemblies"] = stats.get("assemblies", 0) + 1
        if K is None:
            break
        scale = float(np.mean(np.abs(K.diagonal())))
        # the gaps' weight in the complementarity residual: the contact's own stiffness
        # (1/mean diag S) once known, far below mean diag K on a thin shell
        gap_scale = scale if compliance is None else 1.0 / float(np.mean(np.diag(compliance.block)))
        du = np.where(held, target - u, 0.0)
        rhs = -f - K @ du
        rhs[held] = du[held]
        alpha = u_new = None
        # the step on the surface's compliance first; where that is ill-conditioned (a
        # shell whose released contact leaves a soft mode) or fails, with the active
        # bounds held instead
        for mode in ("compliance", "held") if len(bounded) else ("plain",):
            try:
                step, new_active, new_compliance, resolve = _step(
                    mode, K, rhs, u, f, held, c, active, scale, factorize)
            except (RuntimeError, np.linalg.LinAlgError):
                continue
            if not np.all(np.isfinite(step)):
                continue
            alpha, u_new, f_new = _line_search(body, u, step, f, held, target, c, scale,
                                               line_search, stats, gap_scale)
            if u_new is not None:
                if mode == "held":
                    stats["held_steps"] = stats.get("held_steps", 0) + 1
                active, compliance = new_active, new_compliance or compliance
                break
        if u_new is None:
            if it > 1 and residual <= ROUNDOFF_FACTOR * rtol * max(reaction, 1e-300):
                # no step lowers a residual already near the tolerance: round-off, not a
                # failure (the merit is noise there)
                stats["roundoff"] = stats.get("roundoff", 0) + 1
                return NewtonResult(u, active, f, it - 1, residual, True, compliance)
            break
        u, f = u_new, f_new
        if len(bounded):
            # the active set the state itself shows: contact forces that push, gaps closed
            mu = -f[bounded]
            active = np.where(active, mu > 0, u[bounded] > c.upper) if mode == "held" else active
        previous = residual
        residual, reaction = _residual(f, u, held, c, gap_scale)
        stats["iterations"] = stats.get("iterations", 0) + 1
        if alpha == 1.0 and residual <= rtol * max(reaction, 1e-300):
            return NewtonResult(u, active, f, it, residual, True, compliance)
        if alpha == 1.0 and residual <= ROUNDOFF_FACTOR * rtol * max(reaction, 1e-300) \
                and residual > 0.5 * previous:
            # a full step that no longer halves a residual near the tolerance: the linear
            # solves' round-off (a graded mesh's condition number of 1e8 leaves 1e-8 of the
            # reaction), where quadratic convergence would have squared it
            stats["roundoff"] = stats.get("roundoff", 0) + 1
            return NewtonResult(u, active, f, it, residual, True, compliance)
        # a full step that cut the residual a hundredfold: the next may reuse this factor
        chord = resolve if (chord_steps and alpha == 1.0 and resolve is not None
                            and residual < 1e-2 * previous) else None
    if f is None or not np.all(np.isfinite(f)):
        return NewtonResult(u, active, np.full(n, np.nan), max_iterations, float("nan"), False)
    residual, _ = _residual(f, u, held, c, 1.0)
    return NewtonResult(u, active, f, max_iterations, residual, False, compliance)


def _step(mode, K, rhs, u, f, held, c, active, scale, factorize):
    """(Newton step, active set, compliance or None) of one iteration.

    ``compliance``: one factor with the bounded dofs last gives their compliance S; the
    linearised contact is the complementarity problem on S, solved exactly, so the step's
    active set is the linearisation's own. ``held``: the active bounds are held at their
    values (one factor of the matrix with them prescribed), and the active set is updated
    from the new state by the primal–dual rule. ``plain``: no bounds."""
    from .complementarity import solve_lcp
    n = len(u)
    bounded = np.asarray(c.bounded, dtype=np.int64)
    if mode == "plain":
        solve = factorize(_constrained(K, held))
        return solve(rhs), active, None, lambda r, u_now, act: (solve(r), act)
    if mode == "compliance":
        compliance = factorize.condensed(_constrained(K, held), bounded)

        def contact_step(r, u_now, act):
            step = compliance.solve(r)
            # the gaps after the step without contact forces, then the exact
            # complementarity solution on the surface's compliance
            q = c.upper - (u_now + step)[bounded]
            lam, _, new_act, _ = solve_lcp(compliance.block, q, act)
            if lam.any():
                push = np.zeros(n)
                push[bounded] = -lam
                step = step + compliance.solve(push)
            return step, new_act
        step, new_active = contact_step(rhs, u, active)
        return step, new_active, compliance, contact_step
    hold = held.copy()
    hold[bounded[active]] = True
    goal = u.copy()
    goal[c.fixed] = rhs[c.fixed] + u[c.fixed]         # the prescribed values
    goal[bounded[active]] = c.upper[active]
    du = np.where(hold, goal - u, 0.0)
    r = -f - K @ du
    r[hold] = du[hold]
    return factorize(_constrained(K, hold))(r), active, None, None


def _ncp(f, u, c, scale):
    """min(μ, k g) on the bounded dofs: μ = −f_int the force the contact must supply, g the
    gap to the bound, k a stiffness (force per length); zero exactly at a complementary
    solution."""
    b = np.asarray(c.bounded, dtype=np.int64)
    return np.minimum(-f[b], scale * (c.upper - u[b]))


def _residual(f, u, held, c, scale):
    """(‖residual‖∞ of the free dofs, largest reaction or contact force)."""
    free = ~held
    free[np.asarray(c.bounded, dtype=np.int64)] = False
    res = float(np.max(np.abs(f[free]), initial=0.0))
    reaction = float(np.max(np.abs(f[held]), initial=0.0))
    if len(c.bounded):
        res = max(res, float(np.max(np.abs(_ncp(f, u, c, scale)), initial=0.0)))
        reaction = max(reaction, float(np.max(-f[np.asarray(c.bounded)], initial=0.0)))
    return res, reaction


def _line_search(body, u, step, f, held, target, c, scale, enabled, stats, gap_scale=None):
    """(α, u + α step, f_int there) by backtracking on the merit; (0, None, None) if no
    trial point decreases it."""
    free = ~held
    bounded = np.asarray(c.bounded, dtype=np.int64)
    free[bounded] = False

    def merit(f_trial, u_trial, alpha):
        mismatch = (1.0 - alpha) * (target - u)[held]
        out = float(np.sum(f_trial[free] ** 2) + scale**2 * np.sum(mismatch**2))
        if len(bounded):
            out += float(np.sum(_ncp(f_trial, u_trial, c,
                                     scale if gap_scale is None else gap_scale) ** 2))
        return out

    phi0 = merit(f, u, 0.0)
    alpha = 1.0
    for _ in range(12):
        trial = u + alpha * step
        f_trial = body.residual(trial)
        stats["residuals"] = stats.get("residuals", 0) + 1
        phi = merit(f_trial, trial, alpha) if np.all(np.isfinite(f_trial)) else np.inf
        if not enabled and np.isfinite(phi):
            return alpha, trial, f_trial
        # Armijo on φ(α) ≤ (1 − 2·1e-4 α) φ(0), φ'(0) = −2φ(0) for the Newton step; a merit
        # at round-off is accepted as it is (nothing left to decrease)
        if phi <= (1.0 - 2e-4 * alpha) * phi0 or phi <= 1e-28 * max(phi0, 1e-300) \
                or (np.isfinite(phi) and phi0 < 1e-300):
            return alpha, trial, f_trial
        stats["cuts"] = stats.get("cuts", 0) + 1
        if np.isfinite(phi):
            # minimiser of the quadratic through φ(0), φ'(0) = −2φ(0) and φ(α), kept in
            # [α/10, α/2]
            model = phi0 * alpha**2 / (phi - phi0 + 2 * phi0 * alpha)
            alpha = float(np.clip(model, 0.1 * alpha, 0.5 * alpha))
        else:
            alpha *= 0.25
    return 0.0, None, None


@dataclass(frozen=True)
class Step:
    """A converged load level of a continuation: the parameter t and the Newton result."""

    parameter: float
    result: NewtonResult
    constraints: Constraints


def continuation(body, constraints_at: Callable[[float], Constraints], targets, *,
                 first_step=None, max_step=None, min_step=1e-4, rtol=RTOL,
                 max_iterations=25, max_steps=2000, line_search=True, on_step=None,
                 stop=None, stats=None, refine=None) -> list[Step]:
    """Follow the load parameter t from 0 (u = 0) through ``targets`` (ascending), each
    reached exactly (module docstring); returns the converged levels at the targets.

    Parameters
    ----------
    body : FiniteStrainBody
        The body.
    constraints_at : callable
        t ↦ Constraints of that load level.
    targets : sequence of float
        The load levels to report (> 0, ascending; in the unit of the load parameter).
    first_step : float, optional
        Size of the first step, in the unit of the load parameter; default the first target.
    max_step : float, optional
        Largest step, in the unit of the load parameter; default no limit but convergence.
    min_step : float, optional
        Smallest step, relative to the target being approached (–), before giving up.
    rtol : float, optional
        Newton's tolerance (–, :func:`newton`).
    max_iterations : int, optional
        Newton iterations per attempt.
    max_steps : int, optional
        Attempts in all before giving up.
    line_search : bool, optional
        Backtracking line search in each Newton iteration.
    on_step : callable, optional
        Called with each converged level (a :class:`Step`), targets or not.
    stop : callable, optional
        Step ↦ bool: end the continuation after a converged level for which it is true
        (the targets reached so far are returned).
    stats : dict, optional
        Counters to add to (see :func:`newton`; also "steps" and "failed_steps").
    refine : callable, optional
        (Step, factorize, stats) ↦ (Step, convert), after each converged level: a model
        that depends on the converged state (a contact search) updates itself and returns
        the level re-solved, with ``convert`` mapping a state of its old variables to the
        new ones (the predictor's earlier state).

    Returns
    -------
    list of Step
        One per target.

    Raises
    ------
    ConvergenceError
        When a level cannot be reached even with the smallest step.
    """
    targets = np.asarray(targets, float)
    if targets.size == 0 or np.any(targets <= 0) or np.any(np.diff(targets) <= 0):
        raise ValueError("targets must be positive and ascending")
    stats = {} if stats is None else stats
    factorize = _Factorizer(body)
    max_step = np.inf if max_step is None else max_step
    h = targets[0] if first_step is None else first_step
    t, u = 0.0, np.zeros(body.n_dofs)
    previous = None                 # (t, u) of the level before
    active = None
    out = []
    k = 0
    for _ in range(max_steps):
        goal = targets[k]
        h = min(h, max_step)
        landing = t + h >= goal * (1 - 1e-12)
        t_new = goal if landing else t + h
        c = constraints_at(t_new)
        if previous is None:
            u_start = u
        else:
            t_prev, u_prev = previous
            u_start = u + (t_new - t) / (t - t_prev) * (u - u_prev)
        start_active = None if active is None else (
            active | (u_start[c.bounded] > c.upper))
        res = newton(body, u_start, c, start_active, rtol=rtol, max_iterations=max_iterations,
                     line_search=line_search, factorize=factorize, stats=stats)
        if not res.converged and previous is not None:
            # the predictor may have overshot: retry from the last converged state
            res = newton(body, u, c, active, rtol=rtol, max_iterations=max_iterations,
                         line_search=line_search, factorize=factorize, stats=stats)
        if not res.converged:
            stats["failed_steps"] = stats.get("failed_steps", 0) + 1
            h = 0.25 * (t_new - t)
            if h < min_step * goal:
                raise ConvergenceError(
                    f"the finite-strain solve does not converge beyond load level {t:.6g} "
                    f"(toward {goal:.6g}; residual {res.residual:.3g} after "
                    f"{res.iterations} iterations at the smallest step): the body may buckle "
                    "or turn elements inside out there")
            continue
        stats["steps"] = stats.get("steps", 0) + 1
        iterations = res.iterations
        step = Step(float(t_new), res, c)
        if refine is not None:
            step, convert = refine(step, factorize, stats)
            res, u = step.result, convert(u)
        if on_step is not None:
            on_step(step)
        previous, t, u, active = (t, u), t_new, res.u, res.active
        if t_new == goal:
            out.append(step)
            k += 1
        if stop is not None and stop(step):
            stats["stopped_at"] = float(t_new)
            break
        if k == len(targets):
            break
        # the proposed step grows with easy convergence (a step shortened to land on a target
        # does not shrink the next)
        grow = {1: 2.0, 2: 2.0, 3: 2.0, 4: 1.5}.get(iterations,
                                                   0.5 if iterations >= 10 else 1.0)
        h = max((h if landing else t_new - previous[0]) * grow, 1e-300)
    else:
        raise ConvergenceError(f"the finite-strain solve took more than {max_steps} load steps "
                               f"before load level {targets[min(k, len(targets) - 1)]:.6g}")
    return out
