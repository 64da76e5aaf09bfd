#!/usr/bin/env bash
# Set up, configure, build (RelWithDebInfo: optimised, assertions on) and run every test.
#
#   scripts/test.sh              the normal build in build/
#   scripts/test.sh --sanitize   (or SANITIZE=1) the whole suite built with AddressSanitizer and
#                                UndefinedBehaviorSanitizer in build-asan/ (issue 11 §2)
#   scripts/test.sh --sanitize-ci  (or SANITIZE=ci) the same build, only the io, batch and
#                                command-line suites (what .ci/run runs after the normal one)
#   scripts/test.sh --tsan       (or SANITIZE=thread) ThreadSanitizer in build-tsan/ over the
#                                threaded paths: ParallelFor maps and volumes, probability maps,
#                                validate, the progress line, the batch runner with 2 jobs
# The normal build ends with a short fuzz run (scripts/fuzz.sh): every target's
# committed corpus plus FUZZ_RUNS (default 4000) new inputs each from seed FUZZ_SEED (default 1),
# within FUZZ_SECONDS (default 60) s, in build-asan/ with clang-14 (the sanitized build); FUZZ=0 leaves it out, and
# without clang-14/libFuzzer it says so and is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
SANITIZE=${SANITIZE:-0}
for arg in "$@"; do
  case "$arg" in
    --sanitize) SANITIZE=1 ;;
    --sanitize-ci) SANITIZE=ci ;;
    --tsan) SANITIZE=thread ;;
    *) echo "usage: scripts/test.sh [--sanitize|--sanitize-ci|--tsan]" >&2; exit 2 ;;
  esac
done
bash scripts/setup-deps.sh
JOBS=${JOBS:-$(nproc)}
if [ "$SANITIZE" = 1 ] || [ "$SANITIZE" = ci ]; then
  BUILD_DIR=${BUILD_DIR:-build-asan}
  # The flags, the compiler and why -DEIGEN_MALLOC_ALREADY_ALIGNED=1: scripts/sanitize-config.sh
  # (shared with scripts/fuzz.sh, which builds its targets in the same folder).
  . scripts/sanitize-config.sh
  vergence_configure_asan "$BUILD_DIR"
  if [ "$SANITIZE" = ci ]; then
    # The subset .ci/run runs after the normal suite (the whole sanitized suite would add about
    # 25 minutes of build on 2 cores, and CI already takes 40; reports/reliability.md §2):
    # the parsers, the batch runner and the command line through the instrumented binary,
    # hostile files included.
    suites=(io_test motions_csv_test batch_test cli_test calibrate_cli_test convert_cli_test
            latency_cli_test batch_cli_test progress_cli_test hostile_inputs)
    cmake --build "$BUILD_DIR" -j "$JOBS" --target vergence \
          $(printf '%s\n' "${suites[@]}" | grep -v '^hostile_inputs$')
    label=$(IFS='|'; echo "^(${suites[*]})\$")
    # Left out for time: compare-calibration (vergence and OpenCV calibrations per seed) runs
    # ~70x slower sanitized; this test (three seeds) took 759 s in the whole sanitized run, which
    # would add over 12 minutes to CI; --sanitize runs it (its limit scaled, sanitize-config.sh).
    # calibrate itself stays in (CalibrateCli.*, ProgressCli.Calibrate).
    slow='^ProgressCli\.CompareCalibration$'
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" -L "$label" -E "$slow"
    # Every test executable the project defines (built or not: ctest only knows the built ones).
    skipped=$(cmake --build "$BUILD_DIR" --target help | sed -n 's/^\.\.\. \(.*_test\)$/\1/p' |
              { grep -v -E "$label" || true; } | tr '\n' ' ')
    echo "sanitizers (ASan + UBSan): clean on ${suites[*]}"
    echo "sanitizers: skipped here (scripts/test.sh --sanitize runs them): ${skipped}the" \
         "script checks (NumPy, schemas, VTK, install, real parsers) and" \
         "ProgressCli.CompareCalibration (too slow sanitized)"
    exit 0
  fi
elif [ "$SANITIZE" = thread ]; then
  BUILD_DIR=${BUILD_DIR:-build-tsan}
  flags="-O1 -g -fno-omit-frame-pointer -fsanitize=thread"
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
        -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" \
        -DVERGENCE_PYTHON=OFF -DVERGENCE_BUILD_BENCHMARKS=OFF >/dev/null
  threaded=(util_test stability_test sim_test batch_test batch_cli_test progress_cli_test)
  cmake --build "$BUILD_DIR" -j "$JOBS" --target vergence "${threaded[@]}"
  export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp}
  for t in "${threaded[@]}"; do
    echo "== ThreadSanitizer: $t"
    "$BUILD_DIR/bin/$t" --gtest_brief=1
  done
  # The threaded commands themselves, two threads each.
  v="$BUILD_DIR/bin/vergence"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  "$v" stability-map rig --estimate data/rigs/paper.json --perturb inward=5 --volume \
       --x=-0.3:0.3:21 --y=-0.2:0.2:11 --z 0.5:2:21 --threads 2 --json "$tmp/v.json"
  "$v" simulate-log --true data/calibration/paper_true.json --samples 60 --seed 3 \
       -o "$tmp/log.csv" --nominal-out "$tmp/nominal.json"
  "$v" calibrate --log "$tmp/log.csv" --init "$tmp/nominal.json" -o "$tmp/cal.json" --threads 2
  "$v" stability-map rig --estimate "$tmp/cal.json" --covariance "$tmp/cal.json" --samples 20 \
       --plane xz --at 0 --x=-0.3:0.3:21 --z 0.5:2:21 --model sampled --threads 2 \
       --json "$tmp/p.json"
  "$v" validate --estimate data/rigs/paper.json --perturb inward=7.45 --plane xz --at 0 \
       --x=-0.3:0.5:9 --z=-0.2:0.2:5 --model sampled --samples 4 --offsets 1 --duration 2 \
       --threads 2 --json "$tmp/val.json"
  "$v" batch data/experiments/paper.json --out "$tmp/batch" --jobs 2 -q
  echo "ThreadSanitizer: clean"
  exit 0
else
  BUILD_DIR=${BUILD_DIR:-build}
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" >/dev/null
fi
cmake --build "$BUILD_DIR" -j "$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
if [ "$SANITIZE" = 0 ] && [ "${FUZZ:-1}" != 0 ]; then
  rc=0
  # Repeatable: a fixed seed and a fixed number of new inputs per target (well inside the
  # time limit), so that a test run never fails on what a lucky mutation found this time;
  # the long campaigns (scripts/fuzz.sh 600) search without them.
  FUZZ_SEED=${FUZZ_SEED:-1} FUZZ_RUNS=${FUZZ_RUNS:-4000} JOBS=$JOBS \
    scripts/fuzz.sh "${FUZZ_SECONDS:-60}" || rc=$?
  if [ "$rc" = 77 ]; then
    echo "fuzz: SKIPPED (clang-14 with libFuzzer not installed; see above)" >&2
  elif [ "$rc" != 0 ]; then
    exit "$rc"
  fi
fi
