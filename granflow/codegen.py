"""Build, cache and load compiled modules specialised to a scene's component types.

numba's ``cache=True`` cannot cache closures, so the factory works on source text: it
takes a template module (the loops, ``integrators/event_loop.py`` and
``integrators/retrospective_loop.py``, or the pair functions,
``shapes/pair_functions.py``), replaces its SPECIALISATION block with
imports of the scene's kernels (``from <module> import <kernel> as shape_gap`` ...) and
compile-time flags (SHEARED, ROTATING, DISSIPATIVE, RECORD), and writes the result to
``$GRANFLOW_CACHE_DIR`` (default ``$XDG_CACHE_HOME/granflow`` or ``~/.cache/granflow``)
under a name that hashes the generated text, the source of granflow's kernel-bearing
subpackages (shapes, rules, boundaries, integrators) and of every module a kernel
comes from, and the numba version. The file is written once
(atomically) and never rewritten, so numba's on-disk cache next to it stays valid
across processes: a new process pays only the cache load, and any change of any
source gives a new name (numba alone would not notice a change in a kernel's callee).

Kernels are therefore plain module-level ``numba.njit`` functions (no ``cache=True``:
they are compiled into, and cached with, the generated modules), importable by
``module.name`` (plugins included).
"""

import functools
import hashlib
import importlib.util
import inspect
import os
import re
import sys
import tempfile
from pathlib import Path

import numba

_PACKAGE = Path(__file__).parent
_BLOCK = re.compile(r"# --- SPECIALISATION BEGIN ---\n.*?# --- SPECIALISATION END ---\n",
                    re.DOTALL)
_LOADED = {}


def cache_dir():
    """Directory holding generated loops and numba's cache of them."""
    root = os.environ.get("GRANFLOW_CACHE_DIR")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache")
        root = os.path.join(base, "granflow")
    path = Path(root) / "compiled"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".probe"
        probe.write_text("")
        probe.unlink()
    except OSError:
        path = Path(tempfile.gettempdir()) / "granflow-compiled"
        path.mkdir(parents=True, exist_ok=True)
    return path


def _import_line(kernel, alias):
    func = getattr(kernel, "py_func", kernel)
    module, name = func.__module__, func.__name__
    target = getattr(sys.modules.get(module), name, None)
    if target is not kernel:
        raise TypeError(
            f"kernel {name!r} of module {module!r} is not importable as {module}.{name}: "
            "kernels must be module-level numba.njit functions")
    return f"from {module} import {name} as {alias}\n", inspect.getsourcefile(func)


# the compiled code depends only on these parts of granflow (kernels and templates)
_COMPILED_SOURCES = ("codegen.py", "shapes", "rules", "boundaries", "integrators")


@functools.lru_cache(maxsize=1)
def _package_digest():
    digest = hashlib.sha256()
    for part in _COMPILED_SOURCES:
        path = _PACKAGE / part
        for source in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            digest.update(str(source.relative_to(_PACKAGE)).encode())
            digest.update(source.read_bytes())
    return digest.hexdigest()


def specialised(template, kernels, flags):
    """The module made from ``template`` (path relative to the granflow package) for
    ``kernels`` (dict alias -> njit function) and ``flags`` (dict NAME -> bool),
    generated and imported once per process."""
    lines = []
    sources = []
    for alias, kernel in sorted(kernels.items()):
        line, source = _import_line(kernel, alias)
        lines.append(line)
        sources.append(source)
    for name, value in sorted(flags.items()):
        lines.append(f"{name} = {bool(value)}\n")
    block = ("# --- SPECIALISATION BEGIN ---\n" + "".join(lines)
             + "# --- SPECIALISATION END ---\n")
    text = _BLOCK.sub(lambda _: block, (_PACKAGE / template).read_text(), count=1)
    digest = hashlib.sha256(text.encode())
    digest.update(numba.__version__.encode())
    digest.update(_package_digest().encode())
    for source in sorted(set(sources)):
        digest.update(Path(source).read_bytes())
    key = digest.hexdigest()[:20]
    if key in _LOADED:
        return _LOADED[key]
    stem = Path(template).stem
    path = cache_dir() / f"granflow_{stem}_{key}.py"
    if not path.exists():
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(text)
        os.replace(tmp, path)
    name = f"granflow_generated_{stem}_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _LOADED[key] = module
    return module
