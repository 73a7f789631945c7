#!/usr/bin/env bash
# Result databases at scale (issue 38): size per run, and the time and memory of the commands that
# read or merge a database of N runs (default 100 000), built with the synthetic engine
# (experiments/runner/synthetic_engine.hpp) carrying a realistic payload: the result of a real
# whole pole climb (its parameters with the onto-top plan, 543 stage metrics, 180 stages of
# statics), its numbers varied per run, its statics one of 4 programmes.  The database is built
# as SHARDS shard databases (default 10) merged into one, as on a cluster.
#   bench/db_scale.sh [BUILD_DIR] [N] [SHARDS] [REAL]
# REAL = 1 also sweeps bench/db_real.toml (20 real whole climbs, ~4 s each) for the size on real runs.
# Prints one line per figure; the work directory is removed at the end (KEEP=1 keeps it).
set -euo pipefail
BUILD=${1:-build}; N=${2:-100000}; SHARDS=${3:-10}; REAL=${4:-0}
HEX=$(realpath "$BUILD/hexclimb")
ROOT=$(pwd)
W=$(mktemp -d /tmp/hexclimb-db-bench-XXXXXX)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$W"' EXIT
timed() {  # timed LABEL COMMAND...: wall time [s] and peak resident memory [MB] of the command
  local label=$1; shift
  /usr/bin/time -f "%e %M" -o "$W/time" "$@" > "$W/out" 2> "$W/err" || { cat "$W/err" >&2; exit 1; }
  read -r s kb < "$W/time"
  printf '%-44s %8.2f s  %7.1f MB resident\n' "$label" "$s" "$(echo "$kb / 1024" | bc -l)"
}
kb_per_run() { echo "scale=2; $(stat -c %s "$1") / 1024 / $2" | bc; }

"$HEX" sim configs/scenarios/pole_climb.toml --seed 1 --set perturb.noise.angle_rad=0.0005 --json > "$W/payload.json" || true
cat > "$W/synthetic.toml" <<TOML
engine = "synthetic"
payload = "payload.json"
[synthetic]
width = 0.1
TOML
reps=$(( N / 1000 )); [ $reps -ge 1 ] || reps=1
cat > "$W/sweep.toml" <<TOML
name = "db_scale"
scenario = "synthetic.toml"
seed = 38
replicates = $reps
[grid]
"synthetic.x" = { start = 0.0, stop = 1.0, count = 20 }
"synthetic.y" = { start = 0.0, stop = 1.0, count = 50 }
TOML
total=$(( 1000 * reps ))
echo "db_scale: $total runs (20 x 50 points x $reps replicates) in $SHARDS shards, payload $(stat -c %s "$W/payload.json") bytes of JSON"
start=$(date +%s.%N)
for k in $(seq 0 $(( SHARDS - 1 ))); do
  "$HEX" sweep "$W/sweep.toml" --db "$W/shard$k.sqlite" -j 2 --shard $k/$SHARDS --wall-limit 0 2> "$W/sweep$k.err" ||
    { cat "$W/sweep$k.err" >&2; exit 1; }
done
printf '%-44s %8.2f s\n' "sweep (synthetic, all shards, -j 2)" "$(echo "$(date +%s.%N) - $start" | bc)"
printf '%-44s %8s KB\n' "size per run (a shard)" "$(kb_per_run "$W/shard0.sqlite" $(( total / SHARDS )))"
shards=(); for k in $(seq 0 $(( SHARDS - 1 ))); do shards+=("$W/shard$k.sqlite"); done
timed "merge of $SHARDS shards" "$HEX" merge "$W/all.sqlite" "${shards[@]}"
printf '%-44s %8s KB  (%s MB)\n' "size per run (merged)" "$(kb_per_run "$W/all.sqlite" $total)" "$(( $(stat -c %s "$W/all.sqlite") / 1000000 ))"
timed "open for reading (query \"SELECT 1\")" "$HEX" query --db "$W/all.sqlite" "SELECT 1"
timed "open with --check (PRAGMA quick_check)" "$HEX" query --db "$W/all.sqlite" --check "SELECT 1"
timed "query --feasibility synthetic.x synthetic.y" "$HEX" query --db "$W/all.sqlite" --feasibility synthetic.x synthetic.y
timed "query --summary" "$HEX" query --db "$W/all.sqlite" --summary
timed "query: stage_metrics max per stage (view)" "$HEX" query --db "$W/all.sqlite" \
  "SELECT stage, max(value) FROM stage_metrics WHERE metric = 'stance_slip_max_m' GROUP BY stage"
