"""Dataset shards from N Ray actors, each owning an insideout vector env, gathered on the driver.

    python python/examples/ray_rollouts.py                       # 2 actors on this machine
    python python/examples/ray_rollouts.py --actors 8 --episodes-per-actor 10 --out data.npz

Actor ``k`` generates episodes ``k*E .. (k+1)*E - 1`` (``E = --episodes-per-actor``); episode
``e`` is reset with ``seed + e``, exactly as ``insideout.generate(N*E, seed)`` and
``insideout generate`` number and seed them, so the gathered shards are that dataset, column
for column, however many actors or machines made them.

One machine: without ``--address`` and without ``RAY_ADDRESS`` it starts a local Ray on
loopback only (127.0.0.1, no dashboard), one CPU slot per actor at least, usage statistics
off. A cluster: run the same script on the head node with ``--address auto`` (or under ``ray
job submit``, which sets ``RAY_ADDRESS``); every node needs insideout installed in the same
Python environment. Nothing is pickled but arguments and numpy shards: each actor builds its
own env.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

# Before Ray is imported: never report usage statistics.
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import numpy as np  # noqa: E402

import insideout  # noqa: E402

#: Sub-envs per actor stepped together (as insideout.generate batches 8).
BATCH = 8


def rollout_shard(
    env: insideout.InsideoutVectorEnv, first: int, episodes: int, seed: int
) -> dict[str, np.ndarray]:
    """Episodes ``first .. first + episodes - 1`` (episode ``e`` reset with ``seed + e``) rolled
    out on ``env`` (``action_mode="auto"``) as dataset columns (``insideout.COLUMNS``)."""
    n = env.num_envs
    per_episode: list[dict[str, list[np.ndarray]]] = []
    for start in range(first, first + episodes, n):
        m = min(n, first + episodes - start)  # the last chunk may use fewer sub-envs
        rows: list[dict[str, list[np.ndarray]]] = [
            {c: [] for c in insideout.COLUMNS} for _ in range(m)
        ]
        obs, info = env.reset(seed=seed + start)
        alive = np.ones(m, dtype=bool)

        def record(i: int) -> None:
            r = rows[i]
            for key in ("distances", "points", "origins", "directions", "ups",
                        "statuses", "sigmas", "joint_angles", "joint_velocities"):
                r[key].append(obs[key][i])
            # The truth columns come from info (a real robot has no labels).
            r["labels"].append(info["labels"][i])
            r["human_returns"].append(np.uint8((info["labels"][i] == insideout.LABELS["Human"]).sum()))
            r["episodes"].append(np.uint32(start + i))
            r["times"].append(info["time"][i])
            r["poses"].append(info["human_pose"][i])
            r["true_hits"].append(info["true_hits"][i])
            r["hit_person"].append(info["hit_person"][i].astype(np.uint8))  # -1 (none) -> 255

        for i in range(m):
            record(i)
        while alive.any():
            obs, _, terminated, truncated, info = env.step(None)  # None: automatic motion
            for i in np.flatnonzero(alive):
                record(i)
                alive[i] = not (terminated[i] or truncated[i])
        per_episode.extend(rows)
    return {c: np.stack([a for r in per_episode for a in r[c]]) for c in insideout.COLUMNS}


def gather(shards: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The shards, in order, as one set of columns."""
    return {c: np.concatenate([s[c] for s in shards]) for c in insideout.COLUMNS}


def run(
    actors: int = 2,
    episodes_per_actor: int = 2,
    seed: int = 0,
    config: dict[str, Any] | None = None,
    address: str | None = None,
) -> list[dict[str, np.ndarray]]:
    """Starts (or joins) Ray, lets ``actors`` actors make one shard each, returns the shards."""
    import ray

    config = dict(config or {})
    if address is None and "RAY_ADDRESS" not in os.environ:
        # One machine: loopback only, no dashboard, a CPU slot for every actor.
        ray.init(
            num_cpus=max(os.cpu_count() or 1, actors),
            include_dashboard=False,
            _node_ip_address="127.0.0.1",
            log_to_driver=False,
        )
    else:
        ray.init(address=address)  # None: RAY_ADDRESS, as under `ray job submit`
    try:

        @ray.remote(num_cpus=1)
        class ShardWorker:
            """One process owning one vector env (one Rust thread: Ray gives it one CPU)."""

            def __init__(self, width: int, config: dict[str, Any]) -> None:
                self.env = insideout.InsideoutVectorEnv(
                    num_envs=width, threads=1, action_mode="auto", **config
                )

            def shard(self, first: int, episodes: int, seed: int) -> dict[str, np.ndarray]:
                return rollout_shard(self.env, first, episodes, seed)

        width = min(BATCH, episodes_per_actor)
        workers = [ShardWorker.remote(width, config) for _ in range(actors)]
        futures = [
            w.shard.remote(k * episodes_per_actor, episodes_per_actor, seed)
            for k, w in enumerate(workers)
        ]
        return ray.get(futures)
    finally:
        ray.shutdown()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--actors", type=int, default=2)
    p.add_argument("--episodes-per-actor", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-steps", type=int, default=None, help="episode.max_steps (default 2000)")
    p.add_argument("--address", default=None, help='a Ray cluster ("auto" on a head node)')
    p.add_argument("--out", default=None, help="save the gathered columns to this .npz")
    args = p.parse_args(argv)
    config = {} if args.max_steps is None else {"episode": {"max_steps": args.max_steps}}
    t = time.perf_counter()
    shards = run(args.actors, args.episodes_per_actor, args.seed, config, args.address)
    secs = time.perf_counter() - t
    data = gather(shards)
    frames = data["episodes"].shape[0]
    seen = float((data["human_returns"] > 0).mean())
    print(
        f"{args.actors} actors x {args.episodes_per_actor} episodes: {frames} frames "
        f"({', '.join(str(s['episodes'].shape[0]) for s in shards)} per shard) in {secs:.1f} s "
        f"(Ray start included); {100 * seen:.1f} % of frames with a human return"
    )
    if args.out:
        np.savez(args.out, **data)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
