"""The background twin from Python: the classes of an observation dict equal the Rust twin's on
the same observation, they agree with the truth labels, they come from the observation alone
(recorded data too), and malformed input is an ObservationError naming the key."""

from __future__ import annotations

import numpy as np
import pytest

import insideout
from insideout import _core

HUMAN = insideout.LABELS["Human"]
#: The keys the twin reads (the observation's).
KEYS = tuple(_core.OBS_KEYS)


def _same(a: dict, b: dict, where: str = "") -> None:
    assert a.keys() == b.keys() == {"labels", "background"}, where
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape, (where, k)
        np.testing.assert_array_equal(a[k], b[k], err_msg=f"{where} {k}")


def test_classes_from_the_observation_dict_equal_the_rust_twins_on_the_same_observation():
    env = insideout.InsideoutEnv(action_mode="auto")
    twin = insideout.Twin()  # the default config: the env's layout and arm
    of_env = insideout.Twin.of(env)
    obs, info = env.reset(seed=4)
    seen = set()
    for t in range(150):
        # From Python: the observation's arrays rebuilt into an Observation. From Rust: the
        # env's own Observation, no arrays read (associate() without an argument).
        rust = env.unwrapped._core.associate_current()
        _same(env.associate(obs), rust, f"step {t}")
        _same(env.associate(), rust, f"step {t} (None)")
        _same(twin.associate(obs), rust, f"step {t} (Twin)")
        _same(of_env.associate(obs), rust, f"step {t} (Twin.of)")
        # A recorded copy, with strided (non-contiguous) arrays, classes the same.
        copy = {k: np.copy(np.stack([v, v], axis=-1)[..., 0]) for k, v in obs.items()}
        strided = {k: np.stack([v, v], axis=-1)[..., 0] for k, v in obs.items()}
        assert not strided["origins"].flags.c_contiguous
        _same(twin.associate(copy), rust, f"step {t} (copy)")
        _same(twin.associate(strided), rust, f"step {t} (strided)")
        assert rust["labels"].dtype == np.uint8 and rust["labels"].shape == (48,)
        assert rust["background"].dtype == np.float32 and rust["background"].shape == (48,)
        seen |= set(np.unique(rust["labels"]).tolist())
        obs, _, term, trunc, info = env.step(0)
    assert {0, 2, 3} <= seen  # no return, its own arm, the floor
    # The twin never reads the truth: an observation without anything but its keys, or with
    # info's labels scrambled alongside, classes the same.
    rust = env.associate()
    _same(twin.associate({k: obs[k] for k in KEYS}), rust)
    _same(twin.associate({**obs, "labels": np.zeros(48, np.uint8)}), rust)


def test_twin_person_class_agrees_with_the_truth_labels():
    """Every live step of the 10 episodes the Rust twin was scored on (examples/association.rs:
    seed 4242, kinematic arm; sub-env i is episode i), the readings the twin classes as the
    person against the truth info["labels"] == 1. With the default twin (k_sigma 4.5, the
    support rule at 2.5 sigmas, the floor ray on) examples/association.rs measures precision
    0.9984, recall 0.9856 on those episodes (the support rule off: 0.9999, 0.9769).

    Not fewer steps: the person's recall over one 200-step window ranged from 0.73 to 0.99
    across seeds 0-3 and windows at steps 0, 200 and 1000 (precision 0.986-1.0), so a short
    window would pass or fail by the choice of seed, not of the twin."""
    n = 10
    env = insideout.InsideoutVectorEnv(n, threads=2, action_mode="auto", robot={"mode": "kinematic"})
    obs, info = env.reset(seed=4242)
    live, ended = np.ones(n, bool), np.zeros(n, bool)
    tp = fp = fn = 0
    while live.any():  # each sub-env's first episode, frame by frame as the dataset holds it
        pred = env.associate(obs)["labels"][live] == HUMAN
        truth = info["labels"][live] == HUMAN
        tp += int((pred & truth).sum())
        fp += int((pred & ~truth).sum())
        fn += int((~pred & truth).sum())
        live &= ~ended  # the frame that ended an episode is its last
        obs, _, term, trunc, info = env.step(None)
        ended = term | trunc
    assert tp + fn >= 10_000, (tp, fp, fn)  # enough person returns to measure
    precision, recall = tp / (tp + fp), tp / (tp + fn)
    assert precision > 0.997 and recall > 0.98, (precision, recall, tp, fp, fn)


