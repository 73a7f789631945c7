#!/usr/bin/env bash
# Rewrites the golden files of tests/golden.test.sh (tests/data/golden/) from a build:
#   scripts/regen-golden.sh [build/hexclimb]
# Run it only when a change of the physics, of a programme or of a default is meant to
# move the results (not for a refactor: that must pass the test unchanged), and commit the
# new golden files with that change, saying in the commit why they moved.
set -euo pipefail
cd "$(dirname "$0")/.."
HEX=$(realpath "${1:-build/hexclimb}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source tests/golden_dump.sh
golden_dump "$HEX" tests/data/golden "$T"
git --no-pager diff --stat -- tests/data/golden || true
