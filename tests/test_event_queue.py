"""The event calendar (granflow.integrators.event_queue): after any sequence of key
changes its root is the earliest key and, among equal keys, the smallest body index
(the order a binary tournament tree whose left child wins ties gives), and every node
is what a fresh build gives."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from granflow.integrators.event_queue import (event_queue_arrays, queue_build, queue_root,
                                              queue_runner_up, queue_update)

# keys from a small set, so that ties are common; inf is a body with nothing to do
KEYS = st.sampled_from([0.0, 0.5, 1.0, 1.5, 2.0, np.inf])


@settings(max_examples=200, deadline=None)
@given(data=st.data(), n=st.integers(2, 150))
def test_root_is_the_earliest_key_with_ties_to_the_smallest_index(data, n):
    ev_t = np.array(data.draw(st.lists(KEYS, min_size=n, max_size=n)))
    cr_t = np.array(data.draw(st.lists(KEYS, min_size=n, max_size=n)))
    queue, qoff = event_queue_arrays(n)
    queue_build(queue, qoff, ev_t, cr_t, n)
    changes = data.draw(st.lists(st.tuples(st.integers(0, n - 1), KEYS, st.booleans()),
                                 max_size=60))
    for i, key, is_crossing in changes:
        (cr_t if is_crossing else ev_t)[i] = key
        queue_update(queue, qoff, ev_t, cr_t, i)
        keys = np.minimum(ev_t, cr_t)
        body, key_root = queue_root(queue, qoff)
        assert key_root == keys.min()
        if np.isfinite(key_root):
            assert body == int(np.argmin(keys))  # argmin: the first of equal keys
    fresh, _ = event_queue_arrays(n)
    queue_build(fresh, qoff, ev_t, cr_t, n)
    assert np.array_equal(queue, fresh)


def test_levels_are_padded_to_whole_cache_lines():
    for n in (2, 3, 4, 5, 17, 1000, 4097):
        queue, qoff = event_queue_arrays(n)
        assert queue.ctypes.data % 64 == 0
        assert qoff[1] >= n and all(np.diff(qoff[:-1]) % 4 == 0)
        assert qoff[-1] - qoff[-2] == 1  # the root alone
        assert len(queue) == qoff[-1]


@settings(max_examples=200, deadline=None)
@given(data=st.data(), n=st.integers(2, 3000))
def test_runner_up_is_the_second_earliest_unless_it_shares_the_winners_branch(data, n):
    """``queue_runner_up`` (the prefetching hint) looks at the children of the two
    nodes below the root on the winner's path: it returns the body of the second
    smallest key (distinct keys) whenever that body's ancestor two levels below the
    root is not the winner's, and otherwise some other body or -1, never the winner."""
    seed = data.draw(st.integers(0, 2 ** 32 - 1))
    ev_t = np.random.default_rng(seed).permutation(n).astype(float)
    cr_t = np.full(n, np.inf)
    queue, qoff = event_queue_arrays(n)
    queue_build(queue, qoff, ev_t, cr_t, n)
    winner, _ = queue_root(queue, qoff)
    second = int(np.argsort(ev_t)[1])
    guess = queue_runner_up(queue, qoff)
    assert guess != winner and -1 <= guess < n
    levels = len(qoff) - 2  # the root's level; bodies sit at level 0
    shift = 2 * max(levels - 2, 0)  # index >> shift: ancestor two levels below the root
    if levels <= 2 or (second >> shift) != (winner >> shift):
        assert guess == second
