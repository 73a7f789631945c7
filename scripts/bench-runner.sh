#!/usr/bin/env bash
# Runner scaling benchmark: walk_bench.toml on 1 and 2 threads into fresh databases;
# prints runs/hour, the 2-thread speedup and the share of time spent in database
# write transactions.
#   scripts/bench-runner.sh [build/hexclimb] [configs/sweeps/walk_bench.toml] [repeats]
# With repeats > 1 (e.g. 3 on a shared, noisy machine) every figure is the median.
#
# The write share is `hexclimb sweep`'s own figure: wall time of the writer thread
# inside its write transactions over the wall time of the run loop (the same interval
# the transactions fall in; process start-up, planning and the database's creation
# and final checkpoint are outside both).  On 2 threads with 2 cores the writer also
# waits for a core while the workers run, so the 2-thread share overstates the CPU the
# writes take from the runs.
set -euo pipefail
HEX=${1:-build/hexclimb}
SW=${2:-configs/sweeps/walk_bench.toml}
REPEATS=${3:-1}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
declare -A wall write loop runs
for r in $(seq 1 "$REPEATS"); do
  for j in 1 2; do
    rm -f "$T/j$j.sqlite" "$T/j$j.sqlite-wal" "$T/j$j.sqlite-shm"
    start=$(date +%s.%N)
    "$HEX" sweep "$SW" --db "$T/j$j.sqlite" -j $j --wall-limit 0 2> "$T/j$j.err"
    end=$(date +%s.%N)
    line=$(grep -E "^sweep [0-9]+: .* run now" "$T/j$j.err")
    runs[$j]=$(echo "$line" | sed -E 's/^sweep [0-9]+: ([0-9]+) run now.*/\1/')
    write[$j,$r]=$(echo "$line" | sed -E 's/.*database writes ([0-9.]+) s of.*/\1/')
    loop[$j,$r]=$(echo "$line" | sed -E 's/.*database writes [0-9.]+ s of ([0-9.]+) s.*/\1/')
    wall[$j,$r]=$(echo "$end - $start" | bc -l)
  done
  cmp <(sqlite3 "$T/j1.sqlite" "SELECT key, digest FROM runs ORDER BY key") \
      <(sqlite3 "$T/j2.sqlite" "SELECT key, digest FROM runs ORDER BY key") || { echo "bench: -j1 and -j2 digests differ" >&2; exit 1; }
done
for j in 1 2; do
  w=$(for r in $(seq 1 "$REPEATS"); do echo "${wall[$j,$r]}"; done | median)
  wr=$(for r in $(seq 1 "$REPEATS"); do echo "${write[$j,$r]}"; done | median)
  pct=$(for r in $(seq 1 "$REPEATS"); do echo "100 * ${write[$j,$r]} / ${loop[$j,$r]}" | bc -l; done | median)
  wall[$j]=$w
  printf 'threads %d: %d runs in %.2f s (%.0f runs/hour), database writes %.3f s = %.2f %% of the run loop\n' \
    $j "${runs[$j]}" "$w" "$(echo "${runs[$j]} * 3600 / $w" | bc -l)" "$wr" "$pct"
done
speedup=$(for r in $(seq 1 "$REPEATS"); do echo "${wall[1,$r]} / ${wall[2,$r]}" | bc -l; done | median)
printf 'speedup 2 threads vs 1: %.2fx (identical digests)%s\n' "$speedup" \
  "$([ "$REPEATS" -gt 1 ] && echo ", medians of $REPEATS" || true)"
