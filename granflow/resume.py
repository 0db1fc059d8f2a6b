"""``resume``: the one way to continue a run from its run file."""

from .integrators import EventDriven
from .io.errors import RunFileError
from .io.layout import VERSION, loads
from .io.read import flat_datasets, open_run, scene_of
from .observables import from_dict as observable_from_dict
from .run import RunProgress, RunSettings
from .simulation import Simulation


def resume(path):
    """A ``Simulation`` at the last checkpoint of the run file ``path``, its run
    (observables, settings, progress) restored: ``sim.run()`` without arguments
    finishes an interrupted run bit for bit as if it had never stopped, writing to
    ``path``; ``sim.run(strain=...)`` measures on.

    Parameters
    ----------
    path : str or os.PathLike
        A granflow run file (``Simulation.run(out=...)``, ``granflow run --out``).

    Returns
    -------
    Simulation

    Raises
    ------
    RunFileError
        The file is missing, not a run file, corrupt, written by an older granflow
        (whose checkpoint this engine does not read), or of an integrator that cannot be
        continued (only ``EventDriven`` runs can).
    """
    with open_run(path) as f:
        version = int(f.attrs["format_version"])
        if version < VERSION:
            raise RunFileError(
                f"{path} was written by an older granflow (run-file format {version}; "
                f"this one writes {VERSION}): granflow.load reads its results, but its "
                "run cannot be continued; start a new run")
        scene = scene_of(f)
        integ = loads(f.attrs["integrator"])
        if integ.pop("type", None) != "EventDriven":
            raise RunFileError(f"{path}: only EventDriven runs can be continued")
        integrator = EventDriven(**integ)
        observables = [observable_from_dict(d) for d in loads(f.attrs["observables"])]
        ck = f["checkpoint"]
        for o in observables:
            o.restore(scene, flat_datasets(ck["observables"][o.name]))
        engine = flat_datasets(ck["engine"])
        settings = RunSettings(**loads(f.attrs["settings"]))
        progress = RunProgress(**loads(ck.attrs["progress"]))
    return Simulation.from_checkpoint(scene, engine, integrator, observables,
                                      run=(settings, progress, path))


__all__ = ["resume"]
