#!/usr/bin/env bash
# Does the order the points are stored in change the decomposition? For each shared model and
# data/comb.pcd, pcl_astar_decomp's own output cloud (the points with the normals it used) is
# written as x y z + normals and as x y z only, each also shuffled (numpy seed 1); all four
# are decomposed with the default options, and the labels (points matched by position) and
# the guards of each stored / shuffled pair compared. A Markdown table on stdout, progress on
# stderr. Usage:
#   bash bench/point_order.sh [clouds or meshes...]   (default: every .obj and .ply of the
#                                                      shared models, and data/comb.pcd;
#                                                      a minute or two on 2 cores)
# Needs a build in ./build, the shared models in ../shared/data/models (or
# $PCL_ASTAR_SHARED_DATA_DIR), and Debian's python3-numpy.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${PCL_ASTAR_SHARED_DATA_DIR:-../shared/data/models}"
tool=build/tools/pcl_astar_decomp
py=/usr/bin/python3 # Debian's python, for Debian's numpy
helpers=bench/pcd_tools.py
"$py" -c 'import numpy' 2> /dev/null \
  || { echo "[point_order] needs the Debian package python3-numpy (apt-get install python3-numpy)" >&2; exit 1; }
[ -x "$tool" ] || { echo "[point_order] no $tool: build first (bash .ci/setup)" >&2; exit 1; }
inputs=("$@")
if [ "${#inputs[@]}" -eq 0 ]; then
  for f in "$data"/*.obj "$data"/*.ply data/comb.pcd; do [ -f "$f" ] && inputs+=("$f"); done
fi
[ "${#inputs[@]}" -gt 0 ] || { echo "[point_order] no input found" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
say() { echo "[point_order] $*" >&2; }
decomp() { # decomp IN OUT GUARDS: default options, the log kept for a failure
  "$tool" "$1" "$2" -guards "$3" -quiet > /dev/null 2> "$2.log" \
    || { say "pcl_astar_decomp failed on $1:"; cat "$2.log" >&2; exit 1; }
}
echo "| model | normals | points | labels that differ | guards equal |"
echo "|---|---|---|---|---|"
for f in "${inputs[@]}"; do
  n="$(basename "${f%.*}")"
  w="$work/$n"
  say "$n: its points and normals from pcl_astar_decomp"
  decomp "$f" "${w}_src.pcd" "${w}_src_g.pcd"
  "$py" "$helpers" split "${w}_src.pcd" "$w" 1
  for v in n xyz; do
    [ "$v" = n ] && what=given || what=estimated
    say "$n, normals $what: stored and shuffled"
    decomp "${w}_$v.pcd" "${w}_${v}_o.pcd" "${w}_${v}_g.pcd"
    decomp "${w}_${v}_shuf.pcd" "${w}_${v}_shuf_o.pcd" "${w}_${v}_shuf_g.pcd"
    cmp="$("$py" "$helpers" compare "${w}_${v}_o.pcd" "${w}_${v}_shuf_o.pcd" \
      "${w}_${v}_g.pcd" "${w}_${v}_shuf_g.pcd")"
    read -r _ points _ differ _ guards <<< "$cmp"
    echo "| $n | $what | $points | $differ | $guards |"
  done
done
