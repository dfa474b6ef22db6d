"""cocreate play: a person in a seat, driven by synthetic pygame events (dummy SDL drivers).

Sessions run the real world, the real play loop and real files; ``speed``
runs them faster than real time (documented in cocreate_ma.live.play as for tests).
"""

from __future__ import annotations

import json

import numpy as np
import pygame
import pytest

from cocreate_ma.cli import main as cli
from cocreate_ma.live import play, play_session, play_window
from cocreate_ma.live.input_map import InputMapping, InputState, MappingError, load_mapping
from cocreate_ma.live.person import PRESSED, RELEASED, LiveInput, LoggedInput, Person
from cocreate_ma.record.trajectory import Trajectory, tables_equal
from cocreate_ma.world.render import Renderer

SPEED = 3.0


class Events:
    """A scripted person: (session time, pygame event) pairs posted once each."""

    def __init__(self, *script):
        self.script = sorted(script, key=lambda item: item[0])
        self.posted = 0
        self.shown = []

    def __call__(self, t_s):
        self.shown.append(t_s)
        while self.posted < len(self.script) and self.script[self.posted][0] <= t_s:
            pygame.event.post(self.script[self.posted][1])
            self.posted += 1


def key(kind, code):
    return pygame.event.Event(kind, key=code)


def log_lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.mark.slow
def test_keyboard_session_is_recorded_and_its_input_log_replays_it_identically(tmp_path):
    script = Events(
        (0.2, key(pygame.KEYDOWN, pygame.K_LEFT)),
        (0.9, key(pygame.KEYUP, pygame.K_LEFT)),
        (1.2, key(pygame.KEYDOWN, pygame.K_SPACE)),
        (2.2, key(pygame.KEYUP, pygame.K_SPACE)),
    )
    out = tmp_path / "live"
    result = play.play(
        "ball_passing",
        play.PlayOptions(
            seat=1, duration_s=3, out=out, speed=SPEED, before_frame=script, echo=lambda _: None
        ),
    )
    assert script.posted == 4 and result.status == "complete"
    meta = json.loads((out / "trajectory.json").read_text())
    assert meta["status"] == "complete" and meta["play"]["input"] == "keyboard"
    assert meta["players"][1]["class"] == "cocreate_ma.live.person:Person"
    assert meta["seat_names"][1] == "person (keyboard)"
    assert (out / "summary.json").exists()
    traj = Trajectory.load(out)
    assert len(traj) == 61
    lines = log_lines(out / play.INPUT_LOG)
    assert lines[0]["type"] == "header" and lines[0]["seat"] == 1 and lines[0]["seed"] == 0
    keys = [(e["key"], e["down"]) for e in lines if e["type"] == "key"]
    assert keys == [("left", True), ("left", False), ("space", True), ("space", False)]
    assert all(isinstance(e["step"], int) and e["t_s"] >= 0 for e in lines if e["type"] == "key")
    assert lines[-1] == {"type": "end", "steps": 60, "reason": "complete"}
    # Left is toward the other for seat 1: reach grew while the key was held.
    reach = traj.column("seat1_action_reach")
    assert reach[-1] > reach[1] + 0.3
    grasp = traj.column("seat1_action_grasp")[1:]  # row 0 is the reset: no action
    assert grasp.max() == pytest.approx(PRESSED) and grasp[-1] == pytest.approx(RELEASED)
    # The same log, no window, as fast as it goes: the identical trajectory.
    replay = play.replay_input_log(out / play.INPUT_LOG, out=tmp_path / "again")
    assert tables_equal(traj.table, replay.trajectory.table)
    assert replay.trajectory.meta["replay_of"].endswith(play.INPUT_LOG)


class Steps:
    """An input source that gives listed events at listed steps."""

    def __init__(self, events):
        self.events = events

    def take(self, step):
        return self.events.get(step, [])


def test_grasp_ramps_to_08_while_held_and_back_to_02_after():
    press = {"type": "key", "key": "space", "down": True}
    release = {"type": "key", "key": "space", "down": False}
    person = Person(seat=0, source=Steps({1: [press], 8: [release]}), control_hz=20)
    person.reset(None)
    obs = np.zeros(17, np.float32)
    obs[:3] = (0.3, 0.5, 0.2)
    grasps = [person.act(obs).action[2] for _ in range(14)]
    # 3 per second at 20 Hz: 0.15 a step, up to 0.8, then down to 0.2.
    expected = [0.2, 0.35, 0.5, 0.65, 0.8, 0.8, 0.8, 0.8, 0.65, 0.5, 0.35, 0.2, 0.2, 0.2]
    np.testing.assert_allclose(grasps, expected, atol=1e-12)


