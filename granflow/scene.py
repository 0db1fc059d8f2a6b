"""``Scene``: what is simulated - one body shape (or a ``Species`` mixture of one shape
type), one collision rule, one boundary."""

import attrs

from .boundaries import Boundary
from .errors import ParameterError
from .rules import CollisionRule
from .shapes import Shape
from .shapes.species import members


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
        The body shape (all bodies alike), or a ``granflow.Species`` mixture.
    rule : CollisionRule
        The law of impact.
    boundary : Boundary
        The box's images and mean flow.

    Raises
    ------
    granflow.ParameterError
        If a component is not of its kind, or the rule is not smooth (a tangential
        impulse changes spins) while the shape does not rotate (``rotating`` False:
        its scenes compile no rotation, so the spins would stay frozen and the
        recorded energy loss would not match the state).
    """

    shape: Shape = attrs.field(validator=_check("shape", Shape))
    rule: CollisionRule = attrs.field(validator=_check("collision rule", CollisionRule))
    boundary: Boundary = attrs.field(validator=_check("boundary", Boundary))

    def __attrs_post_init__(self):
        if not self.rule.smooth and not type(self.shape).rotating:
            raise ParameterError(
                f"{type(self.rule).__name__} is not a smooth rule (its impulse can have "
                f"a tangential part, which spins the bodies), but "
                f"{type(self.shape).__name__} does not rotate (rotating = False: its "
                "scenes compile no rotation): use a rotating shape (rough disks are "
                "granflow.FusedDisks.dumbbell(0.0)), or set smooth = True on a rule "
                "whose impulse is always along the normal")

    @property
    def spins(self):
        """Per species (one entry for a plain shape): do its bodies have a rotational
        degree of freedom, tuple of bool. True when the shape rotates
        (``type(shape).rotating``) and either is oriented (collisions exert torque on a
        dumbbell) or the rule is not smooth (a rough rule spins even a disk); a smooth
        disk's spin never changes, so it is no degree of freedom. The observables count
        T_omega, omega' and <omega> over exactly these bodies, and ``initial_state``
        gives them Maxwellian spins."""
        rotating = type(self.shape).rotating
        return tuple(rotating and (m.oriented or not self.rule.smooth)
                     for m in members(self.shape))

    @property
    def spinning(self):
        """True if any body has a rotational degree of freedom (``spins``)."""
        return any(self.spins)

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
