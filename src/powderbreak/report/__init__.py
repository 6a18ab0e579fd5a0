"""Reports of a run: summary.json, report.md, report.html, PNG figures, CSV tables.
:func:`report_scene` runs a scene and writes its report; :func:`write_report` files the
results of a run already made."""

from .run import SceneReport, report_scene
from .writer import write_document, write_report

__all__ = ["SceneReport", "report_scene", "write_document", "write_report"]
