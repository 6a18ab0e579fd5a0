"""Size distributions in, packing fractions and the bulk density."""

from pathlib import Path

import numpy as np
import pytest

from powderbreak import packing as pk
from powderbreak import psd, psd_files
from powderbreak.errors import ParameterError

BAD = {"decreasing": "line 3: sizes must increase", "negative": "line 3: volume_percent -5",
       "header": "no size table found", "total": "totals 80 %",
       "text": "line 3: expected numbers", "cumulative_falls": "line 4: cumulative % falls",
       "single": "at least two size classes", "empty": "empty file",
       "zero_size": "line 2: size 0 µm must be > 0"}
RADII = np.geomspace(5e-6, 5e-4, 41)


@pytest.mark.parametrize("name, words", BAD.items())
def test_broken_csv_files_give_clear_errors(name, words):
    path = Path(__file__).parent / "psd_bad" / f"{name}.csv"
    with pytest.raises(ParameterError) as err:
        psd_files.read_laser_diffraction(path, RADII)
    assert words in str(err.value) and name in str(err.value)


def test_good_csv_round_trips(tmp_path):
    y = psd.lognormal_volume(RADII, 2e-4, 1.6)
    edges_um = 2e6 * psd.bin_edges(RADII)
    lines = ["size_um,volume_percent"] + [f"{d:.10g},{100 * v / y.sum():.12g}"
                                          for d, v in zip(edges_um[1:], y)]
    (tmp_path / "ok.csv").write_text("\n".join(lines) + "\n")
    back = psd_files.read_laser_diffraction(tmp_path / "ok.csv", RADII)
    np.testing.assert_allclose(back, y / y.sum(), atol=1e-12)
    cum = np.cumsum(100 * y / y.sum())
    (tmp_path / "cum.csv").write_text("size_um,cumulative_percent\n" + "\n".join(
        f"{d:.10g},{c:.12g}" for d, c in zip(edges_um[1:], cum)) + "\n")
    np.testing.assert_allclose(psd_files.read_laser_diffraction(tmp_path / "cum.csv", RADII), back, atol=1e-12)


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
    assert pk.linear_packing([1e-4], [1.0], 0.55) == pytest.approx(0.55, rel=1e-12)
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
    """The worked example (ρ_s = 1450 kg/m³, 20 mL/100 g occluded air: ρ_p ≈ 1124 kg/m³;
    breaking f_b = 0.1, 0.2, 0.5 raises the density by 2.3, 4.7, 12.7 %) and the limits: no
    occluded air or everything broken is the solid density, and breaking only densifies."""
    rho0 = pk.particle_density(1450, 2e-4)
    assert rho0 == pytest.approx(1124, abs=1)
    rises = [pk.particle_density(1450, 2e-4, fb) / rho0 - 1 for fb in (0.1, 0.2, 0.5)]
    np.testing.assert_allclose(rises, [0.023, 0.047, 0.127], atol=6e-4)
    assert pk.particle_density(1450, 0.0) == pytest.approx(1450, rel=1e-15)
    assert pk.particle_density(1450, 2e-4, 1.0) == pytest.approx(1450, rel=1e-12)
    assert np.all(np.diff(pk.particle_density(1450, 2e-4, np.linspace(0, 1, 11))) > 0)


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


# --- the default packing model keeps its bounds (docs/model.md §9) ----------------------------------

from hypothesis import given, settings
from hypothesis import strategies as st


@st.composite
def mixtures(draw):
    n = draw(st.integers(1, 7))
    d = np.array(draw(st.lists(st.floats(1e-6, 1e-3), min_size=n, max_size=n)))
    y = np.array(draw(st.lists(st.floats(1e-3, 1.0), min_size=n, max_size=n)))
    phi0 = draw(st.floats(0.3, 0.7))
    return d, y / y.sum(), phi0


@settings(max_examples=300, deadline=None, derandomize=True)
@given(mixtures())
def test_linear_packing_keeps_the_furnas_bounds_for_every_mixture(mix):
    d, y, phi0 = mix
    phi = pk.linear_packing(d, y, phi0)
    classes = len(np.unique(d))
    assert 1.0 / np.sum(y / phi0) - 1e-12 <= phi                     # never looser than its classes
    assert phi <= 1.0 - (1.0 - phi0) ** classes + 1e-12               # Furnas ideal, n classes
    assert phi <= pk.furnas_bounds("linear", d, y, monosized=phi0) + 1e-12   # every cut
    if classes == 1:
        assert phi == pytest.approx(phi0, rel=1e-12)


