#!/usr/bin/env bash
# Builds stamp (warnings are errors) and runs every test: the Release build (all layers, the installed-package consumer
# project) and an ASan + UBSan build of the ompl_st tests, including the 100-seed planner stress test.
# STAMP_TSAN=1 adds a ThreadSanitizer build of the tests of the threaded paths (about ten minutes on
# two cores; not run by default).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc)"
"$root/scripts/setup.sh"

build="${STAMP_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSTAMP_WARNINGS_AS_ERRORS=ON
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs"

if [ "${STAMP_SKIP_SANITIZERS:-0}" != "1" ]; then
  asan="${build}-asan"
  cmake -S "$root" -B "$asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTAMP_SANITIZE=address,undefined \
        -DSTAMP_OMPL_ST_ONLY=ON -DSTAMP_BUILD_BENCHMARKS=OFF -DSTAMP_WARNINGS_AS_ERRORS=ON
  cmake --build "$asan" -j"$jobs"
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir "$asan" --output-on-failure -j"$jobs"
fi

if [ "${STAMP_TSAN:-0}" = "1" ]; then
  # The work shared among threads: the pool, the scene copies, the shared motion checks, the
  # keyframe rows in copies of the world, the validator's stretches and whole plans on 1, 2
  # and 3 threads.
  tsan="${build}-tsan"
  cmake -S "$root" -B "$tsan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTAMP_SANITIZE=thread \
        -DSTAMP_BUILD_BENCHMARKS=OFF -DSTAMP_WARNINGS_AS_ERRORS=ON
  cmake --build "$tsan" -j"$jobs" --target tamp_tests scene_tests ompl_st_tests keyframes_tests
  export TSAN_OPTIONS="halt_on_error=1"
  "$tsan/tests/ompl_st_tests" --gtest_filter='*ParallelChecks*'
  "$tsan/tests/scene_tests" --gtest_filter='SceneCopy.*'
  "$tsan/tests/keyframes_tests" --gtest_filter='KeyframeSolver.CopiesOfTheWorldGiveTheSameKeyframes'
  "$tsan/tests/tamp_tests" \
    --gtest_filter='WorkerPool.*:Planner.SamePlanOnAnyNumberOfThreads:PlanValidator.ThreadsGiveTheOneThreadReport'
fi
