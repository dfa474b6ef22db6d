"""The one did-you-mean hint of every message about an unknown name."""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterable

__all__ = ["did_you_mean"]


def did_you_mean(
    word: str, known: Iterable[str], n: int = 1, show: Callable[[str], str] = repr
) -> str:
    """``"; did you mean 'x'?"`` with the ``n`` nearest of ``known``, or ``""`` if none is near.

    Args:
        word: The unknown name.
        known: The valid names.
        n: How many suggestions at most.
        show: How a suggestion is written (quoted by default).
    """
    near = difflib.get_close_matches(word, sorted(known), n=n)
    return f"; did you mean {', '.join(map(show, near))}?" if near else ""
