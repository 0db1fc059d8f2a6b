"""granflow.statistics: MSER cut, blocking errors, delta method.

Every random test uses a fixed seed; the tolerances are set from the statistics of the
estimator (stated at each assertion), so a correct implementation fails with a
probability far below 1e-3 for any seed, and a wrong one (no blocking, wrong variance,
no cut) fails by a wide margin.
"""

import math

import numpy as np
import pytest
from scipy.signal import lfilter

from granflow import statistics as st


def ar1(rng, n, phi, reps=1):
    """Stationary AR(1) series x_t = phi x_{t-1} + eps_t, eps ~ N(0, 1): (reps, n)."""
    eps = rng.normal(size=(reps, n))
    eps[:, 0] /= math.sqrt(1.0 - phi ** 2)          # start in the stationary law
    return lfilter([1.0], [1.0, -phi], eps, axis=1)


def ar1_stderr(n, phi):
    """Exact standard deviation of the mean of n samples of the stationary AR(1):
    var = sigma_x^2 / n [1 + 2 sum_k (1 - k/n) phi^k], sigma_x^2 = 1 / (1 - phi^2)."""
    k = np.arange(1, n)
    return math.sqrt((1.0 + 2.0 * np.sum((1.0 - k / n) * phi ** k)) / ((1.0 - phi ** 2) * n))


def test_block_error_of_ar1_matches_the_analytic_standard_error():
    rng = np.random.default_rng(11)
    n, phi, reps = 4096, 0.9, 200          # correlation time (1+phi)/(1-phi) = 19 samples
    x = ar1(rng, n, phi, reps)
    exact = ar1_stderr(n, phi)
    errors = np.array([st.block_error(s)[1] for s in x])
    ratio = errors.mean() / exact
    # The chosen plateau level has n_k ~ 16-32 blocks, so one estimate scatters by
    # ~1/sqrt(2 (n_k - 1)) ~ 17 % (measured); the mean of 200 by ~1.2 %. Blocks of finite
    # length B leave a bias of about -2 tau / B ~ -4 %. [0.90, 1.06] is then > 4 sigma
    # wide on each side. The naive std/sqrt(n) would give ratio 1/sqrt(19) = 0.23.
    assert 0.90 < ratio < 1.06, ratio
    # Coverage of the two-sigma interval: ~0.94 expected; binomial sd over 200 is 1.7 %.
    inside = np.abs(x.mean(axis=1)) < 2.0 * errors
    assert inside.mean() > 0.87


def test_block_error_of_white_noise_is_the_naive_error():
    rng = np.random.default_rng(5)
    x = rng.normal(3.0, 2.0, size=20000)
    b = st.blocking(x)
    mean, err = st.block_error(x)
    naive = x.std(ddof=1) / math.sqrt(len(x))
    # relative error of the estimate at the chosen level: sqrt(2 / (n_k - 1))
    rel = math.sqrt(2.0 / (b.n_blocks[b.level] - 1))
    assert abs(err / naive - 1.0) < 4.0 * rel
    assert abs(mean - 3.0) < 4.0 * naive
    assert b.converged


def test_blocking_table_grows_to_a_plateau_for_correlated_data():
    rng = np.random.default_rng(2)
    x = ar1(rng, 2 ** 15, 0.95)[0]
    b = st.blocking(x)
    # level 0 is the naive estimate, a factor (1 + phi)/(1 - phi) = 39 too small in variance
    assert b.variance[b.level] > 10.0 * b.variance[0]
    assert b.converged
    exact = ar1_stderr(len(x), 0.95)
    # one series: relative scatter sqrt(2 / (n_k - 1)) at the chosen level, plus ~5 % bias
    rel = math.sqrt(2.0 / (b.n_blocks[b.level] - 1))
    assert abs(b.stderr / exact - 1.0) < 3.0 * rel + 0.05