def test_the_issue_mixture_and_ouchiyama_tanaka_flagged():
    """95 % coarse, size ratio 0.1, φ0 = 0.6: no packing can exceed φ0/y_c = 0.632."""
    import warnings
    from powderbreak.errors import ValidityWarning
    for phi0 in (0.6, 0.3):
        bound = phi0 / 0.95
        assert pk.linear_packing([1.0, 0.1], [0.95, 0.05], phi0) <= bound
        with pytest.warns(ValidityWarning, match="above the Furnas bound"):
            assert pk.packing_fraction("ouchiyama_tanaka", [1.0, 0.1], [0.95, 0.05], volume=True,
                                       monosized=phi0) > bound
    # 0.1 % of fines barely moves the linear packing (it raised Ouchiyama–Tanaka's by 7 %)
    base = pk.linear_packing([1.0], [1.0], 0.6)
    assert pk.linear_packing([1.0, 0.1], [0.999, 0.001], 0.6) == pytest.approx(base, rel=2e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pk.packing_fraction("linear", [1.0, 0.1], [0.5, 0.5])


def test_furnas_ideal_binary_curve():
    """Furnas (1931): with the fines infinitely smaller, V = max(V0 y_c, y_c + V0 y_f): a
    triangle peaking at φ0 + (1 − φ0)φ0 at y_c = 1/(2 − φ0). Exact at r → 0."""
    phi0 = 0.625
    for yc in np.linspace(0.05, 0.95, 19):
        ideal = 1.0 / max(yc / phi0, yc + (1 - yc) / phi0)
        assert pk.linear_packing([1.0, 1e-12], [yc, 1 - yc], phi0) == pytest.approx(ideal, rel=1e-9)


def test_binary_maximum_against_mcgeary_and_the_size_ratio_trend():
    """McGeary, J. Am. Ceram. Soc. 44 (1961) 513: vibrated steel shot (φ0 ≈ 0.625) in binary
    mixtures of large size ratio pack at most at ≈ 0.86 near 70 % coarse (as cited in the
    packing literature; no tabulated curve was available here). The model at r = 0.01 gives
    0.855 at 73 %: within 0.01 in φ and 0.05 in y_c. The maximum falls monotonically as the
    size ratio approaches 1, as in Furnas's, Westman & Hugill's and McGeary's series."""
    yc = np.linspace(0.3, 0.95, 651)
    maxima = []
    for r in (0.01, 0.05, 0.1, 1 / 7, 0.2, 1 / 3, 0.5, 1.0):
        phi = np.array([pk.linear_packing([1.0, r], [y, 1 - y], 0.625) for y in yc])
        maxima.append(phi.max())
        if r == 0.01:
            assert phi.max() == pytest.approx(0.86, abs=0.01)
            assert yc[np.argmax(phi)] == pytest.approx(0.70, abs=0.05)
    assert np.all(np.diff(maxima) < 0) and maxima[-1] == pytest.approx(0.625, rel=1e-12)


def test_every_packing_model_is_a_plain_function_bound_to_powder_fields():
    """The registry holds each model's plain function and the powder fields of its keyword
    parameters: every field exists, every keyword is the function's, and φ by name equals the
    function called with the powder's values."""
    import dataclasses
    import inspect
    import warnings

    from powderbreak.errors import ValidityWarning
    from powderbreak.parameter_sets import SPRAY_DRIED_POWDER
    fields = {f.name for f in dataclasses.fields(SPRAY_DRIED_POWDER)}
    d, x = np.array([4e-4, 1e-4, 2e-5]), np.array([0.5, 0.3, 0.2])
    assert set(pk.PACKING_MODELS) == {"linear", "ouchiyama_tanaka", "de_larrard"}
    for name, model in pk.PACKING_MODELS.items():
        assert inspect.isfunction(model.function)
        assert set(model.powder_fields.values()) <= fields, name
        assert set(model.powder_fields) <= set(inspect.signature(model.function).parameters)
        kw = model.parameters(SPRAY_DRIED_POWDER)
        given = x / d**3 if model.fractions == "number" else x
        with warnings.catch_warnings():     # Ouchiyama–Tanaka breaks the bound here: flagged
            warnings.simplefilter("ignore", ValidityWarning)
            phi = pk.packing_fraction(name, d, x, volume=True, **kw)
        assert phi == pytest.approx(model.function(d, given / given.sum(), **kw), rel=1e-14)


def test_furnas_bounds_skip_cuts_with_nothing_on_one_side():
    """A narrow lognormal (σ_g = 1.2) on the default grid has classes of exactly zero volume
    at both ends: the cuts through them bound nothing and are skipped (they recursed on an
    empty distribution and raised); the bound equals the one of the non-empty classes
    alone, to round-off."""
    from powderbreak.errors import ValidityWarning
    a = np.geomspace(5e-6, 5e-4, 41)
    v = psd.lognormal_volume(a, 2e-4, 1.2)
    assert np.sum(v == 0) > 0
    keep = v > 0
    bound = pk.furnas_bounds("linear", 2 * a, v, monosized=0.3)
    alone = pk.furnas_bounds("linear", 2 * a[keep], v[keep], monosized=0.3)
    assert bound == pytest.approx(alone, rel=1e-12)
    with pytest.warns(ValidityWarning, match="Furnas bound"):
        phi = pk.packing_fraction("ouchiyama_tanaka", 2 * a, v, volume=True, monosized=0.3)
    assert 0.3 < phi < 0.74
