"""The side view, drawn from a trajectory row: one renderer for every picture.

A *row* is a mapping with the trajectory's columns (see
:mod:`cocreate_ma.record.trajectory`); the renderer reads only ``t_s``,
``seat{s}_x_m``, ``seat{s}_z_m``, ``seat{s}_grasp``, ``holder``,
``ball_x_m`` and ``ball_z_m``, so a frame needs the record alone, never the
physics. :func:`state_row` makes such a row from a live
:class:`~cocreate_ma.world.state.WorldState`; :mod:`cocreate_ma.live.viewer` reads a
record's rows and its renderer (seat names, games) from a trajectory. The
same :class:`Renderer` draws ``cocreate run --video``, ``cocreate replay``,
the env's ``render()`` and the window of ``cocreate play``.

A frame shows, looking along +y (seat 0 on the left):

- the valley floor, each seat's body (a seated figure whose front is the
  wall the ball bounces off) and the dashed middle line;
- each arm as shoulder, elbow and hand (a two-link arm, elbow down and off
  the floor; the hand is where the record puts it, the elbow is drawn, not
  simulated);
- hand colours as in the paper: yellow while the grasp is below 0.5, red
  when closed on the ball, orange when closed on nothing;
- the ball, seat labels with the player names and a grasp gauge, a clock;
- a caption with the game being played while a detected game's span
  (start of its first cycle to end of its last) covers the frame's time;
- optionally a status line (e.g. "paused") and a side panel of text lines.

Frames are RGB ``uint8`` arrays of shape ``(height, width, 3)`` (wider by
the panel when one is given). Drawing uses Pillow only: no display needed.
A :class:`Renderer` is a :class:`~cocreate_ma.world.side_view.SideView`,
which places things in a frame (the layout, the projection, the elbows).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from cocreate_ma.world.config import WorldConfig
from cocreate_ma.world.side_view import SideView
from cocreate_ma.world.state import WorldState

__all__ = [
    "COLOURS",
    "GameSpan",
    "Renderer",
    "hand_colour",
    "palette",
    "state_row",
]

#: Every colour a frame is drawn in (RGB). Hand colours follow the paper.
COLOURS: dict[str, tuple[int, int, int]] = {
    "sky": (246, 246, 240),
    "floor": (214, 200, 168),
    "floor_edge": (150, 130, 100),
    "middle": (170, 170, 170),
    "body_0": (96, 125, 160),
    "body_1": (110, 150, 110),
    "arm": (70, 70, 80),
    "open": (255, 216, 26),  # yellow: grasp below 0.5
    "closed": (255, 128, 0),  # orange: closed on nothing
    "holding": (230, 26, 26),  # red: closed on the ball
    "ball": (51, 102, 255),
    "text": (30, 30, 30),
    "dim": (120, 120, 120),
    "caption": (40, 90, 160),
    "caption_text": (255, 255, 255),
    "status": (190, 40, 40),
    "panel": (36, 40, 48),
    "panel_text": (230, 230, 230),
    "gauge": (225, 225, 225),
}

#: Seconds a game's caption stays up after its last cycle ended, so a short
#: cycle can be read at a normal video speed.
CAPTION_HOLD_S = 0.5


def hand_colour(grasp: float, holding: bool) -> tuple[int, int, int]:
    """The paper's hand colour: red holding the ball, orange closed, yellow open."""
    if holding:
        return COLOURS["holding"]
    return COLOURS["closed"] if grasp > 0.5 else COLOURS["open"]


@dataclass(frozen=True)
class GameSpan:
    """A detected game's time span, as the caption shows it.

    Attributes:
        game: The detector's name (e.g. ``"passing"``).
        start_s: Start of its first cycle.
        end_s: End of its last cycle.
        cycles: Number of cycles.
        initiator: The seat that opened the first cycle.
    """

    game: str
    start_s: float
    end_s: float
    cycles: int = 1
    initiator: int = 0

    @classmethod
    def from_detection(cls, detection: Any) -> GameSpan:
        """The span of a :class:`cocreate_ma.games.Detection`."""
        return cls(
            str(detection.game),
            float(detection.start_s),
            float(detection.end_s),
            int(detection.n_cycles),
            int(detection.initiator),
        )


