#!/usr/bin/env bash
# Fault injection (issue 20): each fault below is injected into a sweep, merge or report,
# then PRAGMA integrity_check must pass, every run committed before the fault must still be
# there (equal to the same run of an uninterrupted sweep), and redoing the command must give
# rows equal to the uninterrupted sweep (every column but wall time and timestamps:
# dump_rows of tests/runner_common.sh).  Each fault also checks what the user is told.
#   1 kill -9 of merge part-way, merge again      5 a shard truncated in the middle
#   2 kill -9 of report part-way                  6 a corrupted page in a finished database
#   3 disk full during a sweep (a small tmpfs)    7 SIGTERM / SIGINT during a sweep
#   4 a second writer; stale writer locks;        8 a run over --wall-limit
#     a suspended writer whose lock was taken over
# "Part-way" is made reliable by slowing the killed process's writes with strace's
# syscall delay injection (strace -e inject=...:delay_enter=), never by sleeping and hoping.
# Disk full uses a tmpfs mounted by the test (needs root: mount -t tmpfs -o size=4m),
# filled with a filler file so the resumed sweep hits ENOSPC at its first commit; without
# root that fault is skipped (and says so).  Walk scenario, walk.distance 0.3: ~20 s on 2 cores.
source tests/runner_common.sh "$1"
export LC_ALL=C
MNT=""
cleanup() {
  kill $(jobs -p) 2>/dev/null || true
  wait 2>/dev/null || true
  [ -n "$MNT" ] && umount "$MNT" 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT
command -v strace > /dev/null || fail "strace is needed (scripts/install-deps.sh installs it)"

SW="$T/faults.toml"   # 20 runs of ~0.15 s (2 m walks: sweeps outlast their first commit); sweeps to be interrupted run on one thread (> 1 s, batches of 1 s)
cat > "$SW" <<TOML
name = "faults"
scenario = "$ROOT/configs/scenarios/walk.toml"
seed = 11
[set]
"walk.distance" = 2.0
[grid]
"contact.friction" = [0.15, 0.3, 0.6, 1.0]
"walk.step_length" = { start = 0.1, stop = 0.3, count = 5 }
TOML
CMD_OPTS=(-j 1 --wall-limit 0)
"$HEX" sweep "$SW" --db "$T/ref.sqlite" -j 2 --wall-limit 0 2>/dev/null
[ "$(count_runs "$T/ref.sqlite")" = 20 ] || fail "reference sweep"

wait_for() {  # wait_for SECONDS CONDITION...: polls the condition every 20 ms
  local n=$(( $1 * 50 )); shift
  for _ in $(seq 1 $n); do "$@" && return 0; sleep 0.02; done
  return 1
}
runs_at_least() { [ "$(count_runs "$1")" -ge "$2" ]; }
# Every run stored in DB (its row, child rows and membership) is the same as in the reference.
runs_kept() {  # runs_kept DB LABEL
  dump_rows "$T/ref.sqlite" | sort > "$T/ref.sorted"
  dump_rows "$1" | sort > "$T/got.sorted"
  local extra; extra=$(comm -13 "$T/ref.sorted" "$T/got.sorted" | head -3 | cut -c1-200)
  [ -z "$extra" ] || fail "$2: rows of $1 differ from the uninterrupted sweep: $extra"
  pass "$2"
}
child_of() { pgrep -P "$1" | head -1; }   # the process strace runs
rc_of() { local rc=0; "$@" || rc=$?; echo $rc; }

# ---------------------------------------------------------------- 1. kill -9 of merge part-way
for k in 0 1 2; do "$HEX" sweep "$SW" --db "$T/shard$k.sqlite" -j 2 --shard $k/3 --wall-limit 0 2>/dev/null; done
# Every page write of the merge waits 5 ms: about half a second per shard.
strace -f -o /dev/null -e trace=pwrite64 -e inject=pwrite64:delay_enter=5000 \
  "$HEX" merge "$T/m.sqlite" "$T/shard0.sqlite" "$T/shard1.sqlite" "$T/shard2.sqlite" > /dev/null 2>&1 & spid=$!
n0=$(count_runs "$T/shard0.sqlite"); n01=$(( n0 + $(count_runs "$T/shard1.sqlite") ))
wait_for 30 runs_at_least "$T/m.sqlite" 1 || fail "merge did not commit its first shard"
mpid=$(child_of $spid)
[ -n "$mpid" ] || fail "merge ended before it could be killed"
kill -9 "$mpid"; wait $spid 2>/dev/null || true
n=$(count_runs "$T/m.sqlite")
[ "$n" = $n0 ] || [ "$n" = $n01 ] || fail "merge killed part-way holds $n runs: not whole shards ($n0 or $n01 of 20)"
integrity_ok "$T/m.sqlite"
runs_kept "$T/m.sqlite" "merge killed by kill -9 after $n of 20 runs: integrity ok, whole shards, rows kept"
"$HEX" merge "$T/m.sqlite" "$T/shard0.sqlite" "$T/shard1.sqlite" "$T/shard2.sqlite" > "$T/m.out" 2> "$T/m.err" ||
  fail "merge again failed: $(cat "$T/m.err")"
grep -q "taking over the stale writer lock of a hexclimb merge, pid $mpid" "$T/m.err" ||
  fail "merge again does not say it takes over the killed merge's lock: $(cat "$T/m.err")"
grep -q "$((20 - n)) run(s) added, $n duplicate(s) skipped; integrity ok" "$T/m.out" || fail "merge again: $(cat "$T/m.out")"
integrity_ok "$T/m.sqlite"
same_rows "$T/ref.sqlite" "$T/m.sqlite" "merge run again after kill -9 equals the uninterrupted sweep"
[ ! -e "$T/m.sqlite.writer" ] || fail "merge left its writer lock"

# ---------------------------------------------------------------- 2. kill -9 of report part-way
complete_page() { [ -s "$1" ] && [ "$(tail -c 8 "$1")" = "</html>" ]; }
tmp_growing() { compgen -G "$T/rep/index.html.tmp.*" > /dev/null && [ -s "$(compgen -G "$T/rep/index.html.tmp.*" | head -1)" ]; }
kill_report_part_way() {  # every write of the report waits 0.3 s: it is killed with its page half written
  strace -f -o /dev/null -e trace=write -e inject=write:delay_enter=300000 \
    "$HEX" report --db "$T/ref.sqlite" --out "$T/rep" > /dev/null 2>&1 & spid=$!
  wait_for 30 tmp_growing || fail "report did not start writing its page"
  rpid=$(child_of $spid)
  [ -n "$rpid" ] || fail "report ended before it could be killed"
  kill -9 "$rpid"; wait $spid 2>/dev/null || true
  tmp=$(compgen -G "$T/rep/index.html.tmp.*" | head -1)
  complete_page "$tmp" && fail "the report's temporary page was complete: not killed part-way"
  return 0
}
kill_report_part_way
[ ! -e "$T/rep/index.html" ] || fail "a report killed part-way left $T/rep/index.html"
pass "report killed part-way (its page half written) leaves no index.html"
"$HEX" report --db "$T/ref.sqlite" --out "$T/rep" > /dev/null
complete_page "$T/rep/index.html" || fail "report after kill -9: incomplete page"
cp "$T/rep/index.html" "$T/page.first"
kill_report_part_way
cmp -s "$T/rep/index.html" "$T/page.first" || fail "a report killed part-way changed the previous index.html"
pass "report killed part-way leaves the previous index.html in place, whole"
"$HEX" report --db "$T/ref.sqlite" --out "$T/rep" > /dev/null
complete_page "$T/rep/index.html" || fail "report after kill -9: incomplete page"
[ -z "$(compgen -G "$T/rep/index.html.tmp.*")" ] || fail "the killed report's temporary file was not removed"
pass "report run again writes a whole index.html and removes the killed one's temporary file"

# ---------------------------------------------------------------- 3. disk full during a sweep
if mkdir -p "$T/small" && mount -t tmpfs -o size=4m tmpfs "$T/small" 2>/dev/null; then
  MNT="$T/small"
  DB="$MNT/full.sqlite"
  "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" --max-runs 10 2>/dev/null
  # Fill the disk, then leave ~100 KiB: the resumed sweep's first commit does not fit.
  dd if=/dev/zero of="$MNT/filler" bs=64k 2>/dev/null || true
  truncate -s -100K "$MNT/filler"
  rc=$(rc_of "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/full.err")
  [ "$rc" = 2 ] || fail "disk full: exit $rc, expected 2: $(cat "$T/full.err")"
  grep -q "database or disk is full" "$T/full.err" || fail "disk full: no SQLite message: $(cat "$T/full.err")"
  n=$(count_runs "$DB")
  [ "$n" -ge 10 ] || fail "disk full: $n runs stored, fewer than the 10 committed before"
  grep -q "the sweep stopped: $n of 20 planned runs are safely stored in $DB" "$T/full.err" ||
    fail "disk full: the message does not say that $n runs are stored: $(cat "$T/full.err")"
  grep -qF "Free space on the disk holding $DB" "$T/full.err" || fail "disk full: no advice: $(cat "$T/full.err")"
  grep -qF "    hexclimb sweep $SW --db $DB -j 1 --wall-limit 0" "$T/full.err" ||
    fail "disk full: no resume command: $(cat "$T/full.err")"
  integrity_ok "$DB"
  [ "$(sqlite3 "$DB" "SELECT outcome || '|' || substr(reason, 1, 10) FROM executions ORDER BY id DESC LIMIT 1")" = "interrupted|disk full:" ] ||
    fail "disk full: the execution is not ended as interrupted by a full disk: $(sqlite3 "$DB" "SELECT * FROM executions")"
  runs_kept "$DB" "disk full: exit 2, '$n of 20 planned runs are safely stored', the resume command; execution interrupted (disk full); integrity ok, rows kept"
  rm "$MNT/filler"
  "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/full2.err" || fail "resume after disk full: $(cat "$T/full2.err")"
  integrity_ok "$DB"
  same_rows "$T/ref.sqlite" "$DB" "sweep resumed once space is freed equals the uninterrupted sweep"
else
  # Not run here: CTest records a skip (SKIP_RETURN_CODE, CMakeLists.txt) once the other parts
  # passed; under CI, where the disk-full part must run, a failure.
  [ -z "${CI:-}" ] || fail "disk full: mounting a tmpfs failed (needs root); CI must run this part"
  echo "SKIP: disk full (mounting a tmpfs needs root)"
  SKIPPED_PART=1
fi

# ---------------------------------------------------------------- 4. a second writer; stale locks
DB="$T/w.sqlite"
"$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/w1.err" & pid=$!
wait_for 30 test -e "$DB.writer" || fail "the first sweep took no writer lock"
rc=$(rc_of "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/w2.err")
[ "$rc" = 2 ] || fail "second writer: exit $rc, expected 2: $(cat "$T/w2.err")"
grep -q "another hexclimb sweep is writing this database: pid $pid on host $(hostname), since 20" "$T/w2.err" ||
  fail "second writer: the message does not name the first: $(cat "$T/w2.err")"
# A merge into a database being written is refused the same way.
rc=$(rc_of "$HEX" merge "$DB" "$T/shard0.sqlite" 2> "$T/w3.err")
[ "$rc" = 2 ] && grep -q "another hexclimb sweep is writing this database: pid $pid" "$T/w3.err" ||
  fail "merge into a database being written: exit $rc: $(cat "$T/w3.err")"
kill -0 $pid 2>/dev/null || fail "the first sweep ended before the second writers were refused"
# ... and a killed writer's lock is stale: the next sweep takes it over and resumes.
wait_for 30 runs_at_least "$DB" 1 || fail "the sweep committed nothing"
kill -9 $pid; wait $pid 2>/dev/null || true
n=$(count_runs "$DB")
[ -e "$DB.writer" ] || fail "kill -9 left no writer lock to test"
integrity_ok "$DB"
runs_kept "$DB" "a second sweep, and a merge, into a database being written exit 2 naming pid, host, start; its $n runs kept"
# The killed writer's execution is still 'running': a reader says it is stale, the next writer closes it.
"$HEX" query --db "$DB" --summary > /dev/null 2> "$T/w3q.err"
grep -q "note: $DB: execution 1 (started .*, pid $pid on host $(hostname): .*) is marked 'running' but no writer holds the database: stale" \
  "$T/w3q.err" || fail "a killed writer's execution is not shown as stale: $(cat "$T/w3q.err")"
"$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/w4.err" || fail "sweep after a killed writer: $(cat "$T/w4.err")"
grep -q "taking over the stale writer lock of a hexclimb sweep, pid $pid on host $(hostname).*: pid $pid is gone on this host" \
  "$T/w4.err" || fail "stale lock of a killed writer: not said: $(cat "$T/w4.err")"
grep -q "execution 1 (started .*, pid $pid on host .*) was left 'running': its process ended without closing it" "$T/w4.err" ||
  fail "the killed writer's execution: not said stale: $(cat "$T/w4.err")"
[ "$(sqlite3 "$DB" "SELECT outcome || '|' || substr(reason, 1, 6) FROM executions WHERE id = 1")" = "interrupted|stale:" ] ||
  fail "the killed writer's execution is not closed as stale: $(sqlite3 "$DB" "SELECT * FROM executions")"
grep -q "$n already stored" "$T/w4.err" || fail "stale lock: the $n stored runs were not kept: $(cat "$T/w4.err")"
integrity_ok "$DB"
same_rows "$T/ref.sqlite" "$DB" "a killed writer's lock (pid gone on this host) is taken over with a note; the resume is equal"
# A lock of another host: fresh (refused), then without heartbeat for 2 minutes (stale).
forge_lock() {  # forge_lock DB AGE_S
  printf 'pid=4242\nhost=node-elsewhere\nstarted_at=2026-01-01T00:00:00.000Z\nheartbeat_at=-\nheartbeat_unix=%s\ntoken=x\ncommand=hexclimb sweep other.toml --db %s\n' \
    "$(( $(date +%s) - $2 ))" "$1" > "$1.writer"
}
forge_lock "$DB" 0
rc=$(rc_of "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/w5.err")
[ "$rc" = 2 ] && grep -q "pid 4242 on host node-elsewhere, since 2026-01-01T00:00:00.000Z" "$T/w5.err" ||
  fail "a live lock of another host: exit $rc: $(cat "$T/w5.err")"
forge_lock "$DB" 120
"$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/w6.err" || fail "stale lock by heartbeat: $(cat "$T/w6.err")"
grep -q "taking over the stale writer lock.*node-elsewhere.*: no heartbeat for 1[12][0-9] s (.*stale after 60 s)" "$T/w6.err" ||
  fail "stale lock by heartbeat: not said: $(cat "$T/w6.err")"
[ ! -e "$DB.writer" ] || fail "the sweep left its writer lock"
integrity_ok "$DB"
same_rows "$T/ref.sqlite" "$DB" "another host's lock: refused while it beats, taken over after 120 s without heartbeat"

# A writer suspended (SIGSTOP: a laptop asleep) whose lock another writer took over
# meanwhile stops before its next commit, keeping what it committed.
DB="$T/stop.sqlite"
"$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/stop.err" & pid=$!
wait_for 30 runs_at_least "$DB" 1 || fail "the sweep committed nothing"
kill -STOP $pid
n=$(count_runs "$DB")
forge_lock "$DB" 0
kill -CONT $pid
rc=0; wait $pid || rc=$?
[ $rc = 2 ] || fail "a writer whose lock was taken over: exit $rc, expected 2: $(cat "$T/stop.err")"
grep -q "this writer lost its lock $DB.writer .*it is now held by pid 4242 on host node-elsewhere.*every run committed so far is kept" \
  "$T/stop.err" || fail "a writer whose lock was taken over: message: $(cat "$T/stop.err")"
[ "$(count_runs "$DB")" -ge "$n" ] || fail "runs lost"
[ "$(sqlite3 "$DB" "SELECT outcome || '|' || substr(reason, 1, 20) FROM executions ORDER BY id DESC LIMIT 1")" = "interrupted|lost the writer lock" ] ||
  fail "a writer whose lock was taken over: execution not ended as interrupted: $(sqlite3 "$DB" "SELECT * FROM executions")"
integrity_ok "$DB"
runs_kept "$DB" "a writer resumed after its lock was taken over exits 2 before committing more; its runs kept"
forge_lock "$DB" 120
"$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2>/dev/null || fail "resume after a lost lock"
same_rows "$T/ref.sqlite" "$DB" "resumed after a lost lock: equal to the uninterrupted sweep"

# ---------------------------------------------------------------- 5. a shard truncated in the middle
cp "$T/shard1.sqlite" "$T/shard1.good"
truncate -s $(( $(stat -c %s "$T/shard1.sqlite") / 2 )) "$T/shard1.sqlite"
rc=$(rc_of "$HEX" merge "$T/t.sqlite" "$T/shard0.sqlite" "$T/shard1.sqlite" "$T/shard2.sqlite" 2> "$T/t.err")
[ "$rc" = 2 ] || fail "truncated shard: exit $rc, expected 2: $(cat "$T/t.err")"
grep -q "merge: $T/shard1.sqlite is damaged: truncated: the file has [0-9]* bytes but its header says" "$T/t.err" ||
  fail "truncated shard: the message does not name the file and what is wrong: $(cat "$T/t.err")"
grep -q "Nothing was merged into $T/t.sqlite. Redo this shard" "$T/t.err" || fail "truncated shard: no advice: $(cat "$T/t.err")"
[ ! -e "$T/t.sqlite" ] || fail "a refused merge wrote $T/t.sqlite"
pass "a truncated shard is refused by merge, naming it and what is wrong; nothing written"
rm "$T/shard1.sqlite"
"$HEX" sweep "$SW" --db "$T/shard1.sqlite" -j 2 --shard 1/3 --wall-limit 0 2>/dev/null
"$HEX" merge "$T/t.sqlite" "$T/shard0.sqlite" "$T/shard1.sqlite" "$T/shard2.sqlite" > /dev/null
integrity_ok "$T/t.sqlite"
same_rows "$T/ref.sqlite" "$T/t.sqlite" "the shard redone, the shards merge equal to the uninterrupted sweep"

# ---------------------------------------------------------------- 6. a corrupted page in a finished database
cp "$T/ref.sqlite" "$T/bad.sqlite"
page=$(sqlite3 "$T/bad.sqlite" "SELECT pageno FROM dbstat WHERE name = 'runs' AND pagetype = 'leaf' ORDER BY pageno LIMIT 1 OFFSET 1")
[ -n "$page" ] || fail "no leaf page of runs to corrupt"
head -c 512 /dev/urandom | dd of="$T/bad.sqlite" bs=1 seek=$(( (page - 1) * 4096 + 8 )) conv=notrunc 2>/dev/null
says_damaged() {  # says_damaged COMMAND ARGS...: exit 2 and the message names the damaged file
  local rc=0
  "$HEX" "$@" > "$T/c.out" 2> "$T/c.err" || rc=$?
  [ $rc = 2 ] || fail "corrupted page: hexclimb $1: exit $rc, expected 2: $(cat "$T/c.out" "$T/c.err")"
  grep -q "hexclimb: error: $T/bad.sqlite: the database file is damaged" "$T/c.err" ||
    fail "corrupted page: hexclimb $1 does not say which file is damaged: $(cat "$T/c.err")"
}
says_damaged query --db "$T/bad.sqlite" --check "SELECT count(*) FROM sweeps"
says_damaged query --db "$T/bad.sqlite" "SELECT sum(length(result_json)) FROM runs"  # no --check: the page read is damaged
says_damaged verify --db "$T/bad.sqlite" -j 2
says_damaged report --db "$T/bad.sqlite" --out "$T/badrep"
[ ! -e "$T/badrep/index.html" ] || fail "report wrote a page from a damaged database"
[ "$(sqlite3 "$T/bad.sqlite" 'PRAGMA integrity_check' 2>&1)" != ok ] || fail "the corruption was not one"
pass "a corrupted page: query (--check, or reading it), verify and report exit 2 saying which file is damaged (page $page)"

# ---------------------------------------------------------------- 7. SIGTERM and SIGINT during a sweep
for sig in TERM INT; do
  DB="$T/sig$sig.sqlite"
  "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2> "$T/sig.err" & pid=$!
  wait_for 30 runs_at_least "$DB" 1 || fail "SIG$sig: the sweep committed nothing"
  kill -$sig $pid
  rc=0; wait $pid || rc=$?
  want=$([ $sig = TERM ] && echo 143 || echo 130)
  [ $rc = "$want" ] || fail "SIG$sig: exit $rc, expected $want: $(cat "$T/sig.err")"
  n=$(count_runs "$DB")
  grep -q "interrupted by SIG$sig: $n of 20 runs are stored; resume with the same command:" "$T/sig.err" ||
    fail "SIG$sig: no resume hint: $(cat "$T/sig.err")"
  grep -qF "  hexclimb sweep $SW --db $DB -j 1 --wall-limit 0" "$T/sig.err" || fail "SIG$sig: no command: $(cat "$T/sig.err")"
  [ "$(sqlite3 "$DB" "SELECT outcome || '|' || reason FROM executions")" = "interrupted|SIG$sig" ] ||
    fail "SIG$sig: execution not marked interrupted by SIG$sig: $(sqlite3 "$DB" "SELECT * FROM executions")"
  integrity_ok "$DB"
  runs_kept "$DB" "SIG$sig: exit $want, $n runs committed and kept, the resume command printed"
  "$HEX" sweep "$SW" --db "$DB" "${CMD_OPTS[@]}" 2>/dev/null
  same_rows "$T/ref.sqlite" "$DB" "SIG$sig, resumed: equal to the uninterrupted sweep"
done

# ---------------------------------------------------------------- 8. a run over --wall-limit
cat > "$T/hang.toml" <<TOML
name = "hang"
scenario = "$ROOT/configs/scenarios/walk.toml"
seed = 11
[set]
"sim.dt_s" = 0.0005             # small explicit steps keep the long walks slow
"sim.scheme" = "explicit"
[grid]
"walk.distance" = [0.1, 40.0]   # the 40 m walks take ~3 s, well over the 0.6 s limit
"contact.friction" = [0.6, 1.0]
TOML
"$HEX" sweep "$T/hang.toml" --db "$T/hang-ref.sqlite" -j 2 --wall-limit 0 2>/dev/null
DB="$T/hang.sqlite"
rc=$(rc_of "$HEX" sweep "$T/hang.toml" --db "$DB" -j 2 --wall-limit 0.6 2> "$T/hang.err")
[ "$rc" = 1 ] || fail "wall limit: exit $rc, expected 1: $(cat "$T/hang.err")"
grep -q "2 run(s) hit the wall-clock limit and are stored as 'aborted'; rerun the same command" "$T/hang.err" ||
  fail "wall limit: message: $(cat "$T/hang.err")"
[ "$(sqlite3 "$DB" "SELECT p_walk_distance, status FROM runs ORDER BY 1, 2" | sort -u | tr '\n' ' ')" = "0.1|done 40.0|aborted " ] ||
  fail "wall limit: statuses $(sqlite3 "$DB" "SELECT p_walk_distance, status FROM runs")"
"$HEX" query --db "$DB" --summary --csv > "$T/hang.sum"
[ "$(cut -d, -f4-8 "$T/hang.sum" | tail -1)" = "4,2,0,2,2" ] || fail "wall limit: summary counts: $(cat "$T/hang.sum")"
"$HEX" query --db "$DB" --feasibility walk.distance contact.friction --csv | awk -F, '$1 == 40 && $3 != 0 { bad = 1 } END { exit bad }' ||
  fail "wall limit: aborted runs counted in the feasibility table"
[ -z "$(sqlite3 "$DB" "SELECT finished_at FROM sweeps")" ] || fail "wall limit: sweep marked finished with aborted runs"
integrity_ok "$DB"
pass "a run over --wall-limit: exit 1, stored 'aborted', never counted (summary, feasibility), sweep not finished"
"$HEX" sweep "$T/hang.toml" --db "$DB" -j 2 --wall-limit 0 2> "$T/hang2.err" || fail "wall limit resume: $(cat "$T/hang2.err")"
grep -q "2 run now, 2 already stored" "$T/hang2.err" || fail "wall limit: aborted runs not retried: $(cat "$T/hang2.err")"
same_rows "$T/hang-ref.sqlite" "$DB" "aborted runs retried on resume; equal to a sweep without limit"
[ -z "${SKIPPED_PART:-}" ] || exit 77  # CTest: skipped (a part could not run here)
