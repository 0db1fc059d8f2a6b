"""Integrators: the abstract ``Integrator``, the exact ``EventDriven`` engine and the
paper's time-stepped ``Retrospective`` integrator."""

from .base import Integrator
from .event_driven import EventDriven, EventDrivenEngine
from .retrospective import Retrospective, RetrospectiveEngine

__all__ = ["Integrator", "EventDriven", "EventDrivenEngine", "Retrospective",
           "RetrospectiveEngine"]
