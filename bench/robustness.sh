#!/usr/bin/env bash
# The robustness benchmark with Open3D beside it: bench_robustness on the shared models (its
# own table), then Open3D's normal estimation and orientation on the same x-y-z-only clouds, and
# one table with our guards and outward fraction beside Open3D's.
#   bash bench/robustness.sh [bench_robustness options...]
#   e.g. bash bench/robustness.sh --models cubes.obj --sizes 5000 --cases clean-true,noise0.2,scan
# Needs a build in ./build (target bench_robustness) and python3-open3d (Debian's /usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
py=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
data="${PCL_ASTAR_SHARED_DATA_DIR:-../shared/data/models}"
build/bench/bench_robustness --data "$data" "$@" --dump "$work" > "$work/ours.md"
cat "$work/ours.md"
echo
echo "Our outward normals beside Open3D's (estimate_normals KNN 16, orient_normals_consistent_tangent_plane 10) on the same clouds:"
echo
"$py" bench/open3d_orientation.py "$work" "$work/ours.md" 16 10 2>/dev/null