def test_hand_colours_follow_the_paper(make_env):
    from cocreate_ma.world.render import COLOURS, hand_colour, state_row

    assert hand_colour(0.49, False) == COLOURS["open"]  # yellow below 0.5
    assert hand_colour(0.8, True) == COLOURS["holding"]  # red: closed on the ball
    assert hand_colour(0.8, False) == COLOURS["closed"]  # orange: closed on nothing
    env = make_env(ball_start="seat_1")
    env.reset(seed=0)
    for _ in range(10):  # seat 0 closes its hand far from the ball
        env.step({"seat_0": [0.1, 0.9, 0.8], "seat_1": [0.3, 0.5, 0.8]})
    renderer = Renderer(env.world.config)
    state = env.state_now
    frame = renderer.draw(state_row(state))
    for seat, name in ((0, "closed"), (1, "holding")):
        x, y = renderer.to_px(*state.hand_pos_m[seat])
        assert tuple(frame[round(y), round(x)]) == COLOURS[name]
    for _ in range(10):  # both open: yellow, the ball drops
        env.step({"seat_0": [0.1, 0.9, 0.0], "seat_1": [0.3, 0.5, 0.0]})
    state = env.state_now
    frame = renderer.draw(state_row(state))
    for seat in (0, 1):
        x, y = renderer.to_px(*state.hand_pos_m[seat])
        assert tuple(frame[round(y), round(x)]) == COLOURS["open"]


def test_a_mapping_file_overrides_pad_and_keys(tmp_path):
    path = tmp_path / "pad.toml"
    path.write_text(
        "[pad]\nhorizontal_axis = 2\ngrasp_buttons = [3]\ndeadzone = 0.1\n"
        '[keys]\ngrasp = "g"\n[motion]\nspeed_per_s = 2.0\n'
    )
    mapping = load_mapping(path)
    assert mapping.horizontal_axis == 2 and mapping.grasp_buttons == (3,)
    assert mapping.grasp == ("g",) and mapping.speed_per_s == 2.0
    assert mapping.vertical_axis == InputMapping().vertical_axis  # the rest stays default
    # Real pygame events through the play loop's translation, then the person.
    renderer = Renderer()
    events = [
        pygame.event.Event(pygame.JOYAXISMOTION, instance_id=0, axis=2, value=1.0),
        pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=0, button=3),
        pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=7, button=3),  # another pad
    ]
    translated = [play.translate(pygame, e, renderer, "gamepad", 0) for e in events]
    assert translated[2] is None
    person = Person(seat=0, input="gamepad", mapping=mapping, source=Steps({0: translated[:2]}))
    person.reset(None)
    obs = np.zeros(17, np.float32)
    obs[:3] = (0.3, 0.5, 0.2)
    first = person.act(obs)
    # Full deflection right on axis 2 at 2 units/s for one 20 Hz step: reach + 0.1.
    assert first.action[0] == pytest.approx(0.4) and first.action[1] == pytest.approx(0.5)
    assert first.info["grasp_held"] == 1.0
    state = InputState(mapping)
    state.apply({"type": "button", "button": 0, "down": True})  # the default button, now unmapped
    assert not state.grasp_held()
    state.apply({"type": "key", "key": "g", "down": True})
    assert state.grasp_held()
    bad = tmp_path / "bad.toml"
    bad.write_text("[pad]\nhorizontal_axes = 2\n")
    with pytest.raises(MappingError, match="did you mean 'horizontal_axis'"):
        load_mapping(bad)


def test_no_pad_found_is_said_before_anything_starts(tmp_path, capsys):
    with pytest.raises(play.PlayError, match="no game pad found"):
        play.play(
            "ball_passing",
            play.PlayOptions(input="gamepad", out=tmp_path / "x", echo=lambda _: None),
        )
    assert not (tmp_path / "x").exists()
    code = cli.main(["play", "ball_passing", "--input", "gamepad", "--out", str(tmp_path / "y")])
    assert code == 2
    err = capsys.readouterr().err
    assert "no game pad found" in err and "--input keyboard" in err


