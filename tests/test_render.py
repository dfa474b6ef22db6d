"""The one renderer: frames from records, streamed videos, replay, paced windows."""

from __future__ import annotations

import time
from pathlib import Path

import imageio.v2 as iio2
import imageio.v3 as iio
import numpy as np
import pygame
import pytest

import cocreate_ma
from cocreate_ma.cli import main as cli
from cocreate_ma.live import viewer
from cocreate_ma.record.trajectory import Trajectory
from cocreate_ma.reports.run_summary import write_video
from cocreate_ma.world import render
from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.render import COLOURS, GameSpan, Renderer


def _row(cfg, t_s=1.0, reach=(0.7, 0.2), height=(0.3, 0.6), grasp=(0.8, 0.2), holder=0):
    row = {"t_s": t_s, "holder": holder}
    for s in (0, 1):
        x, z = cfg.hand_xz(s, np.array([reach[s], height[s]]))
        row |= {f"seat{s}_x_m": x, f"seat{s}_z_m": z, f"seat{s}_grasp": grasp[s]}
    bx, bz = cfg.grip_point(0, cfg.hand_xz(0, np.array([reach[0], height[0]])))
    return row | {"ball_x_m": bx, "ball_z_m": bz}


def _is(pixel, name):
    return tuple(int(v) for v in pixel) == COLOURS[name]


def test_a_frame_shows_both_arms_hands_ball_labels_and_clock():
    cfg = WorldConfig()
    renderer = Renderer(cfg, (640, 360), ("agent", "person"))
    row = _row(cfg)
    frame = renderer.draw(row)
    assert frame.shape == (360, 640, 3) and frame.dtype == np.uint8
    for seat in (0, 1):
        hand = (row[f"seat{seat}_x_m"], row[f"seat{seat}_z_m"])
        elbow = renderer.to_px(*renderer.elbow_m(seat, hand))
        shoulder = renderer.to_px(*renderer.shoulder_m(seat))
        # Arm colour along both links (at their midpoints) and at the elbow.
        hx, hy = renderer.to_px(*hand)
        for x, y in (
            elbow,
            ((shoulder[0] + elbow[0]) / 2, (shoulder[1] + elbow[1]) / 2),
            ((elbow[0] + hx) / 2, (elbow[1] + hy) / 2),
        ):
            assert _is(frame[round(y), round(x)], "arm"), (seat, x, y)
        # The body of each seat is drawn behind its wall.
        bx, by = renderer.to_px(-1.15 if seat == 0 else 1.15, 0.3)
        assert _is(frame[round(by), round(bx)], f"body_{seat}")
    x, y = renderer.to_px(row["seat0_x_m"], row["seat0_z_m"])
    assert _is(frame[round(y), round(x)], "holding")
    x, y = renderer.to_px(row["ball_x_m"], row["ball_z_m"])
    assert _is(frame[round(y), round(x)], "ball")
    # Labels and clock are text in the top band: it changes with the time and the names.
    top = slice(0, renderer._band_top)
    later = renderer.draw(_row(cfg, t_s=61.5))
    assert not np.array_equal(frame[top], later[top])
    renamed = Renderer(cfg, (640, 360), ("someone", "else")).draw(row)
    assert not np.array_equal(frame[top], renamed[top])


def test_a_caption_is_up_while_a_detected_game_is_on():
    cfg = WorldConfig()
    renderer = Renderer(cfg, games=[GameSpan("passing", 10.0, 20.0, 3, 1)])
    bottom = renderer.size[1] - 2
    during = renderer.draw(_row(cfg, t_s=15.0))
    before = renderer.draw(_row(cfg, t_s=5.0))
    assert _is(during[bottom, 5], "caption")
    assert not _is(before[bottom, 5], "caption")
    assert [g.game for g in renderer.active_games(20.2)] == ["passing"]  # held a moment
    assert renderer.active_games(21.0) == []


def test_the_renderer_scales_and_maps_pixels_back_to_the_world():
    renderer = Renderer(size=(160, 120))
    assert renderer.draw(_row(renderer.config)).shape == (120, 160, 3)
    x, z = renderer.to_world(*renderer.to_px(0.3, 0.4))
    assert x == pytest.approx(0.3) and z == pytest.approx(0.4)
    panel = renderer.draw(_row(renderer.config), panel=["motiv 1.0"], status="paused")
    assert panel.shape == (120, 160 + renderer.panel_width, 3)


def test_gif_frames_are_streamed_from_a_generator_and_read_back_exactly(tmp_path):
    cfg = WorldConfig()
    renderer = Renderer(cfg, (320, 180))
    produced = []

    def frames():
        for i in range(12):
            frame = renderer.draw(_row(cfg, t_s=i * 0.1, reach=(0.2 + 0.05 * i, 0.3)))
            produced.append(frame)
            yield frame

    path = tmp_path / "v.gif"
    assert write_video(path, frames(), fps=10) == 12
    back = iio.imread(path, index=None)
    assert back.shape == (12, 180, 320, 3)
    # The drawing's flat colours are in the palette: a hand pixel comes back exact.
    x, y = renderer.to_px(*cfg.hand_xz(0, np.array([0.75, 0.3])))
    assert _is(back[11][round(y), round(x)], "holding")
    assert np.array_equal(back[0][100:150, 150:170], produced[0][100:150, 150:170])


