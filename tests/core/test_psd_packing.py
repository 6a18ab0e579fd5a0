"""Size distributions in, packing fractions and the bulk density."""

from pathlib import Path

import numpy as np
import pytest

from powderbreak import packing as pk
from powderbreak import psd
from powderbreak.errors import ParameterError

BAD = {"decreasing": "line 3: sizes must increase", "negative": "line 3: volume_percent -5",
       "header": "line 1: header must name 'size_um'", "total": "totals 80 %",
       "text": "line 3: expected two numbers", "cumulative_falls": "line 4: cumulative % falls",
       "single": "at least two size classes", "empty": "empty file",
       "zero_size": "line 2: size 0.0 µm must be > 0"}
RADII = np.geomspace(5e-6, 5e-4, 41)


@pytest.mark.parametrize("name, words", BAD.items())
def test_broken_csv_files_give_clear_errors(name, words):
    path = Path(__file__).parent / "psd_bad" / f"{name}.csv"
    with pytest.raises(ParameterError) as err:
        psd.read_laser_diffraction(path, RADII)
    assert words in str(err.value) and name in str(err.value)


def test_good_csv_round_trips(tmp_path):
    y = psd.lognormal_volume(RADII, 2e-4, 1.6)
    edges_um = 2e6 * psd.bin_edges(RADII)
    lines = ["size_um,volume_percent"] + [f"{d:.10g},{100 * v / y.sum():.12g}"
                                          for d, v in zip(edges_um[1:], y)]
    (tmp_path / "ok.csv").write_text("\n".join(lines) + "\n")
    back = psd.read_laser_diffraction(tmp_path / "ok.csv", RADII)
    np.testing.assert_allclose(back, y / y.sum(), atol=1e-12)
    cum = np.cumsum(100 * y / y.sum())
    (tmp_path / "cum.csv").write_text("size_um,cumulative_percent\n" + "\n".join(
        f"{d:.10g},{c:.12g}" for d, c in zip(edges_um[1:], cum)) + "\n")
    np.testing.assert_allclose(psd.read_laser_diffraction(tmp_path / "cum.csv", RADII), back, atol=1e-12)


def test_distributions_and_means():
    y = psd.lognormal_volume(RADII, 2e-4, 1.6)
    n = psd.number_from_volume(RADII, y, 0.01)
    assert np.sum(n * 4 / 3 * np.pi * RADII**3) == pytest.approx(0.01, rel=1e-12)
    d43, d50 = psd.mean_diameters(RADII, n)
    assert d50 == pytest.approx(2e-4, rel=0.02)
    # lognormal by volume: D[4,3] = d50,3 exp(σ²/2)
    assert d43 == pytest.approx(2e-4 * np.exp(np.log(1.6) ** 2 / 2), rel=0.03)
    rr = psd.rosin_rammler_volume(RADII, 2.5e-4, 2.5)
    assert rr.sum() == pytest.approx(1 - np.exp(-(2 * psd.bin_edges(RADII)[-1] / 2.5e-4) ** 2.5)
                                     - (1 - np.exp(-(2 * psd.bin_edges(RADII)[0] / 2.5e-4) ** 2.5)))


def test_single_size_gives_the_monosized_packing():
    assert pk.ouchiyama_tanaka([1e-4], [1.0], 0.6) == pytest.approx(0.6, rel=1e-12)
    assert pk.ouchiyama_tanaka([2e-4, 2e-4], [0.3, 0.7], 0.55) == pytest.approx(0.55, rel=1e-12)
    # de Larrard, one class: K = (1/β)/(1/φ − 1/β) → φ = βK/(1 + K)
    assert pk.compressible_packing([1e-4], [1.0], 0.64, 4.1) == pytest.approx(0.64 * 4.1 / 5.1, rel=1e-10)


def test_furnas_limit_at_extreme_size_ratio():
    beta = 0.64
    coarse = 1 / (2 - beta)                    # Furnas: coarse volume fraction at the optimum
    gamma = pk.virtual_packing([1.0, 1e-7], [coarse, 1 - coarse], beta)[0]
    assert gamma == pytest.approx(1 - (1 - beta) ** 2, abs=2e-4)
    assert pk.compressible_packing([1.0, 1e-7], [coarse, 1 - coarse], beta, 1e9) == \
        pytest.approx(1 - (1 - beta) ** 2, abs=2e-4)        # K → ∞: the virtual packing


def test_occluded_air_numbers_of_model_md():
    rho0 = pk.particle_density(1450, 2e-4)
    assert rho0 == pytest.approx(1124, abs=1)
    assert 0.27 * rho0 == pytest.approx(300, rel=0.02)
    rises = [pk.particle_density(1450, 2e-4, fb) / rho0 - 1 for fb in (0.1, 0.2, 0.5)]
    np.testing.assert_allclose(rises, [0.023, 0.047, 0.127], atol=6e-4)


def test_bond_numbers_of_model_md():
    bo = pk.bond_number([1e-4, 2e-5], 1450)
    np.testing.assert_allclose(bo, [300, 7500], rtol=0.02)
    eps = pk.cohesive_porosity(0.4, bo, 1.0, 0.25)
    assert np.all(eps > 0.4) and eps[1] > eps[0]              # finer: looser


def test_packing_rejects_bad_input():
    with pytest.raises(ParameterError, match="positive sum"):
        pk.ouchiyama_tanaka([1e-4, 2e-4], [0.0, 0.0])
    from powderbreak.errors import RegistryError
    with pytest.raises(RegistryError, match="unknown packing model 'furnas'"):
        pk.packing_fraction("furnas", [1e-4], [1.0])
