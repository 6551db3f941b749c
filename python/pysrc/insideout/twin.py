"""``insideout.Twin``: the robot's own association of every reading — the estimate of what
``info["labels"]`` holds as truth, made from the observation alone.

A real ranger reports a distance, a status and a sigma, never what it hit. The twin (the Rust
``insideout_env::Twin``) predicts, for every reading, the range of the nearest background
surface inside the sensor's field of view — the robot's own links, posed by forward kinematics
from ``joint_angles`` with the arm's published dimensions, and the cell's static surfaces (by
default the floor) — and classes a return clearly shorter than all of it as foreground (with
one person in the cell: the person). It reads only the observation's arrays, so it runs as
well on a recorded observation, a vector env's batch or a dataset's columns.

``associate(obs)`` takes a mapping with the observation's keys ``distances``, ``sigmas``
(float32 (S,)), ``statuses`` (uint8 (S,)), ``origins``, ``directions``, ``ups``, ``points``
(float32 (S, 3)), ``joint_angles``, ``joint_velocities`` (float32 (6,)) — or all with one
leading batch axis N — and ignores any other key. It returns

==============  =======  =============  ================================================
key             dtype    shape          meaning
==============  =======  =============  ================================================
``labels``      uint8    (S,) / (N, S)  the twin's class as a label code
                                        (:data:`insideout.LABELS`): 0 no return, 1 human
                                        (foreground), 2 robot (its own arm), 3 static
                                        (the cell), 4 dropout
``background``  float32  (S,) / (N, S)  the predicted nearest background range (m) along
                                        the sensor's cone; ``inf`` where none is in view
==============  =======  =============  ================================================

A missing key, another dtype or shape, or an unknown status code raises
:class:`insideout.ObservationError` (a ``ValueError``) naming the key; nothing is converted.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import _config, _core
from .errors import ConfigError

__all__ = ["Twin"]


def _twin_config(twin_config: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """The twin settings as the nested dict ``_core`` takes (dotted keys allowed)."""
    if twin_config is None:
        return None
    if not isinstance(twin_config, Mapping):
        raise ConfigError(
            f"invalid config: `twin_config` must be a dict, got {type(twin_config).__name__}"
        )
    return _config.resolve(twin_config, {})[1]


class Twin:
    """The background twin of an env config; see the module docs.

    ``Twin(config=None, *, twin_config=None, **overrides)``: ``config`` and ``**overrides`` as
    for :class:`insideout.InsideoutEnv` (the twin uses the sensor layout and arm geometry
    of that config); ``twin_config`` a dict of the twin's settings, each optional:
    ``k_sigma`` (foreground margin in reported range sigmas, default 4.5), ``margin`` (m added
    to it, default 0), ``support_sigma`` (the smaller margin of a return beside a person the
    frame's clear returns imply, default 2.5) and ``person`` (``{"radius": r, "height": h}``,
    the body that rule assumes). The cell map is the env config's ``cell`` (``cell={"shapes":
    [...]}`` among the overrides, each ``{"shape": "plane", "normal": [x, y, z], "offset": d}``
    or ``{"shape": "capsule", "a": [...], "b": [...], "radius": r}``; default the floor). Bad
    values raise :class:`insideout.ConfigError` naming the field.
    """

    def __init__(
        self, config: Any = None, *, twin_config: Mapping[str, Any] | None = None, **overrides: Any
    ) -> None:
        path, nested = _config.resolve(config, overrides)
        self._core = _core.CoreTwin(path, nested, _twin_config(twin_config))

    @classmethod
    def of(cls, env: Any, *, twin_config: Mapping[str, Any] | None = None) -> Twin:
        """The twin of a live :class:`insideout.InsideoutEnv` or
        :class:`insideout.InsideoutVectorEnv` (``gymnasium`` wrappers are unwrapped)."""
        core = getattr(getattr(env, "unwrapped", env), "_core", env)
        twin = cls.__new__(cls)
        twin._core = _core.CoreTwin.of_env(core, _twin_config(twin_config))
        return twin

    def associate(self, obs: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """``{"labels", "background"}`` of one observation or a batch (see the module docs)."""
        return self._core.associate(obs)

    @property
    def num_sensors(self) -> int:
        """Readings per frame S."""
        return self._core.num_sensors

    @property
    def config(self) -> dict[str, Any]:
        """The twin settings (``k_sigma``, ``margin``, ``support_sigma``, ``person``) as a
        nested dict."""
        return json.loads(self._core.config_json())

    @property
    def cell(self) -> dict[str, Any]:
        """The cell map it ranges the background from (its env config's ``cell``):
        ``{"shapes": [...]}``."""
        return json.loads(self._core.cell_json())

    def __repr__(self) -> str:
        c = self.config
        return (
            f"Twin({self.num_sensors} sensors, k_sigma={c['k_sigma']}, margin={c['margin']}, "
            f"{len(self.cell['shapes'])} cell shapes)"
        )
