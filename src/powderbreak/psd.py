"""Particle size distributions in: lognormal, Rosin–Rammler, or a laser-diffraction CSV.

All return number densities per pivot on a given radius grid, normalised to a solids volume
fraction, or the volume fractions per bin; size-distribution files (diameters in µm, volume %
per class or cumulative, as laser diffraction exports them) are read by
:mod:`powderbreak.psd_files`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.special import erf

from ._validate import check_positive, check_real
from .errors import ParameterError
from .geometry import sphere_volume
from .registry import ModelSpec, Registry, check_parameters, parameter


def bin_edges(radii):
    """Cell edges (m) between geometric pivots (geometric midpoints, end cells mirrored).

    Parameters
    ----------
    radii : array_like
        (n,) pivot radii (m), increasing geometrically.

    Returns
    -------
    ndarray
        (n + 1,) edge radii (m).
    """
    a = np.asarray(radii, float)
    if a.size == 1:
        return np.array([a[0] / 1.1, a[0] * 1.1])
    mid = np.sqrt(a[1:] * a[:-1])
    return np.concatenate([[a[0] ** 2 / mid[0]], mid, [a[-1] ** 2 / mid[-1]]])


def lognormal_volume(radii, median_diameter, geometric_std):
    """Volume fraction per bin of a lognormal volume distribution of diameters (median m).

    Parameters
    ----------
    radii : array_like
        (n,) pivot radii (m), increasing geometrically.
    median_diameter : float
        Volume median diameter (m), > 0.
    geometric_std : float
        Geometric standard deviation (–), > 1.

    Returns
    -------
    ndarray
        (n,) volume fraction per bin (–); sums to less than 1 where the tails fall outside.
    """
    check_positive("median_diameter", median_diameter)
    s = np.log(check_real("geometric_std", geometric_std, lower=1.0))
    d = 2 * bin_edges(radii)
    cdf = 0.5 * (1 + erf(np.log(d / median_diameter) / (np.sqrt(2) * s)))
    return np.diff(cdf)


def rosin_rammler_volume(radii, characteristic_diameter, spread):
    """Volume fraction per bin, cumulative 1 − exp(−(d/d63)^n) (Rosin & Rammler 1933).

    Parameters
    ----------
    radii : array_like
        (n,) pivot radii (m), increasing geometrically.
    characteristic_diameter : float
        d63 (m), > 0.
    spread : float
        Spread n (–), > 0.

    Returns
    -------
    ndarray
        (n,) volume fraction per bin (–).
    """
    check_positive("characteristic_diameter", characteristic_diameter)
    check_positive("spread", spread)
    d = 2 * bin_edges(radii)
    return np.diff(1 - np.exp(-(d / characteristic_diameter) ** spread))


# --- the distributions a scene may name: one registration each ---------------------------------
# The spec's parameters class is the one table of defaults and ranges; stage inlet_psd takes
# its options from it.

@dataclass(frozen=True)
class LognormalParameters:
    """Lognormal by volume: median diameter d50 (m), geometric standard deviation σ_g (–)."""

    median_diameter: float = parameter(2e-4, lower=0.0, lower_open=True, upper=0.2, unit="m",
                                       doc="lognormal: volume median diameter")
    geometric_std: float = parameter(1.6, lower=1.0, lower_open=True, upper=20.0,
                                     doc="lognormal: σ_g")

    def __post_init__(self):
        check_parameters(self)


@dataclass(frozen=True)
class RosinRammlerParameters:
    """Rosin–Rammler: characteristic diameter d63 (m), spread n (–)."""

    characteristic_diameter: float = parameter(2.5e-4, lower=0.0, lower_open=True, upper=0.2,
                                               unit="m", doc="Rosin–Rammler d63")
    spread: float = parameter(2.5, lower=0.0, lower_open=True, upper=50.0, doc="Rosin–Rammler n")

    def __post_init__(self):
        check_parameters(self)


@dataclass(frozen=True)
class FileParameters:
    """A size-distribution file: the strict CSV or an instrument export."""

    csv_file: str = parameter("", file=True, doc="size-distribution file (the strict CSV or an "
                                                 "instrument export), relative to the scene file")
    csv_size_convention: str = parameter(
        "upper", choices=("upper", "lower", "mid"),
        doc="what a size column whose header does not say stands for: the class's upper bound "
            "(Malvern, Sympatec x0), its lower bound, or its midpoint")


@dataclass(frozen=True, kw_only=True)
class DistributionSpec(ModelSpec):
    """A registered size distribution: ``volume(radii, p)`` gives the volume fraction per bin
    of the radii (m) for parameters p (an instance of ``parameters``)."""

    kind: ClassVar[str] = "size distribution"

    volume: Callable


DISTRIBUTIONS: Registry[DistributionSpec] = Registry("size distribution")

DISTRIBUTIONS.add(DistributionSpec(
    name="lognormal", parameters=LognormalParameters,
    volume=lambda radii, p: lognormal_volume(radii, p.median_diameter, p.geometric_std),
    source="lognormal volume distribution of diameters"))
DISTRIBUTIONS.add(DistributionSpec(
    name="rosin_rammler", parameters=RosinRammlerParameters,
    volume=lambda radii, p: rosin_rammler_volume(radii, p.characteristic_diameter, p.spread),
    source="Rosin & Rammler, J. Inst. Fuel 7 (1933) 29"))
DISTRIBUTIONS.add(DistributionSpec(
    name="csv", parameters=FileParameters,
    volume=lambda radii, p: read_laser_diffraction(p.csv_file, radii,
                                                   size_convention=p.csv_size_convention),
    source="a size-distribution file (powderbreak.psd_files)"))


def volume_fractions(name, radii, **parameters):
    """Volume fraction per bin of the radii of the distribution ``name``.

    Parameters
    ----------
    name : str
        A name of :data:`DISTRIBUTIONS`.
    radii : array_like
        (n,) bin radii (m).
    **parameters
        Fields of the distribution's parameters class (SI units, as the class states).

    Returns
    -------
    ndarray
        (n,) volume fraction in each bin (–); the part of the distribution outside the
        grid is not in them.
    """
    spec = DISTRIBUTIONS[name]
    return spec.volume(radii, spec.make_parameters(**parameters))


def number_from_volume(radii, volume_fractions, solids_volume_fraction=1.0):
    """N_i (1/m³) with Σ N_i v_i = φ_s, from volume fractions per bin.

    Parameters
    ----------
    radii : array_like
        (n,) pivot radii (m), increasing geometrically.
    volume_fractions : array_like
        (n,) volume fraction per bin (–); normalised to sum 1.
    solids_volume_fraction : float, optional
        Solids volume per unit volume φ_s (–).

    Returns
    -------
    ndarray
        (n,) number density N_i (1/m³).
    """
    y = np.asarray(volume_fractions, float)
    if y.sum() <= 0:
        raise ParameterError("the size distribution is empty: no volume in any size class")
    v = sphere_volume(radii)
    return solids_volume_fraction * (y / y.sum()) / v


def mean_diameters(radii, number):
    """(D[4,3], d50 by volume) in m.

    Parameters
    ----------
    radii : array_like
        (n,) pivot radii (m), increasing geometrically.
    number : array_like
        (n,) number per bin (any unit, e.g. 1/m³).

    Returns
    -------
    d43 : float
        Volume-weighted mean diameter D[4,3] (m).
    d50 : float
        Volume median diameter (m).
    """
    d = 2 * np.asarray(radii, float)
    n = np.asarray(number, float)
    d43 = float(np.sum(n * d**4) / np.sum(n * d**3))
    vol = n * d**3
    cum = np.concatenate([[0.0], np.cumsum(vol) / vol.sum()])     # at the bin edges
    d50 = float(np.exp(np.interp(0.5, cum, np.log(2 * bin_edges(radii)))))
    return d43, d50
