#!/usr/bin/env bash
# The Debian package: `cpack -G DEB` of this build, checked with dpkg itself: its control
# fields (name, version, Depends worked out from the libraries the files link), installed
# by dpkg into a scratch root with its own package database (the machine's is not touched;
# dependencies are the machine's own packages, hence --force-depends), then the installed
# binary runs, and loads a library on use from the installed lib folder.
#   deb_test.sh BUILD_DIR
set -euo pipefail
build=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$build" && cpack -G DEB -B "$tmp/pkg" > "$tmp/cpack.log") || { cat "$tmp/cpack.log"; exit 1; }
deb=$(ls "$tmp"/pkg/vergence_*.deb)
[ "$(dpkg-deb -f "$deb" Package)" = vergence ] || { echo "wrong package name"; exit 1; }
version=$(dpkg-deb -f "$deb" Version)
depends=$(dpkg-deb -f "$deb" Depends)
echo "package $deb: version $version"
echo "depends: $depends"
for lib in libopencv-core libnlopt libpng16 libjpeg62-turbo libstdc++6; do
  case "$depends" in *"$lib"*) ;; *) echo "Depends lacks $lib"; exit 1 ;; esac
done
case "$depends" in *imgcodecs*) echo "Depends has OpenCV's image codecs"; exit 1 ;; esac
mkdir -p "$tmp/admin/info" "$tmp/admin/updates" "$tmp/admin/triggers" "$tmp/root"
touch "$tmp/admin/status"
dpkg --force-depends --force-script-chrootless --admindir="$tmp/admin" --instdir="$tmp/root" \
     --log=/dev/null -i "$deb" > "$tmp/dpkg.log" 2>&1 || { cat "$tmp/dpkg.log"; exit 1; }
dpkg --admindir="$tmp/admin" -s vergence | grep -q "^Status: install ok installed"
out=$("$tmp/root/usr/bin/vergence" --version)
[ "$out" = "vergence $version" ] || { echo "installed binary says '$out'"; exit 1; }
"$tmp/root/usr/bin/vergence" calibrate --help > /dev/null
echo "installed from the package: $out"
