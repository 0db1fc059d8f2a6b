"""The neighbour-list estimate (granflow.bench.engine.neighbour_list_estimate) on a small
sheared scene: lists grow with the skin and last longer, and a list of skin s holds
about the bodies of a disk of radius range + s at the number density."""

import math

import pytest

from granflow.bench.engine import neighbour_list_estimate as estimate


def test_lists_grow_and_last_longer_with_the_skin(capsys):
    estimate.main(["--n", "300", "--time", "0.3", "--skins", "0.5", "1.5"])
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[2:]]
    (s1, size1, life1, nu1, rebuild1), (s2, size2, life2, nu2, rebuild2) = [
        [float(x) for x in row] for row in rows]
    assert (s1, s2) == (0.5, 1.5)
    assert size1 < size2 and life1 < life2 and rebuild1 > rebuild2 > 0.0
    assert nu1 == nu2 > 0.0              # the same stretch of the same run
    # 300 dumbbells L/D 1 (area pi / 2 each) at area fraction 0.5, range 2: a disk of
    # radius 3.5 holds 0.5 / (pi / 2) pi 3.5^2 = 12.25 centres, +- 15 % for the pair
    # correlation at this density (11.3 with 2000 bodies)
    expected = 0.5 / (math.pi / 2) * math.pi * 3.5 ** 2
    assert abs(size2 - expected) < 0.15 * expected


@pytest.mark.parametrize("argv", [["--n", "1"], ["--dt", "0"], ["--skins", "1", "-1"]])
def test_bad_arguments_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        estimate.main(argv)
    assert exit_info.value.code == 2 and "must be" in capsys.readouterr().err
