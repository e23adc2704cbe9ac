"""Frames of a match: the Rust rasterizer and the pygame window of ``render_mode="human"``.

``render_frame(batch)`` draws a match as an RGB ``uint8`` array (height, width, 3):
the field, both teams (home red, away blue) with a heading tick and a number
per player, the ball, the score and the clock. It runs in Rust in well under
a millisecond at the default 640 x 440. The window needs the optional extra
``pip install '.[human]' in the sos-soccer checkout`` (pygame).
"""

from __future__ import annotations

import importlib.util
import os
from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

from sos_soccer_env import _core

#: Default frame size (width, height): the field with its margin fills it.
DEFAULT_SIZE: tuple[int, int] = tuple(_core.RENDER_SIZE)

#: Render modes of the envs ("human" needs pygame: see ``available_render_modes``).
RENDER_MODES = ("human", "rgb_array")

#: What to do when "human" is asked for without pygame.
PYGAME_HINT = (
    "render_mode='human' opens a window with pygame, which is not installed: "
    "pip install '.[human]' in the sos-soccer checkout (or pip install pygame), or use "
    "render_mode='rgb_array' for frames as arrays"
)


def available_render_modes() -> list[str]:
    """The render modes an env lists in ``metadata["render_modes"]``: "rgb_array"
    always, "human" only where pygame can be imported, so that checkers that try
    every listed mode (Gymnasium's ``check_env``, PettingZoo's ``render_test``)
    pass on a plain install. ``render_mode="human"`` is still accepted without
    pygame; ``render()`` then raises ``DependencyNotInstalled`` with the hint."""
    try:
        found = importlib.util.find_spec("pygame") is not None
    except (ImportError, ValueError):  # a broken or hidden pygame
        found = False
    return list(RENDER_MODES) if found else ["rgb_array"]


def render_frame(batch: Any, index: int = 0, size: tuple[int, int] = DEFAULT_SIZE) -> np.ndarray:
    """Match ``index`` of a ``_core.Batch`` as an RGB uint8 array of shape (height, width, 3)."""
    width, height = check_size(size)
    return _core.render_rgb(batch, index, width, height)


def check_size(size: Any) -> tuple[int, int]:
    """Validates a (width, height) pair of ints."""
    try:
        width, height = (int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"render size must be (width, height) in pixels, got {size!r}") from None
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise ValueError(f"render size {width} x {height} is not allowed: each side in 16..=8192")
    return width, height


def check_render_mode(render_mode: str | None, allowed: tuple[str, ...] | list[str]) -> None:
    """Raises a ValueError naming the allowed modes (pygame is only needed by render())."""
    if render_mode is not None and render_mode not in allowed:
        raise ValueError(
            f"render_mode {render_mode!r} is not supported; allowed: None"
            + "".join(f", {m!r}" for m in allowed)
        )


def _require_pygame():
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as e:
        raise DependencyNotInstalled(PYGAME_HINT) from e
    return pygame


def render_env(env: Any) -> np.ndarray | None:
    """``render()`` of the envs (ParallelEnv and team env): the frame for ``rgb_array``,
    a pygame window for ``human`` (returns None), None without a render mode."""
    if env.render_mode is None:
        return None
    frame = render_frame(env._batch, 0, env.render_size)
    if env.render_mode == "rgb_array":
        return frame
    if env._window is None:
        # Imports pygame here, not at construction (Gymnasium's envs do the same).
        env._window = HumanWindow("sos-soccer", env.metadata["render_fps"])
    env._window.show(frame)
    return None


class HumanWindow:
    """A pygame window that shows frames at the match's real-time pace (``fps``)."""

    def __init__(self, title: str = "sos-soccer", fps: float = 5.0):
        self._pygame = _require_pygame()
        self.title = title
        self.fps = fps
        self._screen = None
        self._clock = None

    def show(self, frame: np.ndarray) -> None:
        pg = self._pygame
        height, width = frame.shape[:2]
        if self._screen is None or self._screen.get_size() != (width, height):
            pg.display.init()
            pg.display.set_caption(self.title)
            self._screen = pg.display.set_mode((width, height))
            self._clock = pg.time.Clock()
        # pygame surfaces are (width, height): transpose the (height, width, 3) frame.
        surface = pg.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pg.event.pump()
        pg.display.flip()
        if self.fps and self.fps > 0:
            self._clock.tick(self.fps)

    def close(self) -> None:
        if self._screen is not None:
            self._pygame.display.quit()
            self._screen = None


__all__ = [
    "DEFAULT_SIZE",
    "RENDER_MODES",
    "HumanWindow",
    "available_render_modes",
    "check_render_mode",
    "render_frame",
]
