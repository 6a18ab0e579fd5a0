"""The core (the top-level modules of powderbreak) imports neither the finite elements nor
the pipeline layers: plain functions on numpy arrays below everything else."""

import ast
from pathlib import Path

import powderbreak

ABOVE = ("fem", "stages", "pipeline", "cli", "report", "studies", "calibration", "scenes")


def _imports(path):
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level:                 # from .x import y / from . import x
                yield from ([mod] if mod else [a.name for a in node.names])
            elif mod.startswith("powderbreak."):
                yield mod.removeprefix("powderbreak.")
        elif isinstance(node, ast.Import):
            yield from (a.name.removeprefix("powderbreak.") for a in node.names
                        if a.name.startswith("powderbreak."))


def test_core_modules_import_no_layer_above_them():
    root = Path(powderbreak.__file__).parent
    core = [p for p in sorted(root.glob("*.py")) if p.name != "__main__.py"]
    assert {"collisions.py", "hertz.py", "transport.py", "conveying.py"} <= {p.name for p in core}
    bad = [(p.name, m) for p in core for m in _imports(p) if m.split(".")[0] in ABOVE]
    assert not bad, bad
