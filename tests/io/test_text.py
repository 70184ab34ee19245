"""The one "is this token a number" rule of the text readers."""

import pytest

from chaosynth.io.text import is_number


@pytest.mark.parametrize("token", ["0", "-1.5", "+2e-3", " 7 ", "1E6", "nan", "inf", "-Infinity"])
def test_numbers(token):
    assert is_number(token)


@pytest.mark.parametrize("token", ["", "x", "1,5", "1.2.3", "e5", "--1", "0x10"])
def test_not_numbers(token):
    assert not is_number(token)
