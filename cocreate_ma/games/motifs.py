"""Discovery of unnamed games: motifs that recur in the joint event stream.

The two seats' salient events are turned into one stream of tokens:

- ``A:grasp`` / ``A:release`` (seats are relabelled ``A``, ``B`` by order of
  appearance *within each window*, so a motif and its mirror image are one);
- ``A:out`` / ``A:in``: an arm going out / in (with hysteresis, as the
  detectors see it);
- ``cross>A``: the free or carried ball passing the middle toward A;
- ``land`` and ``roll``: the ball landing, starting to roll.

A *candidate* is a contiguous run of 3-12 tokens that occurs at least
``min_count`` times without overlap. Trivial repeats are kept out by five
rules, each of which removed real noise in sessions with random players:

1. a fixed, salient alphabet: no ``turn``/``stop``/``bounce`` (physics
   jitter), and immediate repeats of a token collapse into one;
2. both seats must handle the ball in it (each has a grasp or a release):
   arm-only motifs turned out to be chance in sessions of random players,
   whose arms go out and in all the time (the one arm game, complementary
   arms, has its own detector);
3. only primitive motifs: ``A:out A:in A:out A:in`` is ``A:out A:in`` twice;
4. rotations of one cycle (``x y z`` / ``y z x``, also with the seats
   swapped, as in a game whose halves swap roles) are one candidate: of
   same-length motifs whose occurrences overlap in time, the most frequent
   is kept; and a motif is dropped when a longer kept motif contains it at
   least as often;
5. it must beat chance *coupling*: its count is compared with the mean
   count over ``n_null`` surrogate streams in which seat 1's own tokens are
   shifted in time by a random circular offset (each seat keeps its own
   rhythm, e.g. an arm that goes out must come in again, but the timing
   between the seats is destroyed), and kept only when at least
   ``min_ratio`` times that and ``min_excess`` more. A plain shuffle of all
   tokens is too weak a null: it also destroys each arm's alternation, so
   random players' arm rhythms looked like games.

Candidates whose occurrences mostly fall inside a named game's detections
are marked with that game (``matches``), so new games stand out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cocreate_ma.games.base import Detection, Series
from cocreate_ma.record.trajectory import Trajectory

NAME = "motifs"
_KINDS = {"grasp", "release", "cross", "land", "roll_start"}


@dataclass(frozen=True)
class Candidate:
    """A recurring motif no detector names (or, with ``matches``, one that does).

    Attributes:
        tokens: The motif, seats relabelled A / B by first appearance.
        count: Non-overlapping occurrences in the session.
        null_mean: Mean count in shuffled streams.
        occurrences: (start_s, end_s) of each occurrence.
        matches: The named game its occurrences mostly fall into, or None.
    """

    tokens: tuple[str, ...]
    count: int
    null_mean: float
    occurrences: tuple[tuple[float, float], ...]
    matches: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "tokens": list(self.tokens),
            "count": self.count,
            "null_mean": self.null_mean,
            "occurrences": [list(o) for o in self.occurrences],
            "matches": self.matches,
        }


def tokens(trajectory: Trajectory) -> list[tuple[float, str, int | None]]:
    """The salient token stream: (time, kind, seat or None), repeats collapsed."""
    series = Series(trajectory)
    raw: list[tuple[float, str, int | None]] = []
    for e in series.events:
        if e.kind not in _KINDS:
            continue
        if e.kind in ("grasp", "release"):
            raw.append((e.t_s, e.kind, e.seat))
        elif e.kind == "cross":
            raw.append((e.t_s, "cross>", e.seat))
        else:
            raw.append((e.t_s, "roll" if e.kind == "roll_start" else "land", None))
    raw += [(m.t_s, "out" if m.out else "in", m.seat) for m in series.arm_moves()]
    raw.sort(key=lambda x: x[0])
    out: list[tuple[float, str, int | None]] = []
    for item in raw:
        if out and out[-1][1:] == item[1:]:
            continue
        out.append(item)
    return out


def _canonical(window: Sequence[tuple[float, str, int | None]]) -> tuple[str, ...]:
    labels: dict[int, str] = {}
    out = []
    for _, kind, seat in window:
        if seat is None:
            out.append(kind)
            continue
        if seat not in labels:
            labels[seat] = "AB"[len(labels)]
        label = labels[seat]
        out.append(f"{kind}{label}" if kind == "cross>" else f"{label}:{kind}")
    return tuple(out)


def _token(kind: str, seat: int | None, labels: str) -> str:
    """One token as :func:`_canonical` writes it, seat ``s`` labelled ``labels[s]``."""
    if seat is None:
        return kind
    return f"{kind}{labels[seat]}" if kind == "cross>" else f"{labels[seat]}:{kind}"


def _primitive(motif: tuple[str, ...]) -> bool:
    n = len(motif)
    return not any(n % p == 0 and motif == motif[:p] * (n // p) for p in range(1, n))


def _count(
    stream: Sequence[tuple[float, str, int | None]], n: int
) -> dict[tuple[str, ...], list[tuple[int, int]]]:
    """Non-overlapping occurrences (start, end index) of each canonical n-gram."""
    return _counts(stream, (n,))[n]


def _counts(
    stream: Sequence[tuple[float, str, int | None]],
    lengths: Sequence[int],
    only: dict[int, set[tuple[str, ...]]] | None = None,
) -> dict[int, dict[tuple[str, ...], list[tuple[int, int]]]]:
    """:func:`_count` for each of ``lengths``, the tokens labelled once for all.

    With ``only``, just the n-grams in ``only[n]`` are counted (a length with
    none is skipped): a null needs only the real stream's candidates' counts.
    """
    # _canonical of each window, from two labellings made once: the window's
    # first seated token decides which seat is A (the same tuples, faster).
    as_a = [_token(kind, seat, "AB") for _, kind, seat in stream]  # seat 0 is A
    as_b = [_token(kind, seat, "BA") for _, kind, seat in stream]  # seat 1 is A
    first = [-1] * (len(stream) + 1)  # the seat of the first seated token at or after i
    for i in range(len(stream) - 1, -1, -1):
        seat = stream[i][2]
        first[i] = first[i + 1] if seat is None else seat
    labels = [as_b if first[i] == 1 else as_a for i in range(len(stream))]
    out: dict[int, dict[tuple[str, ...], list[tuple[int, int]]]] = {}
    for n in lengths:
        found: dict[tuple[str, ...], list[tuple[int, int]]] = {}
        wanted = None if only is None else only.get(n, set())
        if wanted is not None and not wanted:
            out[n] = found
            continue
        for i in range(len(stream) - n + 1):
            gram = tuple(labels[i][i : i + n])
            if wanted is not None and gram not in wanted:
                continue
            spots = found.setdefault(gram, [])
            if not spots or spots[-1][1] <= i:
                spots.append((i, i + n))
        out[n] = found
    return out


def _contains(big: tuple[str, ...], small: tuple[str, ...]) -> bool:
    """Whether ``small`` (or its seat-swapped form) is a contiguous part of ``big``."""
    n = len(small)
    forms = {small, _swap(small)}
    return any(big[i : i + n] in forms for i in range(len(big) - n + 1))


def discover(
    trajectory: Trajectory,
    detections: Sequence[Detection] = (),
    *,
    min_count: int = 3,
    lengths: range = range(3, 13),
    n_null: int = 20,
    min_ratio: float = 2.0,
    min_excess: float = 2.0,
) -> list[Candidate]:
    """Recurring motifs of the session (see the module docstring), best first."""
    stream = tokens(trajectory)
    rng = np.random.default_rng(0)  # the null is part of the method: fixed, reproducible
    end_s = float(trajectory.column("t_s")[-1]) if len(trajectory) else 0.0
    shuffles = [_shifted(stream, rng, end_s) for _ in range(n_null)]
    kept: list[Candidate] = []
    all_counts = _counts(stream, lengths)
    # Only the motifs that pass these tests are compared with the nulls.
    wanted = {
        n: {
            motif
            for motif, spots in all_counts[n].items()
            if len(spots) >= min_count
            and {t[0] for t in motif if t.endswith((":grasp", ":release"))} == {"A", "B"}
            and _primitive(motif)
        }
        for n in lengths
    }
    all_nulls = [_counts(s, lengths, wanted) for s in shuffles]
    for n in lengths:
        counts = all_counts[n]
        nulls = [c[n] for c in all_nulls]
        for motif, spots in counts.items():
            if motif not in wanted[n]:
                continue
            null = float(np.mean([len(c.get(motif, ())) for c in nulls])) if nulls else 0.0
            if len(spots) < min_ratio * null or len(spots) - null < min_excess:
                continue
            occurrences = tuple((stream[i][0], stream[j - 1][0]) for i, j in spots)
            kept.append(Candidate(motif, len(spots), null, occurrences))
    kept = _drop_rotations(kept)
    kept = [
        c
        for c in kept
        if not any(
            len(o.tokens) > len(c.tokens) and o.count >= c.count and _contains(o.tokens, c.tokens)
            for o in kept
        )
    ]
    marked = [_mark(c, detections) for c in kept]
    return sorted(marked, key=lambda c: (-c.count * len(c.tokens), c.occurrences[0][0]))


def _shifted(
    stream: Sequence[tuple[float, str, int | None]], rng: np.random.Generator, end_s: float
) -> list[tuple[float, str, int | None]]:
    """A surrogate: seat 1's tokens moved by a circular time offset."""
    if end_s <= 0:
        return list(stream)
    offset = rng.uniform(0.1, 0.9) * end_s
    moved = [
        ((t + offset) % end_s, kind, seat) if seat == 1 and kind != "cross>" else (t, kind, seat)
        for t, kind, seat in stream
    ]
    moved.sort(key=lambda x: x[0])
    out: list[tuple[float, str, int | None]] = []
    for item in moved:
        if not (out and out[-1][1:] == item[1:]):
            out.append(item)
    return out


