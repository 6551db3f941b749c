"""The Gymnasium spaces of insideout's observations and actions.

Observation: a :class:`gymnasium.spaces.Dict` (``S`` sensors, ring-major; 48 by default):

=====================  =======  =======  ====================================================
key                    dtype    shape    bounds
=====================  =======  =======  ====================================================
``distances``          float32  (S,)     [0, ``sensors.max_range``] m (``max_range``: no return)
``joint_angles``       float32  (6,)     [-2π, 2π] rad
``joint_velocities``   float32  (6,)     ±1.5 × ``robot.max_speed`` rad/s
``origins``            float32  (S, 3)   ±R m per coordinate (R: a sphere holding every sensor
                                         origin, ≈ 1.86 m by default; see ``python/src/spaces.rs``)
``directions``         float32  (S, 3)   [-1, 1] (unit)
``ups``                float32  (S, 3)   [-1, 1] (unit)
``points``             float32  (S, 3)   ±(R + ``max_range``) m
``statuses``           uint8    (S,)     ``MultiDiscrete([4] * S)``: the sensor's own status, 0 valid,
                                         1 no target, 2 invalid, 3 dropout (``Status::code``)
``sigmas``             float32  (S,)     [0, largest sigma the layout reports] m: the range sigma
                                         the sensor reported
=====================  =======  =======  ====================================================

Everything in the observation is the robot's own: readings and its joint state. The ground
truth is in ``info`` — among it ``labels`` (uint8 (S,), the label codes :data:`LABELS` of what
each return really hit); the robot's own estimate of those is :class:`insideout.Twin`.
``gymnasium.wrappers.FlattenObservation`` turns the observation into one float Box (statuses
one-hot).

Action, by ``action_mode``:

- ``"joint_targets"`` (default): ``Box(-1, 1, (6,), float32)``, joint targets normalised onto
  ``[robot.joint_low, robot.joint_high]`` (``-1`` → low, ``1`` → high, linear); the arm moves
  toward them no faster than the UR10's joint speed limits.
- ``"auto"``: ``Discrete(1)``: the one action ``0`` keeps the paper's random joint targets.

Every mode also takes ``None`` for "automatic motion this step".
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from . import _core

#: Number of label codes (``info["labels"]`` and the twin's ``labels`` take 0 .. NUM_LABELS - 1).
NUM_LABELS = len(_core.LABELS)
#: Label name → code, e.g. ``LABELS["Human"] == 1``.
LABELS = dict(_core.LABELS)
#: Number of status codes (``statuses`` takes 0 .. NUM_STATUSES - 1).
NUM_STATUSES = len(_core.STATUSES)
#: Status name → code, e.g. ``STATUSES["Valid"] == 0``.
STATUSES = dict(_core.STATUSES)


def observation_space(core) -> spaces.Dict:
    """The Dict observation space of a ``_core.CoreEnv`` / ``CoreVecEnv``'s single env."""
    bounds = core.observation_bounds()
    s = core.num_sensors
    parts = {k: spaces.Box(lo, hi, dtype=np.float32) for k, (lo, hi) in bounds.items()}
    parts["statuses"] = spaces.MultiDiscrete(np.full(s, NUM_STATUSES), dtype=np.uint8)
    return spaces.Dict({k: parts[k] for k in _core.OBS_KEYS})


def action_space(mode: str) -> spaces.Space:
    """The action space of ``action_mode`` ``mode``."""
    if mode == "joint_targets":
        return spaces.Box(-1.0, 1.0, shape=(6,), dtype=np.float32)
    if mode == "auto":
        return spaces.Discrete(1)
    raise ValueError(f"no space for action_mode {mode!r}")  # _core rejects unknown modes first
