#!/usr/bin/env bash
# Our physics + 48 rays per 2 ms step against the MuJoCo anchor's pure-C loop, in one run on
# this machine, single thread: prints one JSON object with both figures and the ratios.
# Usage: benches/vs_mujoco.sh [SECONDS_PER_FIGURE]   (run from the repository root)
# The anchor is copied to a temporary folder and pip-installs mujoco into a venv on first use
# ($TMPDIR/insideout-mujoco-venv), as ../shared/anchors/mujoco/README.md describes.
set -euo pipefail
HERE="$(cd "$(dirname "$0")/.." && pwd)"
cd "$HERE"
exec cargo run --release --quiet --bin insideout -- bench --json --vs-mujoco --no-detector \
  --seconds "${1:-1.0}" --mujoco-dir "${MUJOCO_ANCHOR:-$HERE/../shared/anchors/mujoco}"
