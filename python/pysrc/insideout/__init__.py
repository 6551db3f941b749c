"""insideout: a rapier3d UR10 with rings of time-of-flight sensors and a walking person, as
Gymnasium environments.

- :class:`InsideoutEnv` — a :class:`gymnasium.Env`, registered as ``"insideout/UR10ToF-v0"``
  (``gymnasium.make("insideout/UR10ToF-v0")`` after ``import insideout``).
- :class:`InsideoutVectorEnv` — a :class:`gymnasium.vector.VectorEnv` over the Rust ``VecEnv``
  (``gymnasium.make_vec("insideout/UR10ToF-v0", num_envs=n)``).
- :func:`generate` — a dataset as numpy arrays, the columns ``insideout generate`` writes.
- :func:`read_recording` — an MCAP log (``insideout record``'s, or a ROS 2 bag) as the
  dataset's columns.
- :class:`Twin` — the robot's own association of every reading (the background twin), on a
  live or a recorded observation; ``env.associate(obs)`` is the env's default twin.
- :mod:`insideout.errors` — the exceptions, each carrying the Rust message.

Spaces, dtypes and bounds: :mod:`insideout.spaces`; the env's contract: :mod:`insideout.env`.
"""

from __future__ import annotations

import gymnasium as gym

from . import _core
from .dataset import COLUMNS, Dataset, generate
from .env import InsideoutEnv
from .errors import (
    ActionError,
    ConfigError,
    InsideoutError,
    ObservationError,
    ResetNeeded,
    SimulationError,
)
from .recording import read_recording
from .spaces import LABELS, STATUSES
from .twin import Twin
from .vector import InsideoutVectorEnv

__version__ = _core.__version__

#: The registered id.
ENV_ID = "insideout/UR10ToF-v0"

__all__ = [
    "ENV_ID",
    "COLUMNS",
    "LABELS",
    "STATUSES",
    "Dataset",
    "InsideoutEnv",
    "InsideoutVectorEnv",
    "Twin",
    "generate",
    "read_recording",
    "InsideoutError",
    "ConfigError",
    "ActionError",
    "ObservationError",
    "ResetNeeded",
    "SimulationError",
]

if ENV_ID not in gym.registry:  # re-registering would warn "Overriding environment ..."
    # No max_episode_steps: the env truncates itself (episode.max_steps), so no TimeLimit.
    gym.register(
        id=ENV_ID,
        entry_point="insideout.env:InsideoutEnv",
        vector_entry_point="insideout.vector:InsideoutVectorEnv",
    )
