#!/usr/bin/env bash
# The cluster path against a real SLURM scheduler (issue 6).
#   bash tests/cluster.test.sh [path/to/hexclimb]      (cwd = source root)
# $HEXCLIMB, if set, overrides the program argument; CLUSTER_TEST_SWEEP the
# sweep file (default tests/data/cluster_sweep.toml, 12 short walks).
#
# Installs slurmctld/slurmd/slurm-client/munge through scripts/install-deps.sh
# --cluster, starts a private single-node cluster on loopback (state, logs,
# munge key and socket under a temporary folder, free ports, no cgroups,
# SLURM_CONF pointing at its own slurm.conf; nothing system-wide), then:
#   1. runs a small sweep through scripts/slurm-array.sh with 3 array tasks and
#      checks the merged database equals the same sweep run locally (every
#      `runs` column except wall time, timestamps, host, thread count, and
#      the torque_peaks and events rows);
#   2. cancels one running array task with scancel: the script must exit
#      non-zero naming that shard and print the --only resubmission; re-running
#      only that shard merges a database equal to the local one;
#   3. tears everything down from an EXIT trap: jobs cancelled and drained
#      before the daemons stop, then slurmd, slurmctld, munged; fails if any
#      process started by the test is left.
set -euo pipefail

cd "$(dirname "$0")/.."
t0=$SECONDS
prog=${HEXCLIMB:-${1:-build/hexclimb}}
sweep_file=${CLUSTER_TEST_SWEEP:-tests/data/cluster_sweep.toml}
ntasks=3

log() { printf '[cluster %3ds] %s\n' "$((SECONDS - t0))" "$*"; }
fail() { printf '[cluster %3ds] FAIL: %s\n' "$((SECONDS - t0))" "$*" >&2; exit 1; }

prog=$(command -v "$prog" || true)
{ [ -n "$prog" ] && [ -x "$prog" ]; } || fail "hexclimb program not found or not executable (argument '${1:-}', HEXCLIMB='${HEXCLIMB:-}')"
prog=$(realpath "$prog")
[ -f "$sweep_file" ] || fail "test sweep $sweep_file is missing"

log "installing SLURM and munge (scripts/install-deps.sh --cluster)"
scripts/install-deps.sh --cluster || fail "scripts/install-deps.sh --cluster failed"
for c in munged slurmctld slurmd sbatch squeue scancel scontrol sinfo sqlite3 python3; do
  command -v "$c" >/dev/null || fail "$c not found after installing the dependencies"
done

tmp=$(mktemp -d "${TMPDIR:-/tmp}/hexclimb-cluster.XXXXXX")
# Every process the test starts carries this in its environment; the teardown
# looks for it to prove that nothing is left behind.
export HEXCLIMB_CLUSTER_TEST_ID=$tmp
me=$(id -un)
munged_pid="" slurmctld_pid="" slurmd_pid="" bg_pid=""