timed "query: the same, the view's rows first (CTE)" "$HEX" query --db "$W/all.sqlite" \
  "WITH m AS MATERIALIZED (SELECT stage, value FROM stage_metrics WHERE metric = 'stance_slip_max_m') SELECT stage, max(value) FROM m GROUP BY stage"
timed "query: stage_metrics max (view, no GROUP BY)" "$HEX" query --db "$W/all.sqlite" \
  "SELECT max(value) FROM stage_metrics WHERE metric = 'stance_slip_max_m'"
timed "query --run KEY --json" "$HEX" query --db "$W/all.sqlite" --run "$(sqlite3 "$W/all.sqlite" 'SELECT key FROM runs LIMIT 1')" --json
timed "report --views 0" "$HEX" report --db "$W/all.sqlite" --out "$W/report" --views 0
timed "verify --sample 100 (full check included)" "$HEX" verify --db "$W/all.sqlite" --sample 100 -j 2

if [ "$REAL" = 1 ]; then
  mkdir -p "$W/real"
  cp bench/db_real.toml "$W/real/"
  sed -i "s#^scenario = .*#scenario = \"$ROOT/configs/scenarios/pole_climb.toml\"#" "$W/real/db_real.toml"
  start=$(date +%s.%N)
  "$HEX" sweep "$W/real/db_real.toml" --db "$W/real/real.sqlite" -j 2 --wall-limit 0 2>/dev/null
  printf '%-44s %8.2f s\n' "sweep of 20 real whole climbs (-j 2)" "$(echo "$(date +%s.%N) - $start" | bc)"
  sqlite3 "$W/real/real.sqlite" "PRAGMA journal_mode=DELETE; VACUUM" > /dev/null
  # Marginal size: the file less an empty database of the same schema (one run of it kept).
  cp "$W/real/real.sqlite" "$W/real/one.sqlite"
  sqlite3 "$W/real/one.sqlite" "DELETE FROM runs WHERE rowid > (SELECT min(rowid) FROM runs); DELETE FROM run_parts WHERE key NOT IN (SELECT key FROM runs); DELETE FROM stage_values WHERE key NOT IN (SELECT key FROM runs); DELETE FROM torque_peaks WHERE key NOT IN (SELECT key FROM runs); DELETE FROM events WHERE key NOT IN (SELECT key FROM runs); DELETE FROM sweep_runs WHERE key NOT IN (SELECT key FROM runs); VACUUM"
  printf '%-44s %8s KB  (file %s KB, marginal of 19 runs)\n' "size per run, 20 real whole climbs" \
    "$(echo "scale=2; ($(stat -c %s "$W/real/real.sqlite") - $(stat -c %s "$W/real/one.sqlite")) / 1024 / 19" | bc)" \
    "$(( $(stat -c %s "$W/real/real.sqlite") / 1024 ))"
  # By table and index (pages of SQLite's dbstat, a table's indexes with it), the same marginal.
  by_table() { sqlite3 "$1" "SELECT coalesce((SELECT tbl_name FROM sqlite_schema s WHERE s.name = d.name), d.name), sum(pgsize) FROM dbstat d GROUP BY 1"; }
  join -t '|' -a 1 -e 0 -o 0,1.2,2.2 <(by_table "$W/real/real.sqlite" | sort) <(by_table "$W/real/one.sqlite" | sort) |
    awk -F'|' '{ kb = ($2 - $3) / 1024 / 19; if (kb >= 0.05) printf "  %-42s %8.2f KB\n", $1, kb }' | sort -k2 -n -r
fi
