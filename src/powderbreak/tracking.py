r"""Particles followed through a bend at any Stokes number: wall impacts and rebounds (docs/model.md §9).

The leading-order drift (4.14) and the boundary layer of §3 hold for St = τ_p v_p/R_b ≪ 1.
Here every particle is followed through the bend instead, with finite-Re drag in the gas::

    dv/dt = f(Re_p) (u(x) − v)/τ_p,   dx/dt = v,   τ_p = 2ρ_p a²/(9μ)              (3.1)/(4.1)

in Cartesian coordinates centred on the bend, z along the binormal. The pipe is the torus
(√(x² + y²) − R_b)² + z² = σ²; a particle of radius a touches it when its centre is σ − a from
the centreline. The gas moves along the bend with the axial profile of §2,
U_c g(r/σ) e_φ (U_c the centreline speed, r the distance from the centreline), plus a Dean
secondary flow of scale V_s: with (X, Z) = (√(x² + y²) − R_b, z)/σ and r̂² = X² + Z²::

    ψ = Z (1 − r̂²)²,   (u_X, u_Z) = V_s (∂ψ/∂Z, −∂ψ/∂X)

two counter-rotating cells (outward along the symmetry plane, back along the walls), zero on
the wall, V_s on the centreline. Particles enter at φ = 0 moving along the pipe with their
entry speed, at positions over the cross-section (uniform concentration, a nested rule, so
the quadrature error is estimated from the embedded coarse rule).

At the wall the normal velocity v_n reverses with the normal restitution e_n (constant,
Table 3's e by default, or Thornton's elastic–perfectly-plastic e(V), J. Appl. Mech. 64
(1997) 383), and the tangential velocity loses a Coulomb impulse min(μ_w(1 + e_n)v_n,
(2/7)\|v_t\|) (sliding, or rolling from the 2/7 limit of a sphere) or keeps e_t v_t. A contact
slower than ``slide_ratio`` \|v\| (with Thornton's e(V), slower than 2 V_y, where e ≥ 0.93
and a grazing rebound would chatter: see :class:`Rebound`) is sustained contact: the particle slides on the wall, its
normal velocity is removed and sliding friction μ_w v_n applied, which is the classical bend
loss v = v0 e^{−μ_w θ} of a particle sliding round the outer wall without drag.

Integration: an exponential (ETD2, predictor–corrector) step per particle, vectorised over
all particles. The drag is integrated exactly for a gas velocity linear in time along the
step, so the step is stable and accurate however small τ_p is (the stiff limit reproduces the
drift u − τ_p Du/Dt), and the step's closed form locates wall contacts by bisection.
A per-particle ``solve_ivp`` (Radau) of the same equations is the independent check.

Oracles (tests): in the symmetry plane without drag a particle from radius r0 hits the outer
wall R_o at bend angle α = arccos(r0/R_o) with normal speed v sin α; with e = 1 the impacts
repeat every 2α; no particle is faster than max(entry speed, gas speed), and no normal impact
faster than that times the ballistic bound over all entries (``normal_speed_bound``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._validate import check_choice, check_positive, check_real, positive_array
from .errors import ParameterError
from .flow import VELOCITY_PROFILES
from .registry import Registry
from .transport import DRAG_LAWS, ballistic_normal_speed, relaxation_time

# --- restitution ---------------------------------------------------------------------------

RESTITUTION_MODELS: Registry = Registry("normal restitution model")


@RESTITUTION_MODELS.register("constant")
def constant_restitution(normal_speed, coefficient, yield_velocity=None):
    """e_n = ``coefficient`` at every speed (Table 3: e = 0.2).

    Parameters
    ----------
    normal_speed : float or array_like
        Normal impact speed (m/s); only its shape is used.
    coefficient : float
        Restitution coefficient e (–).
    yield_velocity : float or array_like, optional
        Unused (the signature of every restitution model) (m/s).

    Returns
    -------
    ndarray
        e_n (–), in the shape of ``normal_speed``.
    """
    return np.full_like(np.asarray(normal_speed, float), coefficient)


@RESTITUTION_MODELS.register("thornton")
def thornton_restitution(normal_speed, coefficient=None, yield_velocity=None):
    """Elastic–perfectly-plastic restitution (Thornton, J. Appl. Mech. 64 (1997) 383):
    e = 1 for V ≤ V_y, else with q = V_y/V::

        e = (6√3/5)^{1/2} [1 − q²/6]^{1/2} {q / (q + 2 (6/5 − q²/5)^{1/2})}^{1/4},

    continuous at V_y (e = 1) and → 1.185 q^{1/4} for V ≫ V_y. V_y (m/s) is the yield
    velocity, ½ m V_y² = E_r of (5.8) with the contact yield stress (= Thornton's
    1.56 (p_y⁵/(E*⁴ρ))^{1/2} for a sphere on a wall).

    Parameters
    ----------
    normal_speed : float or array_like
        Normal impact speed V (m/s).
    coefficient : float, optional
        Unused (the signature of every restitution model) (–).
    yield_velocity : float or array_like
        Yield velocity V_y (m/s), broadcastable with ``normal_speed``.

    Returns
    -------
    ndarray
        e_n (–), in the shape of ``normal_speed``.
    """
    v = np.asarray(normal_speed, float)
    vy = np.broadcast_to(np.asarray(yield_velocity, float), v.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(v > vy, vy / np.where(v > 0, v, 1.0), 1.0)
    e = (np.sqrt(6 * np.sqrt(3) / 5) * np.sqrt(1 - q * q / 6)
         * (q / (q + 2 * np.sqrt(6 / 5 - q * q / 5))) ** 0.25)
    return np.where(v > vy, e, 1.0)


TANGENTIAL_MODELS = ("friction", "restitution")


@dataclass(frozen=True)
class Rebound:
    r"""How a particle leaves the wall.

    Attributes
    ----------
    normal : str
        'constant' (e_n = ``restitution``) or 'thornton' (needs ``yield_velocity``).
    restitution : float
        e_n (–) in [0, 1] of the constant model; Table 3: 0.2.
    tangential : str
        'friction' (Coulomb, coefficient ``friction``) or 'restitution' (v_t → e_t v_t).
    friction : float
        μ_w (–) ≥ 0.
    tangential_restitution : float
        e_t (–) in [0, 1].
    yield_velocity : float or array_like or None
        V_y (m/s) per particle radius (array) or one value, for 'thornton'.
    slide_ratio : float
        Contacts with v_n below this fraction of \|v\| are sustained (sliding) (–).

    yield_slide_factor : float
        With 'thornton', contacts with v_n ≤ this multiple of V_y are sustained too (–), ≥ 1;
        default 2, where e = 0.93 (see the notes).

    Notes
    -----
    Thornton's rebound speed e(V) V never falls below V_y (it tends to V_y as V → V_y+, with
    e → 1), so a particle grazing the curved outer wall would re-hit every 2α, α ≈ v_n/\|v\|,
    nearly elastically and for ever: its normal speed approaches V_y geometrically, by about
    0.6 % per impact (54 impacts from 70 V_y to 1.1 V_y, 435 to 1.01 V_y). Those hops are
    R_w (v_n/\|v\|)²/2 high, about 1e-6 m at plant conditions (V_y ≈ 0.07 m/s, \|v\| ≈ 25 m/s,
    R_w ≈ 0.3 m): below a particle's radius and a steel wall's roughness, i.e. sliding. So with
    'thornton' a contact at v_n ≤ ``yield_slide_factor`` V_y is sustained: there the model is
    within 7 % of elastic (e(2V_y) = 0.93), and e(V) and the sliding threshold agree at grazing
    incidence instead of chattering hundreds of times per bend.
    """

    normal: str = "constant"
    restitution: float = 0.2
    tangential: str = "friction"
    friction: float = 0.3
    tangential_restitution: float = 1.0
    yield_velocity: object = None
    slide_ratio: float = 1e-3
    yield_slide_factor: float = 2.0

    def __post_init__(self):
        check_choice("Rebound.normal", self.normal, RESTITUTION_MODELS.names())
        check_choice("Rebound.tangential", self.tangential, TANGENTIAL_MODELS)
        for name in ("restitution", "tangential_restitution"):
            check_real(f"Rebound.{name}", getattr(self, name), lower=0.0, upper=1.0,
                       lower_open=False, upper_open=False)
        check_real("Rebound.friction", self.friction, lower=0.0, lower_open=False)
        check_real("Rebound.slide_ratio", self.slide_ratio, lower=0.0, upper=1.0)
        check_real("Rebound.yield_slide_factor", self.yield_slide_factor, lower=1.0,
                   lower_open=False)
        if self.normal == "thornton":
            if self.yield_velocity is None:
                raise ParameterError("Rebound.yield_velocity (m/s) is required for normal = "
                                     "'thornton'")
            positive_array("Rebound.yield_velocity", self.yield_velocity)

    def sustained(self, normal_speed, speed, particle):
        r"""Which contacts slide instead of rebounding: v_n ≤ ``slide_ratio`` \|v\|, or, with
        'thornton', v_n ≤ ``yield_slide_factor`` V_y, where e(V) is within 7 % of 1 and a
        grazing rebound would chatter (see the class notes).

        Parameters
        ----------
        normal_speed, speed : ndarray
            Normal impact speed v_n and speed \|v\| of each contact (m/s).
        particle : ndarray
            Size index of each contact (for V_y per size).

        Returns
        -------
        ndarray
            bool, True where the contact is sustained.
        """
        slides = normal_speed <= self.slide_ratio * speed
        if self.normal == "thornton":
            vy = np.asarray(self.yield_velocity, float)
            slides |= normal_speed <= self.yield_slide_factor * (vy[particle] if vy.ndim else vy)
        return slides

    def normal_coefficient(self, normal_speed, particle):
        """e_n (–) at normal speeds (m/s) of particles with size indices ``particle``."""
        vy = None
        if self.yield_velocity is not None:
            vy = np.asarray(self.yield_velocity, float)
            vy = vy[particle] if vy.ndim else np.full(len(particle), float(vy))
        return RESTITUTION_MODELS[self.normal](normal_speed, self.restitution, vy)


# --- the bend and the gas in it ----------------------------------------------------------------

@dataclass(frozen=True)
class BendGeometry:
    """pipe_radius σ (m), curvature_radius R_b (m) of the centreline (> σ), angle Θ (rad).

    Attributes
    ----------
    pipe_radius : float
        Pipe radius σ (m).
    curvature_radius : float
        Centreline radius of curvature R_b (m), > σ.
    angle : float
        Bend angle Θ (rad), up to 2π.
    """

    pipe_radius: float
    curvature_radius: float
    angle: float

    def __post_init__(self):
        check_positive("BendGeometry.pipe_radius", self.pipe_radius)
        check_real("BendGeometry.curvature_radius", self.curvature_radius, lower=self.pipe_radius)
        check_real("BendGeometry.angle", self.angle, lower=0.0, upper=2 * math.pi,
                   upper_open=False)

    @property
    def length(self) -> float:
        """Centreline arc length R_b Θ (m)."""
        return self.curvature_radius * self.angle


@dataclass(frozen=True)
class BendGas:
    """The gas in the bend: centreline speed U_c (m/s), axial profile g ('laminar' or
    'turbulent' with power-law exponent n), secondary-flow speed V_s (m/s, 0: off), and the
    viscosity μ (Pa s) and density ρ_g (kg/m³) for the drag.

    Attributes
    ----------
    centreline_speed : float
        U_c (m/s).
    viscosity : float
        μ (Pa s).
    density : float
        ρ_g (kg/m³).
    profile : str
        'laminar' or 'turbulent'.
    exponent : float
        Power-law exponent n (–).
    secondary_speed : float
        V_s (m/s); 0: no secondary flow.
    """

    centreline_speed: float
    viscosity: float
    density: float
    profile: str = "turbulent"
    exponent: float = 7.0
    secondary_speed: float = 0.0

    def __post_init__(self):
        check_real("BendGas.centreline_speed", self.centreline_speed, lower=0.0,
                   lower_open=False)
        check_positive("BendGas.viscosity", self.viscosity)
        check_positive("BendGas.density", self.density)
        check_choice("BendGas.profile", self.profile, VELOCITY_PROFILES.names())
        check_real("BendGas.secondary_speed", self.secondary_speed, lower=0.0, lower_open=False)

    @property
    def max_speed(self) -> float:
        r"""An upper bound of \|u\| (m/s): U_c plus the peak of the secondary cells."""
        return float(self.centreline_speed + SECONDARY_PEAK * self.secondary_speed)

    def axial_profile(self, rho):
        """g(r̂) at r̂ = r/σ clipped to [0, 1] (zero on and beyond the wall)."""
        rho = np.clip(rho, 0.0, 1.0)
        if self.profile == "turbulent":
            return (1.0 - rho) ** (1.0 / self.exponent)
        return VELOCITY_PROFILES[self.profile](rho)

    def velocity(self, x, bend: BendGeometry):
        """Gas velocity (m/s) at points x (…, 3) in the bend's Cartesian frame."""
        X, Z, e_rho, e_phi = _local(x, bend)
        rho = np.hypot(X, Z)
        axial = self.centreline_speed * self.axial_profile(rho)
        u = axial[..., None] * e_phi
        if self.secondary_speed > 0:
            inside = np.clip(1.0 - rho * rho, 0.0, None)
            ux = self.secondary_speed * (inside * inside - 4.0 * Z * Z * inside)
            uz = self.secondary_speed * 4.0 * X * Z * inside
            u = u + ux[..., None] * e_rho
            u[..., 2] += uz
        return u


