#!/usr/bin/env bash
# The compact result database (schema version 5 on, analysis/SCHEMA.md "Compact storage"):
# `hexclimb query --run KEY --json` rebuilds a stored run's whole result, equal to what
# `hexclimb sim --json` prints for the same run, field for field but wall_time_s: for a whole
# pole climb (ground -> pole -> rim -> onto the top: the onto-top plan in its parameters, 145
# stages of statics) and two walks.  The parts stored once are stored once; the views
# stage_metrics and stage_statics give a row per stage and metric.  A truncated file is refused
# by the cheap check on open, a damaged page by --check.
source tests/runner_common.sh "$1"
cat > "$T/c.toml" <<TOML
name = "compact"
scenario = "$ROOT/configs/scenarios/pole_climb.toml"
seed = 9
[set]
"perturb.noise.angle_rad" = 0.0005
[grid]
"contact.friction" = [1.4]
TOML
cat > "$T/w.toml" <<TOML
name = "compact_walk"
scenario = "$ROOT/configs/scenarios/walk.toml"
seed = 9
[set]
"walk.distance" = 0.3
[grid]
"contact.friction" = [0.3, 1.0]
TOML
DB="$T/c.sqlite"
"$HEX" sweep "$T/c.toml" --db "$DB" -j 1 --wall-limit 0 2>/dev/null
"$HEX" sweep "$T/w.toml" --db "$DB" -j 2 --wall-limit 0 2>/dev/null
[ "$(count_runs "$DB")" = 3 ] || fail "3 runs expected"
[ "$(sqlite3 "$DB" 'PRAGMA user_version')" = 7 ] || fail "schema version"

strip_wall() { python3 -c 'import json,sys; d=json.loads(sys.stdin.read()); d.pop("wall_time_s"); print(json.dumps(d))'; }
sqlite3 -separator ' ' "$DB" "SELECT key, seed FROM runs ORDER BY key" > "$T/keys"
while read -r key seed; do
  mapfile -t sets < <(sqlite3 "$DB" "SELECT value FROM json_each((SELECT overrides FROM runs WHERE key = '$key'))")
  scenario=$(sqlite3 "$DB" "SELECT scenario FROM runs WHERE key = '$key'")
  args=(); for s in "${sets[@]}"; do args+=(--set "$s"); done
  "$HEX" sim "$scenario" --seed "$seed" "${args[@]}" --json > "$T/sim.json" 2>/dev/null || true
  "$HEX" query --db "$DB" --run "${key:0:12}" --json > "$T/q.json"
  # The same fields in the same order, each equal (the text of both without wall_time_s).
  [ "$(strip_wall < "$T/sim.json")" = "$(strip_wall < "$T/q.json")" ] ||
    { diff <(strip_wall < "$T/sim.json" | tr ',' '\n') <(strip_wall < "$T/q.json" | tr ',' '\n') | head -5 >&2
      fail "run $key: query --run --json differs from sim --json"; }
done < "$T/keys"
pass "query --run KEY --json equals sim --json (but wall_time_s) for a whole pole climb and two walks"

# What repeats is stored once: one parameter base per sweep, one statics row set per programme.
[ "$(sqlite3 "$DB" 'SELECT count(*) FROM param_bases')" = 2 ] || fail "param_bases: $(sqlite3 "$DB" 'SELECT count(*) FROM param_bases')"
[ "$(sqlite3 "$DB" "SELECT count(*) FROM runs WHERE result_json LIKE '%\"params\":\"@params\"%'")" = 3 ] ||
  fail "the runs' parameters are not stored apart"
n=$(sqlite3 "$DB" "SELECT count(*) FROM stage_statics s JOIN runs r USING (key) WHERE r.manoeuvre = 'pole_climb'")
[ "$n" -gt 100 ] || fail "stage_statics view: $n rows for the whole climb"
[ "$(sqlite3 "$DB" "SELECT count(*) FROM stage_metrics WHERE metric = 'stance_slip_max_m' AND typeof(value) NOT IN ('real', 'null')")" = 0 ] ||
  fail "stage_metrics values are not REAL"
# The per-stage values are REALs in rows of stage_values (version 7), the result keeps placeholders.
n=$(sqlite3 "$DB" "SELECT count(*) FROM stage_values v JOIN runs r USING (key) WHERE r.manoeuvre = 'pole_climb'")
m=$(sqlite3 "$DB" "SELECT count(*) FROM stage_metrics m JOIN runs r USING (key) WHERE r.manoeuvre = 'pole_climb'")
[ "$n" = $(( (m + 31) / 32 )) ] || fail "stage_values: $n rows for the whole climb's $m values (32 a row)"
[ "$(sqlite3 "$DB" "SELECT count(*) FROM runs WHERE result_json LIKE '%\"@stage\"%'")" = 3 ] ||
  fail "the runs' per-stage values are not stored apart"
sqlite3 "$DB" "SELECT m.stage, max(m.value) FROM stage_metrics m JOIN runs r USING (key) WHERE m.metric = 'stance_slip_max_m' GROUP BY m.stage ORDER BY min(m.stage_index)" > "$T/q.out"
[ "$(wc -l < "$T/q.out")" -gt 100 ] || fail "the README's stage_metrics query: $(wc -l < "$T/q.out") stages"
pass "parameters once per sweep, statics once per programme; the views stage_metrics and stage_statics answer SCHEMA.md's queries"

# The cheap check on open: a truncated file is refused by every reader, without --check.
cp "$DB" "$T/t.sqlite"
truncate -s $(( $(stat -c %s "$T/t.sqlite") / 2 )) "$T/t.sqlite"
rc=0; "$HEX" query --db "$T/t.sqlite" "SELECT 1" > /dev/null 2> "$T/t.err" || rc=$?
[ $rc = 2 ] || fail "truncated: exit $rc: $(cat "$T/t.err")"
grep -q "$T/t.sqlite: the database file is damaged (truncated: the file has" "$T/t.err" || fail "truncated: $(cat "$T/t.err")"
pass "a truncated file is refused on open (exit 2, naming what is wrong)"
