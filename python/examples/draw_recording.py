"""Draws one frame of an insideout recording from its Foxglove messages alone (this machine has
no Foxglove viewer to take a screenshot with), composed as Foxglove's 3D panel composes them: the /tf chain (world -> link_i every frame, link_i -> each sensor once),
the /scene entities (the arm's capsules locked to their links, fixtures, people), every
sensor_msgs/Range as its cone in its sensor's frame, /tof/returns coloured by class, the
particle cloud and the track's covariance ellipse. Also checks that the file is coherent: each
valid Range's tip, placed through /tf, lands on its return point (``coherence``, which the
Python tests run; drawing needs matplotlib, which nothing else does).

    python draw_recording.py RECORDING.mcap OUT.png [TIME_S]
"""

import base64
import json
import sys

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def quat_mat(q):
    x, y, z, w = q["x"], q["y"], q["z"], q["w"]
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def pose_mat(t, q):
    m = np.eye(4)
    m[:3, :3] = quat_mat(q)
    m[:3, 3] = [t["x"], t["y"], t["z"]]
    return m


def stamp(ts):
    return ts["sec"] * 1_000_000_000 + ts["nsec"]


def load(path):
    tf, scene, returns, particles, ranges, tracks, decisions = {}, {}, {}, {}, {}, {}, {}
    static = {}
    factory, decoders = DecoderFactory(), {}
    with open(path, "rb") as f:
        for schema, channel, m in make_reader(f).iter_messages():
            t = m.log_time
            if channel.message_encoding == "json":
                v = json.loads(m.data)
                if channel.topic == "/tf":
                    for tr in v["transforms"]:
                        mat = pose_mat(tr["translation"], tr["rotation"])
                        key = (tr["parent_frame_id"], tr["child_frame_id"])
                        if tr["child_frame_id"].startswith("tof_"):
                            static[tr["child_frame_id"]] = (tr["parent_frame_id"], mat)
                        else:
                            tf.setdefault(t, {})[tr["child_frame_id"]] = (tr["parent_frame_id"], mat)
                elif channel.topic == "/scene":
                    for e in v["entities"]:
                        scene.setdefault(e["id"], []).append((t, e))
                elif channel.topic == "/tof/returns":
                    returns[t] = v
                elif channel.topic == "/insideout/particles":
                    particles[t] = v
                elif channel.topic == "/insideout/decision":
                    decisions[t] = v
                continue
            if schema.name not in ("sensor_msgs/msg/Range", "geometry_msgs/msg/PoseWithCovarianceStamped"):
                continue
            if schema.id not in decoders:
                decoders[schema.id] = factory.decoder_for("cdr", schema)
            msg = decoders[schema.id](m.data)
            if schema.name == "sensor_msgs/msg/Range":
                ranges.setdefault(t, []).append(msg)
            else:
                tracks[t] = msg
    return tf, static, scene, returns, particles, ranges, tracks, decisions


def cloud_points(pc):
    data = base64.b64decode(pc["data"])
    stride = pc["point_stride"]
    fields = {f["name"]: f["offset"] for f in pc["fields"]}
    n = len(data) // stride
    pts, cols = [], []
    for i in range(n):
        row = data[i * stride : (i + 1) * stride]
        p = [np.frombuffer(row[fields[k] : fields[k] + 4], np.float32)[0] if k in fields else 0.0 for k in "xyz"]
        pts.append(p)
        if "red" in fields:
            cols.append([row[fields[c]] / 255 for c in ("red", "green", "blue", "alpha")])
    return np.array(pts).reshape(-1, 3), np.array(cols).reshape(-1, 4)


def latest(d, t):
    keys = [k for k in d if k <= t]
    return d[max(keys)] if keys else None


def coherence(path, when=None):
    """(frame time in s, valid ranges, the largest distance from a valid Range's tip placed
    through /tf to the nearest point of /tof/returns, m) at ``when`` (default the frame with
    the most person returns), and what ``main`` draws it from."""
    data = load(path)
    tf, static, scene, returns, particles, ranges, tracks, decisions = data
    times = sorted(ranges)
    if when is None:
        # The frame with the most person returns.
        def person_returns(t):
            _, c = cloud_points(returns[t])
            return int(np.sum((c[:, 0] > 0.9) & (c[:, 1] < 0.3))) if len(c) else 0

        t = max(times, key=person_returns)
    else:
        t = min(times, key=lambda x: abs(x - when * 1e9))
    links = {k: m for k, (_, m) in tf[t].items()}
    links["world"] = np.eye(4)

    def world_of(frame):
        if frame in static:
            parent, m = static[frame]
            return links[parent] @ m
        return links[frame]

    # Coherence: every valid Range's tip, through /tf, against the returns' points.
    pts, cols = cloud_points(returns[t])
    worst, tips, cones = 0.0, [], []
    for r in ranges[t]:
        w = world_of(r.header.frame_id)
        o, x = w[:3, 3], w[:3, 0]
        reach = r.range if np.isfinite(r.range) else r.max_range
        cones.append((o, w[:3, :3], reach, r.field_of_view, np.isfinite(r.range)))
        if np.isfinite(r.range) and 0 <= r.range <= r.max_range:
            tip = o + r.range * x
            tips.append(tip)
            worst = max(worst, float(np.min(np.linalg.norm(pts - tip, axis=1))))
    return t * 1e-9, len(tips), worst, (data, t, links, world_of, pts, cols, cones)


