#!/usr/bin/env bash
# Adaptive sweep through the binary on the synthetic test engine: -j 1 and -j 2 give the
# same rows; kill -9 during round 3, then resume, gives the rows of an uninterrupted run;
# shards run the initial design, merged, then refined locally = one machine; report and
# query --boundary; a bad [adaptive] table names the key.
source tests/runner_common.sh "$1"
mk() {  # mk NAME DELAY_S
  cat > "$T/$1.toml" <<TOML
name = "$1"
scenario = "$ROOT/tests/data/adaptive/synthetic.toml"
seed = 5
sampler = "adaptive"
[set]
"synthetic.width" = 0.03
"synthetic.delay_s" = $2
[adaptive]
initial = "sobol"
initial_count = 12
budget = 60
batch = 6
boundary_axis = "synthetic.y"
resolution = 0.03
[adaptive.ranges]
"synthetic.x" = { lo = 0.0, hi = 1.0, slices = 4 }
"synthetic.y" = { lo = 0.0, hi = 1.0 }
TOML
  echo "$T/$1.toml"
}
SW=$(mk fast 0)
"$HEX" sweep "$SW" --db "$T/j1.sqlite" -j 1 2>/dev/null
"$HEX" sweep "$SW" --db "$T/j2.sqlite" -j 2 2>/dev/null
same_rows "$T/j1.sqlite" "$T/j2.sqlite" "adaptive sweep: -j 1 and -j 2 give identical rows"
[ "$(sqlite3 "$T/j1.sqlite" 'SELECT count(*) FROM runs WHERE adaptive_round = 0')" = 12 ] || fail "round 0 is not the initial design"

# kill -9 during round 3 (rounds of 6 runs of 0.4 s at -j 1, 2.4 s; the writer commits every second,
# so at least two commits fall inside the round even on a loaded machine)
SL=$(mk slow 0.4)
"$HEX" sweep "$SL" --db "$T/ref.sqlite" -j 2 --wall-limit 0 2>/dev/null
"$HEX" sweep "$SL" --db "$T/k.sqlite" -j 1 --wall-limit 0 2>/dev/null & pid=$!
for _ in $(seq 1 1500); do
  n3=$(sqlite3 -cmd ".timeout 2000" "$T/k.sqlite" "SELECT count(*) FROM runs WHERE adaptive_round = 3" 2>/dev/null || echo 0)  # waits out a commit instead of missing the round
  [ "${n3:-0}" -ge 1 ] && break
  kill -0 $pid 2>/dev/null || fail "sweep ended before round 3 could be interrupted"
  sleep 0.02
done
kill -9 $pid; wait $pid 2>/dev/null || true
n3=$(sqlite3 "$T/k.sqlite" "SELECT count(*) FROM runs WHERE adaptive_round = 3")
[ "$n3" -ge 1 ] && [ "$n3" -lt 6 ] || fail "not killed inside round 3 ($n3 of its 6 runs stored)"
integrity_ok "$T/k.sqlite"
pass "killed with $n3 of round 3's 6 runs stored"
"$HEX" sweep "$SL" --db "$T/k.sqlite" -j 2 --wall-limit 0 2>/dev/null || fail "resume failed"
[ "$(sqlite3 "$T/k.sqlite" 'SELECT count(*) = count(DISTINCT key) FROM runs')" = 1 ] || fail "runs duplicated"
same_rows "$T/ref.sqlite" "$T/k.sqlite" "adaptive sweep killed in round 3 and resumed equals the uninterrupted one"

# Shards for the initial design, merged, then refined on one machine
for k in 0 1 2; do "$HEX" sweep "$SW" --db "$T/shard$k.sqlite" --shard $k/3 -j 1 2>/dev/null; done
[ "$(sqlite3 "$T/shard1.sqlite" 'SELECT count(*), max(adaptive_round) FROM runs')" = "4|0" ] || fail "a shard ran more than its slice of round 0"
"$HEX" merge "$T/merged.sqlite" "$T"/shard?.sqlite > /dev/null
"$HEX" sweep "$SW" --db "$T/merged.sqlite" -j 2 2> "$T/refine.err"
grep -q "12 already stored" "$T/refine.err" || fail "refinement did not reuse the merged initial design: $(tail -2 "$T/refine.err")"
same_rows "$T/j1.sqlite" "$T/merged.sqlite" "initial design in 3 shards, merged, refined locally = one machine"

# Report and query
"$HEX" query --db "$T/j1.sqlite" --boundary --csv > "$T/b.csv"
[ "$(wc -l < "$T/b.csv")" = 5 ] || fail "query --boundary: expected 4 slices: $(cat "$T/b.csv")"
"$HEX" report --db "$T/j1.sqlite" --out "$T/rep" > /dev/null
grep -q 'id="adaptive-boundary"' "$T/rep/index.html" || fail "report has no adaptive boundary figure"
grep -q "runs spent of a budget of 60" "$T/rep/index.html" || fail "report does not state the runs spent"
pass "report draws the boundary and states precision and runs; query --boundary lists the slices"
"$HEX" verify --db "$T/j1.sqlite" --sample 5 > /dev/null || fail "verify of adaptive runs"
pass "verify re-simulates adaptive runs from their rows"

# Bad input names the file and the key
sed 's/^budget = 60/budget = 5/' "$SW" > "$T/bad.toml"
rc=0; "$HEX" sweep "$T/bad.toml" --db "$T/bad.sqlite" 2> "$T/bad.err" || rc=$?
[ $rc -eq 2 ] && grep -q "bad.toml: key 'adaptive.budget': expected at least the initial design's 12 runs" "$T/bad.err" ||
  fail "budget < initial size: $(cat "$T/bad.err")"
pass "budget below the initial design is refused, naming the key"
