#!/usr/bin/env bash
# Builds the libFuzzer targets of the parsers (tests/fuzz/, issue 11 §1) with clang-14 and
# runs each one: the committed corpus (tests/fuzz/corpus/TARGET/) and its dictionary
# (tests/fuzz/dict/TARGET.dict), then new inputs for SECONDS_PER_TARGET seconds.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     default 10 s, every target
#   FUZZ_RUNS=10000000 scripts/fuzz.sh 600               stop at 10 M executions or 600 s
#   scripts/fuzz.sh 0                                    the committed corpus only, once
#
# The libraries are built with -fsanitize=fuzzer-no-link,address,undefined, the targets with
# -fsanitize=fuzzer,address,undefined, in build-asan/ (FUZZ_BUILD_DIR; the folder of the
# sanitized test suites, scripts/test.sh --sanitize). New inputs go to
# build-asan/corpus/TARGET/ (the committed corpus is read, never written), crashes to
# build-asan/crashes/ (copy one into tests/fuzz/corpus/TARGET/ as a regression case once
# fixed). FUZZ_OUT=DIR puts corpus/, crashes/ and logs/ there instead (a long run beside
# short ones); FUZZ_SKIP_BUILD=1 runs what is built. Prints executions and coverage (cov: edges, ft: features) per target; exits 1 if
# any target found a crash, a leak, a timeout or ran out of memory. Exits 77 (and says why)
# when clang-14 with libFuzzer is not installed (scripts/setup-deps.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-10}
shift $(( $# > 0 ? 1 : 0 ))
BUILD_DIR=${FUZZ_BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}

# One build folder with the sanitized test suites (scripts/sanitize-config.sh: the flags, and
# the probe for clang-14 with libFuzzer).
. scripts/sanitize-config.sh
if ! vergence_asan_compiler >/dev/null; then
  echo "fuzz: SKIPPED: clang-14 with libFuzzer is not available (install clang-14" \
       "libfuzzer-14-dev libclang-rt-14-dev: scripts/setup-deps.sh)" >&2
  exit 77
fi
if [ "${FUZZ_SKIP_BUILD:-0}" != 1 ]; then
  vergence_configure_asan "$BUILD_DIR"
  cmake --build "$BUILD_DIR" -j "$JOBS" --target fuzz_targets
fi
OUT=${FUZZ_OUT:-$BUILD_DIR}

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in tests/fuzz/*_fuzz.cc; do t=$(basename "$f" _fuzz.cc); targets+=("$t"); done
fi
mkdir -p "$OUT/crashes" "$OUT/logs"
failed=()
printf '%-24s %12s %8s %8s %s\n' target executions cov ft result
for t in "${targets[@]}"; do
  bin="$BUILD_DIR/bin/${t}_fuzz"
  seeds="tests/fuzz/corpus/$t"
  work="$OUT/corpus/$t"
  log="$OUT/logs/$t.log"
  mkdir -p "$work"
  args=(-rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 -print_final_stats=1
        -artifact_prefix="$OUT/crashes/$t-")
  [ -f "tests/fuzz/dict/$t.dict" ] && args+=(-dict="tests/fuzz/dict/$t.dict")
  if [ "$SECONDS_PER_TARGET" = 0 ]; then
    args+=(-runs=0)
  else
    args+=(-max_total_time="$SECONDS_PER_TARGET")
    [ -n "${FUZZ_RUNS:-}" ] && args+=(-runs="$FUZZ_RUNS")
    # A fixed seed (with FUZZ_RUNS inside the time limit) makes the run repeatable.
    [ -n "${FUZZ_SEED:-}" ] && args+=(-seed="$FUZZ_SEED")
  fi
  result=ok
  "$bin" "${args[@]}" "$work" "$seeds" >"$log" 2>&1 || result="FAILED (see $log)"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  printf '%-24s %12s %8s %8s %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$result"
  if [ "$result" != ok ]; then
    failed+=("$t")
    grep -m1 -A12 -E 'ERROR: |FUZZ_CHECK|==ERROR|runtime error|deadly signal' "$log" >&2 || tail -20 "$log" >&2
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs in $OUT/crashes/)" >&2
  exit 1
fi
echo "fuzz: ${#targets[@]} targets clean"
