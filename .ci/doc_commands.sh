#!/usr/bin/env bash
# The documented commands, run as a user would type them, so that a renamed flag or a moved
# file breaks CI and not a reader. Every fenced block that follows a `<!-- ci -->` line in
# README.md and docs/guide.md is run: each line of a ```sh block as one command, a ```python
# block as one script (with $INSIDEOUT_PYTHON, else target/py-venv/bin/python where .ci/run
# built the binding; skipped, and said so, when neither has `insideout`). Blocks are marked
# only where every command takes under a minute on two cores after the release build.
#
# Usage: .ci/doc_commands.sh [FILE...]   (default: README.md docs/guide.md)
set -euo pipefail
cd "$(dirname "$0")/.."
files=("$@")
[ ${#files[@]} -gt 0 ] || files=(README.md docs/guide.md)

python="${INSIDEOUT_PYTHON:-}"
if [ -z "$python" ] && [ -x target/py-venv/bin/python ]; then
  python=target/py-venv/bin/python
fi
if [ -n "$python" ] && ! "$python" -c 'import insideout' 2>/dev/null; then
  python=""
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
ran=0
for f in "${files[@]}"; do
  # Split the marked blocks out of the file: one file per block, named N.sh or N.python.
  awk -v out="$work/$(echo "$f" | tr / _)" '
    /^<!-- ci -->[[:space:]]*$/ { marked = 1; next }
    marked && /^```(sh|python)[[:space:]]*$/ { lang = substr($0, 4); gsub(/[[:space:]]/, "", lang);
      n++; file = sprintf("%s.%02d.%s", out, n, lang); inblock = 1; marked = 0; next }
    inblock && /^```[[:space:]]*$/ { inblock = 0; close(file); next }
    inblock { print > file; next }
    { if ($0 !~ /^[[:space:]]*$/) marked = 0 }
  ' "$f"
  found=0
  for block in "$work/$(echo "$f" | tr / _)".*; do
    [ -e "$block" ] || continue
    found=1
    case "$block" in
      *.sh)
        while IFS= read -r line; do
          cmd="${line%%#*}"
          cmd="${cmd%"${cmd##*[![:space:]]}"}"
          [ -n "$cmd" ] || continue
          echo "== $f: $cmd"
          start=$SECONDS
          if ! bash -euo pipefail -c "$cmd" > "$work/out.log" 2>&1; then
            tail -n 30 "$work/out.log"
            echo "FAILED ($f): $cmd" >&2
            exit 1
          fi
          echo "   ok, $((SECONDS - start)) s"
          ran=$((ran + 1))
        done < "$block"
        ;;
      *.python)
        if [ -z "$python" ]; then
          echo "== $f: python block skipped (no interpreter with insideout: set INSIDEOUT_PYTHON)"
          continue
        fi
        echo "== $f: python block ($python)"
        start=$SECONDS
        if ! "$python" "$block" > "$work/out.log" 2>&1; then
          tail -n 30 "$work/out.log"
          echo "FAILED ($f): its python block" >&2
          exit 1
        fi
        echo "   ok, $((SECONDS - start)) s"
        ran=$((ran + 1))
        ;;
    esac
  done
  if [ "$found" = 0 ]; then
    echo "no block of $f is marked <!-- ci -->: nothing of it would be checked" >&2
    exit 1
  fi
done
echo "== documented commands: $ran ran, all passed"
