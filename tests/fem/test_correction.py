"""The correction table's reading of where a hollow wall departs from the solid sphere."""

import numpy as np
import pytest

from powderbreak.fem.correction import CorrectionTable


def _table(hollow):
    strengths = (1e-4, 1e-3, 1e-2)
    values = {"pressure": np.array([[hollow], [[1.0, 1.0, 1.0]]])}
    return CorrectionTable(0.3, (0.1, 1.0), (1.0,), strengths, values)


def test_deviation_limit_is_the_first_strength_beyond_the_tolerance():
    t = _table([1.0, 1.02, 1.2])
    assert t.deviation_limit(0.1) == 1e-2                      # 20 % > 5 %
    assert t.deviation_limit(0.1, tolerance=0.01) == 1e-3      # 2 % > 1 %
    assert np.isnan(t.deviation_limit(0.1, tolerance=0.5))     # nowhere
    assert np.isnan(t.deviation_limit(1.0))                    # the solid against itself
    # a criterion not reached (nan) is not a departure
    assert _table([np.nan, 0.9, 1.0]).deviation_limit(0.1) == 1e-3


@pytest.mark.parametrize("enabled", [True, False])
def test_a_table_curve_keeps_its_meshes_in_the_caller_s_cache(tmp_path, enabled):
    """A load curve is handed its caller's run cache, so a worker that does not inherit it
    (spawn, forkserver) still stores its meshes there, or nowhere without a cache."""
    from powderbreak.fem import correction, meshes
    meshes.MESHES.clear()
    folder = tmp_path / "run"
    correction._curve(("linear", 0.311, 1.0, (3e-3,), 0.3, 1, False, (folder, enabled)))
    stored = list(folder.glob("sphere-mesh-*.pkl")) if folder.exists() else []
    assert len(stored) == (1 if enabled else 0)


def test_default_provider_reads_the_default_tables(default_correction_table):
    """DefaultProvider is the default table (from the session's disk cache) as an object the
    caller holds; another Poisson's ratio than its own is refused, not silently read."""
    from powderbreak.errors import ParameterError
    from powderbreak.fem.correction import DefaultProvider
    provider = DefaultProvider(0.3)
    assert provider(0.2, 1e-3) == default_correction_table.correction(0.2, 1e-3)
    with pytest.raises(ParameterError, match="DefaultProvider"):
        provider(0.2, 1e-3, "pressure", 0.25)
