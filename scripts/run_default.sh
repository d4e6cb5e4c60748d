#!/usr/bin/env bash
# The main job on the default scenario: builds stamp and plans the wall (36 bricks in running
# bond) with 4 mobile manipulators, writing plan.json, trajectories.csv, schedule.svg and
# report.html into $STAMP_OUT (default: stamp_out/wall). Extra arguments go to `stamp plan`,
# e.g. --seed 3 or --method fixed-time.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
build="${STAMP_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)" --target stamp
"$build/tamp/stamp" plan wall --robots 4 --out "${STAMP_OUT:-stamp_out/wall}" "$@"
