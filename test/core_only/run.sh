#!/usr/bin/env bash
# Configures, builds and tests pcl_astar_core alone, with PCL made unfindable
# (CMAKE_DISABLE_FIND_PACKAGE_PCL): the core needs Eigen and Qhull only.
# Usage: run.sh <project source dir>
set -euo pipefail
src="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake -S "$src" -B "$work" -DCMAKE_BUILD_TYPE=Release -DPCL_ASTAR_CORE_ONLY=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_PCL=ON > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
cmake --build "$work" -j"$(nproc)" > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
ctest --test-dir "$work" -j"$(nproc)" --output-on-failure | tail -n 3
