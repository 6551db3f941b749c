"""``insideout.read_recording``: an MCAP log (``insideout record``'s, or a ROS 2 bag with the
same topics) as the dataset's columns.

It reads what ``insideout replay`` reads, the same way (``docs/recording.md``): a frame is the
sensor messages stamped within half a sensor period of its first, a sensor without a message
in a frame is a dropout (status 3), a ``sensor_msgs/msg/Range`` follows REP 117 (``+inf`` no
target, ``-inf`` a return at ``min_range``, ``NaN`` invalid), times count from the log's first
stamp, and the joint state is the latest stamped at or before the frame. Columns (N frames, S
readings in the layout's order):

``times`` (N,), ``joint_angles`` and ``joint_velocities`` (N, 6), ``distances`` and
``statuses`` (N, S); with the recording's sensor poses ``origins``, ``directions``, ``ups``
and ``points`` (N, S, 3); with its truth ``poses`` (N, 5: x, y, heading, vx, vy) and
``labels`` (N, S). A ``Range`` carries no sigma, so there is no ``sigmas`` column (the Rust
replay gives each reading its sensor's noise model).

Needs the optional packages ``mcap`` and ``mcap-ros2-support`` (``pip install
insideout[recording]``).
"""

from __future__ import annotations

import bisect
import json
import math
from typing import Any

import numpy as np

__all__ = ["read_recording"]


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _sensors(config: dict[str, Any]) -> list[tuple[str, int, int, float]]:
    """(frame id, first reading, readings, max range) of every sensor, in reading order."""
    tof = config["safety"]["paper"]["env"]["sensors"]
    mz = tof.get("multizone", {})
    out, at = [], 0
    for ring, r in enumerate(tof["rings"]):
        kind = r.get("kind") or tof.get("kind", "single_zone")
        n = int(mz.get("zones", 8)) ** 2 if kind == "multizone" else 1
        max_range = float(mz.get("max_range", 4.0) if kind == "multizone" else tof["max_range"])
        for k in range(int(tof["sensors_per_ring"])):
            out.append((f"tof_r{ring}_s{k:02d}", at, n, max_range))
            at += n
    return out


