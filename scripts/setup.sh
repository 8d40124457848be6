#!/usr/bin/env bash
# Set up everything pupper_bt needs, idempotently: Debian packages, a virtualenv in .venv, the
# package with its extras. `make demo` runs it with "core", `make test` with "all".
#   bash scripts/setup.sh core   # the library and CLI (py_trees, pydantic, requests, numpy)
#   bash scripts/setup.sh all    # + voice, ROS 2, local LLM, web console and test dependencies
set -euo pipefail
cd "$(dirname "$0")/.."

level="${1:-core}"
case "$level" in
  core) extras="test" ;;
  all)  extras="$(python3 scripts/extras.py)" ;;
  *) echo "usage: bash scripts/setup.sh [core|all]" >&2; exit 2 ;;
esac

say() { echo "[setup] $*" >&2; }

# --- Debian packages: Graphviz (pictures), espeak-ng + sox (test speech), PortAudio (microphone),
# chromium (browser tests of the web console).
need_apt=()
command -v dot >/dev/null 2>&1 || need_apt+=(graphviz)
if [ "$level" = all ]; then
  command -v espeak-ng >/dev/null 2>&1 || need_apt+=(espeak-ng)
  command -v sox >/dev/null 2>&1 || need_apt+=(sox)
  # Real English words for bench/bench_spelling.py's false-correction count.
  [ -f /usr/share/dict/american-english ] || need_apt+=(wamerican)
  # llama-cpp-python (the llm-local extra) builds from source.
  command -v cmake >/dev/null 2>&1 || need_apt+=(cmake)
  command -v g++ >/dev/null 2>&1 || need_apt+=(build-essential)
  case "$(ldconfig -p 2>/dev/null)" in *libportaudio.so.2*) ;; *) need_apt+=(libportaudio2) ;; esac
  # The web console's browser tests drive Debian's chromium (Playwright's own download does not work).
  command -v chromium >/dev/null 2>&1 || need_apt+=(chromium)
fi
if [ ${#need_apt[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then sudo=""; elif command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    say "please install these Debian packages as root: ${need_apt[*]}"; exit 1; fi
  say "installing Debian packages: ${need_apt[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${need_apt[@]}" >/dev/null
fi

# --- The virtualenv. Users with a system ROS 2 Jazzy can create it themselves with
# `python3 -m venv --system-site-packages .venv` first; this script then reuses it.
if [ ! -x .venv/bin/python ]; then
  say "creating .venv"
  python3 -m venv .venv
fi

# Re-install only when pyproject.toml or the extras asked for change.
stamp=".venv/.pupper_bt-setup-$(cat pyproject.toml scripts/setup.sh | sha1sum | cut -c1-12)-${extras//,/_}"
if [ ! -f "$stamp" ]; then
  say "installing pupper_bt[$extras] into .venv (first run takes a few minutes)"
  .venv/bin/python -m pip install -q --upgrade pip >/dev/null
  # llama-cpp-python builds from source; the native build segfaulted on this kind of CPU, so build
  # for a generic x86-64 target (see DESIGN.md, section 4).
  export CMAKE_ARGS="${CMAKE_ARGS:--DGGML_NATIVE=OFF -DGGML_AVX512=OFF -DGGML_AMX_INT8=OFF -DGGML_AMX_TILE=OFF}"
  .venv/bin/python -m pip install -q -e ".[$extras]"
  rm -f .venv/.pupper_bt-setup-*
  touch "$stamp"
  say "done"
fi

# --- ROS 2 interface packages that are not on PyPI (controller_manager_msgs), built with colcon
# into build/ros2_interfaces; skipped when the system's ROS 2 provides them. Has its own stamp.
if [ "$level" = all ]; then
  bash scripts/build_ros2_interfaces.sh .venv/bin/python
fi
