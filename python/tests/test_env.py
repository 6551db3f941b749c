"""InsideoutEnv: Gymnasium's checker, spaces and dtypes, determinism, config errors, episode
ends, rendering, actions, errors and the GIL."""

from __future__ import annotations

import re
import threading
import time
import warnings

import gymnasium as gym
import numpy as np
import pytest
from conftest import SHORT, assert_same
from gymnasium.utils.env_checker import check_env

import insideout
from insideout import _core

ID = insideout.ENV_ID


@pytest.mark.parametrize("mode", ["joint_targets", "auto"])
def test_check_env_passes_with_warnings_as_errors(mode):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(ID, action_mode=mode)
        check_env(env.unwrapped)  # also makes and renders every declared render mode
        env.close()


def test_make_wraps_our_env_and_make_vec_gives_the_rust_vector_env():
    env = gym.make(ID)
    assert isinstance(env.unwrapped, insideout.InsideoutEnv)
    assert env.spec.id == ID and env.spec.max_episode_steps is None
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    env.close()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        venv = gym.make_vec(ID, num_envs=2)
    assert isinstance(venv, insideout.InsideoutVectorEnv) and venv.num_envs == 2
    venv.close()


def _check_obs(space, obs):
    assert space.contains(obs), {k: (v.dtype, v.shape) for k, v in obs.items()}
    for k, sub in space.spaces.items():
        assert obs[k].dtype == sub.dtype, k
        assert obs[k].shape == sub.shape, k


def test_observations_lie_in_the_space_with_the_documented_dtypes():
    env = insideout.InsideoutEnv()
    s = env.observation_space
    assert list(s.spaces) == sorted(_core.OBS_KEYS)
    assert s["distances"].dtype == np.float32 and s["distances"].shape == (48,)
    assert "labels" not in s.spaces  # ground truth: in info, never in the observation
    assert s["origins"].shape == (48, 3) and np.all(np.isfinite(s["points"].high))
    assert np.all(s["distances"].high == 2.0)
    assert s["statuses"].dtype == np.uint8 and list(s["statuses"].nvec) == [4] * 48
    assert s["sigmas"].dtype == np.float32 and np.all(s["sigmas"].high > 0)
    obs, info = env.reset(seed=3)
    _check_obs(s, obs)
    env.action_space.seed(3)
    labels = set()
    for _ in range(300):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        _check_obs(s, obs)
        labels |= set(np.unique(info["labels"]).tolist())
        assert type(r) is float and type(term) is bool and type(trunc) is bool
        assert r == info["min_separation"]
    assert {0, 2, 3} <= labels  # no return, the arm itself, the floor
    # a valid status exactly where something was ranged
    returned = np.isin(info["labels"], [insideout.LABELS[k] for k in ("Human", "Robot", "Static")])
    assert np.array_equal(obs["statuses"] == insideout.STATUSES["Valid"], returned)
    assert info["human_pose"].dtype == np.float32 and info["human_pose"].shape == (5,)
    assert info["true_hits"].dtype == np.float32 and info["true_hits"].shape == (48, 3)
    assert info["labels"].dtype == np.uint8 and info["labels"].shape == (48,)
    assert info["joint_goal"].shape == (6,) and info["joint_commanded"].dtype == np.float32
    assert info["step"] == 300 and info["time"] == pytest.approx(9.0)
    assert info["episode_seed"].dtype == np.uint64 and info["step"].dtype == np.uint32
    assert info["min_separation"].dtype == np.float32 and np.ndim(info["time"]) == 0
    # nothing of the truth is in the observation: no pose, no true hits, no labels
    assert "human_pose" not in obs and "true_hits" not in obs and "labels" not in obs
    assert list(obs) == list(_core.OBS_KEYS) and list(info) == list(_core.INFO_KEYS)


def test_same_seed_gives_identical_trajectories_and_another_seed_does_not():
    def run(seed):
        env = insideout.InsideoutEnv(**SHORT)
        env.action_space.seed(seed)
        out = [env.reset(seed=seed)]
        for _ in range(20):  # three episodes of 7 steps, the later ones reset without a seed
            step = env.step(env.action_space.sample())
            out.append(step)
            if step[2] or step[3]:
                out.append(env.reset())
        return out

    a, b = run(5), run(5)
    assert len(a) == len(b)
    for k, (x, y) in enumerate(zip(a, b)):
        for i, (u, v) in enumerate(zip(x, y)):
            assert_same(u, v, f"item {k}[{i}]")
    c = run(6)
    assert not np.array_equal(a[0][0]["distances"], c[0][0]["distances"])