def test_a_batch_and_a_dataset_class_as_their_frames_one_by_one():
    venv = insideout.InsideoutVectorEnv(3, threads=1, action_mode="auto")
    obs, _ = venv.reset(seed=1)
    for _ in range(5):
        obs, *_ = venv.step(None)
    batch = venv.associate(obs)
    assert batch["labels"].shape == (3, 48) and batch["background"].dtype == np.float32
    _same(batch, venv.associate())
    twin = insideout.Twin()
    for i in range(3):
        one = twin.associate({k: v[i] for k, v in obs.items()})
        _same(one, {k: v[i] for k, v in batch.items()}, f"sub-env {i}")
    # A dataset is a mapping with the observation's keys: 301 frames, more than one chunk.
    ds = insideout.generate(1, seed=7, episode={"max_steps": 300})
    whole = twin.associate(ds)
    assert whole["labels"].shape == (301, 48)
    env = insideout.InsideoutEnv(action_mode="auto", episode={"max_steps": 300})
    env.reset(seed=7)
    for t in range(301):
        _same(env.associate(), {k: v[t] for k, v in whole.items()}, f"frame {t}")
        if t < 300:
            env.step(0)
    # ... and so is an empty batch.
    empty = twin.associate({k: v[:0] for k, v in ds.items()})
    assert empty["labels"].shape == (0, 48) and empty["background"].shape == (0, 48)


def test_twin_settings_are_used_and_checked():
    env = insideout.InsideoutEnv(action_mode="auto")
    obs, _ = env.reset(seed=2)
    default = insideout.Twin.of(env)
    assert default.config == insideout.Twin().config and default.num_sensors == 48
    assert default.config["k_sigma"] > 0 and default.config["margin"] == 0
    # A wall at x = -0.5 (free space x > -0.5) is a background the default twin lacks: no
    # predicted range grows, and the sensors facing it see it nearer.
    wall = {"shapes": [{"shape": "plane", "normal": [0, 0, 1], "offset": 0},
                       {"shape": "plane", "normal": [1, 0, 0], "offset": -0.5}]}
    walled = insideout.Twin(cell=wall)
    a, b = default.associate(obs)["background"], walled.associate(obs)["background"]
    assert np.all(b <= a) and np.any(b < a)
    assert len(walled.cell["shapes"]) == 2 and len(default.cell["shapes"]) == 1
    twin = insideout.Twin(sensors={"rays_per_sensor": 1}, twin_config={"k_sigma": 5.0, "margin": 0.05})
    assert twin.config["k_sigma"] == 5.0 and twin.config["margin"] == pytest.approx(0.05)
    # The support rule only ever adds person returns, and on two episodes it adds some: its
    # margin at the full one turns it off.
    ds = insideout.generate(2, seed=1)
    off = insideout.Twin.of(env, twin_config={"support_sigma": 4.5})
    on_person = default.associate(ds)["labels"] == insideout.LABELS["Human"]
    off_person = off.associate(ds)["labels"] == insideout.LABELS["Human"]
    assert np.all(on_person >= off_person) and on_person.sum() > off_person.sum()
    assert default.config["support_sigma"] == 2.5 and default.config["person"]["radius"] == 0.2
    for bad, field in [({"k_sigma": -1.0}, "twin.k_sigma"), ({"margin": float("nan")}, "twin.margin"),
                       ({"k_sgima": 1.0}, "k_sgima"), ({"k_sigma": "big"}, "twin_config.k_sigma"),
                       ({"support_sigma": -1.0}, "twin.support_sigma"),
                       ({"person": {"radius": 0.0}}, "twin.person.radius")]:
        with pytest.raises(insideout.ConfigError, match=field):
            insideout.Twin(twin_config=bad)
    with pytest.raises(insideout.ConfigError, match="twin_config"):
        insideout.Twin(twin_config=[1, 2])
    with pytest.raises(ValueError, match="sensors.fov"):
        insideout.Twin(sensors={"fov": 4.0})
    with pytest.raises(TypeError, match="InsideoutEnv"):
        insideout.Twin.of(object())


