#!/usr/bin/env bash
# Normals written by PCL's own command-line tools, through pcl_astar_decomp: for each shared
# model, its vertices as x y z, normals from `pcl_normal_estimation -k 16` and from
# `pcl_mls_smoothing -radius R` (R = 3 x the median nearest-neighbour spacing of the
# vertices), each decomposed with the default options and with -normals orient. A Markdown
# table on stdout (guards of both, the rule the default chose and why, the JSON's sign_check
# figures, the labels that differ between the two runs, the guards with the mesh's own
# normals); progress on stderr. Usage:
#   bash bench/pcl_tool_normals.sh [model files...]   (default: every .obj and .ply of the
#                                                      shared models; a minute or two on 2 cores)
# Needs a build in ./build, the shared models in ../shared/data/models (or
# $PCL_ASTAR_SHARED_DATA_DIR), and Debian's pcl-tools, python3-numpy and python3-open3d.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${PCL_ASTAR_SHARED_DATA_DIR:-../shared/data/models}"
tool=build/tools/pcl_astar_decomp
py=/usr/bin/python3 # Debian's python, for Debian's numpy and open3d
helpers=bench/pcd_tools.py
need=()
command -v pcl_normal_estimation > /dev/null && command -v pcl_mls_smoothing > /dev/null || need+=(pcl-tools)
"$py" -c 'import numpy' 2> /dev/null || need+=(python3-numpy)
"$py" -c 'import open3d' 2> /dev/null || need+=(python3-open3d)
if [ "${#need[@]}" -gt 0 ]; then
  echo "[pcl_tool_normals] needs the Debian packages: ${need[*]} (apt-get install ${need[*]})" >&2
  exit 1
fi
[ -x "$tool" ] || { echo "[pcl_tool_normals] no $tool: build first (bash .ci/setup)" >&2; exit 1; }
models=("$@")
if [ "${#models[@]}" -eq 0 ]; then
  for f in "$data"/*.obj "$data"/*.ply; do [ -f "$f" ] && models+=("$f"); done
fi
[ "${#models[@]}" -gt 0 ] || { echo "[pcl_tool_normals] no .obj or .ply under $data" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
say() { echo "[pcl_tool_normals] $*" >&2; }
names=()
for f in "${models[@]}"; do
  n="$(basename "${f%.*}")"
  names+=("$n")
  w="$work/$n"
  say "$n: the mesh (its vertices, and the guards with its own normals)"
  "$tool" "$f" "${w}_mesh.pcd" -quiet -json "${w}_mesh.json" > /dev/null 2> "${w}_mesh.log" \
    || { say "$n: pcl_astar_decomp failed on the mesh:"; cat "${w}_mesh.log" >&2; exit 1; }
  xyz="$("$py" "$helpers" xyz "${w}_mesh.pcd" "${w}_xyz.pcd")"
  read -r _ points _ spacing <<< "$xyz"
  radius="$(awk -v s="$spacing" 'BEGIN { printf "%.9g", 3 * s }')"
  say "$n: $points vertices, median spacing $spacing; pcl_normal_estimation -k 16"
  pcl_normal_estimation "${w}_xyz.pcd" "${w}_ne.pcd" -k 16 > "${w}_ne.log" 2>&1 \
    || echo "pcl_normal_estimation failed (exit $?)" > "${w}_ne.why"
  say "$n: pcl_mls_smoothing -radius $radius"
  timeout 600 pcl_mls_smoothing "${w}_xyz.pcd" "${w}_mls.pcd" -radius "$radius" > "${w}_mls.log" 2>&1 \
    || echo "pcl_mls_smoothing failed (exit $?)" > "${w}_mls.why"
  for s in ne mls; do
    [ -f "${w}_$s.why" ] && { say "$n: $(cat "${w}_$s.why")"; continue; }
    say "$n $s: $("$py" "$helpers" info "${w}_$s.pcd"); decomposing by default and with -normals orient"
    "$tool" "${w}_$s.pcd" "${w}_${s}_def.pcd" -quiet -json "${w}_${s}_def.json" > /dev/null 2> "${w}_${s}_def.log" \
      || { say "$n $s: pcl_astar_decomp failed:"; cat "${w}_${s}_def.log" >&2; exit 1; }
    "$tool" "${w}_$s.pcd" "${w}_${s}_ori.pcd" -quiet -normals orient -json "${w}_${s}_ori.json" > /dev/null 2> "${w}_${s}_ori.log" \
      || { say "$n $s -normals orient: pcl_astar_decomp failed:"; cat "${w}_${s}_ori.log" >&2; exit 1; }
  done
done
"$py" "$helpers" normals-table "$work" "${names[@]}"
