"""The observation and action spaces of SPEC sections 2 and 3, and unit conversions."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from sos_soccer_env import _core

OBS_NAMES: tuple[str, ...] = tuple(_core.OBS_NAMES)
ACTION_NAMES: tuple[str, ...] = tuple(_core.ACTION_NAMES)
OBS_SIZE = len(OBS_NAMES)
ACTION_SIZE = len(ACTION_NAMES)
RAW_ACTION_LOW = np.array([lo for lo, _ in _core.RAW_ACTION_BOUNDS], dtype=np.float32)
RAW_ACTION_HIGH = np.array([hi for _, hi in _core.RAW_ACTION_BOUNDS], dtype=np.float32)
_ANGLE_INPUTS = np.array([1, 12])
_BORDER_INPUT = 8


def observation_bounds(normalize: bool, max_distance: float) -> tuple[np.ndarray, np.ndarray]:
    bounds = np.array(_core.observation_bounds(normalize, max_distance), dtype=np.float32)
    return bounds[:, 0].copy(), bounds[:, 1].copy()


def observation_space(normalize: bool, max_distance: float, shape=()) -> spaces.Box:
    """Box of one player's 13 inputs, or of a stack of them when ``shape`` is given."""
    low, high = observation_bounds(normalize, max_distance)
    full = tuple(shape) + (OBS_SIZE,)
    return spaces.Box(np.broadcast_to(low, full), np.broadcast_to(high, full), full, np.float32)


def action_space(normalize: bool, shape=()) -> spaces.Box:
    """Box of one player's 4 outputs: raw units, or [-1, 1] each when normalized."""
    full = tuple(shape) + (ACTION_SIZE,)
    if normalize:
        return spaces.Box(-1.0, 1.0, full, np.float32)
    low = np.broadcast_to(RAW_ACTION_LOW, full)
    high = np.broadcast_to(RAW_ACTION_HIGH, full)
    return spaces.Box(low, high, full, np.float32)


def denormalize_observation(obs: np.ndarray, max_distance: float) -> np.ndarray:
    raw = obs * np.float32(max_distance)
    raw[..., _ANGLE_INPUTS] = obs[..., _ANGLE_INPUTS] * 180.0
    raw[..., _BORDER_INPUT] = obs[..., _BORDER_INPUT] * 2.0
    return raw


def normalize_action(raw: np.ndarray) -> np.ndarray:
    """Raw (dash, turn, kick power, kick direction) to [-1, 1] each (inverse of SPEC 3)."""
    out = np.empty_like(raw, dtype=np.float32)
    out[..., 0] = raw[..., 0] / 100.0
    out[..., 1] = raw[..., 1] / 180.0
    out[..., 2] = raw[..., 2] / 50.0 - 1.0
    out[..., 3] = raw[..., 3] / 180.0
    return np.clip(out, -1.0, 1.0)
