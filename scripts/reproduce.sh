#!/usr/bin/env bash
# Set up, build (Release) and regenerate reports/paper/ from scratch by running the code.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
BUILD_DIR=${BUILD_DIR:-build-release}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DVERGENCE_BUILD_TESTS=OFF >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target vergence
"$BUILD_DIR/bin/vergence" reproduce --out reports/paper "$@"
