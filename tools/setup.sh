#!/usr/bin/env bash
# One idempotent set-up of the MAARCO digital twin: .venv with pinned ROS 2 Jazzy wheels, the
# maarco_msgs interface package built into it, and the three Python packages installed editable.
# Run again with nothing changed, it only checks a stamp and an import (a few seconds).
#
#   tools/setup.sh            # uses $PYTHON, else python3.11, python3.12, python3
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv="$repo/.venv"
stamp="$venv/.maarco-setup-stamp"

started=$SECONDS
fail() { echo "setup: error: $*" >&2; exit 1; }
say() { echo "setup: [$((SECONDS - started)) s] $*"; }

pick_python() {
  local candidate
  for candidate in "${PYTHON:-}" python3.11 python3.12 python3; do
    [ -n "$candidate" ] || continue
    command -v "$candidate" >/dev/null 2>&1 && { echo "$candidate"; return; }
  done
  fail "no Python found; install CPython 3.11 or 3.12 or set PYTHON=/path/to/python3.11"
}

# Everything that, when it changes, makes the set-up run again.
inputs_hash() {
  (cd "$repo" && cat requirements.lock tools/setup.sh maarco_msgs/CMakeLists.txt \
    maarco_msgs/package.xml maarco_msgs/msg/*.msg tools/tf2_msgs/CMakeLists.txt tools/tf2_msgs/package.xml \
    tools/tf2_msgs/msg/*.msg \
    maarco_sim/setup.py maarco_control/setup.py maarco_bringup_scripts/setup.py) | sha256sum | cut -d' ' -f1
}

check_ready() {
  AMENT_PREFIX_PATH="$venv" "$venv/bin/python" -c \
    "import rclpy, maarco_msgs.msg, tf2_msgs.msg, maarco_sim, maarco_control, maarco_bringup_scripts" 2>/dev/null
}

if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$(inputs_hash)" ] && check_ready; then
  say "ready (.venv up to date)"
  exit 0
fi

python=$(pick_python)
version=$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
case "$version" in
  3.11|3.12) ;;
  *) fail "$python is Python $version; the ROS 2 Jazzy wheels pinned here need CPython 3.11 (or 3.12)" ;;
esac
[ "$(uname -m)" = "x86_64" ] || fail "the ROS 2 Jazzy wheels exist for x86_64 Linux only (this is $(uname -m))"

if [ ! -x "$venv/bin/python" ]; then
  say "creating .venv with $python (Python $version)"
  "$python" -m venv "$venv" || fail "could not create $venv (is the venv module installed?)"
fi

say "installing pinned packages (requirements.lock)"
# --no-compile, and the byte-compiling done below beside the interface builds instead (on both
# cores): it is about a third of pip's time. Not left to first use: with PYTHONDONTWRITEBYTECODE
# set (as on these machines) every process would compile numpy, scipy and ROS again at import.
if ! "$venv/bin/python" -m pip install --disable-pip-version-check -q --no-compile -r "$repo/requirements.lock" \
    2> >(grep -v "^WARNING: Location" >&2); then
  fail "pip could not install requirements.lock: no network to the package index, or a pinned version is not served for Python $version"
fi

# The exported CMake targets of the message wheels carry the include paths of the machine that
# built them; point them at this venv's Python and numpy headers so rosidl packages configure.
say "pointing the wheels' CMake exports at this venv's headers"
"$venv/bin/python" - "$venv" <<'PY'
import pathlib, re, sys, sysconfig
import numpy
venv = pathlib.Path(sys.argv[1])
py_include = sysconfig.get_paths()["include"]
np_include = numpy.get_include()
baked_py = re.compile(r"/opt/python/cp3\d+-cp3\d+/include/python3\.\d+")
baked_np = re.compile(r"/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include")
for path in venv.glob("share/*/cmake/*Export*.cmake"):
    text = path.read_text()
    fixed = baked_py.sub(py_include, baked_np.sub(np_include, text))
    if fixed != text:
        path.write_text(fixed)
PY

# build_interfaces NAME SOURCE_DIR: an ament_cmake interface package built and installed into .venv.
build_interfaces() {
  local name=$1 source=$2 dir="$repo/build/$1"
  say "building $name into .venv"
  rm -rf "$dir"
  mkdir -p "$dir"
  if ! (cd "$dir" && export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv" PATH="$venv/bin:$PATH" &&
        cmake "$source" -DCMAKE_INSTALL_PREFIX="$venv" -DPython3_EXECUTABLE="$venv/bin/python" \
          -DBUILD_TESTING=OFF &&
        make -j"$(nproc)" && make install) >"$dir/build.log" 2>&1; then
    tail -n 30 "$dir/build.log" >&2
    fail "the $name build failed (full log: $dir/build.log); is cmake >= 3.8 and a C/C++ compiler installed?"
  fi
}

# The two interface packages build at once (their cmake configure steps are single-threaded), and
# the installed packages are byte-compiled meanwhile.
say "byte-compiling the installed packages"
site_packages=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
("$venv/bin/python" -m compileall -q -j 0 "$site_packages" >/dev/null 2>&1 || true) &  # (a few files are not 3.11)
builds=($!)
build_interfaces maarco_msgs "$repo/maarco_msgs" &
builds+=($!)
# tf2_msgs/msg/TFMessage (for /tf, /tf_static): the wheels have none; a ROS install brings its own.
if ! AMENT_PREFIX_PATH="$venv" "$venv/bin/python" -c "import tf2_msgs.msg" 2>/dev/null ||
    [ -f "$venv/share/tf2_msgs/.maarco-built" ]; then
  (build_interfaces tf2_msgs "$repo/tools/tf2_msgs" && touch "$venv/share/tf2_msgs/.maarco-built") &
  builds+=($!)  # (the marker file: ours, rebuilt when its sources change)
fi
for build in "${builds[@]}"; do
  wait "$build" || exit 1  # (the failed build said why)
done

say "installing maarco_sim, maarco_control, maarco_bringup_scripts (editable)"
"$venv/bin/python" -m pip install --disable-pip-version-check -q --no-build-isolation --no-deps \
  -e "$repo/maarco_sim" -e "$repo/maarco_control" -e "$repo/maarco_bringup_scripts" \
  2> >(grep -v "^WARNING: Location" >&2) || fail "could not install the three Python packages"

"$venv/bin/python" -m compileall -q "$repo/maarco_sim" "$repo/maarco_control" "$repo/maarco_bringup_scripts" \
  >/dev/null 2>&1 || true  # the project's own modules too (recompiled in memory once edited)
check_ready || fail "set-up finished but 'import rclpy, maarco_msgs.msg' fails in .venv"
inputs_hash >"$stamp"
say "ready: .venv has ROS 2 Jazzy (rclpy), maarco_msgs and the MAARCO packages"
