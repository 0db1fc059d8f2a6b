"""``write_run``: the whole run file, written atomically (``atomic_path``)."""

import datetime

import h5py
import numpy as np

from ..results import locate
from .atomic import atomic_path
from .layout import FORMAT, STATE_UNITS, VERSION, dumps


def _flat(group, data):
    """Datasets of ``group`` from a flat dict whose keys may hold "/" (subgroups)."""
    for key, value in data.items():
        group.create_dataset(key, data=np.asarray(value))


def _results(group, results):
    for name, est in results.items():
        obs, key, description = locate(name)
        ds = group.create_dataset(name, data=np.asarray(est.value, dtype=float))
        ds.attrs.update({"error": float(est.error), "units": results.units[name],
                         "observable": obs, "key": key, "description": description,
                         **est.attributes()})


def write_run(path, run, results=None):
    """Write ``run`` (a ``granflow.run.Run``) to ``path``: everything in
    ``granflow.io.layout``; ``results`` (its current ``Results``, or None before the
    first sample) fill ``results`` and ``observables``."""
    from .. import __version__

    sim = run.simulation
    scene = sim.scene
    state = sim.state
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        a = f.attrs
        a["format"] = FORMAT
        a["format_version"] = VERSION
        a["granflow_version"] = __version__
        a["scene"] = dumps(scene.to_dict())
        a["shape"] = dumps(scene.shape.to_dict())
        a["rule"] = dumps(scene.rule.to_dict())
        a["boundary"] = dumps(scene.boundary.to_dict())
        a["integrator"] = dumps(sim.integrator.to_dict())
        a["observables"] = dumps([o.to_dict() for o in run.observables])
        a["settings"] = dumps(run.settings.to_dict())
        a["info"] = dumps(run.info() if results is None else dict(results.info))
        a["phase"] = run.progress.phase
        a["n_bodies"] = state.n
        if run.settings.seed is not None:
            a["seed"] = int(run.settings.seed)
        a["area_fraction"] = state.n * scene.shape.area / float(np.prod(state.box))
        a["updated"] = datetime.datetime.now(datetime.timezone.utc).isoformat()

        sg = f.create_group("state")
        for field, units in STATE_UNITS.items():
            sg.create_dataset(field, data=getattr(state, field)).attrs["units"] = units
        sg.attrs["time"] = state.time
        sg.attrs["shear_offset"] = state.shear_offset

        eq = f.create_group("equilibration")
        eq.create_dataset("T", data=np.asarray(run.progress.eq_T, dtype=float)
                          ).attrs["units"] = "m D^2 / tau^2"
        eq.create_dataset("S", data=np.asarray(run.progress.eq_S, dtype=float)
                          ).attrs["units"] = "1"
        eq.attrs["sample_every"] = run.settings.sample_every

        rg = f.create_group("results")
        og = f.create_group("observables")
        if results is not None:
            _results(rg, results)
            cut = int(results.info["cut"])
            for o in run.observables:
                if o.n_samples:
                    o.to_hdf5(og.create_group(o.name), cut)

        cg = f.create_group("checkpoint")
        cg.attrs["progress"] = dumps(run.progress.to_dict())
        _flat(cg.create_group("engine"), sim.checkpoint())
        cog = cg.create_group("observables")
        for o in run.observables:
            _flat(cog.create_group(o.name), o.state_dict())
