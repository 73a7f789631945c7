#!/usr/bin/env bash
# Runner scaling benchmark: walk_bench.toml on 1 and 2 threads into fresh databases;
# prints runs/hour, the 2-thread speedup and the fraction of wall time spent in
# database write transactions.
#   scripts/bench-runner.sh [build/hexclimb] [configs/sweeps/walk_bench.toml]
set -euo pipefail
HEX=${1:-build/hexclimb}
SW=${2:-configs/sweeps/walk_bench.toml}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
declare -A wall write runs
for j in 1 2; do
  start=$(date +%s.%N)
  "$HEX" sweep "$SW" --db "$T/j$j.sqlite" -j $j --wall-limit 0 2> "$T/j$j.err"
  end=$(date +%s.%N)
  line=$(grep -E "^sweep [0-9]+: .* run now" "$T/j$j.err")
  runs[$j]=$(echo "$line" | sed -E 's/^sweep [0-9]+: ([0-9]+) run now.*/\1/')
  write[$j]=$(echo "$line" | sed -E 's/.*database writes ([0-9.]+) s of.*/\1/')
  wall[$j]=$(echo "$end - $start" | bc -l)
done
cmp <(sqlite3 "$T/j1.sqlite" "SELECT key, digest FROM runs ORDER BY key") \
    <(sqlite3 "$T/j2.sqlite" "SELECT key, digest FROM runs ORDER BY key") || { echo "bench: -j1 and -j2 digests differ" >&2; exit 1; }
for j in 1 2; do
  printf 'threads %d: %d runs in %.2f s (%.0f runs/hour), database writes %.3f s = %.2f %% of wall time\n' \
    $j "${runs[$j]}" "${wall[$j]}" "$(echo "${runs[$j]} * 3600 / ${wall[$j]}" | bc -l)" "${write[$j]}" \
    "$(echo "100 * ${write[$j]} / ${wall[$j]}" | bc -l)"
done
printf 'speedup 2 threads vs 1: %.2fx (identical digests)\n' "$(echo "${wall[1]} / ${wall[2]}" | bc -l)"
