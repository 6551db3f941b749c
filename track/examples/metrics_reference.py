"""Scores metrics_reference.rs's sequence with Stone Soup's GOSPA and motmetrics' CLEAR MOT
and compares them with ours (the commands are at the top of metrics_reference.rs)."""

import datetime
import json
import sys

import motmetrics as mm
import numpy as np
from stonesoup.measures import Euclidean
from stonesoup.metricgenerator.ospametric import GOSPAMetric
from stonesoup.types.groundtruth import GroundTruthState
from stonesoup.types.state import State


def main(path: str) -> int:
    d = json.load(open(path))
    acc = mm.MOTAccumulator(auto_id=True)
    gospa = GOSPAMetric(c=1.0, p=2.0, measure=Euclidean(mapping=[0, 1]))
    now = datetime.datetime(2026, 1, 1)
    worst = 0.0
    for f in d["frames"]:
        t = np.array([x[1:] for x in f["truth"]], dtype=float).reshape(-1, 2)
        h = np.array([x[1:] for x in f["tracks"]], dtype=float).reshape(-1, 2)
        dist = np.linalg.norm(t[:, None, :] - h[None, :, :], axis=2)
        dist[dist >= d["threshold"]] = np.nan  # ours: a match is closer than the threshold
        acc.update([x[0] for x in f["truth"]], [x[0] for x in f["tracks"]], dist)
        truth = [GroundTruthState(p.reshape(2, 1), timestamp=now) for p in t]
        est = [State(p.reshape(2, 1), timestamp=now) for p in h]
        ref = gospa.compute_gospa_metric(est, truth)[0].value
        ours = dict(zip(["distance", "localisation", "missed", "false"], f["gospa"]))
        worst = max(worst, max(abs(ref[k] - ours[k]) for k in ours))
    names = ["mota", "motp", "num_switches", "num_misses", "num_false_positives", "num_matches"]
    ref = mm.metrics.create().compute(acc, metrics=names, name="ref").to_dict("records")[0]
    ours = d["mot"]
    # Our matches count switches too; motmetrics' num_matches does not.
    pairs = [("mota", "mota"), ("motp", "motp"), ("num_switches", "switches"),
             ("num_misses", "misses"), ("num_false_positives", "fp")]
    mot = max(abs(ref[r] - ours[o]) for r, o in pairs)
    mot = max(mot, abs(ref["num_matches"] + ref["num_switches"] - ours["matches"]))
    print(f"{len(d['frames'])} frames; GOSPA and its parts against Stone Soup: max |diff| {worst:.3g}")
    print(f"CLEAR MOT against motmetrics: max |diff| {mot:.3g}; motmetrics {ref}; ours {ours}")
    return 0 if worst < 1e-9 and mot < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