def test_mp4_is_streamed_too(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    renderer = Renderer(size=(320, 180))
    stream = (renderer.draw(_row(renderer.config, t_s=i / 10)) for i in range(15))
    path = tmp_path / "v.mp4"
    assert write_video(path, stream, fps=10) == 15
    reader = iio2.get_reader(path)
    decoded = [f for f in reader]
    reader.close()
    assert len(decoded) == 15 and decoded[0].shape == (180, 320, 3)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "r"
    assert cli.main(["run", "ball_passing", "--duration", "2", "--out", str(out), "--quiet"]) == 0
    return out


@pytest.mark.slow
def test_replay_writes_a_video_from_the_records_alone(recorded, tmp_path, capsys):
    gif = tmp_path / "replay.gif"
    assert cli.main(["replay", str(recorded), "--video", str(gif), "--quiet"]) == 0
    assert "41 frames" not in capsys.readouterr().out  # 10 fps of a 20 Hz record: 21 frames
    frames = iio.imread(gif, index=None)
    assert frames.shape == (21, 360, 640, 3)
    trajectory = Trajectory.load(recorded)
    renderer = viewer.renderer_for(trajectory)
    row = list(viewer.iter_rows(trajectory))[-1]
    x, y = renderer.to_px(row["seat1_x_m"], row["seat1_z_m"])
    colour = "holding" if row["holder"] == 1 else ("closed" if row["seat1_grasp"] > 0.5 else "open")
    assert _is(frames[-1][round(y), round(x)], colour)
    assert cli.main(["view", str(recorded), "--video", str(tmp_path / "x.avi")]) == 2


@pytest.mark.slow
def test_run_video_is_drawn_from_the_record(tmp_path):
    out = tmp_path / "v"
    code = cli.main(
        ["run", "rolling", "--duration", "1", "--video", "clip.gif", "--out", str(out), "--quiet"]
    )
    assert code == 0
    frames = iio.imread(out / "clip.gif", index=None)
    assert frames.shape == (11, 360, 640, 3)
    seat_names = viewer.seat_names(Trajectory.load(out).meta)
    assert seat_names == ("cocreation_agent (fast)", "roller")


@pytest.mark.slow
def test_view_shows_a_run_in_a_window_at_its_pace(recorded):
    start = time.perf_counter()
    times = viewer.view(recorded, speed=4.0)  # 2 s of record at 4x
    wall = time.perf_counter() - start
    assert len(times) > 5 and 0.45 <= times[-1] - times[0] <= 1.5 and wall < 10
    closed = viewer.view(
        recorded, before_frame=lambda t: pygame.event.post(pygame.event.Event(pygame.QUIT))
    )
    assert closed == []


@pytest.mark.slow
def test_human_render_mode_keeps_real_time():
    env = cocreate_ma.parallel_env(render_mode="human", duration_s=0.6)
    env.reset(seed=0)
    start = time.perf_counter()
    while env.agents:
        env.step({"seat_0": [0.5, 0.5, 0.2], "seat_1": [0.5, 0.5, 0.2]})
    wall = time.perf_counter() - start
    env.close()
    assert 0.55 <= wall < 2.0


def test_rgb_array_is_the_same_renderer(make_env):
    env = make_env(render_mode="rgb_array", ball_start="seat_0")
    env.reset(seed=0)
    frame = env.render()
    state = env.state_now
    expected = Renderer(env.world.config, env.render_size, duration_s=180.0).draw(
        render.state_row(state)
    )
    assert np.array_equal(frame, expected)
    assert Path(cocreate_ma.__file__).exists()


@pytest.mark.slow
def test_a_clip_is_the_span_asked_for(recorded, tmp_path):
    path = tmp_path / "clip.gif"
    count = viewer.write_run_video(recorded, path, fps=10, start_s=0.5, end_s=1.5)
    frames = iio.imread(path, index=None)
    assert count == 11 == len(frames)
    renderer = viewer.renderer_for(Trajectory.load(recorded))
    first = renderer.draw(list(viewer.iter_rows(Trajectory.load(recorded)))[10])  # t = 0.5 s
    top = slice(0, renderer._band_top)
    assert np.abs(frames[0][top].astype(int) - first[top]).max() < 40  # the clock says 0:00.5


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_video_memory_stays_flat_however_many_frames(tmp_path, suffix):
    import tracemalloc

    if suffix == ".mp4":
        pytest.importorskip("imageio_ffmpeg")
    renderer = Renderer(size=(320, 180))
    frame_bytes = 320 * 180 * 3

    def peak(n):
        stream = (
            renderer.draw(_row(renderer.config, t_s=i / 10, reach=(i % 9 / 10, 0.3)))
            for i in range(n)
        )
        tracemalloc.start()
        try:
            write_video(tmp_path / f"v{n}{suffix}", stream, fps=10)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    short, long = peak(10), peak(80)
    # Holding the frames would cost 70 more frames (12 MB); streaming costs a few.
    assert long - short < 8 * frame_bytes
