#!/usr/bin/env bash
# Installs the Debian packages vergence needs that are missing. Idempotent and quiet
# when everything is present. Run as root (or with sudo available) on Debian 12.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libceres-dev libnlopt-dev libnlopt-cxx-dev
  libboost-math-dev  # Boost.Math (header-only): the planner's gamma and normal quantiles
  libopencv-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  python3 python3-numpy python3-jsonschema  # schema tests of the JSON outputs
  parallel slurm-wlm  # batch tests: GNU parallel shards, a private single-node Slurm
  zsh  # completion test: the generated zsh script run by zsh itself
  python3-vtk9  # .vti volumes read back by VTK's own reader
  # Python module (python/, import vergence) and its pytest suite and example notebook
  python3-dev pybind11-dev python3-pybind11 python3-pytest python3-matplotlib
  jupyter-nbconvert python3-ipykernel
  # rig formats of other tools (vergence convert): YAML, XML, and the real parsers the
  # interop tests check against (OpenCV's FileStorage, ROS camera_calibration_parsers)
  libyaml-cpp-dev libtinyxml2-dev python3-opencv python3-yaml
  python3-camera-calibration-parsers libcamera-calibration-parsers-dev
  # recordings: ROS 1 bag chunks (bz2, lz4) and the real ROS 1 writer of the test bags
  libbz2-dev liblz4-dev python3-rosbag python3-tf2-msgs python3-sensor-msgs python3-geometry-msgs
  # fuzzing (scripts/fuzz.sh, and the short corpus run in scripts/test.sh)
  clang-14 libfuzzer-14-dev libclang-rt-14-dev
  # recordings (src/vergence/recording): MCAP chunks, rosbag2 SQLite; the lz4 command writes
  # the LZ4-framed chunks of the test recordings
  libzstd-dev liblz4-dev libsqlite3-dev lz4
  # boards (src/vergence/board): AprilTag families for AprilTag grids and their detector
  libapriltag-dev
  # the interactive HTML pages' browser test: headless Chromium driven by Selenium
  chromium chromium-driver python3-selenium
)
# Node.js writes the MCAP test recordings (@mcap/core, tests/recording/node): Debian's nodejs
# and npm only where the commands are missing (a Node.js already there brings its own npm,
# which Debian's npm would conflict with).
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "setup-deps: done"
fi
# Plotly's minified bundle (pinned), which the library inlines into the HTML pages it writes
# (src/vergence/report/CMakeLists.txt embeds it): needed to configure the build.
plotly_dir="$(cd "$(dirname "$0")/.." && pwd)/src/vergence/report/plotly"
if [ ! -d "$plotly_dir/node_modules" ] || [ "$plotly_dir/package-lock.json" -nt "$plotly_dir/node_modules" ]; then
  echo "setup-deps: npm ci in src/vergence/report/plotly"
  npm ci --prefix "$plotly_dir" --no-audit --no-fund >/dev/null
  touch "$plotly_dir/node_modules"
fi
# The pinned npm packages of the test recordings, when absent or older than the lock file.
node_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/recording/node"
if [ ! -d "$node_dir/node_modules" ] || [ "$node_dir/package-lock.json" -nt "$node_dir/node_modules" ]; then
  echo "setup-deps: npm ci in tests/recording/node"
  npm ci --prefix "$node_dir" --no-audit --no-fund >/dev/null
  touch "$node_dir/node_modules"
fi
