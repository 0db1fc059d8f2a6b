"""The event calendar of the event-driven loop: a 4-ary tournament tree.

Every body has one key, min(ev_t[i], cr_t[i]) (its next collision candidate or cell
crossing). ``queue`` (rows = entries, columns [key, body]) holds the tree level by
level from the leaves up: level 0 is the n bodies' keys (entry i is body i), and entry
p of level L is the smallest of entries 4p .. 4p + 3 of level L - 1 with the body it
belongs to; ``qoff[L]`` is where level L starts (levels padded to multiples of 4
entries with key inf, body -1) and the last level is the root alone. Ties go to the
smaller body index, as in a binary tournament tree whose left child wins ties, so the
event order is the same as with one.

Why 4-ary with key and body side by side: the four children of a node are 64 bytes,
one cache line when ``queue`` starts on a line (``event_queue_arrays`` aligns it), and
the tree is half as deep as a binary one. ``python -m granflow.bench.engine.event_queue_cost`` (a
pop and two updates per step, CPU ns, against the binary tree with separate key and
winner arrays that it replaced; two runs): N = 1e3 121-146 -> 94-110, 1e4 140-159 ->
113-127, 1e5 207-212 -> 214-216, 1e6 389-539 -> 366-385. (An 8-ary tree was slower
below 1e5.) In the engine the difference is within the noise of the machine; the
event order, and so every run, is exactly the same.

Plain ``numba.njit`` functions inlined into (and cached with) each generated loop.
"""

import math

import numba as nb
import numpy as np

from .body_records import aligned_rows

ARITY = 4


def queue_levels(n):
    """``qoff``: the first entry of each level, then the total number of entries."""
    offsets = []
    size = n
    total = 0
    while True:
        offsets.append(total)
        if size == 1:
            total += 1
            break
        total += -(-size // ARITY) * ARITY
        size = -(-size // ARITY)
    return np.array(offsets + [total], np.int64)


def event_queue_arrays(n):
    """(queue, qoff) for n bodies, ``queue`` starting on a 64-byte boundary (contents
    are set by ``queue_build``)."""
    qoff = queue_levels(n)
    return aligned_rows(int(qoff[-1]), 2), qoff


@nb.njit(inline="always")
def queue_root(queue, qoff):
    """(body, key) of the earliest event."""
    root = qoff[len(qoff) - 2]
    return int(queue[root, 1]), queue[root, 0]


@nb.njit(inline="always")
def queue_runner_up(queue, qoff):
    """A likely body of the event after the root's, or -1: the smallest entry other
    than the root's body among the children of the two nodes below the root on its
    body's path (the true runner-up is there unless it is deeper on that path). A
    hint (for prefetching), read from the top two levels, which stay in cache."""
    top = len(qoff) - 2
    winner = queue[qoff[top], 1]
    key = math.inf
    body = -1.0
    node = 0
    for level in range(top - 1, max(top - 3, -1), -1):
        first = qoff[level] + ARITY * node
        path = 0
        for c in range(ARITY):
            if queue[first + c, 1] == winner:
                path = c
            elif queue[first + c, 0] < key:
                key = queue[first + c, 0]
                body = queue[first + c, 1]
        node = ARITY * node + path
    return int(body)


@nb.njit(inline="always")
def queue_path_lines(qoff, i, level):
    """Row of ``queue`` where the children of body i's ancestor at ``level`` (>= 1)
    start: the cache line ``queue_update(i)`` reads at that level."""
    return qoff[level - 1] + ARITY * (i >> (2 * level))


@nb.njit(inline="always")
def _key(ev_t, cr_t, i):
    a = ev_t[i]
    b = cr_t[i]
    return a if a < b else b


@nb.njit(inline="always")
def _smallest_child(queue, first):
    """(key, body) of the smallest of entries first .. first + 3 (the first on ties)."""
    key = queue[first, 0]
    body = queue[first, 1]
    for c in range(1, ARITY):
        kc = queue[first + c, 0]
        if kc < key:
            key = kc
            body = queue[first + c, 1]
    return key, body


@nb.njit(inline="always")
def queue_update(queue, qoff, ev_t, cr_t, i):
    """Body i's key changed: set its leaf and re-establish the nodes above it, stopping
    at the first node that already holds its new smallest entry (O(log_4 N))."""
    queue[i, 0] = _key(ev_t, cr_t, i)
    idx = i
    for level in range(1, len(qoff) - 1):
        p = idx >> 2
        key, body = _smallest_child(queue, queue_path_lines(qoff, i, level))
        node = qoff[level] + p
        if queue[node, 0] == key and queue[node, 1] == body:
            return
        queue[node, 0] = key
        queue[node, 1] = body
        idx = p


@nb.njit(inline="always")
def queue_build(queue, qoff, ev_t, cr_t, n):
    """Build the whole tree from the bodies' keys (each node as ``queue_update`` sets
    it; nodes of padding only: key inf, body -1)."""
    for e in range(qoff[1]):
        queue[e, 0] = _key(ev_t, cr_t, e) if e < n else math.inf
        queue[e, 1] = e if e < n else -1.0
    for level in range(1, len(qoff) - 1):
        for p in range(qoff[level + 1] - qoff[level]):
            first = qoff[level - 1] + ARITY * p
            key = math.inf
            body = -1.0
            if first < qoff[level]:
                key, body = _smallest_child(queue, first)
            queue[qoff[level] + p, 0] = key
            queue[qoff[level] + p, 1] = body
