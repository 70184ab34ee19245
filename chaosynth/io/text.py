"""Tokens of the text readers (series, and the mocap formats): one rule for "is this a number"."""

from __future__ import annotations


def is_number(token: str) -> bool:
    """Whether ``float(token)`` accepts ``token`` (``'nan'`` and ``'inf'`` included; finiteness is checked apart).

    Examples
    --------
    >>> is_number("-1.5e3"), is_number("nan"), is_number("x1")
    (True, True, False)
    """
    try:
        float(token)
    except ValueError:
        return False
    return True
