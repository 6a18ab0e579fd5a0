r"""Collisions between drifting particles and the rate of those that fracture (report §6).

On a size grid a_i with number fractions n_i (Σ n_i = 1) and total number density N (1/m³),
particles of sizes a and α drifting at ξ̇(a), ξ̇(α) collide per unit volume and time at

    N² n(a) n(α) K(a, α),   K = π (a + α)² |ξ̇(a) − ξ̇(α)|    (m³/s, the collision kernel)

With impact parameter b and s = (b/(a + α))² uniform on [0, 1] the energy released is
E_r = ½ m*(ξ̇(a) − ξ̇(α))² (1 − s); particle a receives the share f(a, α) E_r, the report's
mass-proportional split m(a)/(m(a) + m(α)) (6.1)–(6.2) or another rule. With P_b(E; a, α) the
probability that an energy E breaks particle a, the fractures of size a per volume and time
are (the report's (6.3), garbled in print, corrected in MODEL.md §6)

    F(a) = N² π n(a) Σ_α (a + α)² |ξ̇(a) − ξ̇(α)| n(α) ∫0^1 P_b(f E_max (1 − s); a, α) ds

and the selection rate (fractures per particle and second) is S(a) = F(a)/(N n(a)). For a
sharp threshold P_b = H(E − E_c) the inner integral is max(0, 1 − E_c/(f E_max)) exactly;
the Weibull and Vogel–Peukert models have closed forms too ((1/E)∫0^E P de, an incomplete
gamma function and an exponential); Gauss–Legendre quadrature in s is the generic route.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import check_choice, check_positive, check_real
from .errors import ParameterError
from .hertz import reduced_mass, sphere_mass
from .registry import Registry


def collision_kernel(radii, drift):
    """K_ij = π (a_i + a_j)² |ξ̇_i − ξ̇_j| (m³/s) for radii (m) and drift velocities (m/s)."""
    a = np.asarray(radii, float)
    v = np.asarray(drift, float)
    return np.pi * (a[:, None] + a[None, :]) ** 2 * np.abs(v[:, None] - v[None, :])


def impact_energy(radii, drift, density):
    """E_max,ij = ½ m*_ij (ξ̇_i − ξ̇_j)² (J), the head-on (s = 0) energy released."""
    m = sphere_mass(np.asarray(radii, float), density)
    v = np.asarray(drift, float)
    return 0.5 * reduced_mass(m[:, None], m[None, :]) * (v[:, None] - v[None, :]) ** 2


# --- energy split rules: the share of E_r that particle i receives ------------------------------

SPLIT_RULES: Registry = Registry("energy split rule")


@SPLIT_RULES.register("mass")
def mass_split(radii, density, compliance=None):
    """m_i/(m_i + m_j): the report's mass-proportional split (6.1)–(6.2)."""
    m = sphere_mass(np.asarray(radii, float), density)
    return m[:, None] / (m[:, None] + m[None, :])


@SPLIT_RULES.register("equal")
def equal_split(radii, density, compliance=None):
    """½ each."""
    n = len(radii)
    return np.full((n, n), 0.5)


@SPLIT_RULES.register("compliance")
def compliance_split(radii, density, compliance=None):
    """c_i/(c_i + c_j) with c = (1 − ν²)/E of each particle: in a Hertz contact each body
    stores elastic energy in proportion to its compliance (½ for one material)."""
    n = len(radii)
    c = np.ones(n) if compliance is None else np.broadcast_to(np.asarray(compliance, float), (n,))
    return c[:, None] / (c[:, None] + c[None, :])


# --- breakage probability models ---------------------------------------------------------------