def _secondary_peak():
    """max |(u_X, u_Z)|/V_s over the disc, on a fine polar grid (bounds the gas speed)."""
    r, t = np.meshgrid(np.linspace(0, 1, 801), np.linspace(0, np.pi, 801))
    X, Z = r * np.cos(t), r * np.sin(t)
    inside = 1 - r * r
    return float(np.max(np.hypot(inside**2 - 4 * Z * Z * inside, 4 * X * Z * inside)) * 1.001)


SECONDARY_PEAK = _secondary_peak()


def _local(x, bend):
    """Cross-section coordinates (X, Z)/σ and the unit vectors e_ρ, e_φ at points x."""
    rho_plane = np.hypot(x[..., 0], x[..., 1])
    e_rho = np.empty_like(x)
    np.divide(x[..., 0], rho_plane, out=e_rho[..., 0])
    np.divide(x[..., 1], rho_plane, out=e_rho[..., 1])
    e_rho[..., 2] = 0.0
    e_phi = np.empty_like(x)
    np.negative(e_rho[..., 1], out=e_phi[..., 0])
    e_phi[..., 1] = e_rho[..., 0]
    e_phi[..., 2] = 0.0
    X = (rho_plane - bend.curvature_radius) / bend.pipe_radius
    Z = x[..., 2] / bend.pipe_radius
    return X, Z, e_rho, e_phi


