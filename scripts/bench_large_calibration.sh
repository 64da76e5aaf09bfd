#!/usr/bin/env bash
# The calibration of whole recordings: writes simulated board recordings once (a 7 x 5 ChArUco
# on the tool, three 1280 x 720 cameras; tests/benchmarks/board_recording_writer.cc) into
# BENCH_DIR (default /tmp/vergence-bench-calibration, kept for the next run; never the
# repository), then times `vergence calibrate --board ... --refine intrinsics` on each with
# /usr/bin/time -v (wall time, CPU time, peak resident memory), best of BENCH_RUNS (default 2)
# runs, on BENCH_THREADS threads (default 2), and prints one line a run and a table row a size
# with the bytes an observation at the peak. BENCH_SOLVER (default auto) picks the solver,
# BENCH_POSES the sizes (tool poses; about 50 observations each).
#
#   scripts/bench_large_calibration.sh [BUILD_DIR]          default build/
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
DIR=${BENCH_DIR:-/tmp/vergence-bench-calibration}
RUNS=${BENCH_RUNS:-2}
THREADS=${BENCH_THREADS:-2}
SOLVER=${BENCH_SOLVER:-auto}
POSES=${BENCH_POSES:-"20000 70000"}
writer="$BUILD/bin/bench_board_recording"
vergence="$BUILD/bin/vergence"
for b in "$writer" "$vergence"; do
  [ -x "$b" ] || { echo "bench_large_calibration: build $b first" >&2; exit 2; }
done
printf '| poses | observations | solver | threads | wall s | user+sys s | peak RSS MB | bytes an observation |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for poses in $POSES; do
  d="$DIR/board$poses"
  if [ ! -f "$d/points.csv" ]; then
    "$writer" "$poses" 3 "$d" >&2
  fi
  obs=$(($(wc -l < "$d/points.csv") - 1))
  best_wall=""; best_line=""
  for run in $(seq "$RUNS"); do
    out="$d/run.txt"
    /usr/bin/time -v "$vergence" calibrate --log "$d/log.csv" --points "$d/points.csv" \
      --board "$d/board.json" --init "$d/init.json" --refine intrinsics --threads "$THREADS" \
      --solver "$SOLVER" -o "$d/cal.json" --report "$d/report.json" -q 2> "$out" > /dev/null
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; print s}' "$out")
    cpu=$(awk -F': ' '/User time/ {u = $2} /System time/ {s = $2} END {print u + s}' "$out")
    rss=$(awk -F': ' '/Maximum resident/ {print $2}' "$out")
    method=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["solver"]["method"])' "$d/report.json")
    echo "run $run: $poses poses, $obs observations, $method, wall $wall s, cpu $cpu s, peak ${rss} KB" >&2
    line=$(awk -v p="$poses" -v o="$obs" -v m="$method" -v t="$THREADS" -v w="$wall" -v c="$cpu" -v r="$rss" \
      'BEGIN {printf "| %d | %d | %s | %d | %.1f | %.1f | %.0f | %.0f |\n", p, o, m, t, w, c, r / 1024, r * 1024 / o}')
    if [ -z "$best_wall" ] || awk -v a="$wall" -v b="$best_wall" 'BEGIN {exit !(a < b)}'; then
      best_wall=$wall; best_line=$line
    fi
  done
  printf '%s\n' "$best_line"
done