@dataclass(frozen=True)
class BreakageModel:
    """P_b(E; i, j): probability that energy E (J) breaks particle i in a collision with j.

    ``probability(energy, radii, mass)`` takes energies of shape (n, n, …) broadcast against
    the pair grid; ``critical`` (n, n) is used by the sharp threshold only.
    """

    name: str
    source: str
    parameters: dict

    def probability(self, energy, radii, masses, critical=None):
        return BREAKAGE_MODELS[self.name][0](energy, radii, masses, critical, **self.parameters)

    def mean_probability(self, energy, radii, masses):
        """∫0^1 P(E(1 − s)) ds = (1/E)∫0^E P de in closed form, or ``None`` where the model
        has none (then Gauss–Legendre quadrature in s is used)."""
        exact = BREAKAGE_MODELS[self.name][2]
        return None if exact is None else exact(energy, radii, masses, **self.parameters)

    @property
    def sharp(self) -> bool:
        return self.name == "threshold"


def _threshold(energy, radii, masses, critical):
    return (energy >= critical[(...,) + (None,) * (energy.ndim - 2)]).astype(float)


def _weibull(energy, radii, masses, critical, median_energy, reference_radius, modulus,
             size_exponent):
    e50 = median_energy * (np.asarray(radii) / reference_radius) ** size_exponent
    e50 = e50[:, None][(...,) + (None,) * (energy.ndim - 2)]
    return 1.0 - np.exp(-np.log(2.0) * (energy / e50) ** modulus)


def _vogel_peukert(energy, radii, masses, critical, f_mat, x_w_min, impacts=1):
    size = 2.0 * np.asarray(radii)[:, None][(...,) + (None,) * (energy.ndim - 2)]
    mass = np.asarray(masses)[:, None][(...,) + (None,) * (energy.ndim - 2)]
    w = energy / mass                                          # J/kg
    return np.clip(1.0 - np.exp(-f_mat * size * impacts * (w - x_w_min / size)), 0.0, 1.0)


def _weibull_mean(energy, radii, masses, median_energy, reference_radius, modulus,
                  size_exponent):
    """(1/E) ∫0^E P de exactly: 1 − Γ(1/m) P(1/m, c E^m)/(m c^{1/m} E), c = ln2/E50^m."""
    from scipy.special import gamma, gammainc
    e50 = (median_energy * (np.asarray(radii) / reference_radius) ** size_exponent)[:, None]
    c = np.log(2.0) / e50**modulus
    k = 1.0 / modulus
    with np.errstate(divide="ignore", invalid="ignore"):
        out = 1.0 - gamma(k) * gammainc(k, c * energy**modulus) / (modulus * c**k * energy)
    return np.where(energy > 0, out, 0.0)


def _vogel_peukert_mean(energy, radii, masses, f_mat, x_w_min, impacts=1):
    """(1/E) ∫0^E P de exactly, with e_min = m x W_min / x and rate f_Mat x k / m per joule."""
    size = 2.0 * np.asarray(radii)[:, None]
    mass = np.asarray(masses)[:, None]
    e_min = mass * x_w_min / size
    rate = f_mat * size * impacts / mass
    over = np.clip(energy - e_min, 0.0, None)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (over + np.expm1(-rate * over) / rate) / energy
    return np.where(energy > 0, out, 0.0)


BREAKAGE_MODELS: Registry = Registry("breakage model")
BREAKAGE_MODELS.register("threshold", (_threshold, "sharp threshold at the critical energy, "
                                       "Hertz (5.8) or its finite-element correction", None))
BREAKAGE_MODELS.register("weibull", (_weibull, "Weibull strength with a size effect: "
                                     "P = 1 − exp(−ln2 (E/E50)^m), E50 ∝ a^q (Weibull 1951; "
                                     "Tavares & King, Int. J. Miner. Process. 54 (1998) 1)",
                                     _weibull_mean))
BREAKAGE_MODELS.register("vogel_peukert", (_vogel_peukert, "Vogel & Peukert, Powder Technol. "
                                           "129 (2003) 101; Chem. Eng. Sci. 60 (2005) 5164: "
                                           "P = 1 − exp(−f_Mat x k (W_m,kin − W_m,min))",
                                           _vogel_peukert_mean))

_DEFAULT_PARAMETERS = {
    "threshold": {},
    "weibull": {"median_energy": 1e-9, "reference_radius": 5e-5, "modulus": 2.0,
                "size_exponent": 3.0},
    "vogel_peukert": {"f_mat": 1.0, "x_w_min": 1e-3, "impacts": 1},
}


