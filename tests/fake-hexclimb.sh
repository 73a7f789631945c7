#!/usr/bin/env bash
# Placeholder for the real `hexclimb` while the sweep runner (issue 3) is not
# merged: mimics `sweep --shard K/N --db F`, `merge` and `query --summary` with
# sqlite3 so that scripts/slurm-array.sh and tests/cluster.test.sh can be
# developed.  Select it with HEXCLIMB=tests/fake-hexclimb.sh.
# Sweep file: only `runs = N` is read (default 12).  Each run sleeps
# FAKE_HEXCLIMB_RUN_S seconds (default 0.1).
set -euo pipefail

die() { echo "fake-hexclimb: $*" >&2; exit 2; }

cmd=${1:-}; shift || true
case "$cmd" in
  sweep)
    sweep=${1:?sweep file}; shift
    db="" shard="0/1" threads=1
    while [ $# -gt 0 ]; do
      case "$1" in
        --db) db=$2; shift 2 ;;
        --shard) shard=$2; shift 2 ;;
        -j) threads=$2; shift 2 ;;
        *) die "unknown option $1" ;;
      esac
    done
    [ -n "$db" ] || die "--db is required"
    [ -f "$sweep" ] || die "no sweep file $sweep"
    k=${shard%/*} n=${shard#*/}
    runs=$(sed -n 's/^runs *= *\([0-9]*\).*/\1/p' "$sweep" | head -n1)
    runs=${runs:-12}
    hash=$(sha256sum "$sweep" | cut -c1-16)
    name=$(basename "$sweep" .toml)
    sqlite3 "$db" <<SQL
PRAGMA journal_mode=WAL;
CREATE TABLE IF NOT EXISTS sweeps(name TEXT, hash TEXT PRIMARY KEY, host TEXT, threads INTEGER,
  created_at TEXT, finished_at TEXT);
CREATE TABLE IF NOT EXISTS runs(key TEXT PRIMARY KEY, sweep TEXT, scenario TEXT, seed INTEGER,
  status TEXT, success INTEGER, failure_mode TEXT, sim_time_s REAL, wall_time_s REAL,
  started_at TEXT, finished_at TEXT, host TEXT, threads INTEGER);
INSERT OR IGNORE INTO sweeps VALUES('$name', '$hash', '$(hostname)', $threads, datetime('now'), NULL);
SQL
    for ((i = k; i < runs; i += n)); do
      sleep "${FAKE_HEXCLIMB_RUN_S:-0.1}"
      sqlite3 "$db" "INSERT OR IGNORE INTO runs VALUES(
        '$hash-$i', '$name', 'walk', $((i * 7919 % 1000)), 'done', $((i % 3 != 0)),
        $( ((i % 3 == 0)) && echo "'slip'" || echo NULL ), $i * 0.25, abs(random() % 1000) / 1000.0,
        datetime('now'), datetime('now'), '$(hostname)', $threads);"
    done
    sqlite3 "$db" "UPDATE sweeps SET finished_at = datetime('now');"
    ;;
  merge)
    out=${1:?out}; shift
    [ $# -gt 0 ] || die "merge: no shard databases"
    for s in "$@"; do
      [ -f "$s" ] || die "merge: no such database $s"
      [ "$(sqlite3 "$s" 'PRAGMA integrity_check')" = ok ] || die "merge: $s is corrupt"
    done
    first=$1
    sqlite3 "$out" ".read /dev/stdin" <<SQL
ATTACH '$first' AS s;
CREATE TABLE IF NOT EXISTS sweeps AS SELECT * FROM s.sweeps WHERE 0;
CREATE TABLE IF NOT EXISTS runs AS SELECT * FROM s.runs WHERE 0;
DETACH s;
SQL
    for s in "$@"; do
      h1=$(sqlite3 "$first" 'SELECT hash FROM sweeps') h2=$(sqlite3 "$s" 'SELECT hash FROM sweeps')
      [ "$h1" = "$h2" ] || die "merge: $s is from a different sweep"
      sqlite3 "$out" "ATTACH '$s' AS s; INSERT OR IGNORE INTO runs SELECT * FROM s.runs
        WHERE key NOT IN (SELECT key FROM main.runs);
        INSERT INTO sweeps SELECT * FROM s.sweeps WHERE (SELECT count(*) FROM main.sweeps) = 0;"
    done
    ;;
  query)
    [ "${1:-}" = --db ] || die "query: --db FILE first"
    db=$2; shift 2
    [ "${1:-}" = --summary ] || die "query: only --summary is faked"
    sqlite3 -header -column "$db" \
      "SELECT sweep, count(*) AS runs, avg(success) AS success_rate FROM runs GROUP BY sweep"
    ;;
  *) die "unknown command '$cmd' (sweep, merge, query)" ;;
esac