def main(path, out, when=None):
    time_s, n, worst, drawn = coherence(path, when)
    print(f"frame at {time_s:.2f} s: {n} valid ranges; their tips lie within {worst:.2e} m of a return point")
    (tf, static, scene, returns, particles, ranges, tracks, decisions), t, links, world_of, pts, cols, cones = drawn

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    fig = plt.figure(figsize=(13, 6.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)

    from matplotlib.patches import Circle

    def draw_capsule(a, b, r, color):
        ax3.plot(*zip(a, b), color=color, lw=max(1.0, r * 60), solid_capstyle="round")
        if np.hypot(b[0] - a[0], b[1] - a[1]) < r:
            ax2.add_patch(Circle((a[0], a[1]), r, color=color, alpha=0.55, zorder=3))
        else:
            ax2.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=max(1.0, r * 60), solid_capstyle="round", alpha=0.8)

    for eid, items in scene.items():
        stamped = [e for (tt, e) in items if tt <= t]
        if not stamped:
            continue
        e = stamped[-1]
        frame = world_of(e["frame_id"]) if e["frame_locked"] else np.eye(4)
        for c in e["cylinders"]:
            m = frame @ pose_mat(c["pose"]["position"], c["pose"]["orientation"])
            half = 0.5 * c["size"]["z"] * m[:3, 2]
            col = (c["color"]["r"], c["color"]["g"], c["color"]["b"])
            draw_capsule(m[:3, 3] - half, m[:3, 3] + half, 0.5 * c["size"]["x"], col)
        for c in e["cubes"]:
            m = pose_mat(c["pose"]["position"], c["pose"]["orientation"])
            sx, sy, sz = c["size"]["x"], c["size"]["y"], c["size"]["z"]
            corners = np.array([[i * sx / 2, j * sy / 2, k * sz / 2, 1] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
            w = (m @ corners.T).T[:, :3]
            col = (c["color"]["r"], c["color"]["g"], c["color"]["b"])
            for i in range(8):
                for j in range(i + 1, 8):
                    if bin(i ^ j).count("1") == 1:
                        ax3.plot(*zip(w[i], w[j]), color=col, lw=1)
            ax2.fill(w[[0, 2, 6, 4], 0], w[[0, 2, 6, 4], 1], color=col, alpha=0.35)
    for o, rot, reach, fov, hit in cones:
        x = rot[:, 0]
        color = (0.35, 0.35, 0.35, 0.5) if hit else (0.6, 0.6, 0.6, 0.15)
        ax3.plot(*zip(o, o + reach * x), color=color, lw=0.6)
        ax2.plot([o[0], o[0] + reach * x[0]], [o[1], o[1] + reach * x[1]], color=color, lw=0.6)
    if len(pts):
        ax3.scatter(pts[:, 0], pts[:, 1], pts[:, 2], c=cols[:, :3], s=18, depthshade=False)
        ax2.scatter(pts[:, 0], pts[:, 1], c=cols[:, :3], s=18, zorder=5)
    pc = latest(particles, t)
    if pc is not None:
        pp, _ = cloud_points(pc)
        ax3.scatter(pp[:, 0], pp[:, 1], pp[:, 2], color="#f5a623", s=2, depthshade=False)
        ax2.scatter(pp[:, 0], pp[:, 1], color="#f5a623", s=2, zorder=4)
    tr = tracks.get(t)
    if tr is not None:
        c = np.array(tr.pose.covariance).reshape(6, 6)[:2, :2]
        vals, vecs = np.linalg.eigh(c)
        k = np.sqrt(5.991)  # 95 % of a 2-D Gaussian
        ell = Ellipse(
            (tr.pose.pose.position.x, tr.pose.pose.position.y),
            2 * k * np.sqrt(max(vals[1], 0)),
            2 * k * np.sqrt(max(vals[0], 0)),
            angle=np.degrees(np.arctan2(vecs[1, 1], vecs[0, 1])),
            fill=False,
            color="#e03030",
            lw=2,
            zorder=6,
        )
        ax2.add_patch(ell)
    d = decisions.get(t, {})
    for ax in (ax3,):
        ax.set_xlim(-2.5, 2.5)
        ax.set_ylim(-2.5, 2.5)
        ax.set_zlim(0, 2.2)
        ax.set_box_aspect((5, 5, 2.2))
        ax.view_init(elev=28, azim=-60)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    ax2.set_xlim(-2.5, 2.5)
    ax2.set_ylim(-2.5, 2.5)
    ax2.set_aspect("equal")
    ax2.grid(alpha=0.3)
    ax2.set_xlabel("x (m), world frame")
    ax2.set_ylabel("y (m)")
    ax2.set_title(
        f"t = {t * 1e-9:.2f} s: scale {d.get('scale', float('nan')):.2f} ({d.get('reason', '')}), "
        f"separation seen {d.get('separation') or float('nan'):.2f} m, true {d.get('true_separation', float('nan')):.2f} m",
        fontsize=9,
    )
    ax3.set_title("the recording's /tf, /scene, Range cones, /tof/returns, particles", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    return worst


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) > 3 else None)