def _bad(obs: dict, **change) -> dict:
    out = dict(obs)
    for k, v in change.items():
        if v is None:
            del out[k]
        else:
            out[k] = v
    return out


def test_malformed_observations_raise_observation_error_naming_the_key():
    env = insideout.InsideoutEnv()
    obs, _ = env.reset(seed=0)
    twin = insideout.Twin.of(env)
    cases = [
        (_bad(obs, sigmas=None), "no `sigmas`"),
        (_bad(obs, distances=obs["distances"].astype(np.float64)), "`distances` must be a numpy array of float32"),
        (_bad(obs, statuses=obs["statuses"].astype(np.int64)), "`statuses` must be a numpy array of uint8"),
        (_bad(obs, origins=obs["origins"][:, 0]), r"`origins` must have shape \(48, 3\), got \(48,\)"),
        (_bad(obs, joint_angles=np.zeros(7, np.float32)), r"`joint_angles` must have shape \(6,\)"),
        (_bad(obs, distances=obs["distances"][:40]), r"`distances` must have shape \(48,\) .*48 sensors"),
        (_bad(obs, distances=np.zeros((2, 3, 48), np.float32)), r"`distances` must have shape \(S,\) or \(N, S\)"),
        (_bad(obs, distances=np.stack([obs["distances"]] * 2)), r"`sigmas` must have shape \(2, 48\)"),
        (_bad(obs, ups=obs["ups"].tolist()), "`ups` must be a numpy array of float32 .* got a list"),
        (_bad(obs, statuses=np.full(48, 9, np.uint8)), r"`statuses`\[0\] = 9 is not a status code"),
        ((obs, {}), "no `distances`.*mapping"),
        (None, "no `distances`"),
    ]
    for bad, msg in cases:
        with pytest.raises(insideout.ObservationError, match=msg) as e:
            twin.associate(bad)
        assert isinstance(e.value, ValueError)
        with pytest.raises(insideout.ObservationError, match=msg):
            env.associate(bad) if bad is not None else env.unwrapped._core.associate(None)
    twin.associate(obs)  # still fine afterwards
    fresh = insideout.InsideoutEnv()
    with pytest.raises(insideout.ResetNeeded):
        fresh.associate()
    with pytest.raises(insideout.ResetNeeded):
        insideout.InsideoutVectorEnv(2, threads=1).associate()


def test_fixtures_set_from_python_are_hit_and_the_envs_twin_knows_them():
    """A wall and a table in the env config (`cell=`): rays hit them (truth label static, true
    hits off the floor), and the env's own twin, which ranges the same map, classes those
    returns as the background, where a twin of the bare floor takes them for the person."""
    cell = {"shapes": [{"shape": "plane", "normal": [0, 0, 1], "offset": 0},
                       {"shape": "plane", "normal": [-1, 0, 0], "offset": -1.2},
                       {"shape": "box", "center": [0.3, -1.3, 0.375],
                        "half_extents": [0.5, 0.25, 0.375], "yaw": 0.3}]}
    env = insideout.InsideoutEnv(action_mode="auto", cell=cell, robot={"mode": "kinematic"})
    twin, bare = insideout.Twin.of(env), insideout.Twin(robot={"mode": "kinematic"})
    assert len(twin.cell["shapes"]) == 3 and len(bare.cell["shapes"]) == 1
    static = insideout.LABELS["Static"]
    human = insideout.LABELS["Human"]
    obs, info = env.reset(seed=0)
    fixture = known = blind = 0
    for _ in range(500):
        obs, _, _, _, info = env.step(None)
        on_fixture = (info["labels"] == static) & (info["true_hits"][:, 2] > 1e-3)
        fixture += int(on_fixture.sum())
        known += int((twin.associate(obs)["labels"][on_fixture] == human).sum())
        blind += int((bare.associate(obs)["labels"][on_fixture] == human).sum())
    assert fixture > 1000, fixture
    assert known < 0.001 * fixture and blind > 0.9 * fixture, (fixture, known, blind)
