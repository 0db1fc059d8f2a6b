"""Components by type name: how a run file's components are rebuilt.

A component's ``to_dict()`` names its type, ``{"type": <class name>, ...}``; reading a
run file rebuilds every component from that dict with ``rebuild(kind, data)`` (also
``granflow.shapes.from_dict``, ``granflow.rules.from_dict``,
``granflow.boundaries.from_dict``, ``granflow.observables.from_dict``). A component's
kind ("shape", "rule", "boundary", "observable") is the ``component_kind`` of the base
class it subclasses. The built-in classes are registered by their packages; a plugin
makes its classes known in either of two ways:

- ``granflow.register(cls)`` when its module is imported (it returns ``cls``, so it
  also works as a class decorator);
- an entry point in the group ``granflow.components``, so that files it wrote are read
  without importing it first (its ``pyproject.toml``:
  ``[project.entry-points."granflow.components"]`` ``MyRule = "my_plugin:MyRule"``).
  The entry points are loaded the first time a type is not found.

A registered class is rebuilt by its classmethod ``from_dict(data)`` if it defines
one, else by ``cls(**params)`` with the dict's keys other than ``"type"``.
``plugins/velocity_restitution`` is a worked example.
"""

import importlib.metadata
import inspect

from .errors import ParameterError

ENTRY_POINT_GROUP = "granflow.components"
_CLASSES = {}  # (kind, class name) -> class
_ENTRY_POINTS = {"loaded": False, "failed": []}


KINDS = ("shape", "rule", "boundary", "observable")


def kind_of(cls):
    """"shape", "rule", "boundary" or "observable": the ``component_kind`` of the base
    class (Shape, CollisionRule, Boundary, Observable) that ``cls`` subclasses."""
    kind = getattr(cls, "component_kind", None) if inspect.isclass(cls) else None
    if kind in KINDS:
        return kind
    raise ParameterError(
        f"{cls!r} is not a granflow component class: register subclasses of "
        "granflow.Shape, CollisionRule, Boundary or observables.Observable")


def _full_name(cls):
    return f"{cls.__module__}.{cls.__qualname__}"


def register(cls):
    """Make the component class ``cls`` rebuildable by name from ``to_dict()`` output.

    See the module docstring and docs/kernels.md, "Files".

    Parameters
    ----------
    cls : type
        A subclass of ``Shape``, ``CollisionRule``, ``Boundary`` or ``Observable``.

    Returns
    -------
    type
        ``cls`` itself, so ``register`` also works as a class decorator.

    Raises
    ------
    granflow.ParameterError
        If another class of the same kind is registered under the same name.
    """
    key = (kind_of(cls), cls.__name__)
    known = _CLASSES.get(key)
    if known is not None and _full_name(known) != _full_name(cls):
        raise ParameterError(
            f"two {key[0]} types are called {key[1]!r}: {_full_name(known)} is registered "
            f"and {_full_name(cls)} is not; rename one of the classes")
    _CLASSES[key] = cls
    return cls


def installed_entry_points():
    """The ``granflow.components`` entry points of the installed packages."""
    return importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)


def _load_entry_points():
    """Import every ``granflow.components`` entry point once, registering the component
    classes they name (a module that registers its classes itself works too)."""
    if _ENTRY_POINTS["loaded"]:
        return
    _ENTRY_POINTS["loaded"] = True
    for point in installed_entry_points():
        try:
            target = point.load()
            if inspect.isclass(target):
                register(target)
        except Exception as exc:  # a broken plugin must not hide the others
            _ENTRY_POINTS["failed"].append(f"{point.name} = {point.value} ({exc!r})")


def rebuild(kind, data):
    """The ``kind`` component described by ``data`` (``to_dict()`` output), of a
    registered class: by its classmethod ``from_dict(data)`` if it has one, else by
    ``cls(**params)``; ParameterError naming the known types otherwise."""
    if not isinstance(data, dict):
        raise ParameterError(f"a {kind} description must be a dict with a 'type', got "
                             f"{data!r}")
    name = data.get("type")
    cls = _CLASSES.get((kind, name))
    if cls is None:
        _load_entry_points()
        cls = _CLASSES.get((kind, name))
    if cls is None:
        failed = _ENTRY_POINTS["failed"]
        builtin = sorted(n for (k, n), c in _CLASSES.items()
                         if k == kind and c.__module__.startswith("granflow."))
        raise ParameterError(
            f"unknown {kind} type {name!r}: the built-in ones are {builtin}. A "
            "plugin's types are known once its module is imported (it calls "
            "granflow.register) or, installed, through an entry point in the group "
            f"{ENTRY_POINT_GROUP!r}; on the command line `granflow --plugin MODULE` "
            "imports it"
            + (f"; these entry points failed to load: {'; '.join(failed)}" if failed
               else ""))
    from_dict = getattr(cls, "from_dict", None)
    if from_dict is not None:
        return from_dict(data)
    return cls(**{key: value for key, value in data.items() if key != "type"})


__all__ = ["ENTRY_POINT_GROUP", "KINDS", "kind_of", "rebuild", "register"]
