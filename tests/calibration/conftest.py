"""Fixtures of the compression-fit tests."""

import pytest

from powderbreak.fem import compression as fc


@pytest.fixture(scope="module")
def cache(_session_cache):
    """The session's stage cache: the compression table and the trials' transport are
    computed once, by whichever test worker comes first."""
    return _session_cache


@pytest.fixture(scope="module")
def table(cache):
    """The compression table at ν = 0.3 (the tests' NU)."""
    return fc.compression_table(0.3, cache_dir=cache)
