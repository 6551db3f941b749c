#!/usr/bin/env bash
# What a user builds (issue 25): a crate outside this workspace that depends on insideout-env
# and on insideout by path, with no [patch] and no Cargo.lock of ours, so Cargo picks the
# newest semver-compatible version of every dependency. Built with -D warnings (a deprecation
# upstream fails here, not in a user's build) in the dev profile a user's `cargo run` uses, and
# run: .ci/downstream/main.rs checks what its 1,000-step loop measures. Then the workspace
# itself, `cargo update`d in a scratch copy, is checked with -D warnings against the same
# newest dependencies (sharing the build directory, so the two resolve and build them once).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
export CARGO_TARGET_DIR="$repo/target/downstream"
export RUSTFLAGS="-D warnings"
mkdir -p "$scratch/user/src"
cp "$repo/.ci/downstream/main.rs" "$scratch/user/src/main.rs"
cat > "$scratch/user/Cargo.toml" <<TOML
[package]
name = "insideout-user"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
insideout-env = { path = "$repo/env" }
insideout = { path = "$repo" }
TOML
start=$SECONDS
(cd "$scratch/user" && cargo run --quiet)
echo "== downstream crate: built and ran in $((SECONDS - start)) s"
start=$SECONDS
mkdir "$scratch/ws"
# The committed tree (what a clean clone holds), not edits in progress.
git -C "$repo" archive HEAD | tar -x -C "$scratch/ws"
(cd "$scratch/ws" && cargo update --quiet && cargo check --quiet --workspace --all-targets)
echo "== workspace against the newest compatible dependencies: checked in $((SECONDS - start)) s"
