"""The statistics of study tables: intervals and one-sided tests on session counts."""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["fisher_greater", "mannwhitney_greater", "mcnemar_greater", "sign_test", "wilson"]


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n (NaNs for n = 0)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def fisher_greater(k1: int, n1: int, k2: int, n2: int) -> float:
    """One-sided Fisher exact p that rate 1 (k1 of n1) exceeds rate 2 (k2 of n2)."""
    from scipy.stats import fisher_exact

    if n1 == 0 or n2 == 0:
        return math.nan
    _, p = fisher_exact([[k1, n1 - k1], [k2, n2 - k2]], alternative="greater")
    return float(p)


def mcnemar_greater(observed: Sequence[bool], baseline: Sequence[bool]) -> float:
    """Exact one-sided McNemar p that ``observed`` is true more often than ``baseline``.

    For paired outcomes (a session and its own surrogate): a binomial test on
    the discordant pairs, under the null that either kind is equally likely.
    """
    from scipy.stats import binomtest

    b = sum(o and not s for o, s in zip(observed, baseline, strict=True))
    c = sum(s and not o for o, s in zip(observed, baseline, strict=True))
    if b + c == 0:
        return 1.0
    return float(binomtest(b, b + c, 0.5, alternative="greater").pvalue)


def sign_test(changes: Sequence[float], sign: int) -> dict[str, float]:
    """One-sided sign test that ``sign * change`` is positive: ``{"k", "m", "p"}``.

    ``k`` changes had the sign, of ``m`` non-zero ones (a change of exactly 0
    counts for neither side); ``p`` is the binomial tail at 1/2.
    """
    from scipy.stats import binomtest

    hits = sum(sign * c > 0 for c in changes)
    decided = sum(c != 0 for c in changes)
    p = binomtest(hits, decided, 0.5, alternative="greater").pvalue if decided else math.nan
    return {"k": hits, "m": decided, "p": float(p)}


def mannwhitney_greater(higher: Sequence[float], lower: Sequence[float]) -> float:
    """One-sided Mann-Whitney U p that ``higher`` tends to exceed ``lower`` (NaN if empty)."""
    from scipy.stats import mannwhitneyu

    if not higher or not lower:
        return math.nan
    return float(mannwhitneyu(higher, lower, alternative="greater").pvalue)
