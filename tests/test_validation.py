"""Argument checks shared by the numerical functions (chaosynth.validation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.validation import unit_interval


@pytest.mark.parametrize(
    ("interval", "inside", "outside"),
    [
        ("(0, 1)", [1e-12, 0.5, np.float32(0.25)], [0, 1, -0.1]),
        ("(0, 1]", [1e-12, 1, "0.75"], [0, 1.0000001]),
        ("[0, 1)", [0, 0.999], [1, -1e-12]),
        ("[0, 1]", [0, 1, 0.5], [1.5, -0.5]),
    ],
)
def test_unit_interval_ends(interval, inside, outside):
    for v in inside:
        assert unit_interval(v, "p", interval) == float(v)
    for v in outside:
        with pytest.raises(ParameterError, match=rf"p: expected a number in \{interval[0]}0, 1\{interval[-1]}, got"):
            unit_interval(v, "p", interval)


def test_unit_interval_refuses_nan_and_non_numbers():
    with pytest.raises(ParameterError, match="got nan"):
        unit_interval(math.nan, "alpha", "[0, 1]")
    with pytest.raises(ParameterError, match="alpha: expected a number in"):
        unit_interval("half", "alpha")
    with pytest.raises(ParameterError, match="got 2.0"):  # the range error shows the number read
        unit_interval("2", "alpha")
    with pytest.raises(ValueError, match="interval"):
        unit_interval(0.5, "alpha", "(0, 2)")
