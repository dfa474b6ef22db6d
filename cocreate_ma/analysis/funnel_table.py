"""The co-creation funnel of :mod:`cocreate_ma.analysis.diagnose` as a plain-text table."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

_ROWS = (
    ("1 decisions", "decisions"),
    ("  distinct actions", "distinct_actions"),
    ("  entropy (bits)", "entropy_bits"),
    ("  repeats the previous decision", "repeat_previous"),
    ("2 offers", "actions.offer"),
    ("  extensions with the ball", "actions.extend"),
    ("  drops", "actions.drop"),
    ("  rolls", "actions.roll"),
    ("  interpretable actions", "interpretable"),
    ("  other takes it", "responses.take"),
    ("  other picks it up", "responses.pick_up"),
    ("  other reaches toward it", "responses.reach"),
    ("  other only moves its arm", "responses.move"),
    ("  responded (take, pick up, reach)", "responded"),
    ("3 repeats (same kind, context)", "repeats"),
    ("  ... of a responded action", "repeats_after_response"),
    ("  ... responded alike (confirmed)", "confirmed"),
    ("  agent chose it again after a response", "agent_repeats_after_response"),
    ("4 other kind after a confirmed repeat", "changes_after_confirmed"),
    ("  habit rose at the chosen action", "habit_rises"),
    ("  ... then a different action", "changes_after_habituation"),
)


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.0f}%"


def _num(v: float | None) -> str:
    return "-" if v is None else f"{v:.3g}" if v != int(v) else f"{v:.0f}"


def _possession(pooled: Mapping[str, Any], sessions_with: Mapping[str, int], n: int) -> str:
    parts = []
    for k in (0, 1):
        key = f"possession.seat_{k}"
        part = (
            f"seat {k} holds the ball {_pct(pooled.get(key + '.held_fraction'))} of the time,"
            f" {_pct(pooled.get(key + '.held_within_other_reach'))} of that within seat"
            f" {1 - k}'s reach"
        )
        if n > 1:
            part += f", most of the session in {sessions_with.get(f'ball.{key}.kept_most', 0)}/{n}"
        parts.append(part)
    return "possession: " + "; ".join(parts)


def format_funnel(agg: Mapping[str, Any]) -> str:
    """An :func:`aggregate` as plain text.

    Per cell: the value (one session), or the sum, the median and the number
    of sessions above 0 (several).
    """
    n, s, m, w, p = agg["n"], agg["sum"], agg["median"], agg["sessions_with"], agg["pooled"]

    def cells(key: str) -> list[str]:
        if n == 1:
            return [_num(s.get(key))]
        if key not in s:
            return ["-"] * 3
        total = "-" if key.endswith(("entropy_bits", "distinct_actions")) else _num(s[key])
        return [total, _num(m[key]), f"{w[key]}/{n}"]

    several = ["s0 sum", "median", "n > 0", "s1 sum", "median", "n > 0"]
    head = ["seat 0", "seat 1"] if n == 1 else several
    per = "" if n == 1 else f" (median {_pct(m.get('ball.out_of_play_fraction'))} per session)"
    lines = [
        f"n = {n}; ball out of play {_pct(p['out_of_play_fraction'])} of "
        f"{_num(s.get('ball.session_s'))} s{per}; dead stretches "
        f"{_num(s.get('ball.dead_stretches'))} of {_num(s.get('ball.free_stretches'))} free; "
        f"longest dead {_num(m.get('ball.longest_dead_s'))} s" + ("" if n == 1 else " (median)"),
        "dead ball x (m): "
        + " ".join(f"{k} {_num(v)}" for k, v in p["dead_x_m"].items())
        + f"; within reach of seat 0 {_pct(p['dead_reachable.seat_0'])}, seat 1 "
        f"{_pct(p['dead_reachable.seat_1'])}, either {_pct(p['dead_reachable.either'])}; "
        f"at rest {_pct(p['dead_at_rest'])}",
        _possession(p, w, n),
        f"{'phase (seat = proposer)':<42}" + "".join(f"{h:>9}" for h in head),
    ]
    for label, key in _ROWS:
        row = cells(f"seats.0.{key}") + cells(f"seats.1.{key}")
        lines.append(f"{label:<42}" + "".join(f"{c:>9}" for c in row))
    games = [k[13:] for k in s if k.startswith("reciprocated.") and k != "reciprocated.any"]
    count = s if n == 1 else w  # one session: runs; several: sessions with any
    lines.append(
        f"3 reciprocated {'runs' if n == 1 else 'sessions'}: "
        + ", ".join(f"{g} {_num(count['reciprocated.' + g])}" for g in games)
        + f"; any {_num(count['reciprocated.any'])}"
        + ("" if n == 1 else f"/{n}")
    )
    return "\n".join(lines)
