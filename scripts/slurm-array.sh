#!/usr/bin/env bash
# Runs a hexclimb sweep as a SLURM job array, then merges the shards.
#
#   scripts/slurm-array.sh [--only K[,K...] | --array=K[,K...]] [--shard-dir DIR] SWEEP.toml OUT.sqlite [N_TASKS] [sbatch options...]
#
# Submits `--array=0-(N-1)`; task K runs `hexclimb sweep SWEEP --shard K/N` into
# its own database DIR/shard-K-of-N.sqlite (DIR defaults to OUT.sqlite.shards).
# Waits for the array (sbatch --wait), checks that every shard finished and that
# its database exists and is complete, merges them into OUT.sqlite with
# `hexclimb merge`, and prints `hexclimb query --summary`.
#
# A shard that failed (cancelled, node lost, time limit...) makes the script
# exit 1 naming it, and print the command that re-submits only the failed
# shard(s): `--only K` submits `--array=K` with the same N and the same
# shard folder; the resumed shard continues from its partial database; once it
# has finished, all shards are checked and merged as above.
#
# N_TASKS defaults to 4 (or, with --only, to the N of the earlier submission).
# sbatch options (partition, time limit, --cpus-per-task...) are passed on;
# each task runs with -j $SLURM_CPUS_PER_TASK threads (1 if unset).
# The program is $HEXCLIMB, else `hexclimb` on PATH, else build/hexclimb.
# Every path (program, sweep file, shard folder) must be on a filesystem that
# all compute nodes see at the same path (shared filesystem).
#
# Exit status: 0 merged; 1 a shard failed; 2 usage or setup error;
#              3 merge failed or the merged database is inconsistent.
set -euo pipefail

prog=slurm-array.sh
default_tasks=4

usage() {
  sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"
}
die() { echo "$prog: error: $*" >&2; exit 2; }
is_uint() { [[ $1 =~ ^[0-9]+$ ]]; }

# ---- arguments --------------------------------------------------------------
only="" shard_dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --only) [ $# -ge 2 ] || die "--only needs a shard list, e.g. --only 2 or --only 1,3"
            only=$2; shift 2 ;;
    --only=*) only=${1#--only=}; shift ;;
    --array=*) only=${1#--array=}; shift ;;   # before SWEEP.toml: the same as --only (re-submit shard K: --array=K)
    --shard-dir) [ $# -ge 2 ] || die "--shard-dir needs a folder"
                 shard_dir=$2; shift 2 ;;
    --shard-dir=*) shard_dir=${1#--shard-dir=}; shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; break ;;
    -*) die "unknown option '$1' (this script's options come before SWEEP.toml; sbatch options go after N_TASKS; see --help)" ;;
    *) break ;;
  esac
