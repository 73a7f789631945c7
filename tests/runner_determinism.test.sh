#!/usr/bin/env bash
# -j1 and -j2 give identical rows and columns; three shards merged equal the unsharded sweep;
# verify passes with -j1 and -j2 and catches a tampered metric (also with a matching digest).
source tests/runner_common.sh "$1"
SW=configs/sweeps/walk_friction.toml

"$HEX" sweep $SW --db "$T/j1.sqlite" -j 1 --wall-limit 0 2>/dev/null
"$HEX" sweep $SW --db "$T/j2.sqlite" -j 2 --wall-limit 0 2>/dev/null
[ "$(count_runs "$T/j1.sqlite")" = 30 ] || fail "expected 30 runs in j1.sqlite"
same_rows "$T/j1.sqlite" "$T/j2.sqlite" "-j 1 and -j 2 give identical rows"
same_columns "$T/j1.sqlite" "$T/j2.sqlite" "-j 1 and -j 2 give the same columns of runs, in the same order"
[ "$(sqlite3 "$T/j1.sqlite" "SELECT count(*) FROM pragma_table_info('runs') WHERE name LIKE 'stage\_%' ESCAPE '\'")" = 0 ] ||
  fail "runs has per-stage columns"
[ "$(sqlite3 "$T/j1.sqlite" "SELECT count(DISTINCT key) FROM stage_metrics")" = 30 ] || fail "not every run has stage_metrics rows"
pass "per-stage values are rows of stage_metrics"
[ "$(sqlite3 "$T/j1.sqlite" "SELECT count(DISTINCT key) FROM stage_statics")" = 30 ] || fail "not every run has stage_statics rows"
pass "every run has its programme's statics per stage (stage_statics)"

for k in 0 1 2; do "$HEX" sweep $SW --db "$T/shard$k.sqlite" -j 2 --shard $k/3 --wall-limit 0 2>/dev/null; done
[ "$(count_runs "$T/shard1.sqlite")" = 10 ] || fail "shard 1/3 should hold 10 runs"
"$HEX" merge "$T/merged.sqlite" "$T/shard0.sqlite" "$T/shard1.sqlite" "$T/shard2.sqlite" > "$T/merge.out"
grep -q "30 run(s) added" "$T/merge.out" || fail "merge output: $(cat "$T/merge.out")"
integrity_ok "$T/merged.sqlite"
same_rows "$T/j1.sqlite" "$T/merged.sqlite" "three shards merged equal the unsharded sweep"
same_columns "$T/j1.sqlite" "$T/merged.sqlite" "three shards merged have the unsharded sweep's columns"
# Merging again adds nothing (de-duplication by key).
"$HEX" merge "$T/merged.sqlite" "$T/shard1.sqlite" | grep -q "0 run(s) added, 10 duplicate" || fail "re-merge duplicated runs"
pass "re-merging a shard adds nothing"

# --max-runs takes the first N runs in canonical order, the same every time.
"$HEX" sweep $SW --db "$T/max.sqlite" -j 2 --max-runs 7 --wall-limit 0 2>/dev/null
[ "$(sqlite3 "$T/max.sqlite" 'SELECT group_concat(run_index) FROM (SELECT run_index FROM runs ORDER BY run_index)')" = 0,1,2,3,4,5,6 ] ||
  fail "--max-runs 7 did not run runs 0..6"
pass "--max-runs runs the first N in canonical order"

"$HEX" verify --db "$T/j1.sqlite" -j 2 > "$T/v.out" || fail "verify -j 2 of a -j 1 database: $(cat "$T/v.out")"
"$HEX" verify --db "$T/j2.sqlite" -j 1 --sample 10 > "$T/v.out" || fail "verify -j 1 of a -j 2 database: $(cat "$T/v.out")"
grep -q "10 run(s) re-simulated" "$T/v.out" || fail "verify --sample 10: $(cat "$T/v.out")"
pass "verify passes with -j 1 and -j 2"

KEY=$(sqlite3 "$T/j1.sqlite" "SELECT key FROM runs ORDER BY key LIMIT 1")
cp "$T/j1.sqlite" "$T/tamper1.sqlite"
sqlite3 "$T/tamper1.sqlite" "UPDATE runs SET slip_total_m = slip_total_m * (1 + 1e-15) + 1e-300 WHERE key = '$KEY'"
if "$HEX" verify --db "$T/tamper1.sqlite" -j 2 > "$T/v.out"; then fail "verify passed a tampered metric"; fi
grep -q "slip_total_m" "$T/v.out" || fail "verify did not name slip_total_m: $(cat "$T/v.out")"
pass "verify detects a tampered metric"

# Tamper metric, result_json and digest consistently: only re-simulation can tell.
cp "$T/j1.sqlite" "$T/tamper2.sqlite"
python3 - "$T/tamper2.sqlite" "$KEY" <<'PY'
import hashlib, json, sqlite3, sys
db = sqlite3.connect(sys.argv[1]); key = sys.argv[2]
(text,) = db.execute("SELECT result_json FROM runs WHERE key = ?", (key,)).fetchone()
r = json.loads(text)
r["torque_peak_nm"]["alpha"] = r["torque_peak_nm"]["alpha"] * 0.5
new = json.dumps(r, separators=(",", ":"))
db.execute("UPDATE runs SET torque_peak_nm_alpha = ?, result_json = ?, digest = ? WHERE key = ?",
           (r["torque_peak_nm"]["alpha"], new, hashlib.sha1(new.encode()).hexdigest(), key))
db.commit()
PY
if "$HEX" verify --db "$T/tamper2.sqlite" -j 1 > "$T/v.out"; then fail "verify passed a tampered metric with matching digest"; fi
grep -q "torque_peak_nm_alpha" "$T/v.out" || fail "verify did not name torque_peak_nm_alpha: $(cat "$T/v.out")"
grep -q "digest" "$T/v.out" || fail "verify did not report the digest: $(cat "$T/v.out")"
pass "verify detects a tampered metric whose digest was made to match"

"$HEX" replay --db "$T/j1.sqlite" --run "${KEY:0:10}" --trace "$T/trace.csv" > "$T/replay.out" || fail "replay: $(cat "$T/replay.out")"
grep -q "reproduces the stored run bit for bit" "$T/replay.out" || fail "replay: $(cat "$T/replay.out")"
[ -s "$T/trace.csv" ] || fail "replay wrote no trace"
pass "replay reproduces a stored run and writes its trace"