# --- entry positions ------------------------------------------------------------------------------

@dataclass(frozen=True)
class EntryRule:
    """Entry positions over the (half) cross-section, symmetric about the bend plane.

    A nested product rule: Clenshaw–Curtis in s = (r/r_max)² (area-uniform) with
    2^``level_s`` + 1 points, and the trapezoidal rule in the polar angle ϑ ∈ [0, π] (ϑ = 0
    towards the outer wall, periodic and even, so spectrally accurate for smooth integrands)
    with 2^``level_angle`` + 1 points. The rule one level coarser in both uses a subset of
    the points, so the difference of the two estimates the quadrature error.

    Attributes
    ----------
    level_s : int
        Level of the rule in s, 1–7.
    level_angle : int
        Level of the rule in ϑ, 1–7.
    """

    level_s: int = 3
    level_angle: int = 3

    def __post_init__(self):
        for name in ("level_s", "level_angle"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 7:
                raise ParameterError(f"EntryRule.{name} = {v!r}: allowed an integer 1–7")

    def points(self):
        """(s, ϑ, fine weights, coarse weights), weights summing to 1 each."""
        s, ws = _clenshaw_curtis(self.level_s)
        s_c, ws_c = _clenshaw_curtis(self.level_s - 1)
        t, wt = _trapezoid(self.level_angle)
        _, wt_c = _trapezoid(self.level_angle - 1)
        coarse_s = np.zeros_like(ws)
        coarse_s[::2] = ws_c
        coarse_t = np.zeros_like(wt)
        coarse_t[::2] = wt_c
        S, T = np.meshgrid(s, t, indexing="ij")
        return (S.ravel(), T.ravel(), np.outer(ws, wt).ravel(), np.outer(coarse_s, coarse_t).ravel())


def _clenshaw_curtis(level):
    """Nodes on [0, 1] (2^level + 1, nested) and weights summing to 1."""
    n = 2**level
    k = np.arange(n + 1)
    x = 0.5 * (1 - np.cos(np.pi * k / n))
    w = np.zeros(n + 1)
    for j in range(n + 1):
        c = 1.0 if j in (0, n) else 2.0
        acc = 1.0
        for m in range(1, n // 2 + 1):
            b = 1.0 if 2 * m == n else 2.0
            acc -= b / (4 * m * m - 1) * np.cos(2 * m * np.pi * j / n)
        w[j] = c * acc / n
    return x, w / w.sum()


def _trapezoid(level):
    """Trapezoidal nodes on [0, π] (2^level + 1) and weights summing to 1."""
    n = 2**level
    t = np.linspace(0.0, np.pi, n + 1)
    w = np.full(n + 1, 1.0 / n)
    w[[0, -1]] *= 0.5
    return t, w


# --- the result -------------------------------------------------------------------------------------

@dataclass(frozen=True)
class BendImpacts:
    r"""What :func:`track_bend` found, per particle size i and entry point p (SI units).

    Attributes
    ----------
    radii : ndarray
        (n,) particle radii (m).
    bend : BendGeometry
        The bend the particles went through.
    impacts : dict of ndarray
        One entry per wall impact: 'size', 'entry' (indices), 'order' (1 for the first impact
        of that particle), 'normal_speed', 'tangential_speed' (m/s, before the impact), 'angle'
        (rad, between the velocity and the wall), 'bend_angle' (rad, where the hit is), 'time'
        (s after entry).
    first_contact_time : ndarray
        (n, P) time of the first wall contact (s), inf if none.
    exit_time : ndarray
        (n, P) time at the bend exit (s).
    exit_speed : ndarray
        (n, P) speed at the bend exit (m/s).
    exit_axial_speed : ndarray
        (n, P) axial speed at the bend exit (m/s).
    sample_times : ndarray
        (K,) times (s) of the cross-sectional velocity samples.
    cross_velocity : ndarray
        (n, P, K, 2) velocity across the pipe (m/s): outward in the bend plane and along the
        binormal, while the particle is free in the gas: before its first contact and between
        rebounds, not while it slides on the wall.
    suspended : ndarray
        (n, P, K) bool, the sample is of a free particle (not sliding) in the bend.
    weights : ndarray
        (P,) entry weights of the fine rule (–).
    coarse_weights : ndarray
        (P,) entry weights of the embedded coarse rule (–).
    entry_speed : ndarray
        (n,) entry speed (m/s).
    speed_bound : ndarray
        (n,) max(entry speed, gas speed bound) per size (m/s).
    steps : int
        Integration steps taken.
    stokes_number : ndarray
        (n,) τ_p v_in / R_b with Stokes drag (–).
    max_speed : ndarray
        (n, P) largest \|v\| met (m/s).
    slide_angle : ndarray
        (n, P) bend angle (rad) at which the particle first went into sustained contact
        (began to slide on the wall, joining the strand); nan if it never did.
    normal_speed_bound : ndarray
        (n,) the largest normal impact speed possible per size (m/s): ``speed_bound`` times
        the ballistic bound over all entries, 2√(R_b r_c)/(R_b + r_c), r_c = σ − a
        (:func:`~powderbreak.transport.ballistic_normal_speed`).
    """

    radii: np.ndarray
    bend: BendGeometry
    impacts: dict
    first_contact_time: np.ndarray
    exit_time: np.ndarray
    exit_speed: np.ndarray
    exit_axial_speed: np.ndarray
    sample_times: np.ndarray
    cross_velocity: np.ndarray
    suspended: np.ndarray
    weights: np.ndarray
    coarse_weights: np.ndarray
    entry_speed: np.ndarray
    speed_bound: np.ndarray
    steps: int
    stokes_number: np.ndarray
    max_speed: np.ndarray = field(default=None)     # (n, P) largest |v| met (m/s)
    slide_angle: np.ndarray = field(default=None)   # (n, P) bend angle of the first slide (rad)

    @property
    def normal_speed_bound(self) -> np.ndarray:
        return self.speed_bound * ballistic_normal_speed(self.bend.curvature_radius,
                                                         self.bend.pipe_radius, self.radii)

    @property
    def passage_time(self) -> float:
        """Nominal passage time (s): the bend length over the slowest entry speed."""
        return float(self.bend.length / np.min(self.entry_speed))

    def per_entry(self, values, weights=None):
        """Weighted mean over entry points of (n, P) values → (n,)."""
        w = self.weights if weights is None else weights
        return np.asarray(values, float) @ w

    def hit_fraction(self, weights=None):
        """Fraction of the particles of each size that touch the wall in the bend (–)."""
        return self.per_entry(np.isfinite(self.first_contact_time), weights)

    def impacts_per_particle(self, weights=None):
        """Mean number of (non-sliding) impacts per particle and pass, per size (–)."""
        w = self.weights if weights is None else weights
        out = np.zeros(len(self.radii))
        np.add.at(out, self.impacts["size"], w[self.impacts["entry"]])
        return out

    def largest_normal_speed(self):
        """Largest normal impact speed (m/s) per size in the bend, over every entry point and
        impact; 0 for a size that never touches the wall."""
        out = np.zeros(len(self.radii))
        np.maximum.at(out, self.impacts["size"], self.impacts["normal_speed"])
        return out

    def survival(self, probability):
        """Per size, the mean over entry points of Π_k (1 − P_k) over that particle's
        impacts, for breakage probabilities P_k (one per impact): 1 − this is the fraction
        broken by wall impacts in one pass (–)."""
        n, P = self.first_contact_time.shape
        log_s = np.zeros((n, P))
        with np.errstate(divide="ignore"):
            np.add.at(log_s, (self.impacts["size"], self.impacts["entry"]),
                      np.log1p(-np.clip(probability, 0.0, 1.0)))
        return np.exp(log_s)

    def wall_breakage(self, probability, weights=None):
        """Fraction of each size broken by its wall impacts in one pass (–), from the
        per-impact breakage probabilities."""
        return 1.0 - self.per_entry(self.survival(probability), weights)

    def quadrature_error(self, values):
        r"""\|fine − coarse\| entry average of (n, P) values, per size: the stated error."""
        return np.abs(self.per_entry(values) - self.per_entry(values, self.coarse_weights))

    def mean_first_contact_time(self):
        """Mean time before the first wall contact (s) per size, the exit time standing in
        for particles that never touch the wall."""
        t = np.where(np.isfinite(self.first_contact_time), self.first_contact_time, self.exit_time)
        return self.per_entry(t)

    def mean_exit_speed(self):
        """Mean axial speed at the bend exit (m/s) per size."""
        return self.per_entry(self.exit_axial_speed)


# --- the integrator ---------------------------------------------------------------------------------

def _phi12(z):
    """φ1(z) = (1 − e^{−z})/z and φ2(z) = (z − 1 + e^{−z})/z² = (1 − φ1(z))/z, stable at
    small z (series below |z| = 1e-6 and 1e-3, φ2 → ½), from one expm1."""
    small = np.abs(z) < 1e-3
    if not small.any():             # the usual case: no series needed, same formulas
        em1 = np.expm1(-z)
        return -em1 / z, (z + em1) / (z * z)
    zs = np.where(np.abs(z) < 1e-6, 1.0, z)
    em1 = np.expm1(-zs)
    p1 = np.where(np.abs(z) < 1e-6, 1.0 - 0.5 * z + z * z / 6.0, -em1 / zs)
    p2 = np.where(small, 0.5 - z / 6.0 + z * z / 24.0, (zs + em1) / (zs * zs))
    return p1, p2


def _etd_state(x0, v0, u0, c, lam, t):
    """Position and velocity after time t of dv/dt = λ(u0 + c t − v), dx/dt = v, exactly;
    written with φ1, φ2 so that λ → 0 (no drag) and λt → ∞ (stiff) are both exact."""
    t = t[:, None]
    z = lam[:, None] * t
    p1, p2 = _phi12(z)
    v = v0 + (u0 - v0) * z * p1 + c * t * (1.0 - p1)
    x = x0 + v0 * t * p1 + u0 * t * (1.0 - p1) + c * t * t * (0.5 - p2)
    return x, v


def _wall_distance(x, bend, contact_radius):
    """r − (σ − a) (m): ≥ 0 where the particle touches or crosses the wall."""
    rho_plane = np.hypot(x[..., 0], x[..., 1])
    return np.hypot(rho_plane - bend.curvature_radius, x[..., 2]) - contact_radius


def _contact_time(x0, v0, u0, c, lam, h, bend, contact_radius, iterations=40):
    """First time in (0, h] where the closed-form step reaches the wall, w(0) < 0 ≤ w(h):
    safeguarded Newton (dw/dt = n·v) inside a shrinking bracket, started by regula falsi on
    the bracket's ends.

    Where Newton would leave the bracket, or stay above twice the bracket's geometric middle
    (a tangential start puts the regula-falsi point decades below the root, and Newton from
    above then only halves), the middle is taken: 40 iterations at most, reached only there.

    A time is final once |w| ≤ 1e-10 σ and the Newton step left is below 1e-10 h: a particle
    that starts on the wall and leaves it tangentially stays within 1e-10 σ of it over a span
    of time, so the distance alone does not fix the time. Final times stay put while the
    others iterate (a step from w = 0 would be a bisection away from the root). Where the
    step criterion is out of reach (round-off in w at a grazing rate), the last iterate within
    1e-10 σ is taken, and where none came that close, the bracket's outer end (on or beyond
    the wall)."""
    lo, hi = np.zeros_like(h), h.copy()
    tolerance = 1e-10 * bend.pipe_radius
    w0 = _wall_distance(x0, bend, contact_radius)
    xh, _ = _etd_state(x0, v0, u0, c, lam, h)
    wh = _wall_distance(xh, bend, contact_radius)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = h * (-w0 / (wh - w0))
    t = np.where(np.isfinite(t) & (t > 0) & (t <= h), t, h)
    final = np.zeros(h.shape, bool)
    close = np.zeros(h.shape, bool)          # an iterate came within the distance tolerance
    best = hi.copy()
    for _ in range(iterations):
        xt, vt = _etd_state(x0, v0, u0, c, lam, t)
        w = _wall_distance(xt, bend, contact_radius)
        rate = np.sum(_wall_normal(xt, bend) * vt, axis=1)
        near = np.abs(w) <= tolerance
        best = np.where(near, t, best)
        close |= near
        final |= near & (np.abs(w) <= 1e-10 * h * np.abs(rate))
        if final.all():
            break
        out = w >= 0
        hi, lo = np.where(out, t, hi), np.where(out, lo, t)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - w / rate
        ok = np.isfinite(newton) & (newton >= lo) & (newton <= hi)
        # the bracket can span decades (a tangential start puts the regula-falsi point far
        # below the root, and Newton from above then only halves): its geometric middle,
        # wherever Newton would stay above twice that, or leaves the bracket
        middle = np.where(lo > 0, np.sqrt(lo * hi), 0.5 * (lo + hi))
        ok &= ~((lo > 0) & (newton > 2.0 * middle))
        t = np.where(final, t, np.where(ok, newton, middle))
        if np.all(final | (hi - lo <= 1e-12 * h)):
            break
    return np.where(close, best, hi)


def _row_norm(v):
    """Euclidean norm of each row of an (m, 3) array (np.linalg.norm(axis=1), 2.5× faster)."""
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def _wall_normal(x, bend):
    """Outward unit normal of the torus wall at points x."""
    X, Z, e_rho, _ = _local(x, bend)
    r = np.hypot(X, Z)
    r = np.where(r > 0, r, 1.0)
    n = (X / r)[..., None] * e_rho
    n[..., 2] += Z / r
    return n


def track_bend(radii, density, gas: BendGas, bend: BendGeometry, entry_speed, *,
               rebound: Rebound = Rebound(), drag: str = "schiller_naumann",
               rule: EntryRule = EntryRule(), step_length: float | None = None,
               samples: int = 96, max_impacts: int = 200, time_limit: float = 20.0) -> BendImpacts:
    """Follow particles of every radius from every entry point through one bend.

    Parameters
    ----------
    radii : array_like
        (n,) particle radii a (m), each below the pipe radius.
    density : float
        Particle density ρ_p (kg/m³).
    gas : BendGas
        The gas in the bend: speeds (m/s), viscosity (Pa s), density (kg/m³).
    bend : BendGeometry
        The bend: radii (m) and angle (rad).
    entry_speed : float or array_like
        Axial particle speed at the bend entry (m/s), one value or one per radius.
    rebound : Rebound, optional
        Restitution and friction at the wall.
    drag : str, optional
        'stokes' or 'schiller_naumann' (Re_p from the slip speed at each step).
    rule : EntryRule, optional
        Entry points over the cross-section.
    step_length : float, optional
        Path length per step (m); default σ/32.
    samples : int, optional
        Number of cross-sectional velocity samples over 3 nominal passage times (bend length
        over the slowest entry speed).
    max_impacts : int, optional
        Impacts followed per particle before it is stopped (an error is raised).
    time_limit : float, optional
        A particle still in the bend after this many nominal passage times (–) has stalled; it
        is stopped and counted with exit speed 0.

    Returns
    -------
    BendImpacts
        The impacts, exit states and velocity samples, in SI units.
    """
    a = positive_array("radii", radii)
    if a.ndim != 1:
        raise ParameterError("radii must be a 1-D array")
    if np.any(a >= bend.pipe_radius):
        bad = float(a[a >= bend.pipe_radius][0])
        raise ParameterError(f"particle radius {bad:.3g} m is not smaller than the pipe radius "
                             f"{bend.pipe_radius:.3g} m")
    check_positive("density", density)
    check_choice("drag", drag, DRAG_LAWS.names())
    v_in = np.broadcast_to(positive_array("entry_speed", entry_speed), a.shape).astype(float)
    step = bend.pipe_radius / 32 if step_length is None else check_positive("step_length",
                                                                             step_length)
    flight = _Flight(a, density, gas, bend, v_in, rebound, DRAG_LAWS[drag], rule, step,
                     samples, max_impacts, time_limit)
    while flight.active.any():
        flight.step()
    return flight.result()


class _Flight:
    """The particles of one bend in flight: every (size, entry) pair one particle,
    size-major, followed step by step (:meth:`step`: the drag step, the wall contacts, the
    sliding, the exits) until every one has left or stalled (:meth:`result`)."""

    def __init__(self, a, density, gas, bend, v_in, rebound, drag_factor, rule, step, samples,
                 max_impacts, time_limit):
        self.a, self.density, self.gas, self.bend, self.v_in = a, density, gas, bend, v_in
        self.rebound, self.drag_factor, self.step_path = rebound, drag_factor, step
        self.samples, self.max_impacts, self.time_limit = samples, max_impacts, time_limit
        s, theta, self.w_fine, self.w_coarse = rule.points()
        n, P = len(a), len(s)
        self.n, self.P = n, P
        self.size = size = np.repeat(np.arange(n), P)
        self.entry = entry = np.tile(np.arange(P), n)
        self.r_c = bend.pipe_radius - a[size]                       # centre at contact
        r0 = np.sqrt(s[entry]) * self.r_c * (1 - 1e-9)
        X0, Z0 = r0 * np.cos(theta[entry]), r0 * np.sin(theta[entry])
        M = n * P
        self.x = np.stack([bend.curvature_radius + X0, np.zeros(M), Z0], axis=1)
        self.v = np.zeros((M, 3))
        self.v[:, 1] = v_in[size]
        self.tau = relaxation_time(a, density, gas.viscosity)[size]
        self.t = np.zeros(M)
        self.active = np.ones(M, bool)
        self.on_wall = np.zeros(M, bool)
        self.first_contact = np.full(M, np.inf)
        self.exit_time = np.full(M, np.nan)
        self.exit_speed = np.zeros(M)
        self.exit_axial = np.zeros(M)
        self.max_speed = _row_norm(self.v)
        self.n_impacts = np.zeros(M, int)
        self.phi_acc = np.zeros(M)                     # bend angle reached (rad), unwrapped
        self.t_pass = bend.length / float(np.min(v_in))
        # samples over 3 nominal passages: particles slowed in the bend are still sampled
        self.sample_t = np.linspace(0.0, 3.0 * self.t_pass, samples)
        self.cross = np.full((M, samples, 2), np.nan)
        self.next_sample = np.zeros(M, int)
        self.log = {k: [] for k in ("particle", "normal_speed", "tangential_speed", "angle",
                                    "bend_angle", "wall_angle", "time")}
        self.slide_angle = np.full(M, np.nan)
        self.steps = 0
        self.a_p = a[size]

    def lam_of(self, u, vel, idx):
        """The drag rate λ (1/s) at the slip u − v of particles ``idx``."""
        gas = self.gas
        re = 2.0 * self.a_p[idx] * gas.density * _row_norm(u - vel) / gas.viscosity
        return self.drag_factor(re) / self.tau[idx]

    def record_samples(self, idx, t_old, t_new, x_old, v_old, c_old, lam_old, u_old):
        """Cross-sectional velocity at sample times within (t_old, t_new] (closed form)."""
        samples, sample_t, next_sample = self.samples, self.sample_t, self.next_sample
        while True:
            k = next_sample[idx]
            due = (k < samples) & (sample_t[np.minimum(k, samples - 1)] <= t_new)
            if not due.any():
                return
            j = idx[due]
            kk = k[due]
            dt = sample_t[kk] - t_old[due]
            xs, vs = _etd_state(x_old[due], v_old[due], u_old[due], c_old[due], lam_old[due],
                                np.maximum(dt, 0.0))
            _, _, e_rho, _ = _local(xs, self.bend)
            # free particles only: in flight before the first contact and between rebounds
            # (rebounding ones meet incoming ones); sliding ones belong to the strand
            susp = ~self.on_wall[j]
            vals = np.stack([np.sum(vs * e_rho, axis=1), vs[:, 2]], axis=1)
            self.cross[j, kk] = np.where(susp[:, None], vals, np.nan)
            next_sample[j] += 1

    def step(self):
        """One step of every particle still in the bend."""
        idx = np.nonzero(self.active)[0]
        self.steps += 1
        xn, vn, phi_new, cross_wall, gone = self._drag_step(idx)
        if cross_wall.any():
            self._wall_contacts(idx, np.nonzero(cross_wall)[0], xn, vn, phi_new)
        sliding = self.on_wall[idx] & ~gone
        if sliding.any():
            self._keep_on_wall(idx, np.nonzero(sliding)[0], xn, vn)
        self.x[idx], self.v[idx] = xn, vn
        self.phi_acc[idx] = phi_new
        self.max_speed[idx] = np.maximum(self.max_speed[idx], _row_norm(vn))
        stalled = self.t[idx] > self.time_limit * self.t_pass
        done = gone | stalled
        if done.any():
            self._leave(idx[done], gone[done])

    def _drag_step(self, idx):
        """The closed-form drag step of particles ``idx``, cut at a wall contact inside it:
        (positions, velocities, bend angles, which touched the wall, which left the bend)."""
        bend, gas = self.bend, self.gas
        xa, va = self.x[idx], self.v[idx]
        u0 = gas.velocity(xa, bend)
        # the step covers ``step`` of path at the faster of the particle and the gas it is
        # pulled to (a slow particle in fast gas would otherwise jump)
        speed = np.maximum(np.maximum(_row_norm(va), _row_norm(u0)),
                           1e-3 * max(gas.centreline_speed, 1e-9))
        h = self.step_path / speed
        lam0 = self.lam_of(u0, va, idx)
        zero = np.zeros_like(u0)
        xp, vp = _etd_state(xa, va, u0, zero, lam0, h)
        u1 = gas.velocity(xp, bend)
        c = (u1 - u0) / h[:, None]
        lam = 0.5 * (lam0 + self.lam_of(u1, vp, idx))
        xn, vn = _etd_state(xa, va, u0, c, lam, h)
        t_old = self.t[idx].copy()
        # wall contact inside the step (free particles): bisection on the closed form
        wn = _wall_distance(xn, bend, self.r_c[idx])
        cross_wall = (wn >= 0) & ~self.on_wall[idx]
        dt = h.copy()
        if cross_wall.any():
            j = np.nonzero(cross_wall)[0]
            dt[j] = _contact_time(xa[j], va[j], u0[j], c[j], lam[j], h[j], bend,
                                  self.r_c[idx[j]])
            xn[j], vn[j] = _etd_state(xa[j], va[j], u0[j], c[j], lam[j], dt[j])
        self.record_samples(idx, t_old, t_old + dt, xa, va, c, lam, u0)
        self.t[idx] = t_old + dt
        # bend exit (or back out through the entry)
        dphi = np.arctan2(xn[:, 1], xn[:, 0]) - np.arctan2(xa[:, 1], xa[:, 0])
        phi_new = self.phi_acc[idx] + (dphi + np.pi) % (2 * np.pi) - np.pi
        gone = (phi_new >= bend.angle) | (phi_new < -0.1)
        # particles that go past the exit in this step leave without their contact
        cross_wall &= ~gone
        return xn, vn, phi_new, cross_wall, gone

    def _wall_contacts(self, idx, j, xn, vn, phi_new):
        """The free particles ``idx[j]`` that reached the wall: an impact (logged, rebound)
        or, where the contact is sustained, the start of sliding."""
        bend, rebound, size, t = self.bend, self.rebound, self.size, self.t
        g = idx[j]
        nrm = _wall_normal(xn[j], bend)
        vel = vn[j]
        v_n = np.sum(vel * nrm, axis=1)
        v_t_vec = vel - v_n[:, None] * nrm
        v_t = _row_norm(v_t_vec)
        self.first_contact[g] = np.minimum(self.first_contact[g], t[g])
        impact = ~rebound.sustained(v_n, _row_norm(vel), size[g])
        if impact.any():
            ji, gi = j[impact], g[impact]
            vni, vti = v_n[impact], v_t[impact]
            log = self.log
            log["particle"].append(gi)
            log["normal_speed"].append(vni)
            log["tangential_speed"].append(vti)
            log["angle"].append(np.arctan2(vni, vti))
            log["bend_angle"].append(phi_new[ji])
            log["wall_angle"].append(_wall_angle(xn[ji], bend))
            log["time"].append(t[gi].copy())
            self.n_impacts[gi] += 1
            if np.any(self.n_impacts[gi] > self.max_impacts):
                raise RuntimeError(f"a particle made more than {self.max_impacts} wall impacts "
                                   "in one bend; raise max_impacts or check the rebound model")
            e_n = rebound.normal_coefficient(vni, size[gi])
            vt_new = _tangential(rebound, v_t_vec[impact], vti, (1 + e_n) * vni, rolling=True)
            vn[ji] = -e_n[:, None] * vni[:, None] * nrm[impact] + vt_new
            # restart strictly inside the wall
            xn[ji] -= 1e-9 * bend.pipe_radius * nrm[impact]
        slide = ~impact
        if slide.any():
            js = j[slide]
            vn[js] = _slide(rebound, vel[slide], v_t_vec[slide], v_t[slide], v_n[slide])
            self.on_wall[idx[js]] = True
            first = np.isnan(self.slide_angle[idx[js]])
            self.slide_angle[idx[js[first]]] = phi_new[js[first]]

    def _keep_on_wall(self, idx, j, xn, vn):
        """Sustained contact of the sliding particles ``idx[j]``: projected back onto the
        wall, the outward normal velocity removed; one that moved off the wall flies free."""
        bend = self.bend
        d = _wall_distance(xn[j], bend, self.r_c[idx[j]])
        nrm = _wall_normal(xn[j], bend)
        left = d < -1e-6 * bend.pipe_radius
        self.on_wall[idx[j[left]]] = False
        push = ~left & (d > 0)
        if push.any():
            jp = j[push]
            xn[jp] -= (d[push] + 1e-12 * bend.pipe_radius)[:, None] * nrm[push]
        v_n = np.sum(vn[j] * nrm, axis=1)
        out = ~left & (v_n > 0)
        if out.any():
            jo = j[out]
            vt_vec = vn[jo] - v_n[out, None] * nrm[out]
            vn[jo] = _slide(self.rebound, vn[jo], vt_vec, _row_norm(vt_vec), v_n[out])

    def _leave(self, g, gone):
        """Particles ``g`` are done: out of the bend (``gone``) or stalled (exit speed 0)."""
        self.active[g] = False
        self.exit_time[g] = np.where(gone, self.t[g], np.inf)
        _, _, _, e_phi = _local(self.x[g], self.bend)
        self.exit_speed[g] = np.where(gone, _row_norm(self.v[g]), 0.0)
        self.exit_axial[g] = np.where(gone, np.sum(self.v[g] * e_phi, axis=1), 0.0)

    def result(self) -> BendImpacts:
        """The impacts in time order per particle, the exit states and the samples."""
        log, size, entry = self.log, self.size, self.entry
        if log["particle"]:
            parts = np.concatenate(log["particle"])
            impacts = {k: np.concatenate(vals) for k, vals in log.items() if k != "particle"}
        else:
            parts = np.zeros(0, int)
            impacts = {k: np.zeros(0) for k in log if k != "particle"}
        order = np.zeros(parts.size, int)
        seen = {}
        for k, p_ in enumerate(parts):       # impacts are logged in time order per particle
            seen[p_] = seen.get(p_, 0) + 1
            order[k] = seen[p_]
        impacts.update(size=size[parts], entry=entry[parts], order=order)
        n, P, samples, a, bend, v_in = self.n, self.P, self.samples, self.a, self.bend, self.v_in
        suspended = np.isfinite(self.cross[..., 0])
        shape = (n, P)
        st = relaxation_time(a, self.density, self.gas.viscosity) * v_in / bend.curvature_radius
        bound = np.maximum(v_in, self.gas.max_speed)
        return BendImpacts(
            radii=a, bend=bend, impacts=impacts,
            first_contact_time=self.first_contact.reshape(shape),
            exit_time=self.exit_time.reshape(shape),
            exit_speed=self.exit_speed.reshape(shape),
            exit_axial_speed=self.exit_axial.reshape(shape), sample_times=self.sample_t,
            cross_velocity=np.nan_to_num(self.cross).reshape(n, P, samples, 2),
            suspended=suspended.reshape(n, P, samples), weights=self.w_fine,
            coarse_weights=self.w_coarse, entry_speed=v_in, speed_bound=bound,
            steps=self.steps, stokes_number=st, max_speed=self.max_speed.reshape(shape),
            slide_angle=self.slide_angle.reshape(shape))


def _wall_angle(x, bend):
    """Angle ϑ_w (rad) of wall points x (m) round the pipe's cross-section: 0 at the outer
    wall in the bend plane, ±π/2 on the binormal, ±π at the inner wall."""
    X = np.hypot(x[:, 0], x[:, 1]) - bend.curvature_radius
    return np.arctan2(x[:, 2], X)


def _slide(rebound: Rebound, velocity, vt_vec, vt, normal_speed):
    """Sustained contact: the wall turns the velocity into its tangent plane without work
    (|v| kept: the normal force of a curved wall is perpendicular to the motion), then sliding
    friction takes μ_w v_n, the normal speed the wall removed."""
    speed = _row_norm(velocity)
    with np.errstate(invalid="ignore", divide="ignore"):
        turned = vt_vec * np.where(vt > 0, speed / np.where(vt > 0, vt, 1.0), 0.0)[:, None]
    return _tangential(rebound, turned, np.where(vt > 0, speed, 0.0), np.clip(normal_speed, 0, None),
                       rolling=False)


def _tangential(rebound: Rebound, vt_vec, vt, normal_impulse, rolling):
    """Tangential velocity after a contact: Coulomb friction with the normal impulse (per
    mass, m/s), capped by the sphere's 2/7 rolling limit for impacts and by |v_t| (no
    reversal) for sliding; or the tangential restitution e_t."""
    if rebound.tangential == "restitution":
        return rebound.tangential_restitution * vt_vec
    cap = (2.0 / 7.0) * vt if rolling else vt
    loss = np.minimum(rebound.friction * normal_impulse, cap)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(vt > 0, 1.0 - loss / np.where(vt > 0, vt, 1.0), 1.0)
    return vt_vec * scale[:, None]


def first_contact_radau(radius, density, gas: BendGas, bend: BendGeometry, entry_speed,
                        entry_offset, *, drag="schiller_naumann", rtol=1e-10):
    """The independent check of :func:`track_bend`: one particle from the entry offset
    (X, Z) (m, from the centreline: outward, binormal) integrated by ``solve_ivp``'s Radau
    to the first wall contact or the bend exit. Returns (time (s), normal speed (m/s)), or
    (inf, nan) without contact.

    Parameters
    ----------
    radius : float
        Particle radius a (m).
    density : float
        Particle density ρ_p (kg/m³).
    gas : BendGas
        The gas in the bend.
    bend : BendGeometry
        The bend.
    entry_speed : float
        Axial speed at the entry (m/s).
    entry_offset : tuple of float
        (X, Z) entry position from the centreline (m): outward in the bend plane, binormal.
    drag : str, optional
        'stokes' or 'schiller_naumann'.
    rtol : float, optional
        Relative tolerance of the solve (–).

    Returns
    -------
    time : float
        Time of the first contact (s); inf without contact.
    normal_speed : float
        Normal speed at the contact (m/s); nan without contact.
    """
    from scipy.integrate import solve_ivp
    a = float(radius)
    tau = float(relaxation_time(a, density, gas.viscosity))
    factor = DRAG_LAWS[drag]
    rc = bend.pipe_radius - a

    def rhs(t, y):
        u = gas.velocity(y[None, :3], bend)[0]
        re = 2 * a * gas.density * np.linalg.norm(u - y[3:]) / gas.viscosity
        return np.concatenate([y[3:], float(factor(re)) * (u - y[3:]) / tau])

    def wall(t, y):
        return np.hypot(np.hypot(y[0], y[1]) - bend.curvature_radius, y[2]) - rc
    wall.terminal, wall.direction = True, 1

    def leave(t, y):
        return np.arctan2(y[1], y[0]) - bend.angle
    leave.terminal = True
    x0, z0 = entry_offset
    sol = solve_ivp(rhs, (0, 20 * bend.length / entry_speed),
                    [bend.curvature_radius + x0, 0, z0, 0, entry_speed, 0], method="Radau",
                    rtol=rtol, atol=rtol * 1e-3 * bend.pipe_radius, events=(wall, leave))
    if not sol.t_events[0].size:
        return np.inf, np.nan
    y = sol.y_events[0][0]
    return float(sol.t_events[0][0]), float(_wall_normal(y[None, :3], bend)[0] @ y[3:])