def test_short_and_degenerate_series_are_handled():
    assert all(math.isnan(v) for v in st.block_error([]))
    m, e = st.block_error([2.5])
    assert m == 2.5 and math.isnan(e)
    x = [1.0, 2.0, 4.0, 3.0, 5.0]
    m, e = st.block_error(x)
    assert m == pytest.approx(3.0)
    assert e == pytest.approx(np.std(x, ddof=1) / math.sqrt(5))   # naive below MIN_SAMPLES
    assert not st.blocking(x).converged
    assert st.block_error(np.full(100, 7.0)) == (7.0, 0.0)
    est = st.mean_with_error([4.0, 4.0], cut="auto")
    assert est.value == 4.0 and est.cut == 0 and est.n_samples == 2
    est = st.mean_with_error([1.0, 2.0, 3.0], cut=5)              # cut beyond the end
    assert est.n_samples == 0 and math.isnan(est.value)
    with pytest.raises(ValueError):
        st.mean_with_error([1.0, 2.0], cut="sometimes")
    with pytest.raises(ValueError):
        st.mean_with_error([1.0, 2.0], cut=-1)
    with pytest.raises(ValueError):
        st.block_error(np.zeros((3, 3)))


def test_mser_finds_an_injected_transient():
    rng = np.random.default_rng(3)
    x = ar1(rng, 2000, 0.5)[0]
    sigma = 1.0 / math.sqrt(1.0 - 0.25)
    x[:300] += 5.0 * sigma                     # a step transient of 300 samples
    cut = st.steady_state_start(x)
    # MSER cannot stop inside the step (the mean would carry a 5 sigma offset); it may
    # overshoot by a few batches (at most 30 samples over 50 seeds in a check).
    assert 300 <= cut <= 350
    est = st.mean_with_error(x)
    assert est.cut == cut and est.n_samples == 2000 - cut
    assert abs(est.value) < 4.0 * est.error    # the steady state mean is 0


def test_mser_finds_a_decaying_transient_and_leaves_a_stationary_series_alone():
    rng = np.random.default_rng(4)
    x = ar1(rng, 2000, 0.5)[0]
    t = np.arange(2000)
    cut = st.steady_state_start(x + 10.0 * np.exp(-t / 50.0))
    # the transient falls below the noise (sd 1.15) after 50 ln(10/1.15) = 108 samples;
    # over 50 seeds the cut was between 85 and 180
    assert 60 <= cut <= 250
    # stationary series: over 200 seeds the cut was at most 95 of 2000
    assert st.steady_state_start(x) <= 200
    assert st.steady_state_start(np.arange(3.0)) == 0        # too short to tell


def test_function_of_means_ratio_error_by_the_delta_method():
    rng = np.random.default_rng(8)
    n = 20000
    a = rng.normal(2.0, 1.0, n)
    b = rng.normal(4.0, 1.0, n)
    est = st.function_of_means(lambda u, v: u / v, [a, b], cut=0)
    assert est.value == pytest.approx(a.mean() / b.mean())
    # delta method for independent samples: var = (sa^2 / mb^2 + ma^2 sb^2 / mb^4) / n
    expected = math.sqrt((1.0 / 16.0 + 4.0 / 256.0) / n)
    # the blocking estimate at its level (n_k >= 600 blocks) scatters by <= 6 %
    assert est.error == pytest.approx(expected, rel=0.2)
    assert abs(est.value - 0.5) < 4.0 * est.error


def test_function_of_means_carries_correlations_between_series():
    rng = np.random.default_rng(9)
    a = rng.normal(size=5000)
    c = rng.normal(scale=0.01, size=5000)
    # a and a + c are almost the same series: their difference has the tiny error of c
    est = st.function_of_means(lambda u, v: v - u, [a, a + c], cut=0)
    naive = st.mean_with_error(c, cut=0).error
    assert est.error == pytest.approx(naive, rel=1e-6)
    # a sum of correlated series: the error of 2 a, twice that of a
    est2 = st.function_of_means(lambda u, v: u + v, [a, a], cut=0)
    assert est2.error == pytest.approx(2.0 * st.mean_with_error(a, cut=0).error, rel=1e-6)
    bad = st.function_of_means(lambda u: math.log(u), [np.full(50, -1.0)], cut=0)
    assert math.isnan(bad.value) and math.isnan(bad.error)


def test_resolve_cut_is_the_largest_mser_cut():
    rng = np.random.default_rng(1)
    x = rng.normal(size=1000)
    y = rng.normal(size=1000)
    y[:200] += 10.0
    assert st.resolve_cut("auto", x, y) == max(st.steady_state_start(x),
                                               st.steady_state_start(y)) >= 200
    assert st.resolve_cut(17, x, y) == 17
