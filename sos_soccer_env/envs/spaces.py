"""The observation and action spaces of SPEC sections 2 and 3, and their unit conversions.

The conversions are the simulator's own (``rust/core/src/units.rs``) through the
binding: these functions only turn their input into a float32 array first.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from sos_soccer_env import _core

OBS_NAMES: tuple[str, ...] = tuple(_core.OBS_NAMES)
ACTION_NAMES: tuple[str, ...] = tuple(_core.ACTION_NAMES)
OBS_SIZE: int = _core.OBS_SIZE
ACTION_SIZE: int = _core.ACTION_SIZE
RAW_ACTION_LOW = np.array([lo for lo, _ in _core.RAW_ACTION_BOUNDS], dtype=np.float32)
RAW_ACTION_HIGH = np.array([hi for _, hi in _core.RAW_ACTION_BOUNDS], dtype=np.float32)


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


def normalize_observation(raw, max_distance: float = 140.0) -> np.ndarray:
    """Raw observations (..., 13) to normalized units: distances / D_MAX, angles / 180,
    borders / 2 (SPEC 2). Returns a new float32 array."""
    return _core.normalize_observation(_float32(raw), float(max_distance))


def denormalize_observation(obs, max_distance: float = 140.0) -> np.ndarray:
    """Normalized observations (..., 13) back to raw units (inverse of
    ``normalize_observation``). Returns a new float32 array."""
    return _core.denormalize_observation(_float32(obs), float(max_distance))


def normalize_action(raw) -> np.ndarray:
    """Raw (dash, turn, kick power, kick direction) (..., 4) to [-1, 1] each, clamped
    (inverse of SPEC 3). Returns a new float32 array."""
    return _core.normalize_action(_float32(raw))


def denormalize_action(action) -> np.ndarray:
    """Normalized actions (..., 4), clamped to [-1, 1], to raw units (SPEC 3): dash*100,
    turn*180, kick power (a+1)*50, kick direction*180. Returns a new float32 array."""
    return _core.denormalize_action(_float32(action))


def _float32(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float32)
