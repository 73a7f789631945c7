#!/usr/bin/env bash
# make demo: the main job on its defaults — a small sweep into results/, then its report.
set -euo pipefail
HEXCLIMB=${1:-build/hexclimb}
cd "$(dirname "$0")/.."
mkdir -p results
rm -f results/demo.sqlite results/demo.sqlite-wal results/demo.sqlite-shm
"$HEXCLIMB" sweep configs/sweeps/demo.toml --db results/demo.sqlite -j 2
"$HEXCLIMB" query --db results/demo.sqlite --summary
"$HEXCLIMB" report --db results/demo.sqlite --out results/demo/report --views 6
echo "report: open results/demo/report/index.html in a browser"
