"""The package's layers: no import cycles, every module-level import points to the same
or a lower layer (docs/architecture.md draws them), and imports inside functions only
for optional dependencies.

The graph is read from the source (``ast``), so the test sees what a reader sees; a
fresh interpreter then imports every module, in an order that puts each module's
importers first where it can.
"""

import ast
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1] / "granflow"

# Lowest first. A module belongs to the first layer with a prefix that matches it.
LAYERS = [
    ("foundation", ["granflow._version", "granflow._validate", "granflow.errors",
                    "granflow.statistics", "granflow.state", "granflow.collision_log",
                    "granflow.progress", "granflow.codegen", "granflow.registry"]),
    ("components", ["granflow.shapes", "granflow.rules", "granflow.boundaries",
                    "granflow.scene", "granflow.contact"]),
    ("engines", ["granflow.integrators"]),
    ("measurement", ["granflow.observables", "granflow.results",
                     "granflow.equilibration"]),
    ("run driver", ["granflow.stopping", "granflow.run"]),
    ("files", ["granflow.io"]),
    ("simulation", ["granflow.simulation", "granflow.initial", "granflow.resume"]),
    ("tools", ["granflow.testing", "granflow.config", "granflow.plots"]),
    ("studies", ["granflow.study",        # runs of Simulation, scenes of config
                 "granflow.figures",      # the paper's figures of a study
                 "granflow.reproduction"]),  # the paper's statements checked
    ("public API", ["granflow"]),         # granflow/__init__.py
    ("benchmarks", ["granflow.bench"]),   # users of the public API
    ("command line", ["granflow.cli"]),
]
# Imports allowed inside functions: optional dependencies, imported when used.
OPTIONAL = {"matplotlib", "pandas", "dask", "distributed"}


def module_name(path):
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def layer_of(module):
    for rank, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return rank
    raise AssertionError(f"{module} is in no layer: add it to LAYERS")


def absolute(module, node):
    """The granflow modules an import statement names (resolving relative imports)."""
    package = module if MODULES[module].name == "__init__.py" else module.rpartition(".")[0]
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        base = package.split(".")
        if node.level:
            base = base[:len(base) - node.level + 1]
        stem = ".".join(base + ([node.module] if node.module else [])) if node.level \
            else node.module
        names = [f"{stem}.{a.name}" if f"{stem}.{a.name}" in MODULES else stem
                 for a in node.names]
    return [n for n in names if n.split(".")[0] == "granflow"]


def imports(module):
    """(module-level granflow imports, [(function, line, imported name)] in functions)."""
    tree = ast.parse(MODULES[module].read_text())
    top = {t for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))
           for t in absolute(module, node)}
    late = []
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for node in ast.walk(fn):
                if isinstance(node, ast.Import):
                    late += [(fn.name, node.lineno, a.name) for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    late.append((fn.name, node.lineno, "." * node.level + (node.module or "")))
    return {t for t in top if t in MODULES and t != module}, late


GRAPH = {m: imports(m)[0] for m in MODULES}


def test_every_module_is_in_a_layer():
    for module in MODULES:
        layer_of(module)


def test_imports_point_down_the_layers():
    upward = [f"{m} ({LAYERS[layer_of(m)][0]}) imports {t} ({LAYERS[layer_of(t)][0]})"
              for m, targets in GRAPH.items() for t in sorted(targets)
              if layer_of(t) > layer_of(m)]
    assert not upward, "\n".join(upward)


def test_no_import_cycles():
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in sorted(GRAPH[m]):
            if state.get(t) == "open":
                cycles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)
    # a package importing its own submodules is not a cycle unless they import it back
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)


def test_imports_inside_functions_are_only_optional_dependencies():
    found = [f"{m}:{line} in {fn}(): import {name}" for m in MODULES
             for fn, line, name in imports(m)[1]
             if name.lstrip(".").split(".")[0] not in OPTIONAL]
    assert not found, "\n".join(found)


def test_the_graph_sees_a_known_edge():
    # guards the parser: if it resolved nothing the tests above would pass vacuously
    assert "granflow.integrators.event_driven" in GRAPH["granflow.simulation"] or \
        "granflow.integrators" in GRAPH["granflow.simulation"]
    assert "granflow.io.read" in GRAPH["granflow.resume"]
    assert sum(len(t) for t in GRAPH.values()) > 100


@pytest.mark.parametrize("order", ["top_down", "bottom_up"])
def test_every_module_imports_in_a_fresh_interpreter(order):
    ranked = sorted(MODULES, key=layer_of, reverse=(order == "top_down"))
    code = "import importlib\n" + "".join(
        f"importlib.import_module({m!r})\n" for m in ranked)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
