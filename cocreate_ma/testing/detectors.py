"""The conformance check of a game detector: ``check_detector(detect, game=my_game)``.

``check_detector`` performs ``my_game(k)`` (k cycles, a script of
:mod:`cocreate_ma.testing.scripts`) and checks that the detector finds k
cycles, with the right initiator, and nothing in the near misses you give
it; on every trajectory it sees it also checks the detections' form,
determinism and seat symmetry (:func:`mirror_trajectory`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from cocreate_ma.players.baselines import RandomPlayer, Still
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.testing.scripts import Game, Segment, perform


def mirror_trajectory(trajectory: Any) -> Any:
    """The same session seen with the seats exchanged (x mirrored).

    Every ``seat0_*`` column becomes ``seat1_*`` and back, world x positions
    and velocities change sign (and so does the ball's spin), the holder and
    every event's seat are swapped. A detector that treats the seats alike
    finds the same games in it with the initiators swapped.
    """
    import pyarrow as pa

    table = trajectory.table
    swap = {0: 1, 1: 0, -1: -1}
    columns: dict[str, Any] = {}
    for name in table.column_names:
        if name.startswith("seat0_"):
            source = "seat1_" + name[6:]
        elif name.startswith("seat1_"):
            source = "seat0_" + name[6:]
        else:
            source = name
        values = table.column(source).to_pylist()
        if source.endswith(("_x_m", "_vx_m_s")) or source == "ball_spin_rad_s":
            values = [-v for v in values]
        if name == "holder":
            values = [swap[v] for v in values]
        if name == "events":
            values = [
                [
                    {
                        **e,
                        "seat": None if e["seat"] is None else 1 - e["seat"],
                        "subject": {"seat_0": "seat_1", "seat_1": "seat_0"}.get(
                            e["subject"], e["subject"]
                        ),
                        "x_m": -e["x_m"],
                        "vx_m_s": -e["vx_m_s"],
                    }
                    for e in row
                ]
                for row in values
            ]
        columns[name] = values
    return Trajectory(trajectory.meta, pa.table(columns, schema=table.schema))


def check_detector(
    detect: Callable[[Any], Any],
    game: Game | None = None,
    *,
    cycles: Sequence[int] = (1, 2, 3),
    near_misses: Sequence[Sequence[Segment]] = (),
    ball_start: str = "seat_0",
    seeds: tuple[int, ...] = (0, 1),
    seconds: float = 30.0,
) -> None:
    """Check a game detector on scripted performances and on real sessions.

    With ``game``, a function that returns the script of ``k`` cycles of the
    game initiated by seat 0 (see :func:`perform`), for each ``k`` in
    ``cycles``, played as written and with the seats swapped:

    - the detector finds it exactly once, with ``k`` cycles and the
      performing initiator (seat 0, or seat 1 when swapped), reciprocated
      exactly when ``k >= 2``;

    and each script in ``near_misses`` (something that looks like the game but
    is not one), played both ways, is found nowhere.

    Then, on sessions of random-action players (``seeds``, ``seconds`` long)
    and on one in which nothing happens, and on every performance above:

    - it returns a list of :class:`~cocreate_ma.games.base.Detection`, each
      with seats (0, 1), an initiator 0 or 1, at least one cycle, cycles in
      time order inside the session;
    - it is deterministic and does not modify the trajectory;
    - it treats the seats alike: on the seat-mirrored trajectory it finds the
      same runs with the initiator swapped.

    Args:
        detect: The detector, ``detect(trajectory) -> list[Detection]``.
        game: ``game(k)`` -> the script of k cycles, seat 0 initiating.
        cycles: The numbers of cycles to perform.
        near_misses: Scripts in which the detector must find nothing.
        ball_start: Where the ball starts in ``game``'s and the near misses'
            scripts (``"seat_0"``, ``"seat_1"`` or ``"middle"``).
        seeds: Seeds of the random-action sessions.
        seconds: Their length in simulated seconds.

    Raises:
        AssertionError: What broke (the performance, what was expected, what
            was found).
    """
    import cocreate_ma
    from cocreate_ma.session import run_session

    name = getattr(detect, "__module__", repr(detect))
    for k in cycles if game is not None else ():
        for swap in (False, True):
            assert game is not None
            found = _check_detections(detect, perform(game(k), ball_start, swap=swap), name)
            got = [(d.n_cycles, d.initiator, d.reciprocated) for d in found]
            want = [(k, int(swap), k >= 2)]
            assert got == want, (
                f"{name}: {k} cycle(s) performed with seat {int(swap)} initiating; "
                f"expected (cycles, initiator, reciprocated) {want}, found {got}"
            )
    for i, script in enumerate(near_misses):
        for swap in (False, True):
            found = _check_detections(detect, perform(script, ball_start, swap=swap), name)
            assert not found, (
                f"{name}: near miss {i}{' (seats swapped)' if swap else ''} was found: "
                + "; ".join(f"{d.game} {d.n_cycles} cycle(s) from {d.start_s:.1f} s" for d in found)
            )
    sessions = []
    for seed in seeds:
        env = cocreate_ma.parallel_env(duration_s=seconds, ball_start="random")
        sessions.append(run_session(env, [RandomPlayer(0.5), RandomPlayer(0.5)], seed))
        env.close()
    env = cocreate_ma.parallel_env(duration_s=3.0, ball_start="middle")
    sessions.append(run_session(env, [Still(), Still()], 0))
    env.close()
    for trajectory in sessions:
        _check_detections(detect, trajectory, name)


def _check_detections(detect: Callable[[Any], Any], trajectory: Trajectory, name: str) -> list[Any]:
    """Check the detections' form, determinism and seat symmetry; return them."""
    from cocreate_ma.games.base import Detection
    from cocreate_ma.record.trajectory import tables_equal

    before = trajectory.table
    found = detect(trajectory)
    assert tables_equal(before, trajectory.table), f"{name} modified the trajectory"
    assert isinstance(found, list), f"{name} returned {type(found).__name__}, not a list"
    end = float(trajectory.column("t_s")[-1])
    for d in found:
        assert isinstance(d, Detection), f"{name} returned a {type(d).__name__}"
        assert d.seats == (0, 1) and d.initiator in (0, 1), f"{name}: bad seats in {d}"
        assert d.cycles, f"{name}: a detection without cycles"
        times = [(c.start_s, c.end_s) for c in d.cycles]
        assert all(0 <= s <= e <= end + 1e-9 for s, e in times), f"{name}: cycle times {times}"
        assert times == sorted(times), f"{name}: cycles out of order"
    again = detect(trajectory)
    assert [x.as_dict() for x in again] == [x.as_dict() for x in found], (
        f"{name} is not deterministic"
    )
    mirrored = detect(mirror_trajectory(trajectory))
    expected = [(d.game, 1 - d.initiator, d.n_cycles, d.start_s) for d in found]
    got = [(d.game, d.initiator, d.n_cycles, d.start_s) for d in mirrored]
    assert got == expected, f"{name} does not treat the seats alike: {expected} vs {got}"
    return list(found)
