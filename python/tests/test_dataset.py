"""insideout.generate: the CLI's columns, in memory, equal to a rollout of the Python env."""

from __future__ import annotations

import numpy as np
import pytest

import insideout


def rollout(episodes: int, seed: int, **cfg) -> dict[str, np.ndarray]:
    """What `generate` should hold, from InsideoutEnv steps (episode e reset with seed + e)."""
    env = insideout.InsideoutEnv(action_mode="auto", **cfg)
    rows = {c: [] for c in insideout.COLUMNS}

    def record(obs, info, e):
        for k in ("distances", "points", "origins", "directions", "ups",
                  "statuses", "sigmas", "joint_angles", "joint_velocities"):
            rows[k].append(obs[k])
        rows["labels"].append(info["labels"])  # truth: from info, never from the observation
        rows["human_returns"].append(np.uint8((info["labels"] == insideout.LABELS["Human"]).sum()))
        rows["episodes"].append(np.uint32(e))
        rows["times"].append(np.float32(info["time"]))
        rows["poses"].append(info["human_pose"])
        rows["true_hits"].append(info["true_hits"])
        # int16 with -1 for none in the env's info; the dataset's u8 codes none as 255.
        rows["hit_person"].append(info["hit_person"].astype(np.uint8))

    for e in range(episodes):
        record(*env.reset(seed=seed + e), e)
        while True:
            obs, _, term, trunc, info = env.step(0)
            record(obs, info, e)
            if term or trunc:
                break
    return {k: np.stack(v) for k, v in rows.items()}


def test_generate_has_the_cli_columns_and_equals_a_python_rollout():
    cfg = {"episode": {"max_steps": 12}}
    ds = insideout.generate(3, seed=100, threads=2, **cfg)
    assert tuple(ds) == insideout.COLUMNS
    n = 3 * 13
    assert ds.frames == n and ds.meta["episodes"] == 3 and ds.meta["reset_seeds"] == [100, 101, 102]
    assert ds.meta["env"]["episode"]["max_steps"] == 12
    shapes = {"distances": (n, 48), "labels": (n, 48), "points": (n, 48, 3), "poses": (n, 5),
              "joint_angles": (n, 6), "episodes": (n,), "true_hits": (n, 48, 3)}
    for k, shape in shapes.items():
        assert ds[k].shape == shape, k
    assert ds["labels"].dtype == np.uint8 and ds["episodes"].dtype == np.uint32
    assert ds["distances"].dtype == np.float32
    want = rollout(3, 100, **cfg)
    for k in insideout.COLUMNS:
        assert ds[k].dtype == want[k].dtype, k
        np.testing.assert_array_equal(ds[k], want[k], err_msg=k)


def test_generate_does_not_depend_on_threads_and_rejects_bad_requests():
    a = insideout.generate(2, seed=5, threads=1, episode={"max_steps": 5})
    b = insideout.generate(2, seed=5, threads=2, **{"episode.max_steps": 5})
    for k in insideout.COLUMNS:
        np.testing.assert_array_equal(a[k], b[k])
    for bad in (0, -3):
        with pytest.raises(ValueError, match="`episodes`"):
            insideout.generate(bad)
    with pytest.raises(ValueError, match="seed"):
        insideout.generate(1, seed=-1)
    with pytest.raises(ValueError, match="sensors.fov"):
        insideout.generate(1, sensors={"fov": 4.0})
