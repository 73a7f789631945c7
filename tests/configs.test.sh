#!/usr/bin/env bash
# Every shipped scenario and sweep file is valid and runs: scenarios through
# `hexclimb params` and a short `sim`, sweeps through their first run.
set -euo pipefail
HEXCLIMB=${1:?usage: configs.test.sh HEXCLIMB}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
for sc in configs/scenarios/*.toml; do
  "$HEXCLIMB" params "$sc" > "$tmp/params.txt" || fail "params $sc"
  grep -q '^sim.dt_s ' "$tmp/params.txt" || fail "params $sc lists no sim.dt_s"
  "$HEXCLIMB" sim "$sc" --set sim.max_steps=200 --json > "$tmp/sim.json" || fail "sim $sc"
  python3 -c "import json,sys; d=json.load(open('$tmp/sim.json')); assert d['steps'] > 0, d" || fail "sim $sc ran no step"
done
for sw in configs/sweeps/*.toml; do
  name=$(basename "$sw" .toml)
  "$HEXCLIMB" sweep "$sw" --db "$tmp/$name.sqlite" --max-runs 1 -j 1 --wall-limit 0 2> "$tmp/$name.log" \
    || { cat "$tmp/$name.log" >&2; fail "sweep $sw"; }
  n=$(sqlite3 "$tmp/$name.sqlite" "SELECT count(*) FROM runs WHERE status = 'done'")
  [ "$n" = 1 ] || fail "sweep $sw stored $n done runs, expected 1"
done
echo "configs: all scenario and sweep files valid"
