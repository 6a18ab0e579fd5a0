"""The depth check: its helpers on known functions, and a small study."""

import numpy as np
import pytest

from powderbreak import hertz as hz
from powderbreak.fem.depth import limit_from_differences, run_depth_study, verdict
from powderbreak.fem.stress import fall_depth, smooth_peak


def test_fall_depth_on_huber_sigma_z():
    d = np.linspace(0, 20, 2001)
    sz = np.abs(hz.huber_axis_stress(d, 1.0, 1.0, 0.3)[1])
    assert fall_depth(d, sz, 0.1) == pytest.approx(3.0, abs=1e-4)           # 1/(1+ζ²) = 0.1
    assert fall_depth(d, sz, 0.01) == pytest.approx(np.sqrt(99), abs=1e-3)
    assert fall_depth(d, sz, 1e-4) == np.inf                                  # not in range
    assert fall_depth(d, sz, 2.0) == 0.0


def test_smooth_peak_is_exact_on_huber():
    d = np.linspace(0, 2, 801)
    s = hz.huber_stress(0 * d, d, 1.0, 1.0, 0.3)
    value, where = smooth_peak(d, s.max_shear(), 0.25)
    assert value == pytest.approx(0.3100, abs=1e-4) and where == pytest.approx(0.481, abs=1e-3)


def test_limit_interpolation():
    x = [0.01, 0.1, 1.0]
    assert limit_from_differences(x, [0.0, 0.02, 0.08], 0.05) == pytest.approx(10 ** -0.5, rel=1e-9)
    assert np.isnan(limit_from_differences(x, [0.0, 0.01, 0.02], 0.05))
    assert limit_from_differences(x, [0.06, 0.07, 0.08], 0.05) == 0.0


@pytest.fixture(scope="module")
def study():
    return run_depth_study(walls=(0.4, 0.02), contact_over_thickness=(0.02, 0.2, 0.5))


def test_solid_depths_scale_with_the_contact(study):
    solids = [c for c in study.cases if c.wall_thickness == 1.0]
    for c in solids:
        if c.contact_radius <= 0.01:
            # half-space: |σ_z| = p0/(1 + ζ²) reaches 10 % at 3 a_c and 1 % at √99 a_c
            assert c.depths["sigma_z"][0.1] / c.contact_radius == pytest.approx(3.0, rel=0.02)
            assert c.depths["sigma_z"][0.01] / c.contact_radius == pytest.approx(np.sqrt(99), rel=0.03)
            # largest tension (1 − 2ν)/3 at the contact edge; the recovered value at this
            # stress singularity's edge is within 15 %
            assert c.tension.value == pytest.approx((1 - 2 * 0.3) / 3, rel=0.15)
            assert c.tension.place == "contact edge"
        assert c.difference == 0.0


def test_thick_wall_behaves_like_solid_and_thin_wall_does_not(study):
    thick, thin = study.for_wall(0.4), study.for_wall(0.02)
    assert thick[0].difference < 0.02 and thin[0].difference < 0.03
    assert thin[-1].difference > 0.1                         # a_c/t = 0.5 on a thin shell
    assert thin[-1].tension.place == "inner wall"
    assert thick[0].depth_ratio() < 0.3
    assert not np.isfinite(thin[-1].depths["von_mises"][0.01])   # reaches the inner wall
    lim = study.limits[0.02]
    assert 0.02 < lim < 0.2      # between the bracketing load cases (coarse grid here)


def test_verdict_words(study):
    text = " ".join(verdict(study, 2.4e-4, 0.4))
    assert "t/a = 0.02: the solid-sphere assumption holds" in text
    assert "inside the safe side" in text and "the report's claim holds" in text
