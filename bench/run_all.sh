#!/usr/bin/env bash
# Reproduces the published figures as one raw report, build/benchmarks_report.md, and the
# pictures under docs/img/; docs/benchmarks.md is the curated record they are copied into.
#   bash bench/run_all.sh           full run (about 45 minutes on 2 cores, 30 of them robustness)
#   bash bench/run_all.sh --smoke   seconds-long version (CI): cubes only, 1 seed, to build/
# Needs a build in ./build (bash .ci/setup) and the shared models in ../shared/data/models.
# Installs (Debian, as root) the peers and plotting it runs: python3-open3d (Hidden Point
# Removal, normal orientation), python3-matplotlib (plots), time (peak memory).
set -euo pipefail
cd "$(dirname "$0")/.."
smoke=0
[ "${1:-}" = "--smoke" ] && smoke=1
need=()
for p in python3-open3d python3-matplotlib time; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ "${#need[@]}" -gt 0 ]; then
  echo "[run_all] installing: ${need[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
py=/usr/bin/python3 # Debian's python, for Debian's open3d and matplotlib
b=build/bench
t=build/tools
data="${PCL_ASTAR_SHARED_DATA_DIR:-../shared/data/models}"
if [ "$smoke" = 1 ]; then
  out=build/benchmarks_smoke.md; img=build/img; seeds=1; models=cubes.obj; views=2; randoms=2
  scaling_sizes="10000 30000"; normal_points=20000
else
  out=build/benchmarks_report.md; img=docs/img; seeds=10
  models=cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj; views=10; randoms=10
  scaling_sizes="10000 30000 100000 300000 1000000"; normal_points=50000
