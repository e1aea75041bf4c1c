#!/usr/bin/env bash
# PCL's own test scans through pcl_astar_decomp with default options: a Markdown table of the
# normal rule the tool chose, guards, seconds and peak memory. Usage:
#   bash bench/scans.sh [scan names...]   (default: all four; needs ./build and /usr/bin/time)
set -euo pipefail
cd "$(dirname "$0")/.."
scans="${PCL_ASTAR_SCANS_DIR:-../shared/data/scans}"
names=("$@")
[ "${#names[@]}" -gt 0 ] || names=(milk.pcd bun0.pcd bunny.pcd table_scene_mug_stereo_textured.pcd)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "| scan | points | normals | rule (why) | guards | seconds (whole run) | peak memory (MB) |"
echo "|---|---|---|---|---|---|---|"
for s in "${names[@]}"; do
  if [ ! -f "$scans/$s" ]; then
    echo "| $s | (not found under $scans) | | | | | |"
    continue
  fi
  /usr/bin/time -f "%e %M" -o "$work/time" build/tools/pcl_astar_decomp "$scans/$s" "$work/o.pcd" \
    -quiet -json "$work/s.json" > /dev/null 2>&1
  read -r wall kb < "$work/time"
  field() { grep -o "\"$1\": [0-9.e+-]*" "$work/s.json" | head -1 | cut -d' ' -f2-; }
  text() { grep -o "\"$1\": \"[^\"]*\"" "$work/s.json" | head -1 | cut -d' ' -f2- | tr -d '"'; }
  echo "| $s | $(field points) | $(text normal_source) | $(text normals) ($(text normal_rule_reason | sed "s/:.*//")) | $(field guards) | $wall | $(( kb / 1024 )) |"
done