def breakage_model(name="threshold", **parameters) -> BreakageModel:
    """A breakage model by registry name with its parameters (defaults are placeholders:
    there are no trustworthy published values for infant formula; set them)."""
    check_choice("breakage model", name, BREAKAGE_MODELS.names())
    params = dict(_DEFAULT_PARAMETERS[name])
    unknown = set(parameters) - set(params)
    if unknown:
        raise ParameterError(f"breakage model {name!r}: unknown parameters {sorted(unknown)}; "
                             f"allowed {sorted(params)}")
    params.update(parameters)
    for key, value in params.items():
        check_real(f"{name}.{key}", value, lower=0.0, lower_open=key != "x_w_min")
    return BreakageModel(name, BREAKAGE_MODELS[name][1], params)


# --- the fracture rate -------------------------------------------------------------------------

@dataclass(frozen=True)
class CollisionStatistics:
    """Pair quantities on the size grid (SI): kernel K (m³/s), head-on energy E_max (J),
    split f, and the breakage integral I_ij = ∫0^1 P_b(f E_max (1 − s)) ds (–)."""

    radii: np.ndarray
    kernel: np.ndarray
    energy: np.ndarray
    split: np.ndarray
    breakage: np.ndarray

    def selection_rate(self, number_density):
        """S_i = Σ_j K_ij I_ij N_j (1/s) for number densities per bin N_j (1/m³)."""
        return (self.kernel * self.breakage) @ np.asarray(number_density, float)

    def fracture_rate(self, number_density):
        """F_i = N_i S_i: fractures of size i per m³ and second."""
        n = np.asarray(number_density, float)
        return n * self.selection_rate(n)

    def collision_rate(self, number_density):
        """C_ij = N_i N_j K_ij: collisions between bins i and j per m³ and second."""
        n = np.asarray(number_density, float)
        return n[:, None] * n[None, :] * self.kernel


def collision_statistics(radii, drift, density, critical_energy=None, model=None,
                         split="mass", quadrature=0, compliance=None) -> CollisionStatistics:
    """Build the pair quantities of the module docstring.

    Parameters
    ----------
    radii : size grid (m).   drift : drift velocity per size (m/s).   density : ρ_p (kg/m³).
    critical_energy : E_c (J) per pair (n, n), needed by the sharp threshold.
    model : a :class:`BreakageModel` (default the sharp threshold).
    split : 'mass' (the report's), 'equal' or 'compliance'.
    quadrature : 0 (default) for the models' closed-form inner integral (1/E)∫0^E P de, or
        a number of Gauss–Legendre points in s (the generic route, and a cross-check).
    """
    a = np.asarray(radii, float)
    v = np.asarray(drift, float)
    if a.shape != v.shape or a.ndim != 1:
        raise ParameterError(f"radii and drift must be 1-D of one length, got {a.shape} and {v.shape}")
    check_positive("density", density)
    model = breakage_model() if model is None else model
    K = collision_kernel(a, v)
    e_max = impact_energy(a, v, density)
    f = SPLIT_RULES[split](a, density, compliance)
    received = f * e_max
    masses = sphere_mass(a, density)
    if model.sharp:
        if critical_energy is None:
            raise ParameterError("the threshold model needs critical_energy (J) per pair")
        ec = np.broadcast_to(np.asarray(critical_energy, float), K.shape)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            integral = np.where(received > 0, np.clip(1.0 - ec / received, 0.0, 1.0), 0.0)
    else:
        integral = None if quadrature else model.mean_probability(received, a, masses)
        if integral is None:
            s, w = np.polynomial.legendre.leggauss(quadrature or 16)
            s, w = 0.5 * (s + 1.0), 0.5 * w
            energies = received[..., None] * (1.0 - s)
            integral = model.probability(energies, a, masses) @ w
    return CollisionStatistics(a, K, e_max, f, integral)

