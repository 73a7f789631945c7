#!/usr/bin/env bash
# Sweeps with design = true (docs/design-sweeps.md), end to end on a short rim climb at two radii:
# the designs table (r 0.12: no clean design, its run unreachable at stage design with the binding
# constraint in its detail; r 0.30: clean), resume after an interruption (stored designs skipped, no
# run duplicated), two shards merged equal to the unsharded database (designs and runs), verify
# and verify --redesign pass, a tampered designs row stops merge naming both databases, a design
# missing from the table is named by verify, and bad sweep files are refused before the database
# is created.
source tests/runner_common.sh "$1"
export HEXCLIMB_DESIGN_CACHE="$T/cache"  # no design from the user's results/designs
SW="$T/designs.toml"
cat > "$SW" <<TOML
name = "rim_designs"
scenario = "$ROOT/configs/scenarios/pole_climb.toml"
seed = 3
design = true
design_budget = 9
design_seed = 4
[set]
"pole.until" = "rim"
"sim.scheme" = "implicit"
"sim.dt_s" = 0.002
"control.stance_press_share" = 0.7
"pole.height" = 1.0
[grid]
"pole.radius" = [0.12, 0.30]
"contact.friction" = [1.2]
TOML

# The designs' columns that are the design (not wall_s, origin, sweep).
designs_of() {
  sqlite3 "$1" "SELECT digest, manoeuvre, version, status, quote(mu_star), quote(min_clearance_m), quote(cost), quote(binding),
                keys_json, geometry_json, evaluations, overrides FROM designs ORDER BY digest"
}
same_designs() {  # same_designs A B LABEL
  designs_of "$1" > "$T/da"; designs_of "$2" > "$T/db"
  [ -s "$T/da" ] || fail "$3: no designs in $1"
  cmp -s "$T/da" "$T/db" || { diff "$T/da" "$T/db" | head -4 | cut -c1-300 >&2; fail "$3: designs differ between $1 and $2"; }
  pass "$3"
}

# --- bad sweep files are refused, naming the key, before the database exists
bad() {  # bad LINE EXPECTED_TEXT
  sed "s|^design = true|$1|" "$SW" > "$T/bad.toml"
  rc=0; "$HEX" sweep "$T/bad.toml" --db "$T/bad.sqlite" 2> "$T/bad.err" || rc=$?
  [ $rc -ne 0 ] || fail "accepted: $1"
  grep -qF "$2" "$T/bad.err" || fail "refusal of '$1' does not say '$2': $(cat "$T/bad.err")"
  [ ! -e "$T/bad.sqlite" ] || fail "a refused sweep created its database"
}
bad 'design = "yes"' "key 'design': expected true or false"
bad 'design = false' "key 'design_budget': applies only with design = true"
sed "s|configs/scenarios/pole_climb.toml|configs/scenarios/walk.toml|; /^\"pole\./d; /stance_press_share/d; /\[grid\]/,\$d" "$SW" > "$T/walk.toml"
printf '[grid]\n"contact.friction" = [0.5]\n' >> "$T/walk.toml"
rc=0; "$HEX" sweep "$T/walk.toml" --db "$T/bad.sqlite" 2> "$T/bad.err" || rc=$?
[ $rc -ne 0 ] && grep -q "key 'design'.*has no design space" "$T/bad.err" || fail "a walk with design = true: $(cat "$T/bad.err")"
[ ! -e "$T/bad.sqlite" ] || fail "a refused sweep created its database"
pass "bad design keys and a manoeuvre without a design space are refused before the database is created"

# --- the reference: both geometries designed, then both runs
t0=$(date +%s.%N)
"$HEX" sweep "$SW" --db "$T/ref.sqlite" -j 2 --wall-limit 0 2> "$T/ref.err" || fail "sweep: $(cat "$T/ref.err")"
echo "reference sweep (2 designs at budget 9 + 2 runs): $(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $t0 }") s; $(grep '^designs:' "$T/ref.err")"
[ "$(grep -c ': designing (budget 9' "$T/ref.err")" = 2 ] || fail "two designs expected: $(cat "$T/ref.err")"
[ "$(sqlite3 "$T/ref.sqlite" "SELECT count(*) FROM designs WHERE origin = 'designed' AND evaluations = 9")" = 2 ] || fail "designs rows"
d12=$(sqlite3 "$T/ref.sqlite" "SELECT design FROM runs WHERE p_pole_radius = 0.12")
d30=$(sqlite3 "$T/ref.sqlite" "SELECT design FROM runs WHERE p_pole_radius = 0.3")
[ -n "$d12" ] && [ -n "$d30" ] && [ "$d12" != "$d30" ] || fail "runs.design: '$d12' '$d30'"
[ "$(sqlite3 "$T/ref.sqlite" "SELECT status FROM designs WHERE digest = '$d12'")" = none ] || fail "r 0.12 should have no clean design"
[ "$(sqlite3 "$T/ref.sqlite" "SELECT status, binding IS NULL, mu_star > 0 FROM designs WHERE digest = '$d30'")" = "clean|1|1" ] ||
  fail "r 0.30 should be clean: $(sqlite3 "$T/ref.sqlite" "SELECT * FROM designs WHERE digest = '$d30'" | cut -c1-300)"
