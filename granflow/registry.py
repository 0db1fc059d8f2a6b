"""Plugin components by type name: what ``from_dict`` rebuilds besides the built-ins.

A component's ``to_dict()`` names its type, ``{"type": <class name>, ...}``; reading a
run file rebuilds every component from that dict with the ``from_dict`` of its kind
(``granflow.shapes``, ``granflow.rules``, ``granflow.boundaries``,
``granflow.observables``), which knows the built-ins and asks this registry for any
other type. A plugin makes its classes known in either of two ways:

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


def _bases():
    """kind -> abstract base class (imported late: the component packages import this
    module)."""
    from .boundaries.base import Boundary
    from .observables.base import Observable
    from .rules.base import CollisionRule
    from .shapes.base import Shape

    return {"shape": Shape, "rule": CollisionRule, "boundary": Boundary,
            "observable": Observable}


def kind_of(cls):
    """"shape", "rule", "boundary" or "observable": which base ``cls`` subclasses."""
    if inspect.isclass(cls):
        for kind, base in _bases().items():
            if issubclass(cls, base):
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


def rebuild(kind, data, builtin):
    """The registered ``kind`` component described by ``data`` (``to_dict()`` output of a
    type that is not built in; ``builtin``: the built-in type names, for the error)."""
    name = data.get("type")
    cls = _CLASSES.get((kind, name))
    if cls is None:
        _load_entry_points()
        cls = _CLASSES.get((kind, name))
    if cls is None:
        failed = _ENTRY_POINTS["failed"]
        raise ParameterError(
            f"unknown {kind} type {name!r}: the built-in ones are {sorted(builtin)}. A "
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


__all__ = ["ENTRY_POINT_GROUP", "kind_of", "rebuild", "register"]
