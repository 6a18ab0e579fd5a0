"""The package's layers only look down (README, Layout): every module's imports — at the top
of a file or inside a function, and a module named in a string, as ``importlib`` would load
it — go to its own layer or one below, and no modules import each other in a circle.

The layers, lowest first. Within a layer a module may import any other, as long as no circle
forms; a package's face (its ``__init__``) belongs to its package's layer.
"""

import ast
from pathlib import Path

import powderbreak

LAYERS = (
    # "": the package's face, which holds only the version (every import passes through it)
    ("foundation", ("", "_version", "errors", "units", "_files", "_memory", "_validate",
                    "_threads", "cache", "registry")),
    ("core physics", ("geometry", "parameters", "hertz", "flow", "transport", "psd", "psd_files",
                      "packing", "population", "pressure", "strand", "tracking", "conveying",
                      "collisions", "parameter_sets")),
    ("finite elements", ("fem",)),
    ("drawing", ("plotting",)),
    ("pipeline", ("pipeline", "stages", "scenes")),
    ("studies", ("studies", "calibration")),
    ("report", ("report",)),
    ("command line", ("cli", "__main__")),
)

ROOT = Path(powderbreak.__file__).parent


def _modules() -> dict:
    """'fem.contact' → its file, for every module of the package ('' is the package)."""
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def layer(module: str) -> int:
    for i, (_, members) in enumerate(LAYERS):
        for m in members:
            if module == m or (m and module.startswith(m + ".")):
                return i
    raise AssertionError(f"module {module!r} is in no layer: add it to LAYERS (and README)")


def _known(name: str) -> str | None:
    """The package module a dotted name lands in ('fem.contact.solve' → 'fem.contact')."""
    while name not in MODULES:
        if "." not in name:
            return None
        name = name.rsplit(".", 1)[0]
    return name


def imports(module: str) -> set:
    """The package modules ``module`` imports, and those a string in it names in full (a
    module loaded by name, "powderbreak.fem.correction"); a package-data lookup (``resources.files("powderbreak.scenes")``) is not
    an import."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    data_lookups = {id(node.args[0]) for node in ast.walk(tree)
                    if isinstance(node, ast.Call) and node.args
                    and getattr(node.func, "attr", None) == "files"}
    found = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".") if package else []
                base = base[:len(base) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
                names = [f"powderbreak.{stem}".rstrip(".")]
            else:
                names = [node.module]
            names += [f"{names[0]}.{a.name}" for a in node.names]
        elif (isinstance(node, ast.Constant) and isinstance(node.value, str)
              and id(node) not in data_lookups
              and node.value.startswith("powderbreak.") and " " not in node.value):
            names = [node.value]
        for name in names:
            if name == "powderbreak" or name.startswith("powderbreak."):
                target = _known(name.removeprefix("powderbreak").lstrip("."))
                if target is not None and target != module:
                    found.add(target)
    return found


GRAPH = {m: imports(m) for m in MODULES}


def _circles(graph) -> list:
    """The strongly connected parts of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(sorted(part))
    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_every_module_is_in_a_layer():
    for module in MODULES:
        layer(module)


def test_no_module_imports_a_layer_above_its_own():
    upward = [f"{m} ({LAYERS[layer(m)][0]}) imports {t} ({LAYERS[layer(t)][0]})"
              for m, targets in GRAPH.items() for t in sorted(targets) if layer(t) > layer(m)]
    assert not upward, "\n".join(upward)


def test_no_import_circles():
    assert not _circles(GRAPH), _circles(GRAPH)


def test_the_check_sees_what_it_must():
    """The reader finds imports inside functions and modules named in strings, and the
    circle finder finds a circle: the test above cannot pass by seeing nothing."""
    assert "plotting.figures" in GRAPH["pipeline.runner"]        # inside a function
    assert "stages" in GRAPH["scenes.model"]
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert len(MODULES) > 80 and all(GRAPH[m] <= set(MODULES) for m in GRAPH)


def test_nothing_past_the_scene_parser_reads_the_parsed_scene():
    """Scenes are typed: only the scenes package touches a scene's parsed TOML."""
    readers = [m for m, path in MODULES.items() if not m.startswith("scenes")
               and ".parsed" in path.read_text(encoding="utf-8")]
    assert not readers, readers
