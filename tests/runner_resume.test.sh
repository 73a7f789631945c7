#!/usr/bin/env bash
# kill -9 part-way then resume: every run once, integrity ok, rows identical to an
# uninterrupted sweep.  SIGINT: non-zero exit with a resume hint.  A reader during a
# sweep never errors nor sees a partial run.  A changed sweep file is refused.
source tests/runner_common.sh "$1"
SW=$(make_sweep resume '"walk.distance" = 1.6')   # 30 runs of ~0.1 s
"$HEX" sweep "$SW" --db "$T/ref.sqlite" -j 2 --wall-limit 0 2>/dev/null

wait_runs() {  # wait_runs DB N PID: until DB holds >= N runs (fails if PID exits first)
  for _ in $(seq 1 600); do
    [ "$(count_runs "$1")" -ge "$2" ] && return 0
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}

# --- SIGKILL part-way, then resume
"$HEX" sweep "$SW" --db "$T/k.sqlite" -j 1 --wall-limit 0 2>/dev/null & pid=$!
wait_runs "$T/k.sqlite" 5 $pid || fail "sweep ended before it could be killed"
kill -9 $pid; wait $pid 2>/dev/null || true
n=$(count_runs "$T/k.sqlite")
[ "$n" -lt 30 ] || fail "sweep finished before SIGKILL ($n runs)"
integrity_ok "$T/k.sqlite"
pass "database consistent after kill -9 with $n of 30 runs"
"$HEX" sweep "$SW" --db "$T/k.sqlite" -j 2 --wall-limit 0 2> "$T/resume.err" || fail "resume failed: $(cat "$T/resume.err")"
grep -q "$n already stored" "$T/resume.err" || fail "resume did not skip the $n stored runs: $(cat "$T/resume.err")"
[ "$(sqlite3 "$T/k.sqlite" 'SELECT count(*), count(DISTINCT key) FROM runs')" = "30|30" ] || fail "runs duplicated or lost"
[ "$(sqlite3 "$T/k.sqlite" 'SELECT count(*), count(DISTINCT run_index) FROM sweep_runs')" = "30|30" ] || fail "membership"
integrity_ok "$T/k.sqlite"
same_rows "$T/ref.sqlite" "$T/k.sqlite" "killed and resumed sweep equals the uninterrupted one"

# --- SIGINT: stop handing out runs, commit, exit non-zero with a resume hint
"$HEX" sweep "$SW" --db "$T/i.sqlite" -j 2 --wall-limit 0 2> "$T/int.err" & pid=$!
wait_runs "$T/i.sqlite" 3 $pid || fail "sweep ended before SIGINT"
kill -INT $pid
rc=0; wait $pid || rc=$?
[ $rc -eq 130 ] || fail "SIGINT: exit status $rc, expected 130"
grep -q "resume with the same command" "$T/int.err" || fail "no resume hint: $(cat "$T/int.err")"
integrity_ok "$T/i.sqlite"
[ "$(sqlite3 "$T/i.sqlite" "SELECT outcome FROM executions")" = interrupted ] || fail "execution not marked interrupted"
"$HEX" sweep "$SW" --db "$T/i.sqlite" -j 2 --wall-limit 0 2>/dev/null
same_rows "$T/ref.sqlite" "$T/i.sqlite" "interrupted (SIGINT) and resumed sweep equals the uninterrupted one"

# --- readers while the sweep writes
"$HEX" sweep "$SW" --db "$T/r.sqlite" -j 2 --wall-limit 0 2>/dev/null & pid=$!
for _ in $(seq 1 500); do [ -e "$T/r.sqlite" ] && break; sleep 0.01; done
reads=0
PARTIAL="SELECT count(*) FROM runs r WHERE (SELECT count(*) FROM torque_peaks t WHERE t.key = r.key) != 18
  OR (SELECT count(*) FROM events e WHERE e.key = r.key) != json_array_length(r.result_json, '$.events')
  OR NOT EXISTS (SELECT 1 FROM sweep_runs m WHERE m.key = r.key)"
while kill -0 $pid 2>/dev/null; do
  out=$("$HEX" query --db "$T/r.sqlite" --csv "$PARTIAL" 2>&1) || fail "hexclimb query errored during the sweep: $out"
  [ "$(echo "$out" | tail -1)" = 0 ] || fail "reader saw a partial run: $out"
  # The shell with a busy timeout, as README advises: the writer's closing checkpoint
  # holds an exclusive lock for a few milliseconds at the very end.
  out=$(sqlite3 -cmd ".timeout 5000" "$T/r.sqlite" "$PARTIAL" 2>&1) || fail "sqlite3 errored during the sweep: $out"
  [ "$out" = 0 ] || fail "sqlite3 reader saw a partial run: $out"
  "$HEX" query --db "$T/r.sqlite" --summary > /dev/null || fail "--summary errored during the sweep"
  reads=$((reads + 1))
done
wait $pid || fail "sweep with concurrent readers failed"
[ $reads -ge 3 ] || fail "only $reads reads happened during the sweep"
pass "$reads reads during the sweep: no error, no partial run"

# --- a changed sweep file is refused; --force-new starts a new sweep
sed -i 's/^seed = 11/seed = 12/' "$SW"
rc=0; "$HEX" sweep "$SW" --db "$T/ref.sqlite" -j 2 --wall-limit 0 2> "$T/refuse.err" || rc=$?
[ $rc -eq 2 ] || fail "changed sweep file: exit $rc, expected 2"
grep -q "the sweep file changed: line 3 was \"seed = 11\" and is now \"seed = 12\"" "$T/refuse.err" ||
  fail "refusal does not say what differs: $(cat "$T/refuse.err")"
pass "resuming with a changed sweep file is refused, naming the difference"
"$HEX" sweep "$SW" --db "$T/ref.sqlite" -j 2 --wall-limit 0 --max-runs 4 --force-new 2>/dev/null
[ "$(sqlite3 "$T/ref.sqlite" 'SELECT count(*) FROM sweeps')" = 2 ] || fail "--force-new did not add a sweep"
[ "$(sqlite3 "$T/ref.sqlite" 'SELECT count(*) FROM sweep_runs WHERE sweep = 2')" = 4 ] || fail "--force-new runs"
pass "--force-new starts a new sweep in the same database"