binding=$(sqlite3 "$T/ref.sqlite" "SELECT binding FROM designs WHERE digest = '$d12'")
case "$binding" in "no clean programme in 9 candidates"*) ;; *) fail "binding of r 0.12: $binding" ;; esac
[ "$(sqlite3 "$T/ref.sqlite" "SELECT status, success, failure_mode, failure_stage, failure_time_s FROM runs WHERE design = '$d12'")" = \
  "done|0|unreachable|design|0.0" ] || fail "the r 0.12 run: $(sqlite3 "$T/ref.sqlite" "SELECT status, success, failure_mode, failure_stage, failure_time_s FROM runs WHERE design = '$d12'")"
sqlite3 "$T/ref.sqlite" "SELECT detail FROM events e JOIN runs r USING (key) WHERE r.design = '$d12'" | grep -qF "$binding" ||
  fail "the binding constraint is not in the unreachable run's detail: $(sqlite3 "$T/ref.sqlite" "SELECT kind, detail FROM events e JOIN runs r USING (key) WHERE r.design = '$d12'")"
# The run applied its design first: its overrides begin with the overlay, its key hashes them.
sqlite3 "$T/ref.sqlite" "SELECT json_extract(overrides, '\$[0]') FROM runs WHERE design = '$d30'" | grep -q '=' || fail "no overlay"
[ "$(sqlite3 "$T/ref.sqlite" "SELECT count(*) FROM runs r, json_each(r.overrides) j WHERE j.value = 'design.digest=\"' || r.design || '\"'")" = 2 ] ||
  fail "the runs' overrides do not carry their design's digest"
integrity_ok "$T/ref.sqlite"
pass "designs table: r 0.12 none (its run unreachable at stage design, the binding constraint in its detail), r 0.30 clean"

# --- resume: a sweep of the first run only designs its geometry; the whole sweep then skips it
"$HEX" sweep "$SW" --db "$T/r.sqlite" -j 2 --wall-limit 0 --max-runs 1 2> "$T/r1.err" || fail "sweep --max-runs 1: $(cat "$T/r1.err")"
[ "$(sqlite3 "$T/r.sqlite" 'SELECT count(*) FROM designs')" = 1 ] || fail "--max-runs 1 designed more than its geometry"
"$HEX" sweep "$SW" --db "$T/r.sqlite" -j 1 --wall-limit 0 2> "$T/r2.err" || fail "resume: $(cat "$T/r2.err")"
grep -q "design 1/2 $d12 .*: stored in the database (none)" "$T/r2.err" || fail "resume did not skip the stored design: $(cat "$T/r2.err")"
[ "$(grep -c ': designing' "$T/r2.err")" = 1 ] || fail "resume designed again: $(cat "$T/r2.err")"
grep -q "1 already stored" "$T/r2.err" || fail "resume ran the stored run again: $(cat "$T/r2.err")"
same_rows "$T/ref.sqlite" "$T/r.sqlite" "a resumed design sweep (-j 2 then -j 1) equals the uninterrupted one"
same_designs "$T/ref.sqlite" "$T/r.sqlite" "its designs equal the uninterrupted sweep's"

# --- SIGINT while designing: the sweep stops before any run, the unfinished design is not stored
"$HEX" sweep "$SW" --db "$T/i.sqlite" -j 2 --wall-limit 0 2> "$T/i.err" & pid=$!
for _ in $(seq 1 1000); do ls "$T"/i.sqlite.design-*.journal >/dev/null 2>&1 && break; sleep 0.01; done
kill -INT $pid
rc=0; wait $pid || rc=$?
[ $rc -eq 130 ] || fail "SIGINT while designing: exit $rc, expected 130: $(cat "$T/i.err")"
[ "$(sqlite3 "$T/i.sqlite" 'SELECT count(*) FROM runs')" = 0 ] || fail "runs were stored after SIGINT while designing"
[ "$(sqlite3 "$T/i.sqlite" 'SELECT outcome, reason FROM executions')" = "interrupted|SIGINT while designing" ] ||
  fail "execution row: $(sqlite3 "$T/i.sqlite" 'SELECT outcome, reason FROM executions')"
