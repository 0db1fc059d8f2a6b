"""Reading run files: ``load`` (the ``Results``) and ``read_simulation`` (a
``Simulation`` that continues the run bit for bit)."""

import contextlib
import os

import h5py
import numpy as np

from ..errors import GranflowError
from ..statistics import Estimate
from .errors import RunFileError
from .layout import FORMAT, VERSION, loads


@contextlib.contextmanager
def open_run(path):
    """The h5py File of a granflow run file, read-only; RunFileError (one line saying
    what is wrong) if it is missing, not HDF5, not a run file, newer than this
    granflow, or lacks a part that is read."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise RunFileError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise RunFileError(f"{path} is not a readable HDF5 file ({exc})") from None
    try:
        if f.attrs.get("format") != FORMAT:
            raise RunFileError(f"{path} is an HDF5 file but not a granflow run file")
        version = int(f.attrs.get("format_version", -1))
        if version > VERSION:
            raise RunFileError(f"{path} has run-file format {version}, newer than this "
                               f"granflow reads ({VERSION}): upgrade granflow")
        try:
            yield f
        except (KeyError, ValueError, TypeError, OSError) as exc:
            if isinstance(exc, RunFileError):
                raise
            if isinstance(exc, GranflowError):  # e.g. a plugin's type that is not known
                raise RunFileError(f"{path}: {exc}") from None
            raise RunFileError(f"{path} is corrupt or incomplete ({exc!r})") from None
    finally:
        f.close()


def _estimate(ds):
    value = ds[()]
    value = float(value) if np.ndim(value) == 0 else np.asarray(value)
    error = ds.attrs["error"]
    error = float(error) if np.ndim(error) == 0 else np.asarray(error)
    return Estimate(value, error, int(ds.attrs["n_samples"]), int(ds.attrs["cut"]),
                    float(ds.attrs["n_effective"]), bool(ds.attrs["converged"]),
                    bool(ds.attrs.get("trending", False)))


def _flat(group):
    """Flat dict "a/b" -> numpy array of every dataset below ``group``."""
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            out[name] = np.array(obj[()])
    group.visititems(visit)
    return out


def scene_of(f):
    """The Scene stored in an open run file."""
    from ..boundaries import from_dict as boundary
    from ..rules import from_dict as rule
    from ..scene import Scene
    from ..shapes import from_dict as shape

    return Scene(shape(loads(f.attrs["shape"])), rule(loads(f.attrs["rule"])),
                 boundary(loads(f.attrs["boundary"])))


def load(path):
    """The ``Results`` of the run file ``path`` (as of its last checkpoint);
    ``.simulation()`` on them continues the run."""
    from ..observables import Histogram
    from ..results import NAMES, Results

    with open_run(path) as f:
        estimates, units = {}, {}
        order = {name: k for k, name in enumerate(NAMES)}
        for name, ds in sorted(f["results"].items(), key=lambda kv: order.get(kv[0], 1e9)):
            estimates[name] = _estimate(ds)
            units[name] = str(ds.attrs["units"])
        raw, hists = {}, {}
        for name, g in f["observables"].items():
            raw[name] = {k: _estimate(ds) for k, ds in g["results"].items()}
            if "histograms" in g:
                hists[name] = {
                    k: Histogram(h["edges"][()], h["density"][()], h["error"][()],
                                 int(h.attrs["n_samples"]), int(h.attrs["cut"]),
                                 str(h["edges"].attrs["units"]))
                    for k, h in g["histograms"].items()}
        info = loads(f.attrs["info"])
    return Results(estimates, units, info, raw, hists, path=os.fspath(path))


def read_simulation(path):
    """A ``Simulation`` at the checkpoint of ``path`` with its run (observables,
    settings, progress) restored; ``sim.run()`` continues it, writing to ``path``."""
    from ..integrators import EventDriven
    from ..observables import from_dict as observable
    from ..run import RunProgress, RunSettings
    from ..simulation import Simulation

    with open_run(path) as f:
        scene = scene_of(f)
        integ = loads(f.attrs["integrator"])
        if integ.pop("type", None) != "EventDriven":
            raise RunFileError(f"{path}: only EventDriven runs can be continued")
        integrator = EventDriven(**integ)
        observables = [observable(d) for d in loads(f.attrs["observables"])]
        ck = f["checkpoint"]
        for o in observables:
            o.restore(scene, _flat(ck["observables"][o.name]))
        engine = _flat(ck["engine"])
        settings = RunSettings(**loads(f.attrs["settings"]))
        progress = RunProgress(**loads(ck.attrs["progress"]))
    return Simulation.from_checkpoint(scene, engine, integrator, observables,
                                      run=(settings, progress, path))


def stored_state(path):
    """(Scene, State) of the last checkpoint of ``path`` (for plots)."""
    from ..state import State

    with open_run(path) as f:
        g = f["state"]
        state = State(g["positions"][()], g["velocities"][()], g["angles"][()],
                      g["angular_velocities"][()], g["box"][()],
                      float(g.attrs["time"]), float(g.attrs["shear_offset"]))
        return scene_of(f), state


__all__ = ["load", "open_run", "read_simulation", "scene_of", "stored_state"]
