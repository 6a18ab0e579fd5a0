"""The plant line at the air speeds of the published trials (docs/model.md §9, issue: the line's
answer must be physics): with the particle speed computed, breakage rises with the air speed,
D[4,3] falls, the bulk density rises, no impact exceeds its bound, volume is conserved and
every fraction stays in [0, 1]."""

import numpy as np
import pytest

from powderbreak.pipeline import run_scene
from powderbreak.scenes import build_variants, load_scene, with_changes
from powderbreak.studies.sweep import trend_checks

# the ends and the middle of the published 15–38 m/s, on 13 of the scene's 25 sizes (the same
# span): the scene's own report sweeps all five air speeds at three loadings on its own grid
# and checks the same trends there (the suite's time is tight)
AIR = [15.0, 25.0, 38.0]
SIZES = 13


@pytest.fixture(scope="module")
def variants():
    scene = load_scene("plant_air_speed")
    assert scene.parameters.conditions.particle_speed is None          # computed
    assert scene.sizes.count > SIZES
    scene = with_changes(scene, {"sizes.count": SIZES}, source="plant_air_speed, 13 sizes")
    runs = [run_scene(v.scene, progress=False)
            for v in build_variants(scene, {"parameters.conditions.air_speed": AIR})]
    return runs


def _q(run, stage, name):
    return run.results[stage].quantities[name].value


@pytest.mark.slow
def test_trends_with_air_speed(variants):
    broken = np.array([_q(r, "psd_evolution", "broken_fraction") for r in variants])
    d43 = np.array([_q(r, "psd_evolution", "outlet_d43") for r in variants])
    rho = np.array([_q(r, "bulk_density", "bulk_density_change_percent") for r in variants])
    assert np.all(np.diff(broken) > 0), broken
    assert np.all(np.diff(d43) < 0), d43
    assert np.all(np.diff(rho) > 0), rho


@pytest.mark.slow
def test_bounds_and_conservation_on_every_variant(variants):
    for run in variants:
        line = run.results["line_transport"].outputs["line_transport"]
        assert line.max_impact_speed_ratio() <= 1.0
        for seg in line.bends:
            imp = seg.impacts
            assert np.all(imp.max_speed <= imp.speed_bound[:, None] * (1 + 1e-9))
            v = np.hypot(imp.impacts["normal_speed"], imp.impacts["tangential_speed"])
            assert np.all(imp.impacts["normal_speed"] <= v)
        state = run.results["psd_evolution"].outputs["psd_evolution"]
        assert state.volume[-1] == pytest.approx(state.volume[0], rel=1e-10)
        fractions = [state.broken_fraction(),
                     run.results["fracture_rate"].outputs["fracture_rate"].bends[0].wall_fraction]
        for f in fractions:
            assert np.all((f >= 0) & (f <= 1))
        assert np.all(state.number >= 0)
        phi = run.results["bulk_density"].tables["bulk_density"].columns["packing_fraction"]
        assert np.all((np.asarray(phi) > 0) & (np.asarray(phi) < 1))
        assert all(c.passed for n in run.plan.order for c in run.results[n].checks)


def test_trend_checks_catch_a_reversal():
    from powderbreak.studies.sweep import SweepResult
    rows = [{"variant": i, "k": k, "out": v, "error": "", "failed_checks": []}
            for i, (k, v) in enumerate(zip([1, 2, 3], [1.0, 3.0, 2.0]))]
    result = SweepResult(("k",), ("out",), rows)
    up, ok = trend_checks(result, [("out", "k", "increasing")])
    assert not up.passed and up.error == pytest.approx(1 / 3) and ok.passed   # step 1 of |y| ≤ 3
    (down, _) = trend_checks(result, [("out", "k", "decreasing")])
    assert not down.passed
    rows[2]["failed_checks"] = ["x: y"]
    assert not trend_checks(result, [])[0].passed


def test_trend_checks_along_each_swept_key():
    """Per-key trends on a 2 × 3 grid: y = k1 − k2 rises with k1 and falls with k2 at every
    fixed value of the other key; a wrong sign along either key fails; a scene naming an
    unswept key is refused."""
    from powderbreak.errors import SceneError
    from powderbreak.scenes import parse_scene
    from powderbreak.studies.sweep import SweepResult
    rows = [{"variant": i, "k1": a, "k2": b, "out": a - b, "error": "", "failed_checks": []}
            for i, (a, b) in enumerate((a, b) for a in (1, 2) for b in (1, 2, 3))]
    result = SweepResult(("k1", "k2"), ("out",), rows)
    one, two, ok = trend_checks(result, [("out", "k1", "increasing"),
                                           ("out", "k2", "decreasing")])
    assert one.passed and two.passed and ok.passed
    assert "with k2" in two.oracle
    bad, _ = trend_checks(result, [("out", "k2", "increasing")])
    assert not bad.passed
    with pytest.raises(SceneError, match="not a swept key"):
        parse_scene('outputs = ["bulk_density"]\n[sweep]\n'
                    'vary = { "parameters.conditions.air_speed" = [15.0, 25.0] }\n'
                    'outputs = ["psd_evolution.broken_fraction"]\n'
                    'trends = { "psd_evolution.broken_fraction" = '
                    '{ "parameters.conditions.mass_loading" = "increasing" } }\n')
