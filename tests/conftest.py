"""Shared fixtures: every test runs with its own stage cache, never the user's."""

import pytest


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("POWDERBREAK_CACHE", str(tmp_path_factory.mktemp("cache")))


@pytest.fixture
def table3():
    from powderbreak.parameter_sets import PARAMETER_SETS
    return PARAMETER_SETS["report_table3"]
