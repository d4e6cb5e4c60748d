#!/usr/bin/env bash
# The main job on the default scenario: builds stamp and runs the ompl_st space-time demo
# (every demo problem planned with STRRT and re-validated independently).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
build="${STAMP_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)" --target ompl_st_demo
"$build/ompl_st/ompl_st_demo" "$@"
