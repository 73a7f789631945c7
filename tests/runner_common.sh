# Helpers of the runner's end-to-end tests (sourced by tests/runner_*.test.sh).
# Usage in a test: source tests/runner_common.sh "$1"
set -euo pipefail
HEX=$(realpath "$1")
ROOT=$(pwd)
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$T"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "ok: $*"; }

# A test-local copy of a sweep file whose scenario path is absolute (the test runs in $T).
#   make_sweep NAME EXTRA_SET_LINES  → prints the path
make_sweep() {
  local name=$1 set_lines=$2 f="$T/$1.toml"
  cat > "$f" <<TOML
name = "$name"
scenario = "$ROOT/configs/scenarios/walk.toml"
seed = 11
[set]
$set_lines
[grid]
"contact.friction" = [0.15, 0.3, 0.6, 1.0, 1.5]
"walk.step_length" = { start = 0.1, stop = 0.3, count = 6 }
TOML
  echo "$f"
}

# Every stored value of a database except execution columns (wall time, timestamps),
# exactly (quote() prints reals in round-trip form), in key order.
dump_rows() {
  local db=$1 cols
  cols=$(sqlite3 "$db" "SELECT group_concat('quote(\"' || name || '\")', ' || ''|'' || ') FROM
           (SELECT name FROM pragma_table_info('runs') WHERE name NOT IN ('wall_time_s', 'finished_at') ORDER BY name)")
  sqlite3 "$db" "SELECT $cols FROM runs ORDER BY key"
  sqlite3 "$db" "SELECT key, joint, quote(peak_nm), quote(peak_norm), quote(saturation_s) FROM torque_peaks ORDER BY key, joint"
  sqlite3 "$db" "SELECT key, quote(t), kind, stage, leg, link, detail FROM events ORDER BY key, rowid"
  sqlite3 "$db" "SELECT key, stage_index, stage, metric, quote(value) FROM stage_metrics ORDER BY key, stage_index, metric"
  sqlite3 "$db" "SELECT key, stage_index, stage, quote(min_friction), quote(time_s), quote(binding) FROM stage_statics ORDER BY key, stage_index"
  sqlite3 "$db" "SELECT sweep, run_index, key FROM sweep_runs ORDER BY sweep, run_index"
}

same_rows() {  # same_rows A.sqlite B.sqlite LABEL
  dump_rows "$1" > "$T/a.dump"
  dump_rows "$2" > "$T/b.dump"
  [ -s "$T/a.dump" ] || fail "$3: empty dump of $1"
  if ! cmp -s "$T/a.dump" "$T/b.dump"; then
    diff "$T/a.dump" "$T/b.dump" | head -4 | cut -c1-300 >&2
    fail "$3: rows differ between $1 and $2"
  fi
  pass "$3"
}

# The columns of `runs` exactly as PRAGMA table_info gives them (order, types, constraints).
same_columns() {  # same_columns A.sqlite B.sqlite LABEL
  [ "$(sqlite3 "$1" 'PRAGMA table_info(runs)')" = "$(sqlite3 "$2" 'PRAGMA table_info(runs)')" ] ||
    { diff <(sqlite3 "$1" 'PRAGMA table_info(runs)') <(sqlite3 "$2" 'PRAGMA table_info(runs)') | head -6 >&2
      fail "$3: the columns of runs differ between $1 and $2"; }
  pass "$3"
}

integrity_ok() { [ "$(sqlite3 "$1" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check of $1"; }
count_runs() { [ -e "$1" ] || { echo 0; return; }; sqlite3 "$1" "SELECT count(*) FROM runs WHERE status IN ('done', 'error')" 2>/dev/null || echo 0; }
