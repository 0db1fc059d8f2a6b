"""The layout of a run file (format "granflow-run", version 1; docs/format.md).

Root attributes (JSON strings where marked): ``format``, ``format_version``,
``granflow_version``, ``scene``/``shape``/``rule``/``boundary``/``integrator`` (JSON,
each component's ``to_dict()``), ``observables`` (JSON list of ``to_dict()``),
``settings`` (JSON, ``RunSettings``), ``info`` (JSON, the run counters), ``phase``,
``n_bodies``, ``area_fraction``, ``updated``. Groups: ``state``, ``equilibration``,
``results``, ``observables/<name>`` (``Observable.to_hdf5``) and ``checkpoint``
(``engine/<array>``, ``observables/<name>/<key>``, attribute ``progress`` in JSON).
"""

import json

from ..state import ARRAYS

FORMAT = "granflow-run"
# 2: the observables store their results under the public names, the engine its
# checkpoint by the names of the compiled loops' state (1: gf.load reads it, with the
# old result keys mapped; gf.resume refuses it)
VERSION = 2

STATE_UNITS = {name: units for name, (units, _) in ARRAYS.items()}


def dumps(value):
    """JSON text of ``value`` (NaN allowed: Python's json writes and reads it)."""
    return json.dumps(value, sort_keys=True)


def loads(text):
    """The value of a JSON attribute."""
    return json.loads(text)
