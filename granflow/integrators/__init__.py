"""Integrators: the abstract ``Integrator`` and the exact ``EventDriven`` engine."""

from .base import Integrator
from .event_driven import EventDriven, EventDrivenEngine

__all__ = ["Integrator", "EventDriven", "EventDrivenEngine"]
