#!/usr/bin/env bash
# Our physics + 48 rays per 2 ms step, and the env's frames, against MuJoCo's pure-C loop on the
# same scene, in one run on this machine, single thread: prints one JSON object with both sides'
# figures and the ratios. benches/mujoco/README.md says what is compared and what it needs
# (Python 3 and a C compiler; the first run pip-installs the pinned mujoco into target/).
# Usage: benches/vs_mujoco.sh [SECONDS_PER_FIGURE]   (from anywhere in the repository)
set -euo pipefail
cd "$(dirname "$0")/.."
exec cargo run --release --quiet --bin insideout -- bench --json --vs-mujoco --no-detector \
  --seconds "${1:-1.0}"
