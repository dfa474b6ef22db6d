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


def random_stream(rng, longest):
    stream = []
    for k in range(int(rng.integers(0, longest))):
        kind = KINDS[int(rng.integers(len(KINDS)))]
        seat = None if kind in ("roll", "land") else int(rng.integers(2))
        stream.append((float(k), kind, seat))
    return stream


def test_the_count_is_the_canonical_form_of_every_window():
    rng = np.random.default_rng(7)
    for _ in range(20):
        stream = random_stream(rng, 60)
        counts = motifs._counts(stream, range(1, 13))
        for n in range(1, 13):
            assert counts[n] == reference(stream, n) == motifs._count(stream, n)


def test_counting_only_some_n_grams_gives_them_the_same_spots():
    rng = np.random.default_rng(11)
    for _ in range(20):
        stream = random_stream(rng, 80)
        every = motifs._counts(stream, range(1, 13))
        wanted = {n: {m for i, m in enumerate(every[n]) if i % 3 == 0} for n in range(1, 13)}
        wanted[5] = set()  # a length with nothing wanted is skipped
        some = motifs._counts(stream, range(1, 13), wanted)
        for n in range(1, 13):
            assert some[n] == {m: every[n][m] for m in wanted[n]}
