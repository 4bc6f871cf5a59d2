"""The seeds' aggregates: the interquartile mean against its definition, the bootstrap interval's
coverage of a known mean."""
import numpy as np
import pytest

from train.statistics import aggregate, band, iqm


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm([1.0, 2.0, 3.0, 4.0]) == pytest.approx(2.5)  # drops 1 from each end: mean(2, 3)
    assert iqm([0.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 1000.0]) == pytest.approx(12.5)  # outliers gone
    rng = np.random.default_rng(0)
    x = rng.normal(size=400)
    s = np.sort(x)
    assert iqm(x) == pytest.approx(s[100:300].mean(), rel=1e-12)


def test_the_interval_holds_the_iqm_and_covers_a_known_centre_about_95_percent():
    rng = np.random.default_rng(1)
    hits = 0
    for trial in range(200):
        sample = rng.normal(3.0, 1.0, size=20)  # a symmetric law: its IQM's limit is its mean
        a = aggregate(sample, seed=trial, resamples=500)
        assert a.low <= a.iqm <= a.high and a.n == 20
        hits += a.low <= 3.0 <= a.high
    assert 0.85 <= hits / 200 <= 0.99  # a percentile bootstrap of n = 20 undercovers a little


def test_nan_seeds_are_left_out_and_one_seed_has_no_interval():
    a = aggregate([np.nan, 2.0, np.nan])
    assert (a.iqm, a.low, a.high, a.n) == (2.0, 2.0, 2.0, 1)
    assert np.isnan(aggregate([np.nan, np.nan]).iqm)
    assert (str(a), str(aggregate([np.nan, np.nan]))) == ("2", "—")  # a table says "not measured", not "nan"
    with pytest.raises(ValueError, match="confidence"):
        aggregate([1.0, 2.0], confidence=1.5)


def test_a_band_is_the_aggregate_of_each_point_and_is_reproducible():
    rng = np.random.default_rng(2)
    curves = np.cumsum(rng.normal(size=(5, 30)), axis=1)
    centre, low, high = band(curves)
    assert centre.shape == (30,) and np.all(low <= centre) and np.all(centre <= high)
    assert np.array_equal(band(curves)[1], low)
