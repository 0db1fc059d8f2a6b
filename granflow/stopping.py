"""The stopping rule of a run with target errors: which targets are reached, and
why the others are not.

A target ``name -> error`` is reached when the result's standard error is at most
``error``: relative to the value for results with units (T, p, nu, ...), absolute for
dimensionless ones (S, theta_p, ratios); and only where the error can be trusted (the
blocking found its plateau and the series does not trend, ``Estimate.trusted``).
"""

import math

from .results import locate

TARGET_CHECK = 16         # samples between target-error checks in a run's first 320
CHECKS_PER_DOUBLING = 10  # then as many checks per doubling of the samples


def target_check_due(samples):
    """Whether a run checks its target errors after ``samples`` samples: every
    ``TARGET_CHECK`` samples up to 2 x CHECKS_PER_DOUBLING x TARGET_CHECK, then every
    step = TARGET_CHECK x 2^floor(log2(samples / (CHECKS_PER_DOUBLING x TARGET_CHECK)))
    samples, i.e. ``CHECKS_PER_DOUBLING`` checks per doubling. A check costs time
    proportional to the samples so far, so the checks of a run cost about
    2 x CHECKS_PER_DOUBLING times one final evaluation instead of growing as the
    square of its length; a run stops at most 1 / CHECKS_PER_DOUBLING (10 %) later than
    its target is reached. A function of the count alone, so that a resumed run checks
    where the uninterrupted one does."""
    if samples <= 0:
        return False
    doublings = max(samples // (CHECKS_PER_DOUBLING * TARGET_CHECK), 1).bit_length() - 1
    return samples % (TARGET_CHECK << doublings) == 0


def estimates_so_far(observables, names, cut=None):
    """name -> Estimate of the named results from the samples so far (only their
    observables are evaluated), with the common cut of the final results (the largest
    MSER cut of the sampled observables) unless ``cut`` is given."""
    sampled = [o for o in observables if o.n_samples]
    if cut is None:
        cut = max([o.resolve_cut("auto") for o in sampled] or [0])
    by_name = {o.name: o for o in sampled}
    cache, out = {}, {}
    for name in names:
        obs, key, _ = locate(name, observables)
        if obs in by_name:
            if obs not in cache:
                cache[obs] = by_name[obs].result(cut)
            if key in cache[obs]:
                out[name] = cache[obs][key]
    return out


def units_of(observables, names):
    """name -> units string of each named result ("1": dimensionless)."""
    by_name = {o.name: o for o in observables}
    out = {}
    for name in names:
        obs, key, _ = locate(name, observables)
        out[name] = by_name[obs].unit(key)
    return out


def target_status(targets, estimates, units):
    """name -> "" if the target error of that result is reached, else why not.

    ``targets``: name -> error; ``estimates``: name -> ``Estimate``; ``units``: name ->
    units ("1" = dimensionless: the error is absolute, else relative to the value).
    """
    out = {}
    for name, goal in targets.items():
        est = estimates.get(name)
        if est is None:
            out[name] = "not measured yet"
            continue
        err, value = float(est.error), float(est.value)
        relative = units[name] != "1"
        have = err / abs(value) if relative and value != 0.0 else err
        text = f"{100 * have:.2g}%" if relative else f"{have:.2g}"
        want = f"{100 * goal:.2g}%" if relative else f"{goal:.2g}"
        if not (math.isfinite(err) and math.isfinite(value)):
            out[name] = "no finite estimate yet"
        elif est.trending:
            out[name] = f"error {text}, but the series is still drifting (no steady value)"
        elif not est.converged:
            out[name] = (f"error {text} is a lower bound: the blocking found no plateau "
                         "(the run is short for its correlation time)")
        elif have > goal:
            out[name] = f"error {text} > target {want}"
        else:
            out[name] = ""
    return out


__all__ = ["estimates_so_far", "target_status", "units_of"]
