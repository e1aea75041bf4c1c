#!/usr/bin/env bash
# Reproduces the published figures: writes docs/benchmarks.md and pictures under docs/img/.
#   bash bench/run_all.sh           full run (about 15 minutes on 2 cores)
#   bash bench/run_all.sh --smoke   seconds-long version (CI): cubes only, 1 seed, to build/
# Needs a build in ./build (bash .ci/setup) and the shared models in ../shared/data/models.
set -euo pipefail
cd "$(dirname "$0")/.."
smoke=0
[ "${1:-}" = "--smoke" ] && smoke=1
b=build/bench
t=build/tools
data="${PCL_ASTAR_SHARED_DATA_DIR:-../shared/data/models}"
if [ "$smoke" = 1 ]; then
  out=build/benchmarks_smoke.md; img=build/img; seeds=1; models=cubes.obj; views=2; randoms=2
else
  out=docs/benchmarks.md; img=docs/img; seeds=10
  models=cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj; views=10; randoms=10
fi
mkdir -p "$img"
tmp="$(mktemp)"
trap 'rm -f "$tmp"' EXIT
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
  echo "## Figure 8: no, limited and full expansion"
  for e in none limited full; do
    echo
    "$b/bench_models" --data "$data" --models "$models" --seeds "$(( seeds < 3 ? seeds : 3 ))" --expand "$e" 2>/dev/null
  done
  echo
  echo "## Figure 9: box tree off (flat scan, the default) and on"
  for tree in 0 1; do
    echo
    "$b/bench_models" --data "$data" --models "$models" --seeds "$(( seeds < 3 ? seeds : 3 ))" --tree "$tree" 2>/dev/null
  done
  echo
  echo "## Figure 10: partial coverage"
  for c in 0.8 0.85 0.9 0.95 0.99 1; do
    echo
    "$b/bench_models" --data "$data" --models "$models" --seeds "$(( seeds < 3 ? seeds : 3 ))" --coverage "$c" 2>/dev/null
  done
  echo
  echo "## epsilon-visibility against exact visibility, and true star-ness"
  echo
  "$b/bench_exact_visibility" --data "$data" --models "$models" --views "$views" --random "$randoms" 2>/dev/null
  echo
  echo "## One query: flat scan and box tree (Google Benchmark)"
  echo
  echo '```'
  if [ "$smoke" = 1 ]; then
    "$b/bench_visibility" --benchmark_filter='points:10000/eps_deg:2/' --benchmark_min_time=0.01 --benchmark_color=false 2>&1 | tail -n 6
  else
    "$b/bench_visibility" --benchmark_min_time=0.2 --benchmark_color=false 2>&1 | tail -n 38
  fi
  echo '```'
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
} > "$tmp"
cp "$tmp" "$out"
echo "wrote $out" >&2
