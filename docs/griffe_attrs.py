"""A griffe extension for the API reference (mkdocs.yml): ``__init__`` of attrs classes.

granflow's components and containers are attrs classes (``@attrs.define``,
``@attrs.frozen``), whose ``__init__`` attrs writes at import time. mkdocstrings reads
the sources statically (griffe) and imports nothing, so without help it would show
them without parameters and could not check their "Parameters" sections. This
extension writes the ``__init__`` signature that attrs generates from the class body,
as griffe's own extension does for dataclasses: every annotated attribute that is not
a ``ClassVar``, in order (base classes first), with ``attrs.field``'s ``default`` or
``factory`` (or none, where a helper of the module returns a field without them),
``init=False`` left out, ``alias`` as the name, a leading underscore dropped as attrs
drops it, and ``kw_only``.
"""

from __future__ import annotations

from typing import Any

import griffe

DECORATORS = {"attrs.define", "attrs.frozen", "attrs.mutable", "attr.s", "attr.attrs",
              "attr.define", "attr.frozen"}
FIELDS = {"attrs.field", "attr.field", "attr.ib"}


def _decorator(cls: griffe.Class):
    for decorator in cls.decorators:
        value = decorator.value
        path = getattr(value, "canonical_path", str(value))
        if path in DECORATORS:
            return value
    return None


def _arguments(expr) -> dict[str, Any]:
    if isinstance(expr, griffe.ExprCall):
        return {arg.name: arg.value for arg in expr.arguments
                if isinstance(arg, griffe.ExprKeyword)}
    return {}


def _required_helper(cls: griffe.Class, value) -> bool:
    """Whether ``value`` calls a function of the class's module that returns an
    ``attrs.field`` without a default or factory (``positions: np.ndarray = _array()``)."""
    if not isinstance(value, griffe.ExprCall):
        return False
    helper = cls.module.members.get(str(value.function))
    if helper is None or not helper.is_function:
        return False
    source = helper.source
    return any(f"{field}(" in source for field in FIELDS) and \
        "default=" not in source and "factory" not in source


def _own_parameters(cls: griffe.Class, kw_only: bool) -> list[griffe.Parameter]:
    parameters = []
    for member in cls.members.values():
        if not member.is_attribute or member.is_alias or member.annotation is None:
            continue
        if "class-attribute" in member.labels and "instance-attribute" not in member.labels:
            continue  # a ClassVar
        value = member.value
        field = _arguments(value) if (isinstance(value, griffe.ExprCall) and
                                      value.canonical_path in FIELDS) else None
        if field is not None and str(field.get("init")) == "False":
            continue
        if field is None:
            default = None if _required_helper(cls, value) else value
        elif "default" in field:
            default = field["default"]
        elif "factory" in field:
            default = griffe.ExprCall(function=field["factory"], arguments=[])
        else:
            default = None
        name = str(field["alias"]).strip("'\"") if field and "alias" in field \
            else member.name.lstrip("_")
        kind = (griffe.ParameterKind.keyword_only
                if kw_only or (field and str(field.get("kw_only")) == "True")
                else griffe.ParameterKind.positional_or_keyword)
        parameters.append(griffe.Parameter(name, annotation=member.annotation, kind=kind,
                                           default=default, docstring=member.docstring))
    return parameters


def _set_init(cls: griffe.Class) -> None:
    if "__init__" in cls.members or _decorator(cls) is None:
        return
    try:
        mro = cls.mro()
    except ValueError:
        mro = []
    parameters: dict[str, griffe.Parameter] = {}
    for klass in [*reversed(mro), cls]:
        decorator = _decorator(klass)
        if decorator is None:
            continue
        kw_only = str(_arguments(decorator).get("kw_only")) == "True"
        for parameter in _own_parameters(klass, kw_only):
            parameters.pop(parameter.name, None)
            parameters[parameter.name] = parameter
    ordered = sorted(parameters.values(),
                     key=lambda p: p.kind is griffe.ParameterKind.keyword_only)
    cls.set_member("__init__", griffe.Function(
        "__init__", lineno=0, endlineno=0, parent=cls, returns="None",
        parameters=griffe.Parameters(
            griffe.Parameter("self", kind=griffe.ParameterKind.positional_or_keyword),
            *ordered)))


def _walk(obj, seen: set[str]) -> None:
    if obj.canonical_path in seen:
        return
    seen.add(obj.canonical_path)
    if obj.is_class:
        _set_init(obj)
    for member in obj.members.values():
        if not member.is_alias and (member.is_module or member.is_class):
            _walk(member, seen)


class AttrsInit(griffe.Extension):
    """Writes the attrs-generated ``__init__`` of every attrs class of a package."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        _walk(pkg, set())
