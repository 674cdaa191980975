#!/usr/bin/env bash
# colcon for the native-workspace test: the pinned tools/colcon.lock installed with --no-deps into
# build/colcon (never into .venv, whose setuptools stays as requirements.lock pins it), run with
# .venv's Python. Idempotent: keyed on a hash of the lock. Prints the directory to put on PYTHONPATH.
#
#   tools/colcon.sh     # then: PYTHONPATH=$(tools/colcon.sh) .venv/bin/python -m colcon build ...
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
target="$repo/build/colcon"
stamp="$target/.maarco-colcon-stamp"
hash=$(sha256sum "$repo/tools/colcon.lock" | cut -d' ' -f1)

if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$hash" ]; then
  rm -rf "$target"
  mkdir -p "$target"
  if ! "$repo/.venv/bin/python" -m pip install --disable-pip-version-check -q --no-deps --target "$target" \
      -r "$repo/tools/colcon.lock" 2> >(grep -v "^WARNING: Location" >&2); then
    echo "colcon: error: pip could not install tools/colcon.lock (no network to the package index?)" >&2
    exit 1
  fi
  echo "$hash" >"$stamp"
fi
echo "$target"
