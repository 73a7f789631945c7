#!/usr/bin/env bash
# The report of a pole -> ledge map (tests/data/report_variants.toml: a tiny sweep from the top, the
# rule in force) names each cell's variant and outlines each variant's region: `report_check.py
# variants` recounts the variant per cell from runs.ledge_variant and the outline from the cells, and
# it rejects a page with one cell's variant or one outline edge changed.
# Usage: bash tests/report_variants.test.sh path/to/hexclimb   (from the source root; ctest does this)
set -euo pipefail
HEXCLIMB=$(realpath "${1:?usage: report_variants.test.sh HEXCLIMB}")
cd "$(dirname "$0")/.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

"$HEXCLIMB" sweep tests/data/report_variants.toml --db "$T/v.sqlite" -j 2 --progress-interval 60 2>"$T/sweep.log"
"$HEXCLIMB" report --db "$T/v.sqlite" --out "$T/report" --views 0 >"$T/out.txt"
# The runs themselves: none at -0.2 and 0.8 (time 0), level at 0, tilt at 0.2.
got=$(sqlite3 "$T/v.sqlite" "SELECT group_concat(p_ledge_delta_a || '=' || ledge_variant, ' ') FROM (SELECT DISTINCT p_ledge_delta_a, ledge_variant FROM runs ORDER BY p_ledge_delta_a)")
[ "$got" = "-0.2=none 0.0=level 0.2=tilt 0.8=none" ] || { echo "FAIL: variants per delta/a: $got" >&2; exit 1; }
python3 tests/report_check.py variants "$T/report/index.html" "$T/v.sqlite"
# A cell naming another variant, and an outline edge moved, are caught.
sed '0,/data-variant="tilt"/s//data-variant="level"/' "$T/report/index.html" >"$T/bad_cell.html"
if python3 tests/report_check.py variants "$T/bad_cell.html" "$T/v.sqlite" 2>/dev/null; then
  echo "FAIL: report_check variants accepts a cell naming the wrong variant" >&2; exit 1
fi
python3 - "$T/report/index.html" "$T/bad_edge.html" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
i = s.index('class="region-line" d="M')
j = s.index("L", i)
# Shift the first edge's start by one cell width (48 px or whatever the layout says).
w = float(re.search(r'data-cell-w="([0-9.]+)"', s).group(1))
m = re.match(r'class="region-line" d="M([-0-9.]+) ', s[i:])
x = float(m.group(1)) + w
s = s[:i] + 'class="region-line" d="M%g ' % x + s[i + m.end():]
open(sys.argv[2], "w").write(s)
PY
if python3 tests/report_check.py variants "$T/bad_edge.html" "$T/v.sqlite" 2>/dev/null; then
  echo "FAIL: report_check variants accepts an outline off its cells' boundary" >&2; exit 1
fi
echo "report_variants: ok"
