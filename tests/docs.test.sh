#!/usr/bin/env bash
# The documentation's commands, run (issue 39): every command of a fenced block in README.md
# and docs/*.md runs once against fixtures (a tiny walk sweep, the demo's first runs) and must
# exit 0; the commands that cannot run here are skipped with their reason, a long sweep is cut
# with --max-runs, and a command of a new kind fails until it has a rule (tests/docs_commands.py
# says which, and how placeholders are filled).  The pages' relative links must resolve, and the
# README must still start with `make demo` and `make test`.  About 1.5 min on 2 cores.
# Usage: bash tests/docs.test.sh path/to/hexclimb   (from the source root; ctest does this)
set -euo pipefail
HEXCLIMB=$(realpath "${1:?usage: docs.test.sh HEXCLIMB}")
cd "$(dirname "$0")/.."
exec python3 tests/docs_commands.py "$HEXCLIMB"
