#!/usr/bin/env bash
# CTest statics_scipy_crosscheck: 50 random stances, μ* from the C++ LP (Clp) and from
# tests/statics_crosscheck.py (scipy linprog, Jacobians by finite differences).
#   statics_crosscheck.sh PATH/TO/hexclimb-statics-export
set -euo pipefail
export_bin="$1"
here="$(cd "$(dirname "$0")" && pwd)"
# python3-scipy is Debian's: prefer an interpreter on PATH that has it, else the system one.
py=""
for cand in python3 /usr/bin/python3; do
  if "$cand" -c "import scipy.optimize, numpy" 2>/dev/null; then py="$cand"; break; fi
done
[ -n "$py" ] || { echo "statics_crosscheck: no python3 with scipy (scripts/install-deps.sh installs python3-scipy)" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$export_bin" "$tmp/stances.json" 50 11
"$py" "$here/statics_crosscheck.py" "$tmp/stances.json"
