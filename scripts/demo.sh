#!/usr/bin/env bash
# make demo: the main job on its defaults — a small sweep into results/, then its report.
# Falls back to single walk runs when this build has no sweep runner yet.
set -euo pipefail
HEXCLIMB=${1:-build/hexclimb}
cd "$(dirname "$0")/.."
mkdir -p results
if "$HEXCLIMB" sweep --help >/dev/null 2>&1 && [ -f configs/sweeps/demo.toml ]; then
  rm -f results/demo.sqlite results/demo.sqlite-wal results/demo.sqlite-shm
  "$HEXCLIMB" sweep configs/sweeps/demo.toml --db results/demo.sqlite -j 2
  "$HEXCLIMB" query --db results/demo.sqlite --summary
  if "$HEXCLIMB" report --help >/dev/null 2>&1; then
    "$HEXCLIMB" report --db results/demo.sqlite --out results/demo/report
    echo "report: open results/demo/report/index.html in a browser"
  fi
else
  for kf in 1.0 0.3 0.05; do
    echo "== walk, contact.friction = $kf"
    "$HEXCLIMB" sim configs/scenarios/walk.toml --set contact.friction=$kf | tee "results/walk_kf$kf.txt"
  done
fi