@pytest.mark.slow
def test_closing_the_window_keeps_the_record_and_the_sidecar_says_so(tmp_path):
    script = Events(
        (0.1, key(pygame.KEYDOWN, pygame.K_UP)),
        (1.0, pygame.event.Event(pygame.QUIT)),
    )
    out = tmp_path / "closed"
    messages = []
    result = play.play(
        "rolling",
        play.PlayOptions(
            seat=1, duration_s=10, out=out, speed=SPEED, before_frame=script, echo=messages.append
        ),
    )
    assert result.status == "window closed"
    meta = json.loads((out / "trajectory.json").read_text())
    assert meta["status"] == "aborted" and "the window was closed" in meta["reason"]
    traj = Trajectory.load(out)
    assert 20 <= len(traj) < 120  # about 1 s of 10 s, kept
    assert any("record up to then is kept" in m for m in messages)
    lines = log_lines(out / play.INPUT_LOG)
    assert lines[-1]["type"] == "end" and lines[-1]["steps"] == len(traj) - 1
    assert "window was closed" in lines[-1]["reason"]
    assert json.loads((out / "summary.json").read_text())["status"] == "window closed"
    replay = play.replay_input_log(out / play.INPUT_LOG, out=tmp_path / "again")
    assert tables_equal(traj.table, replay.trajectory.table)


@pytest.mark.slow
def test_an_unplugged_pad_pauses_the_session_and_a_new_one_goes_on(tmp_path):
    axis = pygame.event.Event(pygame.JOYAXISMOTION, instance_id=0, axis=1, value=-1.0)
    script = Events(
        (0.1, axis),  # stick up: the hand rises
        (0.4, pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=0)),
    )
    paused_frames = []

    def before_frame(t_s):
        script(t_s)
        if script.posted == 2:
            paused_frames.append(t_s)
            if len(paused_frames) == 15:  # 0.5 s of frames with the session held
                pygame.event.post(pygame.event.Event(pygame.JOYDEVICEADDED, device_index=0))

    out = tmp_path / "pad"
    messages = []
    result = play.play(
        "ball_passing",
        play.PlayOptions(
            seat=1,
            input="gamepad",
            duration_s=2,
            out=out,
            speed=SPEED,
            pad_required=False,
            before_frame=before_frame,
            echo=messages.append,
        ),
    )
    assert result.status == "complete" and len(result.trajectory) == 41
    held = paused_frames[2:15]  # once the pause took hold, time stood still
    assert len(set(held)) == 1
    assert any("unplugged" in m and "everything so far is kept" in m for m in messages)
    lines = log_lines(out / play.INPUT_LOG)
    kinds = [e["type"] for e in lines]
    assert kinds.index("pad_removed") < kinds.index("pause") < kinds.index("pad_added")
    assert kinds.index("pad_added") < kinds.index("resume")
    # The stick was up from the step its event entered to the step the pad went
    # away: 1 unit/s at 20 Hz raises the hand 0.05 a step, and not a step more
    # (a removed pad holds nothing).
    up = next(e["step"] for e in lines if e["type"] == "axis")
    gone = next(e["step"] for e in lines if e["type"] == "pad_removed")
    assert gone > up
    height = result.trajectory.column("seat1_action_height")[1:]
    assert height.max() == pytest.approx(min(1.0, height[0] + 0.05 * (gone - up)))
    assert height[-1] == height.max()


@pytest.mark.slow
def test_replay_of_an_input_log_needs_its_own_scenario(tmp_path):
    out = tmp_path / "live"
    play.play(
        "ball_passing", play.PlayOptions(duration_s=0.5, out=out, speed=SPEED, echo=lambda _: None)
    )
    log = LoggedInput(out / play.INPUT_LOG)
    assert log.header["scenario"] == "ball_passing" and log.end["steps"] == 10
    with pytest.raises(play.PlayError, match="recorded with scenario 'ball_passing'"):
        play.replay_input_log(out / play.INPUT_LOG, scenario_name="rolling")


@pytest.mark.slow
def test_the_cli_plays_and_replays_from_an_input_log(tmp_path, capsys):
    out = tmp_path / "cli"
    argv = ["play", "ball_passing", "--duration", "0.5", "--speed", "5", "--out", str(out)]
    assert cli.main(argv) == 0
    printed = capsys.readouterr().out
    assert "frames:" in printed and "(complete)" in printed
    assert cli.main(argv) == 2  # the record is not replaced without --force
    assert "already holds a trajectory" in capsys.readouterr().err
    log = out / play.INPUT_LOG
    again = tmp_path / "again"
    assert cli.main(["play", "ball_passing", "--input-log", str(log), "--out", str(again)]) == 0
    assert tables_equal(Trajectory.load(out).table, Trajectory.load(again).table)
    assert cli.main(["play", "ball_passing", "--input-log", str(tmp_path / "none.jsonl")]) == 2


