#!/usr/bin/env bash
# The shard checks of scripts/slurm-array.sh, without a cluster:
#   bash tests/slurm_array_checks.test.sh path/to/hexclimb   (cwd = source root)
# A stand-in `sbatch` on PATH runs the array tasks one after the other on this
# machine (the real scheduler is exercised by tests/cluster.test.sh); a wrapper
# around the real hexclimb damages shard 2 after it ran, one way per case.
# Each damage must make the script exit 1 naming shard 2 (or 3 for a merge
# that must be refused), and merge nothing.
set -euo pipefail

cd "$(dirname "$0")/.."
prog=$(realpath "${1:-build/hexclimb}")
[ -x "$prog" ] || { echo "FAIL: no hexclimb at '${1:-build/hexclimb}'" >&2; exit 1; }
sweep=$PWD/tests/data/cluster_sweep.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ "${KEEP:-}" != 1 ] || trap 'echo "kept $tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir -p "$tmp/bin"
cat > "$tmp/bin/sbatch" <<'EOF'
#!/usr/bin/env bash
# stand-in for sbatch --wait: runs the tasks of --array here, in order
spec="" out="" job=""
for a in "$@"; do
  case "$a" in
    --test-only) exit 0 ;;
    --array=*) spec=${a#--array=} ;;
    --output=*) out=${a#--output=} ;;
  esac
  job=$a
done
echo "Submitted batch job 7"
IFS=, read -r -a parts <<< "$spec"
rc=0
for p in "${parts[@]}"; do
  if [[ $p == *-* ]]; then ks=$(seq "${p%-*}" "${p#*-}"); else ks=$p; fi
  for k in $ks; do
    SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_JOB_ID=7 bash "$job" >> "${out//%a/$k}" 2>&1 || rc=1
  done
done
exit "$rc"
EOF
# another sweep (different seed) for the "shard of another sweep" case
sed 's/^seed = .*/seed = 7/' "$sweep" > "$tmp/other.toml"
sed -i "s|^scenario = .*|scenario = \"$PWD/configs/scenarios/walk.toml\"|" "$tmp/other.toml"
cat > "$tmp/bin/hexclimb" <<EOF
#!/usr/bin/env bash
# the real program; then, for shard 2, the damage named by \$DAMAGE
set -uo pipefail
$(printf '%q' "$prog") "\$@"; rc=\$?
if [ "\$1" = sweep ] && [[ " \$* " == *" --shard 2/"* ]]; then
  db=\$4
  case "\${DAMAGE:-}" in
    fail) rc=3 ;;
    outcome) sqlite3 "\$db" "UPDATE executions SET outcome = 'interrupted';" ;;
    status) sqlite3 "\$db" "UPDATE runs SET status = 'aborted' WHERE rowid = (SELECT min(rowid) FROM runs);" ;;
    missing) rm -f "\$db" ;;
    corrupt) printf 'garbage' | dd of="\$db" bs=1 seek=100 conv=notrunc status=none ;;
    othersweep) rm -f "\$db"; $(printf '%q' "$prog") sweep "$tmp/other.toml" --db "\$db" --shard 2/3 -j 1 2>/dev/null ;;
  esac
fi
exit \$rc
EOF
chmod +x "$tmp/bin/sbatch" "$tmp/bin/hexclimb"

run() {  # run DAMAGE EXPECTED_RC EXPECTED_MESSAGE
  local damage=$1 want_rc=$2 want=$3 rc=0 out=$tmp/$1.sqlite
  DAMAGE=$damage PATH="$tmp/bin:$PATH" HEXCLIMB="$tmp/bin/hexclimb" \
    scripts/slurm-array.sh "$sweep" "$out" 3 > "$tmp/$damage.log" 2>&1 || rc=$?
  [ "$rc" -eq "$want_rc" ] || { cat "$tmp/$damage.log" >&2; fail "$damage: exit $rc, expected $want_rc"; }
  grep -qF -- "$want" "$tmp/$damage.log" || { cat "$tmp/$damage.log" >&2; fail "$damage: no '$want' in the output"; }
  if [ "$want_rc" -ne 0 ]; then
    [ ! -e "$out" ] || fail "$damage: $out was left although the script failed"
  fi
  echo "ok: $damage -> exit $rc"
}
run none 0 "merged 3 shards (12 runs)"
run fail 1 "shard 2 of 3 FAILED: did not finish"
run outcome 1 "shard 2 of 3 FAILED: database $tmp/outcome.sqlite.shards/shard-2-of-3.sqlite: the last execution of shard 2/3 ended 'interrupted'"
run status 1 "shard 2 of 3 FAILED: database $tmp/status.sqlite.shards/shard-2-of-3.sqlite has 1 unfinished run(s)"
run missing 1 "shard 2 of 3 FAILED: database $tmp/missing.sqlite.shards/shard-2-of-3.sqlite is missing"
run corrupt 1 "shard 2 of 3 FAILED: database $tmp/corrupt.sqlite.shards/shard-2-of-3.sqlite fails the integrity check"
run othersweep 3 "hexclimb merge failed"
grep -qF -- "--only 2 " "$tmp/fail.log" || fail "no '--only 2' re-run command printed"

# the re-run of only shard 2 completes and merges (here: the 'fail' case)
DAMAGE="" PATH="$tmp/bin:$PATH" HEXCLIMB="$tmp/bin/hexclimb" \
  scripts/slurm-array.sh --only 2 "$sweep" "$tmp/fail.sqlite" > "$tmp/redo.log" 2>&1 \
  || { cat "$tmp/redo.log" >&2; fail "--only 2 after a failed shard 2"; }
grep -qF "submitting cluster_sweep as --array=2 of N=3" "$tmp/redo.log" || fail "--only 2 did not submit --array=2 with N=3"
[ "$(sqlite3 "$tmp/fail.sqlite" 'SELECT count(*) FROM runs;')" = 12 ] || fail "--only 2: merged database lacks runs"
echo "ok: --only 2 re-run merged"
# a different N for the same shard folder is refused
rc=0; PATH="$tmp/bin:$PATH" HEXCLIMB="$tmp/bin/hexclimb" \
  scripts/slurm-array.sh --only 1 "$sweep" "$tmp/outcome.sqlite" 4 > "$tmp/n.log" 2>&1 || rc=$?
if [ "$rc" -ne 2 ] || ! grep -qF "were made with N_TASKS=3, not 4" "$tmp/n.log"; then
  cat "$tmp/n.log" >&2; fail "a different N was not refused (exit $rc)"
fi
echo "ok: different N refused"
