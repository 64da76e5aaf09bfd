#!/usr/bin/env bash
# The installed tree and the CMake package, as a user would use them: `cmake --install` of
# this build into a scratch root (DESTDIR), the installed binary (and a library it loads on
# use, from the installed lib folder), then examples/consumer configured with
# find_package(vergence) against that tree, built and run; its numbers must equal the
# installed CLI's on the same map.
#   consumer_test.sh BUILD_DIR SOURCE_DIR [LINKER_FLAGS]
# LINKER_FLAGS: the build's own (a sanitized build's libraries need the consumer linked with
# the sanitizer runtime first).
set -euo pipefail
build=$1
src=$2
linker_flags=${3:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
DESTDIR="$tmp/root" cmake --install "$build" > "$tmp/install.log"
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
root="$tmp/root$prefix"
for f in bin/vergence lib/libvergence_util.so lib/libvergence_cli_calibration.so \
         include/vergence/stability/map.h lib/cmake/vergence/vergenceConfig.cmake \
         lib/cmake/vergence/vergenceTargets.cmake; do
  [ -e "$root/$f" ] || { echo "not installed: $f"; exit 1; }
done
"$root/bin/vergence" --version
"$root/bin/vergence" calibrate --help > /dev/null  # loads cli_calibration from $root/lib
cmake -S "$src/examples/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$root" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXE_LINKER_FLAGS="$linker_flags" > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
rig="$src/data/rigs/paper.json"
got=$("$tmp/consumer/stable_fraction" "$rig" 1.yaw=30)
echo "consumer: $got"
want=$("$root/bin/vergence" stability-map rig --estimate "$rig" --perturb 1.yaw=30 --plane xz \
       --at 0 --x=-0.5:0.5:101 --z 0.5:3:101 --json - |
       /usr/bin/python3 -c 'import json, sys; d = json.load(sys.stdin)
print("points %d valid %d stable %d" % (d["points"], d["valid_points"], d["stable_points"]))')
echo "cli:      $want"
case "$got" in
  "$want stable_fraction "*) ;;
  *) echo "the consumer and the CLI disagree"; exit 1 ;;
esac
# Bad input: exit 2 and the library's message naming the file.
set +e
"$tmp/consumer/stable_fraction" "$tmp/missing.json" 2> "$tmp/err.txt"
code=$?
set -e
[ "$code" -eq 2 ] && grep -q "missing.json" "$tmp/err.txt" || { echo "bad input: exit $code"; cat "$tmp/err.txt"; exit 1; }
echo "installed package OK"
