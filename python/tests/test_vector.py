"""InsideoutVectorEnv: batched spaces, NEXT_STEP auto-reset, seeding of every sub-env on reset
and on auto-reset, thread-count independence."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from conftest import SHORT, assert_same

import insideout


def _row(batch: dict, i: int) -> dict:
    """Sub-env i's entries of a batched obs or info dict (without the `_key` masks)."""
    return {k: v[i] for k, v in batch.items() if not k.startswith("_")}


def _close(a: dict, b: dict, where: str) -> None:
    """One env's dict equals a batch's row: same keys, values and dtypes (scalars included)."""
    assert a.keys() == b.keys(), where
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.dtype == y.dtype and x.shape == y.shape, f"{where}.{k}: {x.dtype} vs {y.dtype}"
        assert np.array_equal(x, y), f"{where}.{k}"


#: Episodes that end by contact at different steps in different sub-envs.
CONTACT = {"episode": {"terminate_on_contact": True, "max_steps": 300}, "room": {"keep_out": 0.25}}


@pytest.mark.parametrize(
    "mode, cfg, steps, min_resets",
    [
        ("auto", SHORT, 25, 9),  # 7-step episodes: three auto-resets per sub-env, all at once
        ("joint_targets", SHORT, 25, 9),
        ("auto", CONTACT, 700, 6),  # contacts and time limits: auto-resets at different steps
    ],
)
def test_sub_env_k_equals_a_single_env_reset_with_seed_plus_k_across_auto_resets(
    mode, cfg, steps, min_resets
):
    n, seed = 3, 40
    venv = insideout.InsideoutVectorEnv(n, threads=2, action_mode=mode, **cfg)
    singles = [insideout.InsideoutEnv(action_mode=mode, **cfg) for _ in range(n)]
    venv.action_space.seed(1)
    vobs, vinfo = venv.reset(seed=seed)
    done = [False] * n
    for k, env in enumerate(singles):
        obs, info = env.reset(seed=seed + k)
        _close(obs, _row(vobs, k), f"reset obs {k}")
        _close(info, _row(vinfo, k), f"reset info {k}")
    auto_resets, reset_steps = 0, [[] for _ in range(n)]
    for t in range(steps):
        actions = venv.action_space.sample()
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions)
        for k, env in enumerate(singles):
            if done[k]:  # NEXT_STEP: this step resets sub-env k, with its own next seed
                obs, info = env.reset()
                rew, term, trunc = 0.0, False, False
                auto_resets += 1
                reset_steps[k].append(t)
            else:
                obs, rew, term, trunc, info = env.step(actions[k])
            _close(obs, _row(vobs, k), f"step {t} obs {k}")
            _close(info, _row(vinfo, k), f"step {t} info {k}")
            assert (vrew[k], vterm[k], vtrunc[k]) == (rew, term, trunc), (t, k)
            done[k] = term or trunc
    assert auto_resets >= min_resets
    if cfg is CONTACT:  # the sub-envs really did reset at different steps
        assert len({tuple(r) for r in reset_steps}) == n, reset_steps


def test_batched_spaces_dtypes_and_masks():
    venv = insideout.InsideoutVectorEnv(2, threads=1, action_mode="auto")
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert isinstance(venv.single_action_space, gym.spaces.Discrete)
    obs, info = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    assert obs["distances"].shape == (2, 48) and "labels" not in obs
    assert info["labels"].shape == (2, 48) and info["labels"].dtype == np.uint8
    obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
    assert venv.observation_space.contains(obs)
    for k, sub in venv.single_observation_space.spaces.items():
        assert obs[k].dtype == sub.dtype and obs[k].shape == (2, *sub.shape), k
    assert rew.dtype == np.float64 and term.dtype == np.bool_ and trunc.dtype == np.bool_
    assert info["human_pose"].shape == (2, 5) and info["true_hits"].shape == (2, 48, 3)
    assert info["labels"].shape == (2, 48) and info["_labels"].all()
    assert info["episode_seed"].dtype == np.uint64 and info["step"].dtype == np.uint32
    assert all(info["_" + k].all() for k in insideout._core.INFO_KEYS)
    np.testing.assert_array_equal(rew, info["min_separation"].astype(np.float64))


