#!/usr/bin/env bash
# Builds the libFuzzer targets of the parsers of user text (tests/fuzz/) with clang-14 and
# runs each one: the committed corpus (tests/fuzz/corpus/TARGET/) and its dictionary
# (tests/fuzz/dict/TARGET.dict), then new inputs for SECONDS_PER_TARGET seconds.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     default 10 s, every target
#   FUZZ_RUNS=10000000 scripts/fuzz.sh 600               stop at 10 M executions or 600 s
#   scripts/fuzz.sh 0                                    the committed corpus only, once
#   FUZZ_REPORT=1 FUZZ_MERGE=1 FUZZ_RUNS=10000000 nice -n 19 scripts/fuzz.sh 300
#                                                        a long run that updates the report
#                                                        and the committed corpora
#
# The libraries are built with -fsanitize=fuzzer-no-link,address,undefined, the targets with
# -fsanitize=fuzzer,address,undefined, in build-asan/ (FUZZ_BUILD_DIR; the folder of the
# sanitized test suites, scripts/test.sh --sanitize). New inputs go to
# build-asan/corpus/TARGET/ (the committed corpus is read, and written only by FUZZ_MERGE=1),
# crashes to build-asan/crashes/ (copy one into tests/fuzz/corpus/TARGET/ as a regression case
# once fixed). FUZZ_OUT=DIR puts corpus/, crashes/ and logs/ there instead (a long run beside
# short ones); FUZZ_SKIP_BUILD=1 runs what is built. Prints executions and coverage (cov:
# edges, ft: features) per target; exits 1 if any target found a crash, a leak, a timeout or
# ran out of memory. Exits 77 (and says why) when clang-14 with libFuzzer is not installed
# (scripts/setup-deps.sh installs it).
#
# FUZZ_MERGE=1: after each target's run, minimises its committed corpus with libFuzzer's
# -merge=1: the named files (seeds from data/ and the tests, regression-* inputs) are kept, and
# of the hash-named inputs (committed or found in this run) only those that add coverage to
# them are kept.
# FUZZ_REPORT=1: writes this run's rows (per target: executions, seconds, cov, ft, corpus
# files, committed files, crashes, what stopped it, and the run's date, commit and niceness)
# into the table of reports/reliability.md between the lines <!-- fuzz-table:begin --> and
# <!-- fuzz-table:end --> (FUZZ_REPORT_FILE), atomically: the rows of the targets run replace
# theirs, the other targets' rows stay (a long run may cover the targets over several days).
# Neither is done unless asked (scripts/test.sh asks for neither).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-10}
shift $(( $# > 0 ? 1 : 0 ))
BUILD_DIR=${FUZZ_BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}
REPORT_FILE=${FUZZ_REPORT_FILE:-reports/reliability.md}
if [ "${FUZZ_REPORT:-0}" = 1 ]; then
  for m in begin end; do
    if ! grep -qx "<!-- fuzz-table:$m -->" "$REPORT_FILE"; then
      echo "fuzz: $REPORT_FILE has no line '<!-- fuzz-table:$m -->' (FUZZ_REPORT=1)" >&2
      exit 2
    fi
  done
fi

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

# Files in a folder (0 when it does not exist).
count_files() { find "$1" -maxdepth 1 -type f 2>/dev/null | wc -l; }

# merge_corpus TARGET BIN WORK: the committed corpus of TARGET minimised with -merge=1 (see
# above). Replaces tests/fuzz/corpus/TARGET/ only when the merge succeeded.
merge_corpus() {
  local t=$1 bin=$2 work=$3 seeds="tests/fuzz/corpus/$1" tmp f
  tmp=$(mktemp -d "$OUT/merge-$t.XXXXXX")
  for f in "$seeds"/*; do
    [ -f "$f" ] || continue
    [[ $(basename "$f") =~ ^[0-9a-f]{40}$ ]] || cp "$f" "$tmp/"
  done
  if ! "$bin" -merge=1 -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 \
       "$tmp" "$seeds" "$work" >"$OUT/logs/$t.merge.log" 2>&1; then
    echo "fuzz: $t: the merge failed (see $OUT/logs/$t.merge.log); corpus left as it was" >&2
    rm -rf "$tmp"
    return 1
  fi
  find "$seeds" -maxdepth 1 -type f -regextype posix-extended -regex '.*/[0-9a-f]{40}' -delete
  find "$tmp" -maxdepth 1 -type f -regextype posix-extended -regex '.*/[0-9a-f]{40}' \
       -exec cp {} "$seeds/" \;
  rm -rf "$tmp"
}

# The commit of the code under test, taken before the run (commits made while it runs are not
# in its binaries); changes to that code not committed are said (not the report or corpora).
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if ! git diff --quiet HEAD -- src tests/fuzz/*.cc tests/fuzz/*.h tests/fuzz/CMakeLists.txt \
     tests/fuzz/dict scripts 2>/dev/null; then
  commit+=" with uncommitted changes"
fi

mkdir -p "$OUT/crashes" "$OUT/logs"
run_at=$(date -u '+%Y-%m-%d %H:%M UTC')
failed=()
rows=()
printf '%-24s %12s %8s %8s %8s %8s %s\n' target executions seconds cov ft corpus result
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
  crashes_before=$(find "$OUT/crashes" -maxdepth 1 -type f -name "$t-*" | wc -l)
  start=$SECONDS
  "$bin" "${args[@]}" "$work" "$seeds" >"$log" 2>&1 || result="FAILED (see $log)"
  elapsed=$((SECONDS - start))
  crashes=$(( $(find "$OUT/crashes" -maxdepth 1 -type f -name "$t-*" | wc -l) - crashes_before ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  corpus=$(count_files "$work")
  committed=$(count_files "$seeds")
  if [ "$result" = ok ] && [ "${FUZZ_MERGE:-0}" = 1 ]; then
    merge_corpus "$t" "$bin" "$work" || result="FAILED (merge: see $OUT/logs/$t.merge.log)"
    committed=$(count_files "$seeds")
  fi
  printf '%-24s %12s %8s %8s %8s %8s %s\n' "$t" "${execs:-?}" "$elapsed" "${cov:-?}" "${ft:-?}" \
    "$corpus" "$result"
  # What ended the run: a finding, the execution limit, the time limit (or the corpus only).
  if [ "$result" != ok ] || [ "$crashes" -gt 0 ]; then
    stopped="a finding"
  elif [ "$SECONDS_PER_TARGET" = 0 ]; then
    stopped="the corpus only"
  elif [ -n "${FUZZ_RUNS:-}" ] && [ "${execs:-0}" -ge "$FUZZ_RUNS" ]; then
    stopped="$FUZZ_RUNS executions"
  else
    stopped="the $SECONDS_PER_TARGET s limit"
  fi
  rows+=("| \`$t\` | ${execs:-?} | $elapsed | ${cov:-?} | ${ft:-?} | $corpus | $committed | $crashes | $stopped | $run_at, $commit, nice $(nice) |")
  if [ "$result" != ok ]; then
    failed+=("$t")
    grep -m1 -A12 -E 'ERROR: |FUZZ_CHECK|==ERROR|runtime error|deadly signal' "$log" >&2 || tail -20 "$log" >&2
  fi
done

if [ "${FUZZ_REPORT:-0}" = 1 ]; then
  # One row per target: this run's rows replace those of the same targets, the rows of targets
  # not run now stay as their own runs wrote them (each row says its run), sorted by target.
  cpu=$(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo | head -1)
  table=$(mktemp "$REPORT_FILE.XXXXXX")
  chmod --reference="$REPORT_FILE" "$table"
  ran=$(printf '| `%s` |\n' "${targets[@]}")
  {
    echo "Written by \`scripts/fuzz.sh\` (\`FUZZ_REPORT=1\`), one row per target: the target's" \
         "latest such run, one target at a time on this machine ($(nproc) cores," \
         "${cpu:-CPU unknown}), its date, commit and niceness in the last column. \"seconds\":" \
         "the target's wall time (its corpus read, then new inputs; the merge not counted);" \
         "\"corpus\": inputs in the run's corpus at its end; \"committed\": files in" \
         "\`tests/fuzz/corpus/TARGET/\` after the run (minimised with \`-merge=1\` when the run" \
         "merged: \`FUZZ_MERGE=1\`); \"crashes\": crash, leak, timeout and out-of-memory inputs" \
         "the run found; \"stopped by\": what ended it (the execution limit, the time limit or a" \
         "finding)."
    echo
    echo "| target | executions | seconds | cov (edges) | ft (features) | corpus | committed | crashes | stopped by | run |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    {
      sed -n '/^<!-- fuzz-table:begin -->$/,/^<!-- fuzz-table:end -->$/p' "$REPORT_FILE" |
        grep '^| `' | grep -vF "$ran" || true
      printf '%s\n' "${rows[@]}"
    } | LC_ALL=C sort
  } >"$table.rows"
  awk -v rows="$table.rows" '
    $0 == "<!-- fuzz-table:begin -->" { print; while ((getline line < rows) > 0) print line; skip = 1; next }
    $0 == "<!-- fuzz-table:end -->" { skip = 0 }
    !skip { print }' "$REPORT_FILE" >"$table"
  rm -f "$table.rows"
  mv "$table" "$REPORT_FILE"
  echo "fuzz: table written to $REPORT_FILE"
fi

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs in $OUT/crashes/)" >&2
  exit 1
fi
echo "fuzz: ${#targets[@]} targets clean"