def _swap(motif: tuple[str, ...]) -> tuple[str, ...]:
    """The motif with seats A and B exchanged."""
    table = str.maketrans({"A": "B", "B": "A"})
    return tuple(
        t[:-1] + t[-1].translate(table)
        if t.startswith("cross>")
        else (t[0].translate(table) + t[1:] if ":" in t else t)
        for t in motif
    )


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def _drop_rotations(candidates: list[Candidate]) -> list[Candidate]:
    """Keep one of each set of same-length motifs that are one cycle in other phases.

    Two such motifs are windows onto the same stretches of the session, so
    their occurrences overlap in time; of those, the most frequent is kept.
    """
    kept: list[Candidate] = []
    for c in sorted(candidates, key=lambda c: (-c.count, c.occurrences[0][0])):
        same_cycle = any(
            len(k.tokens) == len(c.tokens)
            and 2 * sum(any(_overlap(o, p) for p in k.occurrences) for o in c.occurrences)
            >= c.count
            for k in kept
        )
        if not same_cycle:
            kept.append(c)
    return kept


def _mark(candidate: Candidate, detections: Sequence[Detection]) -> Candidate:
    for game in sorted({d.game for d in detections}):
        spans = [(d.start_s, d.end_s) for d in detections if d.game == game]
        inside = sum(
            any(a - 0.5 <= s and e <= b + 0.5 for a, b in spans) for s, e in candidate.occurrences
        )
        if inside * 2 >= candidate.count:
            return Candidate(
                candidate.tokens, candidate.count, candidate.null_mean, candidate.occurrences, game
            )
    return candidate
