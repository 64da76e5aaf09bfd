#!/usr/bin/env bash
# Reading speed of the MCAP reader on one core: writes two large MCAP files with @mcap/core
# (tests/recording/make_bench_mcap.mjs: 640x480 mono8 images in uncompressed chunks, real JPEG
# CompressedImages in zstd chunks; BENCH_MB megabytes of messages each, default 600) into
# BENCH_DIR (default /tmp/vergence-bench-recording, kept for the next run; never the
# repository), then reads every message of each, pinned to CPU 0, from the page cache:
#   cat FILE > /dev/null          the floor
#   bench_recording_read FILE     vergence (recording::OpenContainer), with its peak RSS
#   node read_mcap.mjs FILE       @mcap/core's McapStreamReader under Node.js, with its peak RSS
# Best of BENCH_RUNS (default 3) runs each. reports/benchmarks.md records the figures.
#
#   scripts/bench_recording.sh [BUILD_DIR]          default build/
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
DIR=${BENCH_DIR:-/tmp/vergence-bench-recording}
MB=${BENCH_MB:-600}
RUNS=${BENCH_RUNS:-3}
bin="$BUILD/bin/bench_recording_read"
[ -x "$bin" ] || { echo "bench_recording: build $bin first (cmake --build $BUILD --target bench_recording_read)" >&2; exit 2; }
if [ ! -f "$DIR/jpeg_zstd.mcap" ]; then
  node tests/recording/make_bench_mcap.mjs "$DIR" "$MB"
fi
best() { sort -g | head -1; }
# Runs a command pinned to CPU 0 (util-linux's taskset is not everywhere; Python is).
pin=(/usr/bin/python3 -c 'import os, sys; os.sched_setaffinity(0, {0}); os.execvp(sys.argv[1], sys.argv[1:])')
for name in uncompressed jpeg_zstd; do
  file="$DIR/$name.mcap"
  size=$(stat -c %s "$file")
  cat "$file" > /dev/null
  cat_s=(); ours=(); node_s=()
  for _ in $(seq "$RUNS"); do
    cat_s+=("$("${pin[@]}" bash -c 'TIMEFORMAT=%R; { time cat "$0" > /dev/null; } 2>&1' "$file")")
    ours+=("$("${pin[@]}" "$bin" "$file" | sed -n 's/.*"seconds": \([0-9.]*\).*/\1/p')")
    node_s+=("$("${pin[@]}" node tests/recording/read_mcap.mjs "$file" | sed -n 's/.*"seconds":\([0-9.]*\).*/\1/p')")
  done
  messages=$("$bin" "$file" | sed -n 's/.*"messages": \([0-9]*\).*/\1/p')
  # Peak RSS from runs without the pinning wrapper (whose Python would be the peak).
  rss_ours=$( { /usr/bin/time -f "%M" "$bin" "$file" > /dev/null; } 2>&1 )
  rss_node=$( { /usr/bin/time -f "%M" node tests/recording/read_mcap.mjs "$file" > /dev/null; } 2>&1 )
  c=$(printf '%s\n' "${cat_s[@]}" | best)
  o=$(printf '%s\n' "${ours[@]}" | sort -g | head -1)
  n=$(printf '%s\n' "${node_s[@]}" | sort -g | head -1)
  mbps() { awk -v s="$1" -v b="$size" 'BEGIN { printf "%.0f", b / 1e6 / s }'; }
  rss() { awk -v k="$1" 'BEGIN { printf "%.0f", k / 1024 }'; }
  printf '%s: %.0f MB, %s messages\n' "$name.mcap" "$(awk -v b="$size" 'BEGIN{print b/1e6}')" "$messages"
  printf '  %-22s %8s s %7s MB/s\n' "cat > /dev/null" "$c" "$(mbps "$c")"
  printf '  %-22s %8s s %7s MB/s  peak RSS %s MB\n' vergence "$o" "$(mbps "$o")" "$(rss "$rss_ours")"
  printf '  %-22s %8s s %7s MB/s  peak RSS %s MB\n' "@mcap/core (Node.js)" "$n" "$(mbps "$n")" "$(rss "$rss_node")"
done