for j in "$T"/i.sqlite.design-*.journal; do
  [ -e "$j" ] || continue
  dg=${j##*design-}; dg=${dg%.journal}
  [ "$(sqlite3 "$T/i.sqlite" "SELECT count(*) FROM designs WHERE digest = '$dg'")" = 0 ] || fail "the interrupted design $dg was stored"
done
grep -qE "interrupted after|not started \(the sweep was stopped" "$T/i.err" || fail "no word of the interruption: $(cat "$T/i.err")"
"$HEX" sweep "$SW" --db "$T/i.sqlite" -j 2 --wall-limit 0 2> "$T/i2.err" || fail "resume after SIGINT: $(cat "$T/i2.err")"
! ls "$T"/i.sqlite.design-*.journal >/dev/null 2>&1 || fail "a finished design left its journal"
[ "$(sqlite3 "$T/i.sqlite" 'SELECT count(*), count(DISTINCT key) FROM runs')" = "2|2" ] || fail "runs duplicated or lost"
same_rows "$T/ref.sqlite" "$T/i.sqlite" "interrupted while designing (SIGINT) and resumed: equal to the uninterrupted sweep"
same_designs "$T/ref.sqlite" "$T/i.sqlite" "and its designs"

# --- two shards, each designing its own geometry, merged
"$HEX" sweep "$SW" --db "$T/s0.sqlite" -j 1 --wall-limit 0 --shard 0/2 2> "$T/s0.err" || fail "shard 0: $(cat "$T/s0.err")"
"$HEX" sweep "$SW" --db "$T/s1.sqlite" -j 2 --wall-limit 0 --shard 1/2 2> "$T/s1.err" || fail "shard 1: $(cat "$T/s1.err")"
[ "$(sqlite3 "$T/s0.sqlite" 'SELECT digest FROM designs')" = "$d12" ] || fail "shard 0 should design r 0.12 only"
[ "$(sqlite3 "$T/s1.sqlite" 'SELECT digest FROM designs')" = "$d30" ] || fail "shard 1 should design r 0.30 only"
"$HEX" merge "$T/m.sqlite" "$T/s0.sqlite" "$T/s1.sqlite" > /dev/null || fail "merge"
same_rows "$T/ref.sqlite" "$T/m.sqlite" "two shards merged: the runs equal the unsharded sweep's"
same_designs "$T/ref.sqlite" "$T/m.sqlite" "two shards merged: the designs equal the unsharded sweep's"
"$HEX" merge "$T/m.sqlite" "$T/s1.sqlite" "$T/ref.sqlite" > /dev/null || fail "merging the same designs again"
same_designs "$T/ref.sqlite" "$T/m.sqlite" "merging equal designs again changes nothing"

# --- verify re-simulates the runs with their stored designs; --redesign re-derives the designs
"$HEX" verify --db "$T/m.sqlite" -j 2 > "$T/v.out" 2>&1 || fail "verify: $(cat "$T/v.out")"
grep -q "verify: 2 run(s) re-simulated, all stored metrics and digests match" "$T/v.out" || fail "verify: $(cat "$T/v.out")"
"$HEX" verify --db "$T/ref.sqlite" -j 2 --redesign --sample 1 > "$T/rd.out" 2> "$T/rd.err" || fail "verify --redesign: $(cat "$T/rd.out" "$T/rd.err")"
grep -q "verify --redesign: 2 design(s) re-derived in .* s, all equal the stored ones" "$T/rd.out" || fail "verify --redesign: $(cat "$T/rd.out")"
[ "$(grep -c ' same ' "$T/rd.out")" = 2 ] || fail "verify --redesign: $(cat "$T/rd.out")"
pass "verify passes; verify --redesign re-derives both designs: $(grep 'verify --redesign' "$T/rd.out")"

# A run whose design is missing from the table: verify names the digest.
cp "$T/ref.sqlite" "$T/gone.sqlite"
sqlite3 "$T/gone.sqlite" "DELETE FROM designs WHERE digest = '$d30'"
rc=0; "$HEX" verify --db "$T/gone.sqlite" > "$T/gone.out" 2>&1 || rc=$?
[ $rc -ne 0 ] && grep -q "the design $d30 of its geometry is missing from table designs" "$T/gone.out" ||
  fail "verify with a missing design: exit $rc: $(cat "$T/gone.out")"
pass "verify names the digest of a design missing from the table"

# --- a tampered design stops the merge, naming both databases and the digest
cp "$T/s1.sqlite" "$T/tampered.sqlite"
sqlite3 "$T/tampered.sqlite" "UPDATE designs SET toml = replace(toml, 'evaluations = 9', 'evaluations = 8')"
rc=0; "$HEX" merge "$T/t.sqlite" "$T/ref.sqlite" "$T/tampered.sqlite" > "$T/t.out" 2>&1 || rc=$?
[ $rc -ne 0 ] || fail "a merge of two different designs of one digest succeeded"
grep -q "design $d30 differs between $T/ref.sqlite and $T/tampered.sqlite" "$T/t.out" || fail "merge conflict message: $(cat "$T/t.out")"
[ ! -e "$T/t.sqlite" ] || [ "$(sqlite3 "$T/t.sqlite" 'SELECT count(*) FROM runs')" = 0 ] || fail "the refused merge wrote runs"
pass "a tampered designs row stops merge, naming both databases and the digest"

# --- the report shows each geometry's design beside its threshold
"$HEX" report --db "$T/ref.sqlite" --out "$T/report" --views 0 > /dev/null 2>&1 || fail "report"
grep -q 'id="designs"' "$T/report/index.html" || fail "report: no designs section"
grep -q 'no design (unreachable at stage design)' "$T/report/index.html" || fail "report: the r 0.12 geometry is not marked as without design"
pass "report: a designs section, the geometry without a design marked as such"
