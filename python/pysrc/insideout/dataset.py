"""``insideout.generate``: a dataset in memory, the same columns ``insideout generate`` writes.

=======================  =======  ==========  ================================================
column                   dtype    shape       meaning
=======================  =======  ==========  ================================================
``distances``            float32  (N, S)      measured range (m), ``max_range`` when no return
``labels``               uint8    (N, S)      truth: what each return really hit, label
                                              codes (0 no return, 1 human, 2 robot, 3 static,
                                              4 dropout; ``info["labels"]`` of each frame)
``points``               float32  (N, S, 3)   ``origin + distance · direction``, world (m)
``origins``              float32  (N, S, 3)   sensor origin, world (m)
``directions``           float32  (N, S, 3)   unit centre-ray direction, world
``ups``                  float32  (N, S, 3)   unit sensor +x, world
``statuses``             uint8    (N, S)      the sensor's status: 0 valid, 1 no target, 2 invalid,
                                              3 dropout
``sigmas``               float32  (N, S)      the range sigma the sensor reported (m)
``joint_angles``         float32  (N, 6)      rad
``joint_velocities``     float32  (N, 6)      rad/s
``human_returns``        uint8    (N,)        truth: readings whose return hit the person
``episodes``             uint32   (N,)        episode index from 0
``times``                float32  (N,)        episode time (s)
``poses``                float32  (N, 5)      truth: person x, y, heading, vx, vy
``true_hits``            float32  (N, S, 3)   truth: where each return really came from (m)
=======================  =======  ==========  ================================================

Every column but the truth ones (``labels``, ``human_returns``, ``poses``, ``true_hits``) is an
observation key, so :meth:`insideout.Twin.associate` takes a dataset whole: ``Twin().associate(ds)``
gives the twin's classes of every frame, (N, S), to compare with ``ds["labels"]``.

Episode ``e`` is the episode a fresh env gives for ``reset(seed=seed + e)``: its first frame is
the reset observation, then one frame per step up to and including the one that ended it
(``episode.max_steps + 1`` frames per episode by default).
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from . import _config, _core
from .env import check_seed

__all__ = ["Dataset", "generate", "COLUMNS"]

#: The column names, as ``insideout generate`` names its ``.npy`` files.
COLUMNS: tuple[str, ...] = tuple(_core.DATASET_COLUMNS)


class Dataset(Mapping[str, np.ndarray]):
    """Columns by name (``ds["distances"]``) and ``meta``, the dict ``meta.json`` would hold
    (``env`` config, ``seed``, ``episodes``, ``frames``, ``sensors``, ``reset_seeds``,
    ``episode_seeds``, ...). ``dict(ds)`` or ``np.savez(path, **ds)`` take the arrays."""

    def __init__(self, columns: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        self._columns = columns
        self.meta = meta

    def __getitem__(self, key: str) -> np.ndarray:
        return self._columns[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def frames(self) -> int:
        """Number of frames N."""
        return int(self._columns["episodes"].shape[0])

    def __repr__(self) -> str:
        return (
            f"Dataset({self.meta.get('episodes')} episodes, {self.frames} frames, "
            f"{self.meta.get('sensors')} sensors, seed {self.meta.get('seed')})"
        )


def generate(
    episodes: int, seed: int = 0, *, threads: int = 0, config: Any = None, **overrides: Any
) -> Dataset:
    """Simulates ``episodes`` episodes with the automatic motion (episode ``e`` reset with
    ``seed + e``) on ``threads`` Rust threads (0 = one per core; the result does not depend on
    it), with the GIL released. ``config`` and ``**overrides`` as for
    :class:`insideout.InsideoutEnv`. Runs the Rust ``Dataset::generate``, the code behind
    ``insideout generate``."""
    path, nested = _config.resolve(config, overrides)
    episodes = _config.count("episodes", episodes, 0)  # 0 is rejected by Rust, with the limit
    threads = _config.count("threads", threads, 0)
    columns, meta = _core.generate(episodes, check_seed(seed), threads, path, nested)
    return Dataset(columns, json.loads(meta))
