"""The prose helpers of balking.report.notebook: numbers formatted as the commentary quotes them,
comparisons worded from their signs, the run named by its parameters."""

import pytest

from balking.report.notebook import (differs, interval, number, percent, pm, prose, record_defaults,
                              run_parameters, versus)


@pytest.mark.parametrize("x, digits, text", [
    (-131.24, 1, "-131.2"), (0.04, 1, "0.0"), (-0.04, 1, "0.0"), (-0.06, 1, "-0.1"),
    (2.0, 0, "2"), (float("nan"), 1, "nan")])
def test_number_has_fixed_decimals_and_no_negative_zero(x, digits, text):
    assert number(x, digits) == text


@pytest.mark.parametrize("mean, sem, text", [
    (-131.24, 1.41, "-131.2 ± 1.4"), (10.79, 0.055, "10.790 ± 0.055"),
    (-139.49, 0.41, "-139.49 ± 0.41"), (3.78, 0.10, "3.78 ± 0.10"),
    (5.0, 0.0, "5.0 ± 0.0"), (5.0, float("nan"), "5.0 ± nan")])
def test_pm_gives_the_sem_two_significant_digits(mean, sem, text):
    assert pm(mean, sem) == text


def test_pm_percent_and_interval_take_fixed_decimals():
    assert pm(-131.24, 1.41, 2) == "-131.24 ± 1.41"
    assert percent(8.644) == "8.6 %"
    assert interval(15.836, 18.638) == "[15.8, 18.6]"


@pytest.mark.parametrize("a, b, text", [(2.0, 1.0, "above"), (1.0, 2.0, "below"),
                                        (1.01, 1.04, "level with")])
def test_versus_words_the_comparison(a, b, text):
    assert versus(a, b) == text


def test_versus_and_differs_take_other_words():
    assert versus(3, 1, ("more", "less"), "as much as") == "more"
    assert differs(-17.26, unit=" %") == "17.3 % below"
    assert differs(11.5, ("higher than", "lower than")) == "11.5 higher than"
    assert differs(0.04) == "level with"


def test_run_parameters_names_the_defaults_or_what_changed():
    namespace = {"seeds": 30, "reading": "literal", "levels": [0.0, 0.5]}
    record_defaults(namespace)
    assert run_parameters(namespace) == "the default parameters"
    namespace.update(seeds=10, levels=[0.0])
    assert run_parameters(namespace) == ("the parameters seeds = 10 (default 30), "
                                         "levels = [0.0] (default [0.0, 0.5])")


def test_prose_renders_markdown_one_line_per_paragraph_and_list_item():
    text = prose("""
        In this run IL-O earns
        -131.2 ± 1.4.

        - first item,
          continued
        - second
        """)
    assert text._repr_markdown_() == ("In this run IL-O earns -131.2 ± 1.4.\n\n"
                                      "- first item, continued\n- second")
