#!/usr/bin/env bash
# Installs the built project into a temporary prefix, then configures, builds and runs the
# consumer against it, and the examples/ project with them. Usage:
#   run.sh <build dir> <source dir of this consumer> <project source dir>
set -euo pipefail
build="$1"
src="$2"
project="$3"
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

# examples/ as a project of its own against the installed package (COMPONENTS io): the
# large-cloud pipeline must label every point of the bundled sample.
cmake -S "$project/examples" -B "$work/examples" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/examples-configure.log" || { cat "$work/examples-configure.log"; exit 1; }
cmake --build "$work/examples" > "$work/examples-build.log" || { cat "$work/examples-build.log"; exit 1; }
out=$(env -u LD_LIBRARY_PATH "$work/examples/large_cloud_pipeline" "$project/data/box_set.pcd" 2000)
echo "$out"
grep -q "5940 points, subsample 2000, [0-9]* components, [0-9]* guards added by the labelling, 5940 points labelled" <<< "$out"
# Only relative or imported include directories in the exported targets.
if grep -n "INTERFACE_INCLUDE_DIRECTORIES" "$work"/prefix/lib*/cmake/pcl_astar/*Targets.cmake | grep -E '"/|;/'; then
  echo "an exported target names an absolute include directory" >&2
  exit 1
fi
