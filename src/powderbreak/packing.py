r"""Packing fraction of a size distribution and the bulk density (docs/model.md §8, §9).

ρ_b = φ ρ_p, with φ from a packing model and ρ_p the particle (envelope) density. Spray-dried
particles hold occluded air, ρ_p = 1/(1/ρ_s + v_oa); a crack opens the vacuoles it cuts, so
with a fraction f_r of the air released, ρ_p = 1/((1 − f_r)/ρ_p,0 + f_r/ρ_s) (f_r from the
population balance: :func:`powderbreak.population.air_release`).

Models, a registry of :class:`PackingModel` (the plain function, the fractions it takes and
the fields of the powder, :class:`~powderbreak.parameters.Powder`, its parameters come from):

* ``linear`` (the default): the linear packing model of Yu, Zou & Standish, Ind. Eng. Chem.
  Res. 35 (1996) 3730 (after Westman 1936; Yu & Standish 1991). Sizes d_1 > d_2 > …,
  volume fractions X, monosized specific volumes V_i = 1/φ0,i::

      V = max_i V_i^T,   V_i^T = Σ_{j<i} [V_j − (V_j − 1) g(d_i/d_j)] X_j + V_i X_i
                                 + Σ_{j>i} V_j [1 − f(d_j/d_i)] X_j,
      f(r) = (1 − r)^3.3 + 2.8 r (1 − r)^2.7,   g(r) = (1 − r)^2 + 0.4 r (1 − r)^3.7,

  φ = 1/V. With 0 ≤ f, g ≤ 1 it keeps the Furnas bounds for every mixture and every cut into
  coarse (volume fraction y_c) and fine: φ ≤ φ(coarse)/y_c, φ ≤ 1/(y_c + y_f/φ(fine)), hence
  φ ≤ 1 − (1 − φ0)^n for n classes; at r → 0 it is Furnas's ideal mixture (Ind. Eng. Chem.
  23 (1931) 1052) and at r = 1 the monosized packing.
* ``de_larrard``: the compressible packing model (Concrete Mixture Proportioning, 1999),
  compaction index K (4.1 poured, 4.75 vibrated).
* ``ouchiyama_tanaka``: Ind. Eng. Chem. Fundam. 23 (1984) 490 (number fractions). Its
  published form exceeds the Furnas bounds at large size ratios (0.839 against a bound of
  0.632 for 95 % coarse, size ratio 0.1, φ0 = 0.6): it warns where it does so and is not
  the default.

Optional cohesion correction for fines, ε = ε0 + (1 − ε0) exp(−m Bo^{−n}) (Yu et al., Powder
Technol. 130 (2003) 70), Bo the van der Waals force over the weight.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ._validate import check_choice, check_positive, check_real
from .errors import ParameterError, ValidityWarning
from .geometry import sphere_volume
from .registry import Registry



@dataclass(frozen=True)
class PackingModel:
    """A registered packing model: its plain ``function`` ``φ(diameters, fractions,
    **parameters)``; the ``fractions`` it takes ("volume" or "number"); ``powder_fields``, the
    field of the powder (:class:`~powderbreak.parameters.Powder`) each keyword parameter is
    (keyword → field name); ``furnas_checked``: its result is compared with the Furnas bounds
    and warned where it exceeds them (a model known to break them); ``title`` for messages."""

    function: Callable[..., float]
    fractions: str = "volume"
    powder_fields: Mapping[str, str] = field(default_factory=dict)
    furnas_checked: bool = False
    title: str = ""

    def __post_init__(self):
        check_choice("PackingModel.fractions", self.fractions, ("volume", "number"))

    def parameters(self, powder) -> dict:
        """The keyword parameters of :attr:`function` from a powder (any object with the
        fields named in :attr:`powder_fields`)."""
        return {keyword: getattr(powder, name) for keyword, name in self.powder_fields.items()}


PACKING_MODELS: Registry[PackingModel] = Registry("packing model")


def _fractions(diameters, fractions):
    d = np.asarray(diameters, float)
    f = np.asarray(fractions, float)
    if d.shape != f.shape or d.ndim != 1 or d.size == 0:
        raise ParameterError("diameters and fractions must be 1-D arrays of one length ≥ 1")
    if np.any(f < 0) or f.sum() <= 0:
        raise ParameterError("fractions must be ≥ 0 with a positive sum")
    return d, f / f.sum()


def _filling(r):
    """f(r) of Yu, Zou & Standish (1996): the voids of the coarse filled by fines, r = d_f/d_c."""
    return (1 - r) ** 3.3 + 2.8 * r * (1 - r) ** 2.7


def _occupation(r):
    """g(r) of Yu, Zou & Standish (1996): the room coarse grains take among fines."""
    return (1 - r) ** 2 + 0.4 * r * (1 - r) ** 3.7


def linear_packing(diameters, volume_fractions, monosized=0.6):
    """φ of the linear packing model (module docstring); ``monosized`` φ0 (one value, or one
    per class) in (0, 1). One size gives φ0; volume fractions in.

    Parameters
    ----------
    diameters : array_like
        (n,) particle diameters (m); only their ratios count.
    volume_fractions : array_like
        (n,) volume fractions (–), ≥ 0; normalised to sum 1.
    monosized : float or array_like, optional
        Packing fraction φ0 of each size alone (–), one value or one per class, in (0, 1).

    Returns
    -------
    float
        Packing fraction φ (–).
    """
    d, x = _fractions(diameters, volume_fractions)
    phi0 = np.broadcast_to(np.asarray(monosized, float), d.shape)
    if np.any((phi0 <= 0) | (phi0 >= 1)):
        raise ParameterError(f"monosized = {monosized!r}: allowed range (0, 1)")
    order = np.argsort(-d, kind="stable")
    d, x, vol = d[order], x[order], 1.0 / phi0[order]
    ratio = np.minimum(d[None, :], d[:, None]) / np.maximum(d[None, :], d[:, None])   # ≤ 1
    n = len(d)
    larger = np.tri(n, k=-1, dtype=bool)          # [i, j]: j < i, d_j ≥ d_i
    smaller = larger.T
    terms = np.where(larger, vol[None, :] - (vol[None, :] - 1) * _occupation(ratio),
                     np.where(smaller, vol[None, :] * (1 - _filling(ratio)), vol[None, :]))
    return float(1.0 / np.max(terms @ x))


def furnas_bounds(model, diameters, volume_fractions, **options):
    """The tightest of the bounds any packing of the mixture must respect, for every cut of
    the sizes into coarse and fine: min over cuts of φ(coarse)/y_c and 1/(y_c + y_f/φ(fine)),
    the subsets packed by the same ``model`` (Furnas 1931; docs/model.md §9). Volume fractions in.

    Parameters
    ----------
    model : str
        Packing model name (:data:`PACKING_MODELS`) that packs the subsets.
    diameters : array_like
        (n,) particle diameters (m); only their ratios count.
    volume_fractions : array_like
        (n,) volume fractions (–).
    **options
        Options of the model, e.g. ``monosized`` φ0 (–).

    Returns
    -------
    float
        Upper bound of the packing fraction (–); inf for one size.
    """
    d, x = _fractions(diameters, volume_fractions)
    order = np.argsort(-d, kind="stable")
    d, x = d[order], x[order]
    mono = options.get("monosized")
    per_class = mono is not None and np.ndim(mono) > 0
    if per_class:
        mono = np.asarray(mono, float)[order]
    bound = np.inf
    for cut in range(1, len(d)):
        yc = x[:cut].sum()
        # a cut with nothing on one side bounds nothing (y_c may round to just below 1)
        if not (np.any(x[:cut] > 0) and np.any(x[cut:] > 0)):
            continue
        opts_c = dict(options, monosized=mono[:cut]) if per_class else options
        opts_f = dict(options, monosized=mono[cut:]) if per_class else options
        phi_c = packing_fraction(model, d[:cut], x[:cut], volume=True, **opts_c)
        phi_f = packing_fraction(model, d[cut:], x[cut:], volume=True, **opts_f)
        bound = min(bound, phi_c / yc, 1.0 / (yc + (1 - yc) / phi_f))
    return bound


def ouchiyama_tanaka(diameters, number_fractions, monosized=0.6):
    """φ of spheres with number fractions f_i, Ouchiyama & Tanaka (1984):
    φ = Σ D³f / [Σ (D − D̄)³ H f + (1/n̄) Σ ((D + D̄)³ − (D − D̄)³ H) f],
    n̄ = 1 + (4/13)(8φ0 − 1) D̄ Σ (D + D̄)² (1 − (3/8) D̄/(D + D̄)) f / Σ (D³ − (D − D̄)³ H) f,
    D̄ = Σ D f, H = 1 where D ≥ D̄. One size gives φ0.

    Parameters
    ----------
    diameters : array_like
        (n,) particle diameters (m); only their ratios count.
    number_fractions : array_like
        (n,) number fractions f_i (–); normalised to sum 1.
    monosized : float, optional
        Packing fraction φ0 of one size (–), in (0, 1).

    Returns
    -------
    float
        Packing fraction φ (–).
    """
    d, f = _fractions(diameters, number_fractions)
    phi0 = check_real("monosized", monosized, lower=0.0, upper=1.0)
    dm = float(np.sum(d * f))
    h = (d >= dm).astype(float)
    big = (d - dm) ** 3 * h
    nbar = 1 + 4 / 13 * (8 * phi0 - 1) * dm * np.sum((d + dm) ** 2 * (1 - 3 / 8 * dm / (d + dm)) * f) \
        / np.sum((d**3 - big) * f)
    return float(np.sum(d**3 * f) / (np.sum(big * f) + np.sum(((d + dm) ** 3 - big) * f) / nbar))


def virtual_packing(diameters, volume_fractions, residual=0.64):
    """de Larrard's virtual packing density γ = min_i γ_i with wall and loosening effects,
    a_ij = (1 − (1 − d_j/d_i)^{1.02})^{1/2}, b_ij = 1 − (1 − d_i/d_j)^{1.50}.

    Parameters
    ----------
    diameters : array_like
        (n,) particle diameters (m); only their ratios count.
    volume_fractions : array_like
        (n,) volume fractions y_i (–).
    residual : float or array_like, optional
        Residual packing density β_i of each size alone (–).

    Returns
    -------
    gamma : float
        Virtual packing density γ (–).
    diameters : ndarray
        The diameters sorted coarse to fine (m).
    fractions : ndarray
        The volume fractions in that order (–).
    residual : ndarray
        β_i in that order (–).
    partial : ndarray
        γ_i of each size dominant (–).
    """
    d, y = _fractions(diameters, volume_fractions)
    beta = np.broadcast_to(np.asarray(residual, float), d.shape)
    order = np.argsort(-d)
    d, y, beta = d[order], y[order], beta[order]
    gam = np.empty(len(d))
    for i in range(len(d)):
        s = 0.0
        for j in range(len(d)):
            if j < i:        # coarser: wall effect on i
                bij = 1 - (1 - d[i] / d[j]) ** 1.50
                s += (1 - beta[i] + bij * beta[i] * (1 - 1 / beta[j])) * y[j]
            elif j > i:      # finer: loosening effect on i
                aij = np.sqrt(1 - (1 - d[j] / d[i]) ** 1.02)
                s += (1 - aij * beta[i] / beta[j]) * y[j]
        gam[i] = beta[i] / (1 - s)
    return float(gam.min()), d, y, beta, gam


def compressible_packing(diameters, volume_fractions, residual=0.64, compaction=4.1):
    """φ of de Larrard's compressible packing model: K = Σ (y_i/β_i)/(1/φ − 1/γ_i).

    Parameters
    ----------
    diameters : array_like
        (n,) particle diameters (m); only their ratios count.
    volume_fractions : array_like
        (n,) volume fractions y_i (–).
    residual : float or array_like, optional
        Residual packing density β_i of each size alone (–).
    compaction : float, optional
        Compaction index K (–): 4.1 poured, 4.75 vibrated.

    Returns
    -------
    float
        Packing fraction φ (–).
    """
    K = check_positive("compaction", compaction)
    gamma, d, y, beta, gam = virtual_packing(diameters, volume_fractions, residual)
    keep = y > 0

    def index(phi):
        return np.sum((y[keep] / beta[keep]) / (1 / phi - 1 / gam[keep])) - K
    return float(brentq(index, 1e-6, gamma * (1 - 1e-12), xtol=1e-14))


PACKING_MODELS.register("linear", PackingModel(
    linear_packing, "volume", {"monosized": "monosized_packing"},
    title="the linear packing model"))
PACKING_MODELS.register("ouchiyama_tanaka", PackingModel(
    ouchiyama_tanaka, "number", {"monosized": "monosized_packing"}, furnas_checked=True,
    title="Ouchiyama–Tanaka"))
PACKING_MODELS.register("de_larrard", PackingModel(
    compressible_packing, "volume", {"residual": "residual_packing",
                                     "compaction": "compaction_index"},
    title="de Larrard's compressible packing model"))


def packing_fraction(model, diameters, fractions, *, volume=False, **options):
    """φ of the registered ``model`` (a name of :data:`PACKING_MODELS`); number fractions in
    (``volume=True``: volume fractions), converted to what the model takes. A model that
    breaks the Furnas bounds (Ouchiyama–Tanaka) warns
    :class:`~powderbreak.errors.ValidityWarning` where its result exceeds them.

    Parameters
    ----------
    model : str
        A name of :data:`PACKING_MODELS`: 'linear', 'de_larrard' or 'ouchiyama_tanaka'.
    diameters : array_like
        (n,) particle diameters (m); only their ratios count.
    fractions : array_like
        (n,) number fractions (–), or volume fractions with ``volume=True``.
    volume : bool, optional
        ``fractions`` are volume fractions.
    **options
        The model's keyword parameters: ``monosized`` φ0 (–), ``residual`` β (–),
        ``compaction`` K (–).

    Returns
    -------
    float
        Packing fraction φ (–).

    Warns
    -----
    ValidityWarning
        Where the model exceeds the Furnas bound of the mixture.
    """
    d, f = _fractions(diameters, fractions)
    spec = PACKING_MODELS[model]
    by_number = spec.fractions == "number"
    if by_number:
        given = f / d**3 if volume else f
    else:
        given = f if volume else f * d**3
    phi = spec.function(d, given, **options)
    if spec.furnas_checked and len(d) > 1:
        y = given * d**3 if by_number else given
        bound = furnas_bounds("linear", d, y / y.sum(), **options)
        if phi > bound * (1 + 1e-9):
            warnings.warn(f"{spec.title} gives φ = {phi:.4g} above the Furnas bound "
                          f"{bound:.4g} of this mixture (its published form fails at large "
                          "size ratios); use packing_model = 'linear'", ValidityWarning,
                          stacklevel=2)
    return phi


def particle_density(solid_density, occluded_air, released_fraction=0.0):
    """ρ_p (kg/m³) = 1/((1 − f_r)/ρ_p,0 + f_r/ρ_s), ρ_p,0 = 1/(1/ρ_s + v_oa); v_oa in m³/kg,
    f_r the fraction of the occluded air released (the broken fraction f_b where every crack
    opens all of a particle's air; :func:`powderbreak.population.air_release`).

    Parameters
    ----------
    solid_density : float
        Solid (skeletal) density ρ_s (kg/m³).
    occluded_air : float
        Occluded air volume v_oa (m³/kg), ≥ 0.
    released_fraction : float or array_like, optional
        Released fraction of the occluded air f_r (–), clipped to [0, 1].

    Returns
    -------
    float or ndarray
        Particle (envelope) density ρ_p (kg/m³).
    """
    rho_s = check_positive("solid_density", solid_density)
    v = check_real("occluded_air", occluded_air, lower=0.0, lower_open=False)
    fr = np.clip(np.asarray(released_fraction, float), 0.0, 1.0)
    rho0 = 1.0 / (1.0 / rho_s + v)
    return 1.0 / ((1.0 - fr) / rho0 + fr / rho_s)


def bond_number(diameters, solid_density, hamaker=8.6e-20, separation=4e-10, gravity=9.81):
    """Granular Bond number: van der Waals force A d/(24 z0²) over the weight (π/6) d³ ρ g.

    Parameters
    ----------
    diameters : float or array_like
        Particle diameter d (m).
    solid_density : float
        Particle density ρ (kg/m³).
    hamaker : float, optional
        Hamaker constant A (J).
    separation : float, optional
        Contact separation z0 (m).
    gravity : float, optional
        Gravitational acceleration g (m/s²).

    Returns
    -------
    float or ndarray
        Bond number Bo (–).
    """
    d = np.asarray(diameters, float)
    return (hamaker * d / (24 * separation**2)) / (sphere_volume(d / 2) * solid_density * gravity)


def cohesive_porosity(porosity, bond, m=1.0, n=0.25):
    """ε = ε0 + (1 − ε0) exp(−m Bo^{−n}) (Yu et al. 2003); m, n are fitted inputs.

    Parameters
    ----------
    porosity : float or array_like
        Porosity ε0 without cohesion (–).
    bond : float or array_like
        Bond number Bo (–).
    m : float, optional
        Fitted coefficient (–).
    n : float, optional
        Fitted exponent (–).

    Returns
    -------
    float or ndarray
        Porosity ε with cohesion (–).
    """
    e0 = np.asarray(porosity, float)
    return e0 + (1 - e0) * np.exp(-m * np.asarray(bond, float) ** (-n))
