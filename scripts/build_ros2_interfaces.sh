#!/usr/bin/env bash
# Build the ROS 2 interface packages under src/ that are not on PyPI (controller_manager_msgs,
# the subset pupper_bt's Pupper v3 backend and emulator use) with colcon, from the PyPI wheels of
# ament_cmake and rosidl (the `ros2-build` extra), into build/ros2_interfaces/install.
# pupper_bt finds them there at run time (pupper_bt/ros2/interfaces.py). Idempotent: a stamp
# names the sources' hash. setup.sh all runs it; on a robot with ROS 2 Jazzy nothing is built,
# because the system's controller_manager_msgs already imports.
#   bash scripts/build_ros2_interfaces.sh [PYTHON]     # default .venv/bin/python
set -euo pipefail
cd "$(dirname "$0")/.."

python="${1:-.venv/bin/python}"
out="build/ros2_interfaces"
packages=(controller_manager_msgs)
say() { echo "[ros2-interfaces] $*" >&2; }
fail() {
  echo "error: building the ROS 2 interfaces (${packages[*]}) failed: $1" >&2
  exit 1
}

# Already provided (a sourced system Jazzy, or a venv over it): nothing to build.
if "$python" -c "import controller_manager_msgs.srv" 2>/dev/null; then
  exit 0
fi

stamp="$out/.stamp-$(cat scripts/build_ros2_interfaces.sh \
  $(find "${packages[@]/#/src/}" -type f | sort) | sha1sum | cut -c1-12)"
if [ -f "$stamp" ]; then
  exit 0
fi

command -v cmake >/dev/null 2>&1 || fail "cmake is missing: apt-get install cmake (or run bash scripts/setup.sh all)"
command -v c++ >/dev/null 2>&1 || fail "a C++ compiler is missing: apt-get install build-essential"
prefix="$("$python" -c 'import sys; print(sys.prefix)')"
[ -x "$prefix/bin/colcon" ] || fail "colcon is not installed in $prefix: pip install -e '.[ros2-build]'"
[ -d "$prefix/share/rosidl_default_generators" ] ||
  fail "the rosidl generators are not installed in $prefix: pip install -e '.[ros2-build]'"

# The wheels' CMake exports name the include directories of the Python that built them
# (/opt/python/cp311-cp311/...): point them at this interpreter's headers and numpy's.
py_include="$("$python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
np_include="$("$python" -c 'import numpy; print(numpy.get_include())')" ||
  fail "numpy is not installed in $prefix: pip install -e '.[ros2-build]'"
{ grep -rlZ --include='*.cmake' '/opt/python/cp311-cp311' "$prefix/share" 2>/dev/null || true; } |
  xargs -0 -r sed -i \
    -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#${np_include}#g" \
    -e "s#/opt/python/cp311-cp311/include/python3.11#${py_include}#g"

say "building ${packages[*]} into $out/install (about a minute)"
started=$(date +%s)
rm -rf "$out"
mkdir -p "$out"
export AMENT_PREFIX_PATH="$prefix${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$prefix${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export PATH="$prefix/bin:$PATH"
if ! "$prefix/bin/colcon" --log-base "$out/log" build \
    --base-paths src --packages-select "${packages[@]}" \
    --build-base "$out/build" --install-base "$out/install" \
    --event-handlers console_cohesion- status- summary- \
    --cmake-args -DPython3_EXECUTABLE="$("$python" -c "import sys; print(sys.executable)")" \
    -DBUILD_TESTING=OFF >"$out/colcon.log" 2>&1; then
  fail "see $out/colcon.log"
fi
# Proof that it imports (with the same lookup pupper_bt uses), not just that colcon finished.
PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" "$python" -c \
  "from pupper_bt.ros2.interfaces import controller_manager_srv; controller_manager_srv()" \
  >>"$out/colcon.log" 2>&1 || fail "the built package does not import; see $out/colcon.log"
touch "$stamp"
say "built in $(( $(date +%s) - started )) s"
