"""Motif discovery's n-gram count against the plain per-window canonical form."""

from __future__ import annotations

import numpy as np

from cocreate_ma.games import motifs

KINDS = ("grasp", "release", "cross>", "roll", "land", "out", "in")


def reference(stream, n):
    found = {}
    for i in range(len(stream) - n + 1):
        spots = found.setdefault(motifs._canonical(stream[i : i + n]), [])
        if not spots or spots[-1][1] <= i:
            spots.append((i, i + n))
    return found


def test_the_count_is_the_canonical_form_of_every_window():
    rng = np.random.default_rng(7)
    for _ in range(20):
        stream = []
        for k in range(int(rng.integers(0, 60))):
            kind = KINDS[int(rng.integers(len(KINDS)))]
            seat = None if kind in ("roll", "land") else int(rng.integers(2))
            stream.append((float(k), kind, seat))
        counts = motifs._counts(stream, range(1, 13))
        for n in range(1, 13):
            assert counts[n] == reference(stream, n) == motifs._count(stream, n)
