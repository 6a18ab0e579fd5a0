"""The package's version (pyproject.toml's), on the lowest floor, so that the cache keys and
the reports can stamp it without importing the package's face."""

__version__ = "0.1.0"
