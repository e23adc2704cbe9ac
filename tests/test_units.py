"""The unit conversions of SPEC 2 and 3, through the binding (one copy: rust/core/src/units.rs).

Expected values are worked by hand from the SPEC: dash*100, turn*180, kick power
(a+1)*50, kick direction*180; distances /D_MAX, angles /180, borders /2.
"""

from __future__ import annotations

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env import _core
from sos_soccer_env.envs.spaces import (
    OBS_NAMES,
    denormalize_action,
    denormalize_observation,
    normalize_action,
    normalize_observation,
)

# One player's raw row: ball at 70 m, 90 deg to the right; sectors empty (D_MAX);
# inside the field (1 border); border 35 m away; goals 14 m and 105 m; goal 45 deg left.
RAW_ROW = [70.0, -90.0, 140, 140, 140, 140, 140, 140, 1.0, 35.0, 14.0, 105.0, 45.0]
NORMALIZED_ROW = [0.5, -0.5, 1, 1, 1, 1, 1, 1, 0.5, 0.25, 0.1, 0.75, 0.25]


def test_actions_denormalize_as_spec_3_says():
    normalized = np.array(
        [[0.5, -0.25, 0.0, 1.0], [-1.0, 1.0, -1.0, -0.5], [3.0, -7.0, 2.0, -1.5]], np.float32
    )
    want = [[50, -45, 50, 180], [-100, 180, 0, -90], [100, -180, 100, -180]]  # last: clamped
    np.testing.assert_array_equal(denormalize_action(normalized), want)


def test_actions_normalize_to_the_inverse_clamped():
    raw = np.array([[50, -45, 50, 180], [-100, 90, 0, -36], [250, -400, 150, 200]], np.float32)
    want = np.array([[0.5, -0.25, 0, 1], [-1, 0.5, -1, -0.2], [1, -1, 1, 1]], np.float32)
    np.testing.assert_array_equal(normalize_action(raw), want)


def test_observations_normalize_as_spec_2_says():
    assert OBS_NAMES[1] == "ball_direction" and OBS_NAMES[12] == "opponent_goal_direction"
    assert OBS_NAMES[8] == "borders_seen"
    got = normalize_observation(np.array([RAW_ROW], np.float32))
    np.testing.assert_allclose(got, [NORMALIZED_ROW], rtol=1e-6)
    back = denormalize_observation(got, 140.0)
    np.testing.assert_allclose(back, [RAW_ROW], rtol=1e-6)
    # Another D_MAX scales the distances, not the angles or the border count.
    half = normalize_observation(np.array(RAW_ROW, np.float32), max_distance=70.0)
    assert half[0] == 1.0 and half[1] == -0.5 and half[8] == 0.5 and half[10] == 0.2


def test_any_leading_shape_any_layout_and_the_input_is_left_alone():
    rows = np.tile(np.array(RAW_ROW, np.float32), (2, 3, 1))  # (2, 3, 13): matches x players
    before = rows.copy()
    got = normalize_observation(rows)
    assert got.shape == (2, 3, 13) and got.dtype == np.float32
    np.testing.assert_allclose(got, np.broadcast_to(NORMALIZED_ROW, (2, 3, 13)), rtol=1e-6)
    np.testing.assert_array_equal(rows, before)
    # A strided view and float64 or list input convert the same.
    wide = np.zeros((3, 8), np.float32)
    wide[:, ::2] = [0.5, -0.25, 0.0, 1.0]
    np.testing.assert_array_equal(denormalize_action(wide[:, ::2]), [[50, -45, 50, 180]] * 3)
    np.testing.assert_array_equal(denormalize_action([0.5, -0.25, 0.0, 1.0]), [50, -45, 50, 180])
    assert denormalize_action(np.zeros((0, 4))).shape == (0, 4)


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match=r"shape \(3, 5\), expected \(\.\.\., 4\)"):
        normalize_action(np.zeros((3, 5)))
    with pytest.raises(ValueError, match=r"shape \(12,\), expected \(\.\.\., 13\)"):
        normalize_observation(np.zeros(12))
    for bad in (0.0, -140.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="max_distance"):
            denormalize_observation(np.zeros((1, 13)), bad)


def test_the_normalized_env_observes_the_raw_env_normalized():
    """The sensors normalize with the same function the binding exposes: the same game
    seen raw and normalized differs by exactly normalize_observation."""
    raw_env = sos_soccer_env.parallel_env(max_cycles=20)
    norm_env = sos_soccer_env.parallel_env(max_cycles=20, normalize=True)
    raw, _ = raw_env.reset(seed=3)
    norm, _ = norm_env.reset(seed=3)
    chase = sos_soccer_env.make_bot("chase")
    chase_n = sos_soccer_env.make_bot("chase", normalize=True)
    rng = np.random.default_rng(0)
    for _ in range(20):
        agents = raw_env.agents
        raw_obs = np.stack([raw[a] for a in agents])
        norm_obs = np.stack([norm[a] for a in agents])
        np.testing.assert_array_equal(normalize_observation(raw_obs), norm_obs)
        # The bot in normalized units plays the same raw actions, up to float rounding.
        np.testing.assert_allclose(
            denormalize_action(chase_n.act(norm_obs)), chase.act(raw_obs), atol=1e-3
        )
        # Eighths convert exactly both ways, so both games get the very same raw actions.
        eighths = rng.integers(-8, 9, (len(agents), 4)).astype(np.float32) / 8
        raw, *_ = raw_env.step(dict(zip(agents, denormalize_action(eighths))))
        norm, *_ = norm_env.step(dict(zip(agents, eighths)))


def test_the_binding_names_the_sizes():
    assert (_core.OBS_SIZE, _core.ACTION_SIZE) == (13, 4)