# ---- teardown -----------------------------------------------------------------
alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
stop_pid() {  # stop_pid NAME PID: TERM, wait up to 10 s, then KILL
  local name=$1 pid=$2 i
  alive "$pid" || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do alive "$pid" || break; sleep 0.1; done
  if alive "$pid"; then
    echo "teardown: $name ($pid) ignored SIGTERM; killing it" >&2
    kill -KILL "$pid" 2>/dev/null || true
  fi
  wait "$pid" 2>/dev/null || true
}
leftovers() {  # PIDs (other than this shell) whose environment has our id
  local p
  for p in /proc/[0-9]*; do
    p=${p#/proc/}
    [ "$p" = "$$" ] && continue
    env -u HEXCLIMB_CLUSTER_TEST_ID grep -qzxF "HEXCLIMB_CLUSTER_TEST_ID=$tmp" "/proc/$p/environ" 2>/dev/null \
      && echo "$p"
  done
  return 0
}
teardown() {
  local rc=$? i left
  trap - EXIT INT TERM
  set +e
  if [ "$rc" -ne 0 ] && [ -d "$tmp" ]; then
    echo "---- cluster test failed (rc=$rc); logs:" >&2
    for f in "$tmp"/log/* "$tmp"/*.shards/*.log; do
      [ -f "$f" ] && { echo "-- $f (last 15 lines)" >&2; tail -n 15 "$f" >&2; }
    done
  fi
  alive "$bg_pid" && { kill -TERM "$bg_pid" 2>/dev/null; wait "$bg_pid" 2>/dev/null; }
  if alive "$slurmctld_pid"; then
    scancel --user="$me" 2>/dev/null
    for ((i = 0; i < 300; i++)); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.1
    done
    if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
      echo "FAIL: teardown: jobs still listed 30 s after scancel: $(squeue -h 2>&1)" >&2
      rc=1
    fi
  fi
  stop_pid slurmd "$slurmd_pid"
  stop_pid slurmctld "$slurmctld_pid"
  stop_pid munged "$munged_pid"
  left=$(leftovers)
  if [ -n "$left" ]; then
    echo "FAIL: processes left behind by the cluster test:" >&2
    for p in $left; do echo "  $p: $(tr '\0' ' ' < "/proc/$p/cmdline" 2>/dev/null)" >&2; done
    # shellcheck disable=SC2086
    kill -KILL $left 2>/dev/null
    rc=1
  fi
  if [ "${HEXCLIMB_KEEP_TMP:-0}" = 1 ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi
  [ "$rc" -eq 0 ] && log "PASS (teardown complete, no process left)"
  exit "$rc"
}
trap teardown EXIT
trap 'exit 130' INT TERM

daemons_alive() {  # fails naming the first daemon that was started and has exited
  local d pid
  for d in munged slurmctld slurmd; do
    pid=${d}_pid; pid=${!pid}
    [ -z "$pid" ] || alive "$pid" || fail "$d exited early (see $tmp/log/$d.log)"
  done
}
wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
  local secs=$1 what=$2 i; shift 2
  for ((i = 0; i < secs * 10; i++)); do
    "$@" >/dev/null 2>&1 && return 0
    daemons_alive
    sleep 0.1
  done
  fail "timed out after ${secs}s waiting for $what"
}

# ---- private cluster ----------------------------------------------------------
chmod 0755 "$tmp"   # munged wants every folder above its socket searchable
mkdir -p "$tmp"/{munge,munge-run,state,spool,log,run}
chmod 0700 "$tmp/munge"
chmod 0755 "$tmp/munge-run"   # munged refuses a 0700 socket folder
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/munge/munge.key"
sock=$tmp/munge-run/munge.socket
munged -F --key-file="$tmp/munge/munge.key" --socket="$sock" --pid-file="$tmp/run/munged.pid" \
  --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed" >> "$tmp/log/munged.out" 2>&1 &
munged_pid=$!
wait_for 10 "munged socket" test -S "$sock"

read -r ctld_port slurmd_port < <(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss: s.bind(("", 0))
print(*[s.getsockname()[1] for s in ss])')
hw=$(slurmd -C | head -n1)
hw_field() { sed -n "s/.*\\b$1=\\([0-9]*\\).*/\\1/p" <<< "$hw"; }
cpus=$(hw_field CPUs) sockets=$(hw_field SocketsPerBoard) cores=$(hw_field CoresPerSocket) threads=$(hw_field ThreadsPerCore)
{ [ -n "$cpus" ] && [ -n "$sockets" ] && [ -n "$cores" ] && [ -n "$threads" ]; } || fail "cannot parse 'slurmd -C': $hw"

export SLURM_CONF=$tmp/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=hexclimbci
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$me
SlurmdUser=$me
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MinJobAge=5
KillWait=2
ReturnToService=2
NodeName=ci0 NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$cpus Sockets=$sockets CoresPerSocket=$cores ThreadsPerCore=$threads State=UNKNOWN
PartitionName=ci Nodes=ci0 Default=YES MaxTime=10 State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >> "$tmp/log/slurmctld.out" 2>&1 &
slurmctld_pid=$!
slurmd -D -N ci0 -f "$SLURM_CONF" >> "$tmp/log/slurmd.out" 2>&1 &
slurmd_pid=$!
ping_up() { scontrol ping | grep -q UP; }
node_idle() { [ "$(sinfo -h -o %T)" = idle ]; }
wait_for 20 "slurmctld to answer scontrol ping" ping_up
wait_for 20 "node ci0 to be idle" node_idle
log "cluster up (ports $ctld_port/$slurmd_port, $cpus CPUs, SLURM_CONF=$SLURM_CONF)"

# ---- the reference: the same sweep run locally --------------------------------
"$prog" sweep "$sweep_file" --db "$tmp/local.sqlite" -j 2 > "$tmp/local.out" 2>&1 \
  || { cat "$tmp/local.out" >&2; fail "local sweep failed"; }
log "local sweep done"

# Comparable columns: every column of `runs` except wall time (and the
# real-time factor derived from it), timestamps, host and thread count;
# discovered, not hard-coded, so that every new metric column is compared.
mapfile -t all_cols < <(sqlite3 "$tmp/local.sqlite" "SELECT name FROM pragma_table_info('runs') ORDER BY cid;")
[ ${#all_cols[@]} -gt 0 ] || fail "local database has no runs table"
cmp_cols=() skip_cols=()
for c in "${all_cols[@]}"; do
  if [[ ${c,,} =~ (^|_)wall|realtime|timestamp|(^|_)(started|finished|created|updated|start|end)(_at|_time|_utc)?$|_at$|(^|_)host|thread ]]; then
    skip_cols+=("$c")
  else
    cmp_cols+=("$c")
  fi
done
for need in key seed status success failure_mode; do
  # (a test on the array itself: `printf | grep -q` under pipefail fails when grep exits before printf is done)
  [[ " ${cmp_cols[*]} " == *" $need "* ]] || fail "column '$need' missing from the compared columns (${cmp_cols[*]})"
done
[[ " ${skip_cols[*]} " == *" wall_time_s "* ]] || fail "wall_time_s not among the skipped columns (${skip_cols[*]})"
log "comparing ${#cmp_cols[@]} runs columns; skipping: ${skip_cols[*]}"
select_list=$(printf 'quote("%s"),' "${cmp_cols[@]}"); select_list=${select_list%,}
dump() {  # dump DB > rows of the comparable runs columns, in key order, then
          # the per-run child tables (torque peaks, events, stage metrics), sorted
  sqlite3 -readonly "$1" "SELECT $select_list FROM runs ORDER BY key;"
  sqlite3 -readonly "$1" "SELECT 'torque_peaks', quote(key), quote(joint), quote(peak_nm), quote(peak_norm),
                            quote(saturation_s) FROM torque_peaks;" | LC_ALL=C sort
  sqlite3 -readonly "$1" "SELECT 'events', quote(key), quote(t), quote(kind), quote(stage), quote(leg),
                            quote(link), quote(detail) FROM events;" | LC_ALL=C sort
  sqlite3 -readonly "$1" "SELECT 'stage_metrics', quote(key), stage_index, quote(stage), quote(metric),
                            quote(value) FROM stage_metrics;" | LC_ALL=C sort
  sqlite3 -readonly "$1" "SELECT 'stage_statics', quote(key), stage_index, quote(stage), quote(min_friction),
                            quote(time_s), quote(binding) FROM stage_statics;" | LC_ALL=C sort
}
dump "$tmp/local.sqlite" > "$tmp/local.rows"
nruns=$(sqlite3 "$tmp/local.sqlite" "SELECT count(*) FROM runs;")
[ "$nruns" -ge "$ntasks" ] || fail "test sweep has $nruns runs; need at least $ntasks (one per array task)"
same_as_local() {  # same_as_local DB LABEL
  dump "$1" > "$tmp/$2.rows"
  if ! diff -u "$tmp/local.rows" "$tmp/$2.rows" > "$tmp/$2.diff"; then
    head -n 40 "$tmp/$2.diff" >&2
    fail "$2: merged database differs from the local sweep (see diff above)"
  fi
  log "$2: $nruns runs (+ $(($(wc -l < "$tmp/local.rows") - nruns)) torque-peak/event rows) identical to the local sweep"
}

# The program as seen by the jobs: the real one, except that while the file
# $tmp/stall-shard exists (failure case only), a task of the shard it names
# stalls instead of running, so that it is certainly running when cancelled.
# (A file, not `sbatch --export=ALL,VAR=...`: as root that makes slurmd fetch
# the user's login environment with `su -`, seconds per task.)
wrapper=$tmp/hexclimb
cat > "$wrapper" <<EOF
#!/usr/bin/env bash
set -euo pipefail
if [ "\${1:-}" = sweep ] && [ -f "$tmp/stall-shard" ] && [[ " \$* " == *" --shard \$(cat "$tmp/stall-shard")/"* ]]; then
  echo "\${SLURM_ARRAY_JOB_ID}_\${SLURM_ARRAY_TASK_ID}" > "$tmp/stalled.tmp" && mv "$tmp/stalled.tmp" "$tmp/stalled"
  sleep 120
  exit 1
fi
exec $(printf '%q' "$prog") "\$@"
EOF
chmod +x "$wrapper"

# ---- 0. usage errors (exit 2, nothing submitted) ------------------------------
usage_error() {  # usage_error EXPECTED-MESSAGE-PART ARGS...
  local want=$1 rc=0; shift
  HEXCLIMB=$wrapper scripts/slurm-array.sh "$@" > "$tmp/usage.out" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || { cat "$tmp/usage.out" >&2; fail "slurm-array.sh $* exited $rc, expected 2"; }
  grep -qF -- "$want" "$tmp/usage.out" || { cat "$tmp/usage.out" >&2; fail "slurm-array.sh $*: message lacks '$want'"; }
}
usage_error "N_TASKS must be a positive integer" "$sweep_file" "$tmp/u.sqlite" 0
usage_error "do not pass --array" "$sweep_file" "$tmp/u.sqlite" 3 --array=0-2
usage_error "has none" --only 1 "$sweep_file" "$tmp/u1.sqlite" 3
usage_error "not found" "$tmp/no-such-sweep.toml" "$tmp/u.sqlite" 3
usage_error "sbatch refuses the job array" "$sweep_file" "$tmp/u.sqlite" 3 --partition=nosuchpartition
[ ! -e "$tmp/u.sqlite.shards/array.conf" ] || fail "a refused submission recorded N in its shard folder"
touch "$tmp/exists.sqlite"
usage_error "already exists" "$sweep_file" "$tmp/exists.sqlite" 3
[ -z "$(squeue -h -o %i)" ] || fail "a usage error submitted a job"
log "usage errors rejected"

# ---- 1. the whole array -------------------------------------------------------
log "case 1: $ntasks array tasks through scripts/slurm-array.sh"
s1=$SECONDS
# the program found as `hexclimb` on PATH here ($HEXCLIMB in case 2)
timeout 60 env -u HEXCLIMB PATH="$tmp:$PATH" \
  scripts/slurm-array.sh "$sweep_file" "$tmp/ok.sqlite" "$ntasks" --time=5 > "$tmp/ok.out" 2> "$tmp/ok.err" \
  || { cat "$tmp/ok.out" "$tmp/ok.err" >&2; fail "slurm-array.sh failed on an undisturbed array"; }
cat "$tmp/ok.err" "$tmp/ok.out"
for k in $(seq 0 $((ntasks - 1))); do
  [ -f "$tmp/ok.sqlite.shards/shard-$k-of-$ntasks.sqlite" ] || fail "no database for shard $k"
  grep -q "== shard $k/$ntasks, job .* on " "$tmp/ok.sqlite.shards/shard-$k-of-$ntasks.log" \
    || fail "shard $k did not run as a SLURM array task (no log line)"
done
[ -s "$tmp/ok.out" ] || fail "no summary printed"
grep -qF "HEXCLIMB_BIN=$wrapper" "$tmp/ok.sqlite.shards/job-$ntasks.sh" || fail "the job did not use hexclimb from PATH"
export HEXCLIMB=$wrapper
same_as_local "$tmp/ok.sqlite" "case1"
log "case 1 took $((SECONDS - s1))s"

# ---- 2. one array task cancelled, then re-run alone ---------------------------
stall=1
log "case 2: scancel array task $stall while the array runs"
s2=$SECONDS
echo "$stall" > "$tmp/stall-shard"
timeout 60 scripts/slurm-array.sh "$sweep_file" "$tmp/cut.sqlite" "$ntasks" --time=5 > "$tmp/cut.out" 2> "$tmp/cut.err" &
bg_pid=$!
wait_for 30 "array task $stall to start" test -f "$tmp/stalled"
task=$(cat "$tmp/stalled")
[[ $task == *_"$stall" ]] || fail "stalled task is '$task', expected array task $stall"
s_cancel=$SECONDS
scancel "$task"
set +e; wait "$bg_pid"; rc=$?; set -e
bg_pid=""
log "slurm-array.sh returned $rc, $((SECONDS - s_cancel))s after the scancel"
cat "$tmp/cut.err"
[ "$rc" -ne 0 ] || fail "slurm-array.sh exited 0 although array task $task was cancelled"
[ "$rc" -eq 1 ] || fail "slurm-array.sh exited $rc after a cancelled task; expected 1 (a shard failed)"
grep -q "shard $stall of $ntasks FAILED" "$tmp/cut.err" || fail "the error does not name shard $stall"
grep -q "failed: $stall;" "$tmp/cut.err" || fail "the summary line does not list exactly shard $stall as failed"
grep -q -- "--array=$stall " "$tmp/cut.err" || fail "no --array=$stall resubmission hint"
grep -q -- "--only $stall " "$tmp/cut.err" || fail "no '--only $stall' resubmission command"
[ ! -e "$tmp/cut.sqlite" ] || fail "a merged database was written although a shard failed"
for k in $(seq 0 $((ntasks - 1))); do
  [ "$k" = "$stall" ] && continue
  [ -f "$tmp/cut.sqlite.shards/shard-$k-of-$ntasks.done" ] || fail "shard $k should have completed"
done

log "re-running only shard $stall (--only $stall)"
rm -f "$tmp/stalled" "$tmp/stall-shard"
timeout 60 scripts/slurm-array.sh --only "$stall" "$sweep_file" "$tmp/cut.sqlite" "$ntasks" --time=5 \
  > "$tmp/redo.out" 2> "$tmp/redo.err" \
  || { cat "$tmp/redo.out" "$tmp/redo.err" >&2; fail "re-running only shard $stall failed"; }
cat "$tmp/redo.err" "$tmp/redo.out"
grep -q -- "--array=$stall of N=$ntasks" "$tmp/redo.err" || fail "the re-run did not submit only --array=$stall"
[ ! -e "$tmp/stalled" ] || fail "the re-run stalled: the stall switch leaked into the resubmission"
same_as_local "$tmp/cut.sqlite" "case2"
log "case 2 took $((SECONDS - s2))s"
log "all checks passed in $((SECONDS - t0))s; tearing down"
