#!/usr/bin/env bash
# The robustness benchmark with Open3D beside it: bench_robustness on the shared models, then
# Open3D's normal estimation and orientation on the same x-y-z-only clouds, and bench_robustness's
# table with Open3D's outward fractions and seconds beside ours.
#   bash bench/robustness.sh [bench_robustness options...]
#   e.g. bash bench/robustness.sh --models cubes.obj --sizes 5000 --cases clean-true,noise0.2,scan
# Needs a build in ./build (target bench_robustness) and python3-open3d (Debian's /usr/bin/python3;
# without it, our table alone).
set -euo pipefail
cd "$(dirname "$0")/.."
py=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
data="${PCL_ASTAR_SHARED_DATA_DIR:-../shared/data/models}"
build/bench/bench_robustness --data "$data" "$@" --dump "$work" > "$work/ours.md"
if ! "$py" -c 'import open3d' 2>/dev/null; then
  cat "$work/ours.md"
  echo
  echo "(python3-open3d is not installed: no Open3D columns)"
  exit 0
fi
grep -v '^|' "$work/ours.md" | sed '/^$/d'
echo
echo "Open3D 0.16 on the same x-y-z-only clouds (estimate_normals KNN 16, then"
echo "orient_normals_consistent_tangent_plane 10): its outward fraction, the same up to one global"
echo "flip (Open3D chooses no outward sign), and its seconds, beside ours."
echo
"$py" bench/open3d_orientation.py "$work" "$work/ours.md" 16 10 2>/dev/null