def test_with_the_mouse_the_hand_goes_to_the_pointer():
    renderer = Renderer()
    cfg = renderer.config
    target = cfg.hand_xz(1, np.array([0.6, 0.4]))
    px, py = renderer.to_px(*target)
    moves = [
        pygame.event.Event(
            pygame.MOUSEMOTION, pos=(round(px), round(py)), rel=(0, 0), buttons=(0, 0, 0)
        ),
        pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=(round(px), round(py)), button=1),
    ]
    events = [play.translate(pygame, e, renderer, "mouse", None) for e in moves]
    assert events[0]["type"] == "mouse_move" and events[1] == {
        "type": "mouse_button",
        "button": 1,
        "down": True,
    }
    assert play.translate(pygame, moves[0], renderer, "keyboard", None) is None
    person = Person(seat=1, input="mouse", source=Steps({0: events}))
    person.reset(None)
    obs = np.zeros(17, np.float32)
    obs[:3] = (0.3, 0.5, 0.2)
    action = person.act(obs).action
    # Within a pixel of where the pointer is, in seat 1's own reach and height.
    assert action[0] == pytest.approx(0.6, abs=0.01) and action[1] == pytest.approx(0.4, abs=0.01)
    assert person.act(obs).info["grasp_held"] == 1.0


def test_the_panel_reads_the_agents_values_of_its_chosen_action():
    from cocreate_ma.agent import CoCreationAgent
    from cocreate_ma.world.render import GameSpan

    agent = CoCreationAgent(preset="fast")
    agent.reset(0)
    assert play_session._panel_values(agent) == {}  # before its first decision
    obs = np.zeros(17, np.float32)
    agent.act(obs)
    values = play_session._panel_values(agent)
    snapshot = agent.snapshot()
    chosen = int(snapshot["action"])
    for rule in ("partner", "ball"):
        for key in ("motiv", "ruled", "habit"):
            assert values[f"{key}_{rule}"] == float(snapshot[f"{key}_{rule}"][chosen])
    assert play_session._panel_values(Person()) == {}  # a player without any: nothing, no error
    lines = play_window._panel_lines(values, [GameSpan("passing", 3.0, 9.0, 2, 0)], ("a", "b"), {})
    assert any(line.strip().startswith("motiv_partner") for line in lines)
    assert "games so far (1)" in lines and any("passing 3-9 s x2" in line for line in lines)


@pytest.mark.slow
def test_a_killed_session_with_a_person_resumes_and_the_person_takes_over(tmp_path):
    """The recorded steps are replayed; the person plays on from where the hand is."""
    from cocreate_ma.environment.parallel import CoCreationEnv
    from cocreate_ma.session import SessionOptions, run_session
    from partners.passer import ResponsivePasser

    def person(key):
        live = LiveInput(None, {}, clock=lambda: 0.0)
        live.put({"type": "key", "key": key, "down": True})  # left: toward the other
        return Person(seat=1, source=live), live

    stop = {"n": 0}

    def interrupt(_env):
        stop["n"] += 1
        if stop["n"] == 31:
            raise KeyboardInterrupt

    env = CoCreationEnv(max_cycles=60)
    first, _ = person("left")
    assert first.live and not Person(seat=1).live  # a log or no input replays
    with pytest.raises(KeyboardInterrupt):
        run_session(
            env,
            [ResponsivePasser(), first],
            5,
            SessionOptions(out_dir=tmp_path / "r", on_step=interrupt),
        )
    recorded = Trajectory.load(tmp_path / "r")
    again, live = person("right")
    resumed = run_session(
        env, [ResponsivePasser(), again], 5, SessionOptions(out_dir=tmp_path / "r", resume=True)
    )
    env.close()
    n = len(recorded)
    assert tables_equal(resumed.table.slice(0, n), recorded.table)
    assert len(resumed) == 61 and live.count == 1  # asked to act only after the record
    reach = resumed.column("seat1_action_reach")
    hand = resumed.column("seat1_reach")
    assert abs(reach[n] - hand[n - 1]) < 0.1  # it takes over from where the hand is
    assert reach[-1] < reach[n] - 0.2  # and plays on live, now pulling back