done
[ $# -ge 2 ] || { usage >&2; die "expected SWEEP.toml OUT.sqlite [N_TASKS] [sbatch options...]"; }
sweep_arg=$1 out_arg=$2; shift 2
ntasks=""
if [ $# -gt 0 ] && [[ $1 != -* ]]; then
  if ! is_uint "$1" || [ "$((10#$1))" -lt 1 ]; then die "N_TASKS must be a positive integer, got '$1'"; fi
  ntasks=$((10#$1)); shift
fi
sbatch_opts=("$@")
for o in "${sbatch_opts[@]}"; do
  case "$o" in
    -a|-a*|--array|--array=*) die "do not pass --array: the script sets it (use N_TASKS, or --only K to re-run shard K)" ;;
    -W|--wait) die "do not pass $o: the script always waits for the array" ;;
  esac
done

[ -f "$sweep_arg" ] || die "sweep file '$sweep_arg' not found"
sweep=$(realpath "$sweep_arg")
sweep_sha=$(sha256sum "$sweep" | cut -d' ' -f1)
sweep_name=$(basename "$sweep" .toml)
out=$(realpath -m "$out_arg")
[ -d "$(dirname "$out")" ] || die "folder of '$out_arg' does not exist"
[ ! -e "$out" ] || die "'$out_arg' already exists; remove it or choose another name (the shard databases are kept in ${shard_dir:-$out_arg.shards})"
shard_dir=$(realpath -m "${shard_dir:-$out.shards}")

# ---- the program ------------------------------------------------------------
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [ -n "${HEXCLIMB:-}" ]; then
  hx=$(command -v "$HEXCLIMB" || true)
  if [ -z "$hx" ] || [ ! -x "$hx" ]; then die "HEXCLIMB='$HEXCLIMB' is not an executable program"; fi
elif command -v hexclimb >/dev/null 2>&1; then
  hx=$(command -v hexclimb)
elif [ -x build/hexclimb ]; then
  hx=build/hexclimb
elif [ -x "$script_dir/../build/hexclimb" ]; then
  hx=$script_dir/../build/hexclimb
else
  die "hexclimb not found: set HEXCLIMB=/path/to/hexclimb, put hexclimb on PATH, or build it (make build)"
fi
hx=$(realpath "$hx")
command -v sbatch >/dev/null 2>&1 || die "sbatch not found: this needs the SLURM client commands and a configured cluster (SLURM_CONF or /etc/slurm/slurm.conf)"

# ---- shard folder and its record of N ---------------------------------------
mkdir -p "$shard_dir"
meta=$shard_dir/array.conf new_meta=0
if [ -f "$meta" ]; then
  old_n=$(sed -n 's/^ntasks=//p' "$meta")
  old_sha=$(sed -n 's/^sweep_sha256=//p' "$meta")
  [ "$old_sha" = "$sweep_sha" ] || die "the shards in $shard_dir are from a different version of the sweep file (sha256 $old_sha); remove that folder or use --shard-dir"
  if [ -n "$ntasks" ] && [ "$ntasks" != "$old_n" ]; then
    die "the shards in $shard_dir were made with N_TASKS=$old_n, not $ntasks; a shard is only meaningful with its own N (remove that folder or use --shard-dir)"
  fi
  ntasks=$old_n
else
  [ -z "$only" ] || die "--only re-runs shards of an earlier submission, but $shard_dir has none (no $meta)"
  ntasks=${ntasks:-$default_tasks}
  new_meta=1
fi
last=$((ntasks - 1))

if [ -n "$only" ]; then
  IFS=, read -r -a only_list <<< "$only"
  [ ${#only_list[@]} -gt 0 ] || die "--only needs a shard list"
  for k in "${only_list[@]}"; do
    if ! is_uint "$k" || [ "$((10#$k))" -gt "$last" ]; then
      die "--only: '$k' is not a shard number between 0 and $last"
    fi
  done
  array_spec=$only
  submit=("${only_list[@]}")
else
  array_spec=0-$last
  mapfile -t submit < <(seq 0 "$last")
fi

shard_db() { echo "$shard_dir/shard-$1-of-$ntasks.sqlite"; }
shard_done() { echo "$shard_dir/shard-$1-of-$ntasks.done"; }
shard_log() { echo "$shard_dir/shard-$1-of-$ntasks.log"; }
done_line() { printf 'shard=%s/%s sweep_sha256=%s' "$1" "$ntasks" "$sweep_sha"; }

# ---- the job script (N is written into it, never $SLURM_ARRAY_TASK_COUNT) ----
job=$shard_dir/job-$ntasks.sh
{
  echo '#!/usr/bin/env bash'
  echo "# Generated by scripts/slurm-array.sh: one task of the job array of $sweep_name."
  printf 'N=%q\nDIR=%q\nHEXCLIMB_BIN=%q\nSWEEP=%q\nSWEEP_SHA=%q\n' \
    "$ntasks" "$shard_dir" "$hx" "$sweep" "$sweep_sha"
  cat <<'JOB'
set -euo pipefail
K=${SLURM_ARRAY_TASK_ID:?this script runs as a task of a SLURM job array}
db=$DIR/shard-$K-of-$N.sqlite
done_file=$DIR/shard-$K-of-$N.done
rm -f "$done_file"
echo "== shard $K/$N, job ${SLURM_ARRAY_JOB_ID:-?}_$K on $(hostname) at $(date -Is)"
"$HEXCLIMB_BIN" sweep "$SWEEP" --db "$db" --shard "$K/$N" -j "${SLURM_CPUS_PER_TASK:-1}"
echo "shard=$K/$N sweep_sha256=$SWEEP_SHA" > "$done_file.tmp"
mv -f "$done_file.tmp" "$done_file"
echo "== shard $K/$N finished at $(date -Is)"
JOB
} > "$job"
chmod +x "$job"

sbatch_args=(--job-name="hexclimb-$sweep_name" --array="$array_spec"
             --output="$shard_dir/shard-%a-of-$ntasks.log" --open-mode=append --chdir="$shard_dir"
             "${sbatch_opts[@]}")
# Let the controller validate the options first, so that a refused submission
# is reported as such and not as N failed shards.
if ! msg=$(sbatch --test-only "${sbatch_args[@]}" "$job" 2>&1); then
  die "sbatch refuses the job array: ${msg//$'\n'/; }"
fi
if [ "$new_meta" = 1 ]; then
  printf 'ntasks=%s\nsweep=%s\nsweep_sha256=%s\n' "$ntasks" "$sweep" "$sweep_sha" > "$meta"
fi

for k in "${submit[@]}"; do rm -f "$(shard_done "$k")"; done

trap 'echo "$prog: interrupted; the job array may still be running (squeue --name=hexclimb-$sweep_name; scancel --name=hexclimb-$sweep_name)" >&2; exit 130' INT TERM

echo "$prog: submitting $sweep_name as --array=$array_spec of N=$ntasks shards (shards in $shard_dir)" >&2
set +e
sbatch --wait "${sbatch_args[@]}" "$job" >&2
sbatch_rc=$?
set -e
trap - INT TERM
[ "$sbatch_rc" -eq 0 ] || echo "$prog: sbatch --wait exited with status $sbatch_rc (some task failed, or the submission failed)" >&2

# ---- check every shard (not only the ones just submitted) -------------------
# A task's exit code can be lost (job record aged out), so completion is
# judged from the marker each task writes after the program succeeded, and
# from the database itself.
failed=() total_runs=0
for k in $(seq 0 "$last"); do
  db=$(shard_db "$k") marker=$(shard_done "$k") why=""
  if [ ! -f "$marker" ] || [ "$(cat "$marker")" != "$(done_line "$k")" ]; then
    why="did not finish (cancelled, failed, killed or never started)"
  elif [ ! -f "$db" ]; then
    why="database $db is missing"
  elif ! integ=$(sqlite3 -readonly "$db" 'PRAGMA integrity_check;' 2>&1) || [ "$integ" != ok ]; then
    why="database $db fails the integrity check: ${integ//$'\n'/; }"
  elif ! facts=$(sqlite3 -readonly -separator ' ' "$db" "
      SELECT (SELECT count(*) FROM runs),
             (SELECT count(*) FROM runs WHERE status NOT IN ('done', 'error')),
             coalesce((SELECT outcome FROM executions WHERE shard = '$k/$ntasks' ORDER BY id DESC LIMIT 1), '-');" 2>&1); then
    why="database $db is not a hexclimb sweep database: ${facts//$'\n'/; }"
  else
    # runs: rows; unfinished: runs in flight or stopped by the wall-clock guard
    # (not results); outcome: how the last `hexclimb sweep --shard K/N` ended
    read -r runs unfinished outcome <<< "$facts"
    if [ "$unfinished" -ne 0 ]; then
      why="database $db has $unfinished unfinished run(s) (status other than done/error)"
    elif [ "$outcome" != complete ]; then
      why="database $db: the last execution of shard $k/$ntasks ended '$outcome', not 'complete'"
    else
      total_runs=$((total_runs + runs))
    fi
  fi
  if [ -n "$why" ]; then
    failed+=("$k")
    echo "$prog: shard $k of $ntasks FAILED: $why; log: $(shard_log "$k")" >&2
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  list=$(IFS=,; echo "${failed[*]}")
  resubmit=("$0" --only "$list")
  [ "$shard_dir" = "$out.shards" ] || resubmit+=(--shard-dir "$shard_dir")
  resubmit+=("$sweep_arg" "$out_arg" "$ntasks" "${sbatch_opts[@]}")
  {
    echo "$prog: ${#failed[@]} of $ntasks shard(s) failed: $list; nothing merged."
    echo "To re-run only the failed shard(s) (submits --array=$list with N=$ntasks) and then merge:"
    printf '  '; printf '%q ' "${resubmit[@]}"; echo
  } >&2
  exit 1
fi

# ---- merge ------------------------------------------------------------------
shards=()
for k in $(seq 0 "$last"); do shards+=("$(shard_db "$k")"); done
if ! "$hx" merge "$out" "${shards[@]}"; then
  rm -f "$out" "$out-wal" "$out-shm"
  echo "$prog: error: hexclimb merge failed; the shard databases are intact in $shard_dir" >&2
  exit 3
fi
merged=$(sqlite3 -readonly "$out" 'SELECT count(*) FROM runs;' 2>&1) || merged="unreadable: $merged"
integ=$(sqlite3 -readonly "$out" 'PRAGMA integrity_check;' 2>&1) || true
if [ "$integ" != ok ] || [ "$merged" != "$total_runs" ]; then
  echo "$prog: error: merged database $out_arg is inconsistent (integrity: $integ; runs: $merged, shards hold $total_runs); the shards are intact in $shard_dir" >&2
  exit 3
fi
echo "$prog: merged $ntasks shards ($total_runs runs) into $out_arg; shard databases and logs kept in $shard_dir" >&2
"$hx" query --db "$out" --summary
