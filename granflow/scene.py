"""``Scene``: what is simulated - one body shape, one collision rule, one boundary."""

import attrs

from .boundaries import Boundary
from .errors import ParameterError
from .rules import CollisionRule
from .shapes import Shape


def _check(kind, cls):
    def validator(instance, attribute, value):
        if not isinstance(value, cls):
            raise ParameterError(
                f"Scene {attribute.name} must be a granflow {kind} "
                f"(an instance of granflow.{cls.__name__}), got {value!r}")
    return validator


@attrs.frozen
class Scene:
    """Immutable composition of a ``Shape``, a ``CollisionRule`` and a ``Boundary``.

    Parameters
    ----------
    shape : Shape
        The body shape (all bodies alike).
    rule : CollisionRule
        The law of impact.
    boundary : Boundary
        The box's images and mean flow.

    Raises
    ------
    granflow.ParameterError
        If a component is not of its kind.
    """

    shape: Shape = attrs.field(validator=_check("shape", Shape))
    rule: CollisionRule = attrs.field(validator=_check("collision rule", CollisionRule))
    boundary: Boundary = attrs.field(validator=_check("boundary", Boundary))

    def to_dict(self):
        """JSON-able description of the three components.

        Returns
        -------
        dict
            ``{"shape": ..., "rule": ..., "boundary": ...}``, each the component's
            ``to_dict()``.
        """
        return {"shape": self.shape.to_dict(), "rule": self.rule.to_dict(),
                "boundary": self.boundary.to_dict()}
