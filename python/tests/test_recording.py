"""Record and replay across implementations: an ``insideout record`` file rewritten as a
plain ROS 2 bag by the Python MCAP tools (``examples/ros2_bag.py``: mcap-ros2-support's own
CDR encoder, only joint states and ranges) replays in ``insideout replay`` to the live run's
estimates bit for bit, and ``read_recording`` reads both into the dataset's columns.

Needs the CLI built (``cargo build --release``; ``INSIDEOUT_BIN`` names another binary)."""

from __future__ import annotations

import importlib.util
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import insideout

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("INSIDEOUT_BIN", ROOT / "target" / "release" / "insideout"))


def cli(*args: str) -> dict:
    if not BIN.exists():
        pytest.skip(f"the insideout CLI is not built at {BIN} (cargo build --release)")
    out = subprocess.run([str(BIN), *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def ros2_bag():
    spec = importlib.util.spec_from_file_location("ros2_bag", ROOT / "python" / "examples" / "ros2_bag.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    d = tmp_path_factory.mktemp("rec")
    # The kinematic arm: its links are posed by the robot model's own forward kinematics, so
    # a bag without the readings' poses gives them back exactly from the joint states.
    cfg = d / "kinematic.toml"
    cfg.write_text('[safety.paper.env.robot]\nmode = "kinematic"\n')
    live = cli("record", "--out", str(d), "--steps", "300", "--config", str(cfg))
    return d, live["episodes"][0]


def test_a_python_written_ros2_bag_replays_to_the_live_estimates(recorded):
    d, live = recorded
    bag = d / "bag.mcap"
    written = ros2_bag().convert(str(d / "episode_00.mcap"), str(bag))
    # One joint state a frame and one range a reading that arrived (a dropout sends none).
    assert written == 301 + int(np.sum(read(d / "episode_00.mcap")["statuses"] != 3))
    out = cli("replay", str(bag), "--config", str(d / "replay.json"))["replays"][0]
    assert out["poses"] == "kinematics"
    assert out["summary"]["frames"] == live["frames"] == 301
    # The estimates and decisions of every frame, hashed: the live run's to the last bit.
    assert out["summary"]["digest"] == live["digest"]
    assert out["summary"]["mean_scale"] == live["mean_scale"]
    # The bag holds no truth, so nothing is scored.
    assert out["summary"]["violations"] is None


def read(p):
    return insideout.read_recording(str(p))


def test_read_recording_gives_the_dataset_columns(recorded):
    d, _ = recorded
    rec = read(d / "episode_00.mcap")
    n, s = 301, 48
    assert rec["distances"].shape == (n, s) and rec["distances"].dtype == np.float32
    assert rec["joint_angles"].shape == (n, 6)
    assert rec["origins"].shape == (n, s, 3) and rec["poses"].shape == (n, 5)
    assert np.all(np.diff(rec["times"]) > 0)
    valid = rec["statuses"] == 0
    assert valid.any() and (~valid).any()
    assert np.all(rec["distances"] <= 2.0)
    # The points are where the robot puts each return: origin + distance along the axis.
    gap = np.linalg.norm(rec["points"] - rec["origins"], axis=-1)
    assert np.allclose(gap, rec["distances"], atol=1e-5)
    # The bag has only the joint states and ranges, and reads back to the same of them, with
    # the config of the recording.
    bag = d / "bag.mcap"
    if not bag.exists():
        ros2_bag().convert(str(d / "episode_00.mcap"), str(bag))
    cfg = json.loads((d / "replay.json").read_text())
    back = insideout.read_recording(str(bag), config=cfg)
    for c in ("times", "distances", "statuses", "joint_angles", "joint_velocities"):
        assert np.array_equal(back[c], rec[c]), c
    assert "origins" not in back and "poses" not in back
    with pytest.raises(ValueError, match="no insideout metadata"):
        insideout.read_recording(str(bag))


def test_the_foxglove_scene_is_coherent(recorded):
    """What Foxglove composes: each valid Range drawn in its sensor's frame, placed through
    the /tf chain (world → link every frame, link → sensor once), ends on its return point in
    /tof/returns, so the cones, the arm and the returns line up in the 3D panel."""
    d, _ = recorded
    spec = importlib.util.spec_from_file_location(
        "draw_recording", ROOT / "python" / "examples" / "draw_recording.py"
    )
    draw = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(draw)
    _, n, worst, _ = draw.coherence(str(d / "episode_00.mcap"))
    assert n >= 10, n
    assert worst < 1e-4, worst
