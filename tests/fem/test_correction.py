"""The correction table's reading of where a hollow wall departs from the solid sphere."""

import numpy as np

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