def test_np_random_is_seeded_as_gymnasium_requires():
    env = insideout.InsideoutEnv()
    env.reset(seed=9)
    x = env.np_random.random()
    env.reset(seed=9)
    assert env.np_random.random() == x


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"sensors": {"fov": 3.2}}, "sensors.fov"),
        ({"sensors.fov": 3.2}, "sensors.fov"),
        ({"sensors": {"fov": float("nan")}}, "sensors.fov"),
        ({"sensors": {"max_range": -1.0}}, "sensors.max_range"),
        ({"episode": {"max_steps": 0}}, "episode.max_steps"),
        ({"sensors": {"fvo": 0.4}}, "fvo"),
        ({"sensors": {"rays_per_sensor": "nine"}}, "sensors.rays_per_sensor"),
        ({"robot": {"joint_low": [0.0, 1.0]}}, "robot.joint_low"),
        ({"sensor": {"fov": 0.4}}, "sensor"),
        ({"sensors": {"rings": [{"link": 9, "position": 0.5}]}}, "sensors.rings[0].link"),
        ({"action_mode": "fly"}, "action_mode"),
        ({"render_size": 3}, "render_size"),
    ],
)
def test_bad_config_raises_value_error_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=re.escape(f"`{field}")) as e:
        insideout.InsideoutEnv(**kwargs)
    assert isinstance(e.value, insideout.ConfigError)
    with pytest.raises(ValueError, match=field.split("[")[0].split(".")[-1]):
        gym.make(ID, **kwargs)


def test_config_file_and_overrides(tmp_path):
    good = tmp_path / "env.toml"
    good.write_text("[sensors]\nrays_per_sensor = 1\nmax_range = 1.5\n")
    env = insideout.InsideoutEnv(config=good, sensors={"max_range": 1.2}, **{"episode.max_steps": 5})
    cfg = env.config
    assert cfg["sensors"]["rays_per_sensor"] == 1  # from the file
    assert cfg["sensors"]["max_range"] == pytest.approx(1.2)  # override on top
    assert cfg["episode"]["max_steps"] == 5
    assert np.all(env.observation_space["distances"].high == np.float32(1.2))
    assert insideout.InsideoutEnv(config={"sensors": {"fov": 0.3}}).config["sensors"]["fov"] == pytest.approx(0.3)
    bad = tmp_path / "bad.toml"
    bad.write_text("[sensors]\nfov = 3.2\n")
    with pytest.raises(ValueError, match="sensors.fov"):
        insideout.InsideoutEnv(config=bad)
    with pytest.raises(ValueError, match="nope.toml"):
        insideout.InsideoutEnv(config=tmp_path / "nope.toml")
    with pytest.raises(ValueError, match="both to a value and to a table"):
        insideout.InsideoutEnv(**{"sensors": 1, "sensors.fov": 0.3})


def test_numpy_values_are_accepted_in_the_config():
    env = insideout.InsideoutEnv(sensors={"fov": np.float32(0.3), "rays_per_sensor": np.int64(1)},
                                 robot={"max_speed": np.full(6, 1.0)})
    assert env.config["sensors"]["rays_per_sensor"] == 1
    assert env.config["robot"]["max_speed"] == [1.0] * 6


def test_stepping_after_the_episode_ended_raises_reset_needed_until_reset():
    env = insideout.InsideoutEnv(**SHORT, action_mode="auto")
    with pytest.raises(insideout.ResetNeeded):  # before the first reset
        env.step(0)
    env.reset(seed=0)
    for k in range(7):
        obs, r, term, trunc, info = env.step(0)
    assert trunc and not term and info["step"] == 7
    for _ in range(2):
        with pytest.raises(RuntimeError, match="call reset"):
            env.step(0)
    obs, info = env.reset()
    assert info["step"] == 0
    assert env.step(0)[4]["step"] == 1


def test_terminate_on_contact_ends_the_episode_with_terminated():
    # A small keep-out disc lets the person walk into the arm's reach; seed 0 touches at step 990.
    env = insideout.InsideoutEnv(episode={"terminate_on_contact": True}, room={"keep_out": 0.25},
                                 action_mode="auto")
    env.reset(seed=0)
    for _ in range(2000):
        _, r, term, trunc, info = env.step(0)
        if term or trunc:
            break
    assert term and not trunc and r <= 0.0 and info["step"] < 2000
    with pytest.raises(insideout.ResetNeeded):
        env.step(0)


def test_actions():
    env = insideout.InsideoutEnv()
    env.reset(seed=0)
    lo, hi = env.joint_target_range
    env.step([0.0] * 6)  # a list of Python floats
    env.step(np.zeros(6, np.float64))  # float64 is converted
    env.step(np.zeros(12, np.float32)[::2])  # a strided view
    obs, *_, info = env.step(None)  # None: automatic motion for this step
    obs, *_, info = env.step(np.ones(6, np.float32))
    assert np.allclose(info["joint_goal"], hi)
    obs, *_, info = env.step(-np.ones(6, np.float32))
    assert np.allclose(info["joint_goal"], lo)
    for bad in ([1.5, 0, 0, 0, 0, 0], [np.nan] * 6, [0.0] * 5, "left"):
        with pytest.raises(ValueError, match="invalid action"):
            env.step(bad)
    env.step(np.zeros(6, np.float32))  # the env goes on after a rejected action
    auto = insideout.InsideoutEnv(action_mode="auto")
    auto.reset(seed=0)
    auto.step(0)
    auto.step(np.int64(0))
    with pytest.raises(insideout.ActionError, match="Discrete"):
        auto.step(1)


