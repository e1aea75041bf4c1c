#!/usr/bin/env bash
# Installs the built project into a temporary prefix, then configures, builds and runs the
# consumer against it. Usage: run.sh <build dir> <source dir of this consumer>
set -euo pipefail
build="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/share/pcl_astar/package.xml"
test -x "$work/prefix/bin/pcl_astar_decomp"
# The installed tools run as installed: no LD_LIBRARY_PATH (an install RPATH finds the library).
env -u LD_LIBRARY_PATH "$work/prefix/bin/pcl_astar_decomp" -h > /dev/null
env -u LD_LIBRARY_PATH "$work/prefix/bin/pcl_astar_visible" -h > /dev/null
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
env -u LD_LIBRARY_PATH "$work/build/consumer"