def read_recording(path: str, config: dict[str, Any] | None = None) -> dict[str, np.ndarray]:
    """Reads ``path`` into dataset columns. ``config`` is the recording config (a recording's
    ``replay.json``, loaded); default the file's own ``insideout`` metadata."""
    try:
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory
    except ImportError as e:  # pragma: no cover - the message is the point
        raise ImportError(
            "read_recording needs the mcap and mcap-ros2-support packages: "
            "pip install 'insideout[recording]'"
        ) from e
    with open(path, "rb") as f:
        reader = make_reader(f)
        if config is None:
            for m in reader.iter_metadata():
                if m.name == "insideout":
                    config = json.loads(m.metadata["config"])
            if config is None:
                raise ValueError(
                    f"{path}: no insideout metadata; pass config= (a recording's replay.json)"
                )
        topics = config.get("topics", {})
        js_topic = topics.get("joint_states", "/joint_states")
        prefix = topics.get("sensors", "/tof").rstrip("/") + "/"
        poses_topic = topics.get("sensor_poses", "/insideout/sensor_poses")
        truth_topic = topics.get("truth", "/truth")
        names = topics.get("joint_names")
        if not names:
            raise ValueError(f"{path}: the config names no joints (topics.joint_names)")
        sensors = _sensors(config)
        by_frame = {s[0]: s for s in sensors}
        factory, decoders = DecoderFactory(), {}
        frames: dict[int, dict[str, Any]] = {}
        joints: list[tuple[int, list[float], list[float]]] = []
        truth: dict[int, Any] = {}
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            if channel.message_encoding == "json":
                if topic == truth_topic:
                    t = json.loads(message.data)
                    truth[round(float(np.float32(t["time"])) * 1e9)] = t
                continue
            if channel.message_encoding != "cdr" or schema is None:
                continue
            if topic != js_topic and topic != poses_topic and not topic.startswith(prefix):
                continue
            if schema.id not in decoders:
                decoders[schema.id] = factory.decoder_for("cdr", schema)
            msg = decoders[schema.id](message.data)
            if topic == js_topic:
                missing = [n for n in names if n not in msg.name]
                if missing:
                    raise ValueError(f"{path}: a joint state has no joint {missing[0]!r} (it names {list(msg.name)})")
                order = [list(msg.name).index(n) for n in names]
                vel = list(msg.velocity)
                if len(vel) != len(msg.position):
                    raise ValueError(
                        f"{path}: a joint state without velocities (SSM needs the joints' speeds)"
                    )
                joints.append(
                    (_stamp(msg.header), [msg.position[i] for i in order], [vel[i] for i in order])
                )
            elif topic == poses_topic:
                frames.setdefault(_stamp(msg.header), {})["poses"] = msg
            elif msg.header.frame_id in by_frame:
                frames.setdefault(_stamp(msg.header), {}).setdefault("sensors", []).append(msg)
            else:
                raise ValueError(f"{path}: no sensor of the config has frame {msg.header.frame_id!r}")
    joints.sort(key=lambda j: j[0])
    # Stamps count from the log's first; sensor messages within half a sensor period of a
    # frame's first stamp are that frame (as the Rust reader groups them).
    origin = min([*frames, *(j[0] for j in joints)], default=0)
    window = int(float(config["safety"]["paper"]["env"]["physics"]["sensor_period"]) * 0.5e9)
    grouped: dict[int, dict[str, Any]] = {}
    start = None
    for t in sorted(frames):
        if start is None or t - start >= window:
            start = t
            grouped[start] = {"sensors": []}
        part = frames[t]
        grouped[start]["sensors"].extend(part.get("sensors", []))
        if "poses" in part:
            grouped[start].setdefault("poses", part["poses"])
    joint_stamps = [j[0] for j in joints]
    # A frame before the first joint state cannot be placed: skipped, as the replay does.
    frames = {t: p for t, p in grouped.items() if bisect.bisect_right(joint_stamps, t) > 0}
    stamps = sorted(frames)
    n, s = len(stamps), sensors[-1][1] + sensors[-1][2] if sensors else 0
    cols: dict[str, np.ndarray] = {
        "times": np.array([(s_ - origin) * 1e-9 for s_ in stamps], dtype=np.float32),
        "joint_angles": np.zeros((n, 6), np.float32),
        "joint_velocities": np.zeros((n, 6), np.float32),
        "distances": np.zeros((n, s), np.float32),
        "statuses": np.full((n, s), 3, np.uint8),
    }
    for _, first, count, max_range in sensors:
        cols["distances"][:, first : first + count] = max_range
    has_poses = n > 0 and all("poses" in frames[t] for t in stamps)
    if has_poses:
        for c in ("origins", "directions", "ups"):
            cols[c] = np.zeros((n, s, 3), np.float32)
    for i, t in enumerate(stamps):
        k = bisect.bisect_right(joint_stamps, t) - 1
        cols["joint_angles"][i] = joints[k][1]
        cols["joint_velocities"][i] = joints[k][2]
        for msg in frames[t].get("sensors", []):
            _, first, count, max_range = by_frame[msg.header.frame_id]
            if hasattr(msg, "zones_per_side"):
                if not len(msg.range) == len(msg.status) == count:
                    raise ValueError(f"{path}: {msg.header.frame_id} sends {len(msg.range)} zones, the config has {count}")
                cols["distances"][i, first : first + count] = msg.range
                cols["statuses"][i, first : first + count] = msg.status
                continue
            r = msg.range
            if math.isnan(r):
                cols["statuses"][i, first] = 2
            elif r < max(msg.min_range, 0.0):  # REP 117: -inf is too close to range
                cols["distances"][i, first] = min(max(msg.min_range, 0.0), max_range)
                cols["statuses"][i, first] = 0
            elif r > max_range:
                cols["statuses"][i, first] = 1
            else:
                cols["distances"][i, first] = r
                cols["statuses"][i, first] = 0
        if has_poses:
            p = frames[t]["poses"]
            for c, field in (("origins", p.origin), ("directions", p.direction), ("ups", p.up)):
                cols[c][i] = np.asarray(field, np.float32).reshape(s, 3)
    if has_poses:
        cols["points"] = cols["origins"] + cols["directions"] * cols["distances"][..., None]
    if n > 0 and all(t in truth for t in stamps):
        cols["poses"] = np.array(
            [[*truth[t]["human"][:2], truth[t]["heading"], *truth[t]["human"][2:]] for t in stamps],
            np.float32,
        )
        cols["labels"] = np.array([truth[t]["labels"] for t in stamps], np.uint8)
    return cols
