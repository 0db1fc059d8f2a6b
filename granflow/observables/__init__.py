"""The paper's observables and the ``Observable`` protocol (docs/observables.md).

``paper()`` returns a fresh list of the full set; ``observe`` drives any list of them
over a simulation; ``collect`` gathers their results. See ``base`` for the protocol and
units, ``kinematics`` and ``collisional`` for the shared definitions (peculiar velocity,
stress, energy balance), ``granflow.statistics`` for the errors.
"""

from ..registry import rebuild, register
from .angular_velocity import MeanAngularVelocity
from .base import Observable
from .dissipation import Dissipation
from .driver import observe, observe_interval
from .energy_balance import EnergyBalance
from .fits import PowerLawFit, fit_aspect, fit_power_law, fit_restitution
from .frequency import CollisionFrequency
from .histogram import Histogram
from .order import OrientationalOrder
from .profiles import Profiles
from .ratios import PaperRatios
from .stress import Stress
from .temperature import GranularTemperature
from .velocity_distribution import VelocityDistribution

BUILTIN = {cls.__name__: cls for cls in (
    OrientationalOrder, GranularTemperature, CollisionFrequency, Stress,
    MeanAngularVelocity, Dissipation, EnergyBalance, VelocityDistribution, PaperRatios,
    Profiles)}


def paper(scene=None):
    """A fresh list of the paper's observables, with default parameters.

    Parameters
    ----------
    scene : Scene, optional
        If given, only the observables that apply to it (``Observable.applies_to``: no
        order parameter or mean spin for disks).

    Returns
    -------
    list of Observable"""
    full = [cls() for cls in BUILTIN.values()]
    return [o for o in full if scene is None or o.applies_to(scene)]


for _cls in BUILTIN.values():
    register(_cls)


def from_dict(data):
    """Rebuild an observable from ``Observable.to_dict()`` (a built-in one or a
    registered plugin's: ``granflow.registry.rebuild``)."""
    return rebuild("observable", data)


def collect(observables, cut="auto"):
    """The results of every observable, cut alike.

    Parameters
    ----------
    observables : list of Observable
        Observables fed by the same driver.
    cut : "auto" or int
        "auto": one common cut, the largest MSER cut of all observables, for all of
        them; an integer: that many leading samples.

    Returns
    -------
    dict
        Observable name -> its ``result(cut)``."""
    if isinstance(cut, str):
        cut = max([o.resolve_cut(cut) for o in observables] or [0])
    return {o.name: o.result(cut) for o in observables}


__all__ = [
    "BUILTIN", "CollisionFrequency", "Dissipation", "EnergyBalance",
    "GranularTemperature", "Histogram", "MeanAngularVelocity", "Observable",
    "OrientationalOrder", "PaperRatios", "PowerLawFit", "Profiles", "Stress",
    "VelocityDistribution", "collect", "fit_aspect", "fit_power_law", "fit_restitution",
    "from_dict", "observe", "observe_interval", "paper",
]