def state_row(state: WorldState) -> dict[str, Any]:
    """The columns a frame needs, from a live world state."""
    row: dict[str, Any] = {"t_s": state.t_s, "holder": int(state.holder)}
    for s in (0, 1):
        row[f"seat{s}_x_m"] = float(state.hand_pos_m[s, 0])
        row[f"seat{s}_z_m"] = float(state.hand_pos_m[s, 1])
        row[f"seat{s}_grasp"] = float(state.posture[s, 2])
    row["ball_x_m"] = float(state.ball_pos_m[0])
    row["ball_z_m"] = float(state.ball_pos_m[1])
    return row


#: The columns :meth:`Renderer.draw` reads.
ROW_COLUMNS = (
    "t_s",
    "holder",
    "seat0_x_m",
    "seat0_z_m",
    "seat0_grasp",
    "seat1_x_m",
    "seat1_z_m",
    "seat1_grasp",
    "ball_x_m",
    "ball_z_m",
)


@lru_cache(maxsize=16)
def _font(size_px: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    return ImageFont.load_default(size=size_px)


def _clock(t_s: float) -> str:
    minutes, seconds = divmod(max(t_s, 0.0), 60.0)
    return f"{int(minutes)}:{seconds:04.1f}"


class Renderer(SideView):
    """Draws frames of one world's side view (where things are: :class:`SideView`).

    Args:
        config: The world's geometry (a recorded run's is in its sidecar,
            ``meta["env"]["world"]``).
        size: Frame ``(width, height)`` in pixels, without the side panel.
        names: What each seat's label says after "seat N".
        games: Detected games to caption.
        duration_s: Shown after the clock when given (e.g. ``0:12.3 / 3:00.0``).
        panel_width: Width of the side panel in pixels when one is drawn.
    """

    def __init__(
        self,
        config: WorldConfig | None = None,
        size: tuple[int, int] = (640, 360),
        names: Sequence[str] = ("", ""),
        games: Iterable[GameSpan] = (),
        duration_s: float | None = None,
        panel_width: int = 260,
    ) -> None:
        super().__init__(config, size)
        self.names = (str(names[0]), str(names[1]))
        self.games = sorted(games, key=lambda g: g.start_s)
        self.duration_s = duration_s
        self.panel_width = int(panel_width)
        self._font_px = max(8, round(self.size[1] * 0.045))
        self._captions: dict[tuple[GameSpan, ...], Image.Image] = {}
        self._background = self._draw_background()

    # ----------------------------------------------------------------- drawing
    def _draw_background(self) -> Image.Image:
        w, h = self.size
        cfg = self.config
        img = Image.new("RGB", (w, h), COLOURS["sky"])
        draw = ImageDraw.Draw(img)
        xs = np.linspace(-self._x_half_m - 0.1, self._x_half_m + 0.1, 41)
        top = [self.to_px(float(x), cfg.floor_z(float(x))) for x in xs]
        draw.polygon([*top, (w + 10, h + 10), (-10, h + 10)], fill=COLOURS["floor"])
        draw.line(top, fill=COLOURS["floor_edge"], width=max(1, round(h / 240)))
        mx, mz_top = self.to_px(0.0, cfg.height_max_m + 0.1)
        _, mz_floor = self.to_px(0.0, 0.0)
        dash = max(3, round(h / 60))
        y = mz_top
        while y < mz_floor:
            draw.line([(mx, y), (mx, min(y + dash, mz_floor))], fill=COLOURS["middle"], width=1)
            y += 2 * dash
        for seat in (0, 1):
            self._draw_body(draw, seat)
        self._draw_fixed_text(draw)
        return img

    def _draw_body(self, draw: ImageDraw.ImageDraw, seat: int) -> None:
        cfg = self.config
        sign = -1.0 if seat == 0 else 1.0
        front = sign * cfg.seat_distance_m
        back = sign * (cfg.seat_distance_m + 0.3)
        floor = cfg.floor_z(front)
        x0, y0 = self.to_px(min(front, back), floor + self._shoulder_z_m() + 0.08)
        x1, y1 = self.to_px(max(front, back), floor)
        radius = max(2, round(0.06 * self.scale_px_m))
        draw.rounded_rectangle([x0, y0, x1, y1], radius=radius, fill=COLOURS[f"body_{seat}"])
        hx, hz = self.to_px(
            sign * (cfg.seat_distance_m + 0.15), floor + self._shoulder_z_m() + 0.24
        )
        r = 0.12 * self.scale_px_m
        draw.ellipse([hx - r, hz - r, hx + r, hz + r], fill=COLOURS[f"body_{seat}"])

    def draw(
        self,
        row: Mapping[str, Any],
        *,
        status: str | None = None,
        panel: Sequence[str] | None = None,
    ) -> np.ndarray:
        """One frame of ``row`` (see the module docstring for what it shows).

        Args:
            row: A trajectory row (or :func:`state_row` of a live state).
            status: A line shown large in the middle (e.g. why play paused).
            panel: Lines of text for a side panel on the right; None for none.

        Returns:
            RGB uint8 array, shape ``(height, width [+ panel_width], 3)``.
        """
        img = self._background.copy()
        draw = ImageDraw.Draw(img)
        holder = int(row["holder"])
        for seat in (0, 1):
            self._draw_arm(draw, seat, row, holder == seat)
        bx, bz = self.to_px(float(row["ball_x_m"]), float(row["ball_z_m"]))
        br = max(2.0, self.config.ball_radius_m * self.scale_px_m)
        draw.ellipse([bx - br, bz - br, bx + br, bz + br], fill=COLOURS["ball"])
        self._draw_labels(draw, row, holder)
        t_s = float(row["t_s"])
        self._draw_caption(img, t_s)
        if status:
            self._draw_status(draw, status)
        if panel is not None:
            img = self._with_panel(img, panel)
        return np.asarray(img, dtype=np.uint8)

    def _draw_arm(
        self, draw: ImageDraw.ImageDraw, seat: int, row: Mapping[str, Any], holding: bool
    ) -> None:
        hand = (float(row[f"seat{seat}_x_m"]), float(row[f"seat{seat}_z_m"]))
        shoulder = self.to_px(*self.shoulder_m(seat))
        elbow = self.to_px(*self.elbow_m(seat, hand))
        hand_px = self.to_px(*hand)
        width = max(2, round(0.045 * self.scale_px_m))
        draw.line([shoulder, elbow, hand_px], fill=COLOURS["arm"], width=width, joint="curve")
        for x, y in (shoulder, elbow):
            r = width / 2
            draw.ellipse([x - r, y - r, x + r, y + r], fill=COLOURS["arm"])
        hr = max(3.0, self.config.hand_radius_m * self.scale_px_m)
        colour = hand_colour(float(row[f"seat{seat}_grasp"]), holding)
        x, y = hand_px
        draw.ellipse([x - hr, y - hr, x + hr, y + hr], fill=colour, outline=COLOURS["arm"])

    def _label_layout(self) -> tuple[int, int, int]:
        """Padding, grasp gauge width and height, in pixels."""
        w, _ = self.size
        pad = max(2, round(self._font_px * 0.4))
        return pad, max(20, w // 8), max(3, self._font_px // 3)

    def _draw_fixed_text(self, draw: ImageDraw.ImageDraw) -> None:
        # Names and the clock's "/ duration" never change: drawn once, in the
        # background (text is the costliest part of a frame).
        w, _ = self.size
        font = _font(self._font_px)
        pad, _, _ = self._label_layout()
        for seat in (0, 1):
            name = self.names[seat]
            text = f"seat {seat}" + (f" · {name}" if name else "")
            width = draw.textlength(text, font=font)
            x = pad if seat == 0 else w - pad - width
            draw.text((x, pad), text, font=font, fill=COLOURS["text"])
        if self.duration_s is not None:
            draw.text(
                (w / 2, pad), f" / {_clock(self.duration_s)}", font=font, fill=COLOURS["text"]
            )

    def _draw_labels(self, draw: ImageDraw.ImageDraw, row: Mapping[str, Any], holder: int) -> None:
        w, _ = self.size
        font = _font(self._font_px)
        pad, gauge_w, gauge_h = self._label_layout()
        for seat in (0, 1):
            # Grasp gauge under the label, in the hand's colour, a tick at 0.5.
            grasp = min(max(float(row[f"seat{seat}_grasp"]), 0.0), 1.0)
            gx = pad if seat == 0 else w - pad - gauge_w
            gy = pad + self._font_px + pad // 2
            draw.rectangle([gx, gy, gx + gauge_w, gy + gauge_h], fill=COLOURS["gauge"])
            draw.rectangle(
                [gx, gy, gx + grasp * gauge_w, gy + gauge_h],
                fill=hand_colour(grasp, holder == seat),
            )
            draw.line(
                [(gx + gauge_w / 2, gy - 1), (gx + gauge_w / 2, gy + gauge_h + 1)],
                fill=COLOURS["text"],
            )
        clock = _clock(float(row["t_s"]))
        if self.duration_s is None:
            width = draw.textlength(clock, font=font)
            draw.text(((w - width) / 2, pad), clock, font=font, fill=COLOURS["text"])
        else:  # the running part ends where the fixed " / duration" begins
            draw.text((w / 2, pad), clock, font=font, fill=COLOURS["text"], anchor="ra")

    def active_games(self, t_s: float) -> list[GameSpan]:
        """The detected games whose span covers ``t_s`` (plus the caption hold)."""
        return [g for g in self.games if g.start_s <= t_s <= g.end_s + CAPTION_HOLD_S]

    def _draw_caption(self, img: Image.Image, t_s: float) -> None:
        active = tuple(self.active_games(t_s))
        if not active:
            return
        bar = self._captions.get(active)
        if bar is None:
            bar = self._caption_bar(active)
            if len(self._captions) > 64:  # a long run has many games: keep a few
                self._captions.clear()
            self._captions[active] = bar
        img.paste(bar, (0, self.size[1] - self._band_bottom))

    def _caption_bar(self, active: Sequence[GameSpan]) -> Image.Image:
        w, _ = self.size
        font = _font(self._font_px)
        parts = []
        for g in active:
            cycles = f"{g.cycles} cycle" + ("s" if g.cycles != 1 else "")
            parts.append(f"{g.game.replace('_', ' ')} · {cycles} · seat {g.initiator} began")
        text = "   |   ".join(parts)
        bar = Image.new("RGB", (w, self._band_bottom), COLOURS["caption"])
        draw = ImageDraw.Draw(bar)
        width = draw.textlength(text, font=font)
        y = (self._band_bottom - self._font_px) / 2 - 1
        draw.text(((w - width) / 2, y), text, font=font, fill=COLOURS["caption_text"])
        return bar

    def _draw_status(self, draw: ImageDraw.ImageDraw, status: str) -> None:
        w, h = self.size
        font = _font(self._font_px)
        lines = status.splitlines()
        line_h = self._font_px * 1.3
        box_h = line_h * len(lines) + self._font_px
        top = h / 2 - box_h / 2
        draw.rectangle([0, top, w, top + box_h], fill=COLOURS["sky"], outline=COLOURS["status"])
        for i, line in enumerate(lines):
            width = draw.textlength(line, font=font)
            y = top + self._font_px / 2 + i * line_h
            draw.text(((w - width) / 2, y), line, font=font, fill=COLOURS["status"])

    def _with_panel(self, img: Image.Image, lines: Sequence[str]) -> Image.Image:
        w, h = self.size
        out = Image.new("RGB", (w + self.panel_width, h), COLOURS["panel"])
        out.paste(img, (0, 0))
        draw = ImageDraw.Draw(out)
        font = _font(max(8, self._font_px - 2))
        line_h = self._font_px * 1.15
        for i, line in enumerate(lines):
            y = 6 + i * line_h
            if y + line_h > h:
                break
            draw.text((w + 8, y), line, font=font, fill=COLOURS["panel_text"])
        return out


def palette() -> list[tuple[int, int, int]]:
    """256 colours for GIF frames: the renderer's own, greys, then a colour cube.

    A fixed palette lets every GIF frame share one colour table (streamed
    frames cannot be quantised together), and the drawing's flat colours map
    to themselves exactly; only anti-aliased text edges are approximated.
    """
    colours = list(dict.fromkeys(COLOURS.values()))
    colours += [(v, v, v) for v in range(0, 256, 11)]
    cube = [
        (r, g, b) for r in range(0, 256, 51) for g in range(0, 256, 51) for b in range(0, 256, 51)
    ]
    colours += [c for c in cube if c not in colours]
    return colours[:256] + [(0, 0, 0)] * (256 - len(colours[:256]))