def test_render_returns_the_documented_frame():
    env = gym.make(ID, render_mode="rgb_array", render_size=96)
    env.reset(seed=2)
    frame = env.render()
    h, w, c = frame.shape
    assert c == 3 and h >= 96 and w >= 96 and frame.dtype == np.uint8
    assert frame.min() < 128 < frame.max()  # not blank: lines on white
    reds = (frame[..., 0] > 150) & (frame[..., 1] < 90) & (frame[..., 2] < 90)
    assert reds.any()  # the person is drawn in red
    env.step(env.action_space.sample())
    assert env.render().shape == frame.shape  # the same size every frame
    assert env.unwrapped.metadata["render_fps"] == pytest.approx(1 / 0.030)
    env.close()
    plain = insideout.InsideoutEnv()
    with pytest.warns(UserWarning, match="render mode"):
        assert plain.render() is None


def test_flatten_observation_wrapper_works():
    env = gym.wrappers.FlattenObservation(insideout.InsideoutEnv())
    obs, _ = env.reset(seed=0)
    assert obs.ndim == 1 and env.observation_space.contains(obs)


def test_a_panic_in_rust_is_an_ordinary_exception():
    with pytest.raises(insideout.InsideoutError, match="internal error.*deliberate panic"):
        _core._panic_for_tests()


def test_the_gil_is_released_while_rust_works():
    """While Rust generates a dataset on another thread, this thread keeps running Python."""
    ticks = 0
    done = threading.Event()

    # Six short episodes, so that the work outlasts the 50 ms floor below with room to spare
    # (two took 50 ms on 2026-12-20, and the test failed on its own floor).
    def work():
        insideout.generate(6, seed=0, threads=1, episode={"max_steps": 300})
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    # With the GIL held this loop would run only when Python switches threads (every 5 ms at
    # best, not at all while Rust runs); released, it ticks about once a millisecond.
    assert elapsed > 0.05 and ticks > 0.3 * elapsed / 0.001, (ticks, elapsed)


def test_scenes_bring_their_people_and_the_info_says_whose_return():
    env = gym.make(ID, scene="workbench", **{"episode.max_steps": 200})
    assert len(env.unwrapped.config["people"]) == 1
    assert env.unwrapped.config["human"]["behaviour"]["kind"] == "operator"
    _, info = env.reset(seed=3)
    assert info["people_pose"].shape == (2, 5) and info["people_pose"].dtype == np.float32
    np.testing.assert_array_equal(info["people_pose"][0], info["human_pose"])
    assert info["people_body"].shape == (2, 2) and info["people_activity"].dtype == np.uint8
    seen = set()
    for _ in range(200):
        _, reward, terminated, truncated, info = env.step(env.action_space.sample())
        hit = info["hit_person"]
        assert hit.dtype == np.int16
        # A person's id exactly where the truth label says "human" (code 1).
        np.testing.assert_array_equal(hit >= 0, info["labels"] == 1)
        seen.update(int(k) for k in hit[hit >= 0])
        assert reward == pytest.approx(float(info["people_separation"].min()))
        if truncated:
            break
    assert seen <= {0, 1} and seen
    # The robot stays the config's: a scene sets only the room, fixtures and people.
    bench = insideout.InsideoutEnv(scene="shared-floor", robot={"mode": "dynamic"})
    assert bench.config["robot"]["mode"] == "dynamic" and len(bench.config["people"]) == 2
    with pytest.raises(ValueError, match="panda-bench needs the Franka Panda, an arm of 7 joints"):
        insideout.InsideoutEnv(scene="panda-bench")
    # A shipped URDF robot through the same door: the UR5e's links carry the rings.
    ur5e = insideout.InsideoutEnv(scene="workbench", robot={"model": "ur5e"})
    assert ur5e.config["robot"]["model"] == "ur5e"
    obs, _ = ur5e.reset(seed=2)
    assert ur5e.observation_space.contains(obs)
    # Universal Robots' UR5e turns every joint at most at π rad/s: the config's speeds are cut.
    assert max(ur5e.config["robot"]["max_speed"]) <= np.pi + 1e-6
    one = insideout.InsideoutEnv()
    _, info = one.reset(seed=1)
    assert info["people_pose"].shape == (1, 5)
