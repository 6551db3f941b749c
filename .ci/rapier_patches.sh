#!/usr/bin/env bash
# The rapier fork as a patch series (issue 25): vendor/patches/*.patch, applied in order to the
# published rapier3d 0.36.1 (fetched by Cargo from crates.io into its registry cache, and its
# SHA-256 checked against the one recorded below and in vendor/patches/README.md), must give
# vendor/rapier3d exactly. Then the fork's own tests of its patch run (tests/insideout_patch.rs).
#
#   .ci/rapier_patches.sh          check (CI)
#   .ci/rapier_patches.sh --write  regenerate vendor/patches/*.patch from vendor/rapier3d
#
# vendor/rapier3d is the source of truth: edit it, then --write, and commit both.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
version="0.36.1"
sha256="033e2edc815d61ab97bd74ed5d1cbea5ebe575218774a7cfedbd3551f0033317"
# Each patch and the files it owns; every file that differs from the published crate must be
# in exactly one.
groups=(
  "0001-licence:LICENSE"
  "0002-package-name:Cargo.toml Cargo.lock"
  "0003-multibody:src/dynamics/joint/multibody_joint/multibody.rs"
  "0004-forward-kinematics-skip:src/pipeline/physics_pipeline/substep.rs"
  "0005-solver-buffers:src/dynamics/solver/mod.rs src/dynamics/solver/staged_island_solver/helpers.rs src/dynamics/solver/interaction_groups.rs"
  "0006-free-multibody-path:src/dynamics/solver/staged_island_solver/init.rs src/dynamics/solver/staged_island_solver/worker.rs"
  "0007-test-switches:src/lib.rs src/insideout_patch.rs"
  "0008-tests:tests/insideout_patch.rs tests/insideout/scene.rs tests/insideout/stock_snapshot.bin"
)
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

# The published crate, through Cargo (which checks it against the index's checksum).
mkdir -p "$scratch/fetch/src"
printf '[package]\nname = "fetch"\nversion = "0.0.0"\nedition = "2024"\n[dependencies]\nrapier3d = "=%s"\n' \
  "$version" > "$scratch/fetch/Cargo.toml"
echo 'fn main() {}' > "$scratch/fetch/src/main.rs"
(cd "$scratch/fetch" && cargo fetch --quiet)
crate=$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/rapier3d-"$version".crate | head -1)
echo "$sha256  $crate" | sha256sum --check --quiet
mkdir "$scratch/stock"
tar xzf "$crate" -C "$scratch/stock" --strip-components=1
rm -f "$scratch/stock/.cargo_vcs_info.json"

git_() { git -C "$scratch/stock" -c user.name=ci -c user.email=ci@invalid "$@"; }

if [[ "${1:-}" == "--write" ]]; then
  git_ init --quiet && git_ add -A && git_ commit --quiet -m stock
  find "$scratch/stock" -mindepth 1 -maxdepth 1 ! -name .git -exec rm -rf {} +
  cp -a "$repo/vendor/rapier3d/." "$scratch/stock/"
  git_ add -A
  changed=$(git_ diff --cached --name-only)
  owned=""
  rm -f "$repo"/vendor/patches/*.patch
  for g in "${groups[@]}"; do
    name="${g%%:*}"; files="${g#*:}"
    # shellcheck disable=SC2086
    git_ diff --cached --binary --full-index -- $files > "$repo/vendor/patches/$name.patch"
    owned="$owned $files"
  done
  for f in $changed; do
    [[ " $owned " == *" $f "* ]] || { echo "error: $f differs from the published crate but is in no patch: add it to a group in $0" >&2; exit 1; }
  done
  echo "wrote $(ls "$repo"/vendor/patches/*.patch | wc -l) patches for $(echo "$changed" | wc -l) files"
  exit 0
fi

for p in "$repo"/vendor/patches/*.patch; do
  (cd "$scratch/stock" && git apply --whitespace=nowarn "$p") \
    || { echo "error: $(basename "$p") does not apply to the published rapier3d $version" >&2; exit 1; }
done
if ! diff -r "$scratch/stock" "$repo/vendor/rapier3d" > "$scratch/diff"; then
  head -40 "$scratch/diff" >&2
  echo "error: the patch series and vendor/rapier3d differ: run .ci/rapier_patches.sh --write" >&2
  exit 1
fi
echo "== rapier patch series: $(ls "$repo"/vendor/patches/*.patch | wc -l) patches on the published rapier3d $version give vendor/rapier3d"