fi
mkdir -p "$img"
tmp="$(mktemp)"
work="$(mktemp -d)"
trap 'rm -rf "$tmp" "$work"' EXIT
mkdir -p "$work/hpr" "$work/normals" "$work/scaling"
s3=$(( seeds < 3 ? seeds : 3 ))
{
  echo "# Benchmarks"
  echo
  echo "Produced by \`bash bench/run_all.sh\` on $(date -u +%Y-%m-%d); machine: $(nproc) cores,"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(free -g | awk '/Mem:/ {print $2}') GB,"
  echo "$(uname -sr), $(g++ --version | head -1). Times are wall-clock seconds on all cores."
  echo "The method's choices behind these figures are in docs/decomposition.md and docs/visibility.md."
  echo
  echo "## Table 1 of the paper: guards, lower bound, seconds (limited expansion, $seeds seeds)"
  echo
  "$b/bench_models" --data "$data" --models "$models" --seeds "$seeds" 2>/dev/null
  echo
  echo "The paper reports guards / lower bound of 1.1 to 1.5 on fat models, up to 2.7, and 4.9 on"
  echo "David, and minutes per model (2007, one core). Why our bound is weaker: docs/decomposition.md."
  echo
  echo "## Fewer guards: where guards start, and pooled cover ($seeds seeds)"
  echo
  "$b/bench_refinement" --data "$data" --models "$models" --seeds "$seeds" 2>/dev/null
  echo
  echo "Pool bound: no cover drawn from the refinement's candidates is smaller (docs/decomposition.md)."
  echo
  echo "## Figure 8: no, limited and full expansion"
  for e in none limited full; do
    echo
    "$b/bench_models" --data "$data" --models "$models" --seeds "$s3" --expand "$e" 2>/dev/null | tee "$work/fig8_$e.md"
  done
  echo
  echo "## Figure 9: box tree off (flat scan, the default) and on"
  for tree in 0 1; do
    echo
    "$b/bench_models" --data "$data" --models "$models" --seeds "$s3" --tree "$tree" 2>/dev/null | tee "$work/fig9_$tree.md"
  done
  echo
  echo "## Figure 10: partial coverage"
  for c in 0.8 0.85 0.9 0.95 0.99 1; do
    echo
    "$b/bench_models" --data "$data" --models "$models" --seeds "$s3" --coverage "$c" 2>/dev/null | tee "$work/fig10_$c.md"
  done
  echo
  echo "## Disc and epsilon-visibility against exact visibility, and true star-ness"
  echo
  "$b/bench_exact_visibility" --data "$data" --models "$models" --views "$views" --random "$randoms" --dump "$work/hpr" 2>"$work/exact.log"
  echo
  echo "The same, the decomposition on the paper's epsilon-visibility (-visibility epsilon):"
  echo
  "$b/bench_exact_visibility" --data "$data" --models "$models" --views "$views" --random "$randoms" --visibility epsilon 2>>"$work/exact.log"
  echo
  echo "Components whose guard sees less than half of them truly (from the run above):"
  echo
  echo '```'
  grep '^\[' "$work/exact.log" || echo "(none)"
  echo '```'
  echo
  echo "## The same queries with Hidden Point Removal (Open3D $($py -c 'import open3d; print(open3d.__version__)' 2>/dev/null))"
  echo
  "$py" bench/hpr_compare.py "$work/hpr"
  echo
  echo "## Normals: estimated and oriented, against the face normals and Open3D"
  echo
  "$b/bench_normals" --data "$data" --models "$models" --points "$normal_points" --seeds "$s3" --write "$work/normals" 2>/dev/null
  echo
  echo "### Open3D 0.16 on the same clouds (estimate_normals k = 16, orient_normals_consistent_tangent_plane k = 10)"
  echo
  "$py" bench/open3d_normals.py "$work/normals" 16 10
  echo
  echo "## Robustness: noise, estimated and flipped normals, outliers, density, holes, a simulated scan"
  echo
  if [ "$smoke" = 1 ]; then
    bash bench/robustness.sh --data "$data" --models "$models" --sizes 5000 \
      --cases clean-true,clean-est,noise0.2,flip2,outliers1,scan 2>/dev/null
  else
    bash bench/robustness.sh --data "$data" --models "$models" --sizes 20000,50000 2>/dev/null
  fi
  echo
  echo "## Scaling: armadillo resampled (uniform on the mesh, face normals), default settings"
  echo
  echo "| points | guards | epsilon (deg) | seconds (decomposition) | seconds (whole run) | peak memory (MB) |"
  echo "|---|---|---|---|---|---|"
  echo "points,seconds,peak_mb,guards" > "$work/scaling.csv"
  for n in $scaling_sizes; do
    "$b/pcl_astar_sample_mesh" "$data/armadillo.obj" "$n" "$work/scaling/a.pcd"
    /usr/bin/time -f "%e %M" -o "$work/scaling/time" "$t/pcl_astar_decomp" "$work/scaling/a.pcd" "$work/scaling/o.pcd" -quiet -json "$work/scaling/s.json" > /dev/null
    read -r wall kb < "$work/scaling/time"
    secs=$(grep -o '"total": [0-9.e+-]*' "$work/scaling/s.json" | awk '{print $2}')
    guards=$(grep -o '"guards": [0-9]*' "$work/scaling/s.json" | head -1 | awk '{print $2}')
    eps=$(grep -o '"epsilon_degrees": [0-9.e+-]*' "$work/scaling/s.json" | awk '{printf "%.2f", $2}')
    mb=$(( kb / 1024 ))
    echo "| $n | $guards | $eps | $secs | $wall | $mb |"
    echo "$n,$secs,$mb,$guards" >> "$work/scaling.csv"
  done
  echo
  echo '```'
  "$py" bench/plots.py "$work" "$img" | grep -v '^wrote'
  echo '```'
  echo
  echo "![scaling](img/scaling.png)"
  echo
  echo "Figures 8 to 10 as plots:"
  echo
  echo "![Figure 8](img/fig8.png)"
  echo
  echo "![Figure 9](img/fig9.png)"
  echo
  echo "![Figure 10](img/fig10.png)"
  echo
  echo "## PCL's own test scans, default options"
  echo
  if [ "$smoke" = 1 ]; then
    bash bench/scans.sh milk.pcd bun0.pcd
  else
    bash bench/scans.sh
  fi
  echo
  echo "## One query: flat scan and box tree (Google Benchmark)"
  echo
  echo '```'
  if [ "$smoke" = 1 ]; then
    "$b/bench_visibility" --benchmark_filter='points:10000/eps_deg:2/' --benchmark_min_time=0.01 --benchmark_color=false 2>&1 | tail -n 12
  else
    "$b/bench_visibility" --benchmark_min_time=0.2 --benchmark_color=false 2>&1 | sed -n '/Box tree speedup/,$p'
  fi
  echo '```'
  echo
  echo "## One query from the decomposition's guards: disc and epsilon visibility on the shared models"
  echo
  if [ "$smoke" = 1 ]; then
    "$b/bench_disc_queries" --data "$data" --models "$models" --reps 1 2>/dev/null
  else
    "$b/bench_disc_queries" --data "$data" --models "$models" --reps 5 2>/dev/null
  fi
  echo
  echo "## Pictures"
  echo
  IFS=, read -ra list <<< "$models"
  for m in "${list[@]}"; do
    stem="${m%.*}"
    if [ ! -f "$data/$m" ]; then
      echo "($m not found under $data)"
      echo
      continue
    fi
    "$t/pcl_astar_decomp" "$data/$m" "build/${stem}_astar.pcd" -quiet -seed 1 -png "$img/${stem}.png" > /dev/null
    echo "![$stem](img/${stem}.png)"
    echo
  done
  cat bench/discussion.md
} > "$tmp"
cp "$tmp" "$out"
echo "wrote $out" >&2
