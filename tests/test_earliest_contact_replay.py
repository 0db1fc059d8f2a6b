"""The replay bench's candidate search (granflow.bench.engine.earliest_contact_replay,
variant (c)) rests on its own cos/sin and rotation series: they must be libm's and
``disk_pair.turned``'s to rounding, or its comparison with the engine means nothing."""

import math

import numpy as np

from granflow.bench.engine.earliest_contact_replay import cis, turned_estrin
from granflow.shapes.disk_pair import SERIES_MAX, turned


def test_cis_is_libm_cos_and_sin_to_rounding():
    # within 2 ulp of 1 (4.4e-16): the table's entries are correctly rounded, the
    # reduction exact to |k| < 2^20, the series truncated below 1e-21
    rng = np.random.default_rng(1)
    xs = np.concatenate([rng.uniform(-1e5, 1e5, 2000), rng.uniform(-7.0, 7.0, 2000),
                         [0.0, math.pi / 64, -math.pi / 64, math.pi, 2e5]])
    for x in xs:
        c, s = cis(float(x))
        assert abs(c - math.cos(x)) <= 4.5e-16 and abs(s - math.sin(x)) <= 4.5e-16, x


def test_turned_estrin_is_turned_to_rounding():
    rng = np.random.default_rng(2)
    for x, th in zip(rng.uniform(-2 * SERIES_MAX, 2 * SERIES_MAX, 2000),
                     rng.uniform(-math.pi, math.pi, 2000)):
        c0, s0 = math.cos(th), math.sin(th)
        a, b = turned_estrin(c0, s0, float(x)), turned(c0, s0, float(x))
        assert abs(a[0] - b[0]) <= 4.5e-16 and abs(a[1] - b[1]) <= 4.5e-16, x
    assert turned_estrin(0.6, 0.8, 0.0) == (0.6, 0.8)
