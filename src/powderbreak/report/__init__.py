"""Reports of a run: summary.json, report.md, report.html, PNG figures, CSV tables."""

from .writer import write_report

__all__ = ["write_report"]
