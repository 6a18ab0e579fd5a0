"""Particle size distributions in: lognormal, Rosin–Rammler, or a laser-diffraction CSV.

All return number densities per pivot on a given radius grid, normalised to a solids volume
fraction, or the volume fractions per bin; sizes in the CSV are diameters in µm as exported by
laser diffraction, with either volume % per class or cumulative volume %.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from scipy.special import erf

from ._validate import check_positive, check_real
from .errors import ParameterError


def bin_edges(radii):
    """Cell edges (m) between geometric pivots (geometric midpoints, end cells mirrored)."""
    a = np.asarray(radii, float)
    if a.size == 1:
        return np.array([a[0] / 1.1, a[0] * 1.1])
    mid = np.sqrt(a[1:] * a[:-1])
    return np.concatenate([[a[0] ** 2 / mid[0]], mid, [a[-1] ** 2 / mid[-1]]])


def lognormal_volume(radii, median_diameter, geometric_std):
    """Volume fraction per bin of a lognormal volume distribution of diameters (median m)."""
    check_positive("median_diameter", median_diameter)
    s = np.log(check_real("geometric_std", geometric_std, lower=1.0))
    d = 2 * bin_edges(radii)
    cdf = 0.5 * (1 + erf(np.log(d / median_diameter) / (np.sqrt(2) * s)))
    return np.diff(cdf)


def rosin_rammler_volume(radii, characteristic_diameter, spread):
    """Volume fraction per bin, cumulative 1 − exp(−(d/d63)^n) (Rosin & Rammler 1933)."""
    check_positive("characteristic_diameter", characteristic_diameter)
    check_positive("spread", spread)
    d = 2 * bin_edges(radii)
    return np.diff(1 - np.exp(-(d / characteristic_diameter) ** spread))


def read_laser_diffraction(path, radii, tolerance=1.0):
    """Volume fraction per bin from a CSV with header ``size_um`` and ``volume_percent`` (per
    class, classes ending at the size) or ``cumulative_percent``.

    Validated: sizes increasing and positive, values non-negative (cumulative
    non-decreasing), totals 100 % within ``tolerance`` %; otherwise a :class:`ParameterError`
    naming the file and line.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"size distribution file {str(path)!r} does not exist")
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ParameterError(f"{path}: empty file")
    header = [h.strip().lower() for h in rows[0]]
    kind = next((k for k in ("volume_percent", "cumulative_percent") if k in header), None)
    if "size_um" not in header or kind is None:
        raise ParameterError(f"{path}, line 1: header must name 'size_um' and one of "
                             f"'volume_percent', 'cumulative_percent'; got {rows[0]}")
    i_size, i_val = header.index("size_um"), header.index(kind)
    sizes, values = [], []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        try:
            size, value = float(row[i_size]), float(row[i_val])
        except (ValueError, IndexError):
            raise ParameterError(f"{path}, line {line}: expected two numbers, got {row}") from None
        if not np.isfinite(size) or size <= 0:
            raise ParameterError(f"{path}, line {line}: size {size!r} µm must be > 0")
        if sizes and size <= sizes[-1]:
            raise ParameterError(f"{path}, line {line}: sizes must increase ({size:g} after "
                                 f"{sizes[-1]:g} µm)")
        if not np.isfinite(value) or value < 0:
            raise ParameterError(f"{path}, line {line}: {kind} {value!r} must be ≥ 0")
        if kind == "cumulative_percent" and values and value < values[-1] - 1e-9:
            raise ParameterError(f"{path}, line {line}: cumulative % falls ({value:g} after "
                                 f"{values[-1]:g})")
        sizes.append(size)
        values.append(value)
    if len(sizes) < 2:
        raise ParameterError(f"{path}: at least two size classes are needed")
    cum = np.cumsum(values) if kind == "volume_percent" else np.array(values)
    if abs(cum[-1] - 100.0) > tolerance:
        raise ParameterError(f"{path}: the volume totals {cum[-1]:.4g} %, not 100 % within "
                             f"{tolerance:g} %")
    d_edges = 2 * bin_edges(radii) * 1e6          # µm
    cdf = np.interp(np.log(d_edges), np.log(sizes), cum / cum[-1], left=0.0, right=1.0)
    return np.diff(cdf)


def number_from_volume(radii, volume_fractions, solids_volume_fraction=1.0):
    """N_i (1/m³) with Σ N_i v_i = φ_s, from volume fractions per bin."""
    y = np.asarray(volume_fractions, float)
    if y.sum() <= 0:
        raise ParameterError("the size distribution is empty: no volume in any size class")
    v = 4.0 / 3.0 * np.pi * np.asarray(radii, float) ** 3
    return solids_volume_fraction * (y / y.sum()) / v


def mean_diameters(radii, number):
    """(D[4,3], d50 by volume) in m."""
    d = 2 * np.asarray(radii, float)
    n = np.asarray(number, float)
    d43 = float(np.sum(n * d**4) / np.sum(n * d**3))
    vol = n * d**3
    cum = np.concatenate([[0.0], np.cumsum(vol) / vol.sum()])     # at the bin edges
    d50 = float(np.exp(np.interp(0.5, cum, np.log(2 * bin_edges(radii)))))
    return d43, d50
