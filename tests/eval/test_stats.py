"""Discounted return and interval maths on hand-made episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ltlx.eval.stats import bootstrap_ci, discounted_return, iqm, mean_ci, paired_test, student_t_ppf, welch_test, wilson_ci


def test_discounted_return_conventions_on_hand_made_episodes() -> None:
    g = 0.998
    assert discounted_return(True, False, 1, g) == 1.0  # reward on the first step is not discounted
    assert discounted_return(True, False, 10, g) == pytest.approx(g**9)
    assert discounted_return(False, True, 300, g) == pytest.approx(-(g**299))
    assert discounted_return(False, False, 1000, g) == 0.0
    assert discounted_return(True, False, 0, g) == 1.0  # decided by the first state: γ^0
    # GCRL-LTL's convention: γ^T for successes, violations count 0.
    assert discounted_return(True, False, 10, g, convention="gcrl") == pytest.approx(g**10)
    assert discounted_return(False, True, 10, g, convention="gcrl") == 0.0
    with pytest.raises(ValueError):
        discounted_return(True, True, 3, g)
    with pytest.raises(ValueError):
        discounted_return(True, False, 3, 1.5)


def test_wilson_interval_matches_the_closed_form() -> None:
    ci = wilson_ci(10, 20)
    z = 1.959963984540054
    half = z * math.sqrt(0.25 / 20 + z * z / 1600) / (1 + z * z / 20)
    assert ci.estimate == 0.5 and ci.low == pytest.approx(0.5 - half) and ci.high == pytest.approx(0.5 + half)
    all_won = wilson_ci(20, 20)
    assert all_won.estimate == 1.0 and all_won.high == 1.0 and all_won.low == pytest.approx(0.8389, abs=1e-4)
    none_won = wilson_ci(0, 20)
    assert none_won.low == 0.0 and none_won.high == pytest.approx(1 - all_won.low)
    assert math.isnan(wilson_ci(0, 0).estimate)


@pytest.mark.parametrize(("df", "value"), [(1, 12.706204736), (4, 2.776445105), (9, 2.262157163), (30, 2.042272456)])
def test_student_t_quantiles(df: int, value: float) -> None:
    assert student_t_ppf(0.975, df) == pytest.approx(value, abs=1e-8)
    assert student_t_ppf(0.025, df) == pytest.approx(-value, abs=1e-8)


def test_mean_ci_on_five_seeds() -> None:
    values = [0.2, 0.4, 0.6, 0.8, 1.0]
    ci = mean_ci(values)
    half = 2.776445105 * np.std(values, ddof=1) / math.sqrt(5)
    assert ci.estimate == pytest.approx(0.6) and ci.low == pytest.approx(0.6 - half) and ci.high == pytest.approx(0.6 + half)
    single = mean_ci([0.3])
    assert (single.low, single.high, single.n) == (0.3, 0.3, 1)


def test_bootstrap_is_seeded_and_brackets_the_mean() -> None:
    values = [0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0]
    a, b = bootstrap_ci(values, seed=3), bootstrap_ci(values, seed=3)
    assert a == b
    assert a.estimate == pytest.approx(0.625) and a.low < a.estimate < a.high
    assert 0.0 <= a.low and a.high <= 1.0
    constant = bootstrap_ci([0.5] * 6)
    assert constant.low == constant.high == 0.5


def test_iqm() -> None:
    assert iqm([1, 2, 3, 4]) == pytest.approx(2.5)
    assert iqm(list(range(8))) == pytest.approx(3.5)  # mean of 2, 3, 4, 5
    assert iqm([0, 0, 0, 100]) == pytest.approx(0.0)  # the outlier is trimmed
    assert iqm([7.0]) == 7.0


def test_welch_test_matches_a_published_example() -> None:
    # Welch's t-test, example 1 of its Wikipedia article: t = -2.46, df = 25.0, p = 0.021
    a = [27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4]
    b = [27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4]
    test = welch_test(a, b)
    assert round(test.t, 2) == -2.46 and round(test.df, 1) == 25.0 and round(test.p_value, 3) == 0.021
    assert test.difference == pytest.approx(np.mean(a) - np.mean(b))
    assert -1.0 < test.hedges_g < -0.8  # a large effect, corrected towards 0 from Cohen's d = -0.90
    assert welch_test(b, a).p_value == pytest.approx(test.p_value) and welch_test(b, a).t == pytest.approx(-test.t)


def test_welch_test_edge_cases() -> None:
    assert welch_test([1.0, 1.0, 1.0], [1.0, 1.0]).p_value == 1.0
    constant = welch_test([1.0, 1.0, 1.0], [0.5, 0.5])
    assert constant.p_value == 0.0 and constant.t == math.inf
    assert welch_test([0.9, 0.95, 1.0], [0.9, 0.9]).p_value > 0.05  # one side without spread: still a test
    with pytest.raises(ValueError, match="at least two"):
        welch_test([1.0], [0.5, 0.6])


def test_paired_test_matches_the_sleep_example() -> None:
    # Student's sleep data, paired (R: t.test(extra ~ group, data = sleep, paired = TRUE)):
    # t = -4.0621, df = 9, p = 0.002833, mean difference -1.58, 95 % interval [-2.4599, -0.7001]
    a = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0]
    b = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4]
    test = paired_test(a, b)
    assert round(test.t, 4) == -4.0621 and test.df == 9 and round(test.p_value, 6) == 0.002833
    assert test.difference == pytest.approx(-1.58) and (round(test.low, 4), round(test.high, 4)) == (-2.4599, -0.7001)
    # pairing matters: the same samples as independent ones give a much weaker test
    assert welch_test(a, b).p_value > 0.05
    assert paired_test(b, a).t == pytest.approx(4.0621, abs=1e-4)


def test_paired_test_edge_cases() -> None:
    assert paired_test([1.0, 0.5], [1.0, 0.5]).p_value == 1.0
    shifted = paired_test([1.0, 0.75, 0.5], [0.5, 0.25, 0.0])
    assert shifted.p_value == 0.0 and shifted.t == math.inf
    for a, b in (([1.0], [0.5]), ([1.0, 0.9], [0.5, 0.6, 0.7])):
        with pytest.raises(ValueError, match="at least two pairs"):
            paired_test(a, b)
