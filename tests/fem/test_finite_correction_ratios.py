"""The correction table at finite strain for unequal pairs: another radius ratio reads its
own two-sphere finite-strain curve (docs/model.md §10, fem.finite_pair)."""

import pytest

from powderbreak.fem.correction import LINEAR_LIMIT, correction_from_curve


@pytest.fixture(scope="module")
def unequal_table(_session_cache):
    """A finite-strain table of solid pairs at a/α = 1 and 2 (the second from the
    two-sphere contact), built once into the session's cache."""
    from powderbreak.fem.correction import correction_table
    return correction_table(0.3, walls=(1.0,), radius_ratios=(1.0, 2.0), finite=True,
                            cache_dir=_session_cache)


@pytest.mark.slow
def test_an_unequal_pair_reads_its_own_finite_strain_curve(unequal_table):
    """a/α = 2 above the linear limit is read from the two-sphere finite-strain curve
    (fem.finite_pair), which agrees with the linear table where both hold: within
    −1.0 … −0.2 % under the pressure criterion (s = 5.5e-3 … 1e-2) and −2.1 … −1.1 % under
    von Mises (2.2e-3, 3e-3), measured (the equal pair's: −1.3 … +0.3 %, −1.5 … −0.6 %);
    asserted 2 % and 3.5 % as for the equal pair. C at s = 0.364 is the curve's own, and the
    mirrored pair a/α = 1/2 gives the same C to 0.4 % up to s = 0.36 (measured; the pair
    level's mirror test holds it)."""
    table = unequal_table
    for criterion, strengths, tolerance in (("pressure", (5.5e-3, 7e-3, 8.5e-3, 1e-2), 0.02),
                                            ("von_mises", (2.2e-3, 3e-3), 0.035)):
        for s in strengths:
            fin = correction_from_curve(table.finite_curves[(1.0, 2.0)], criterion, s, 2.0, 0.3)
            lin = correction_from_curve(table.curves[(1.0, 2.0)], criterion, s, 2.0, 0.3)
            assert abs(fin / lin - 1) < tolerance, (criterion, s, fin, lin)
    assert table.correction(1.0, 0.364, "pressure", 2.0) == pytest.approx(
        correction_from_curve(table.finite_curves[(1.0, 2.0)], "pressure", 0.364, 2.0, 0.3,
                              cap=True), rel=1e-12)
    assert not table.is_bound(1.0, 0.364, "pressure", 2.0)
    # C at the switch from the linear curves to the finite ones moves by < 2 %
    below = table.correction(1.0, LINEAR_LIMIT, "pressure", 2.0)
    above = table.correction(1.0, LINEAR_LIMIT * 1.26, "pressure", 2.0)
    assert abs(above / below - 1) < 0.02