def test_results_do_not_depend_on_the_thread_count():
    def run(threads):
        venv = insideout.InsideoutVectorEnv(4, threads=threads, action_mode="auto", **SHORT)
        out = [venv.reset(seed=11)]
        for _ in range(10):
            out.append(venv.step(None))
        return out

    for x, y in zip(run(1), run(2)):
        for u, v in zip(x, y):
            if isinstance(u, dict):
                assert_same(u, v)
            else:
                np.testing.assert_array_equal(u, v)


def test_reset_seed_rules_and_step_before_reset():
    venv = insideout.InsideoutVectorEnv(2, threads=1, action_mode="auto")
    with pytest.raises(insideout.ResetNeeded):
        venv.step(None)
    with pytest.raises(TypeError, match="seed"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=-1)
    a = venv.reset(seed=2**64 - 1)[1]["episode_seed"]  # sub-env 1 wraps to seed 0
    b = insideout.InsideoutEnv().reset(seed=0)[1]["episode_seed"]
    assert int(a[1]) == b


@pytest.mark.parametrize("kwargs, field", [({"num_envs": 0}, "num_envs"), ({"threads": -1}, "threads"),
                                           ({"num_envs": 2.5}, "num_envs")])
def test_bad_sizes_are_config_errors(kwargs, field):
    with pytest.raises(insideout.ConfigError, match=f"`{field}`"):
        insideout.InsideoutVectorEnv(**kwargs)


def test_bad_actions_are_value_errors():
    venv = insideout.InsideoutVectorEnv(2, threads=1)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 6)))
    venv.step(None)
    for bad in (np.zeros((3, 6)), np.full((2, 6), 2.0), [[0.0] * 6]):
        with pytest.raises(ValueError, match="invalid action"):
            venv.step(bad)
    auto = insideout.InsideoutVectorEnv(2, threads=1, action_mode="auto")
    auto.reset(seed=0)
    with pytest.raises(ValueError, match="zeros"):
        auto.step(np.array([0, 1]))


def test_make_vec_passes_config_and_max_episode_steps():
    venv = gym.make_vec(insideout.ENV_ID, num_envs=2, action_mode="auto", max_episode_steps=3,
                        sensors={"rays_per_sensor": 1})
    assert venv.config["episode"]["max_steps"] == 3
    assert venv.config["sensors"]["rays_per_sensor"] == 1
    venv.reset(seed=0)
    truncs = [venv.step(None)[3].copy() for _ in range(4)]
    assert truncs[2].all() and not truncs[3].any()  # truncated at step 3, auto-reset at 4
    venv.close()


def test_vector_render_gives_one_frame_per_sub_env():
    venv = insideout.InsideoutVectorEnv(2, threads=1, render_mode="rgb_array", render_size=64)
    venv.reset(seed=0)
    frames = venv.render()
    assert len(frames) == 2 and frames[0].shape == frames[1].shape
    assert frames[0].shape[2] == 3 and frames[0].shape[0] >= 64 and frames[0].dtype == np.uint8


def test_record_episode_statistics_wrapper_works():
    venv = gym.wrappers.vector.RecordEpisodeStatistics(
        insideout.InsideoutVectorEnv(2, threads=1, action_mode="auto", **SHORT)
    )
    venv.reset(seed=0)
    for _ in range(8):
        *_, info = venv.step(None)
        if "episode" in info:
            break
    assert "episode" in info and np.all(info["episode"]["l"][info["_episode"]] == 7)


def test_equals_gymnasiums_own_sync_vector_env_of_single_envs():
    """Same seeds, same auto-reset, same arrays and dtypes as SyncVectorEnv([InsideoutEnv] * n)."""
    n = 3
    ours = insideout.InsideoutVectorEnv(n, threads=2, action_mode="auto", **SHORT)
    sync = gym.make_vec(insideout.ENV_ID, num_envs=n, vectorization_mode="sync",
                        action_mode="auto", **SHORT)
    a, b = ours.reset(seed=8), sync.reset(seed=8)
    for t in range(20):
        for x, y in zip(a, b):
            if isinstance(x, dict):
                assert x.keys() == y.keys(), t
                for k in x:
                    assert x[k].dtype == y[k].dtype, (t, k)
                    np.testing.assert_array_equal(x[k], y[k], err_msg=f"step {t} {k}")
            else:
                np.testing.assert_array_equal(x, y, err_msg=f"step {t}")
        actions = np.zeros(n, np.int64)
        a, b = ours.step(actions), sync.step(actions)
    sync.close()
