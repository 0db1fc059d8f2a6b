"""Cost of the event calendar: granflow's 4-ary tournament tree against the binary one
it replaced (separate key and winner arrays, left child wins ties, one sibling read
per level).

    python -m granflow.bench.engine.event_queue_cost [--reps 1000000]

Each step pops the root, gives that body a new key (root + exponential(1)) and gives a
random body a new key, as a collision changes the keys of its two bodies. CPU time per
step, minus the time of drawing the random numbers alone, min of two rounds; both
queues must pop the same bodies in the same order (checked).
"""

import argparse
import math
import time

import numba as nb
import numpy as np

from granflow.integrators.event_queue import (event_queue_arrays, queue_build, queue_root,
                                              queue_update)


@nb.njit
def binary_update(tree, tkey, keys, m, i):
    k = m + i
    key = keys[i]
    win = i
    tkey[k] = key
    while k > 1:
        sib = k ^ 1
        sk = tkey[sib]
        if (sk <= key) if (k & 1) else (sk < key):
            key = sk
            win = tree[sib]
        k >>= 1
        if tree[k] == win and tkey[k] == key:
            return
        tree[k] = win
        tkey[k] = key


@nb.njit
def binary_build(tree, tkey, keys, m, n):
    for i in range(m):
        tree[m + i] = i if i < n else -1
        tkey[m + i] = keys[i] if i < n else math.inf
    for k in range(m - 1, 0, -1):
        left = 2 * k
        win = left if tkey[left] <= tkey[left + 1] else left + 1
        tree[k] = tree[win]
        tkey[k] = tkey[win]


@nb.njit
def run_binary(tree, tkey, keys, m, n, reps, seed):
    np.random.seed(seed)
    order = 0
    for _ in range(reps):
        i = tree[1]
        t = tkey[1]
        keys[i] = t + np.random.exponential(1.0)
        binary_update(tree, tkey, keys, m, i)
        j = np.random.randint(0, n)
        keys[j] = t + np.random.exponential(1.0)
        binary_update(tree, tkey, keys, m, j)
        order = order * 31 + i
    return order


@nb.njit
def run_quaternary(queue, qoff, keys, inf_keys, n, reps, seed):
    np.random.seed(seed)
    order = 0
    for _ in range(reps):
        i, t = queue_root(queue, qoff)
        keys[i] = t + np.random.exponential(1.0)
        queue_update(queue, qoff, keys, inf_keys, i)
        j = np.random.randint(0, n)
        keys[j] = t + np.random.exponential(1.0)
        queue_update(queue, qoff, keys, inf_keys, j)
        order = order * 31 + i
    return order


@nb.njit
def draws_only(n, reps, seed):
    np.random.seed(seed)
    s = 0.0
    for _ in range(reps):
        s += np.random.exponential(1.0) + np.random.exponential(1.0) + np.random.randint(0, n)
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=1_000_000)
    args = ap.parse_args()
    print("N | binary ns/step | 4-ary ns/step")
    for n in (1000, 10_000, 100_000, 1_000_000):
        m = 1 << max(1, (n - 1).bit_length())
        best = [math.inf, math.inf]
        for _ in range(2):
            start = np.random.default_rng(1).exponential(1.0, n)
            kb = start.copy()
            tree = np.full(2 * m, -1, np.int64)
            tkey = np.full(2 * m, np.inf)
            binary_build(tree, tkey, kb, m, n)
            kq = start.copy()
            never = np.full(n, np.inf)  # the queue's second key array (crossings)
            queue, qoff = event_queue_arrays(n)
            queue_build(queue, qoff, kq, never, n)
            run_binary(tree, tkey, kb, m, n, 10, 1)
            run_quaternary(queue, qoff, kq, never, n, 10, 1)
            draws_only(n, 10, 1)
            t0 = time.process_time()
            ob = run_binary(tree, tkey, kb, m, n, args.reps, 2)
            t1 = time.process_time()
            oq = run_quaternary(queue, qoff, kq, never, n, args.reps, 2)
            t2 = time.process_time()
            draws_only(n, args.reps, 2)
            t3 = time.process_time()
            assert ob == oq, "the two queues popped different bodies"
            best[0] = min(best[0], ((t1 - t0) - (t3 - t2)) / args.reps * 1e9)
            best[1] = min(best[1], ((t2 - t1) - (t3 - t2)) / args.reps * 1e9)
        print(f"{n} | {best[0]:.0f} | {best[1]:.0f}", flush=True)


if __name__ == "__main__":
    main()
