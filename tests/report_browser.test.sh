#!/usr/bin/env bash
# Browser check of `hexclimb report`: Debian's chromium, installed by the project's
# own dependency script, renders the page headless and offline; inside the
# feasibility map's box the screenshot shows the cells in their own colours — more
# than one colour of the scale, not blank, not one flat colour.  The same check on a
# blank page must fail (the check can fail).
# Usage: bash tests/report_browser.test.sh path/to/hexclimb   (from the source root; ctest does this)
set -euo pipefail
HEXCLIMB=$(realpath "${1:?usage: report_browser.test.sh HEXCLIMB}")
cd "$(dirname "$0")/.."

# Idempotent: installs the Debian package chromium only if it is missing (CI: root, fresh machine).
scripts/install-deps.sh --browser
CHROMIUM=$(command -v chromium || true)
[ -n "$CHROMIUM" ] || { echo "FAIL: scripts/install-deps.sh --browser did not provide 'chromium'" >&2; exit 1; }

T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$HEXCLIMB" sweep tests/data/report_tiny.toml --db "$T/r.sqlite" -j 2 --progress-interval 60 2>"$T/sweep.log"
"$HEXCLIMB" report --db "$T/r.sqlite" --out "$T/report" >/dev/null

shoot() {  # shoot URL PNG: one headless screenshot with a fresh profile, no network services
  rm -rf "$T/profile"
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --disable-quic --disable-extensions \
    --user-data-dir="$T/profile" --force-device-scale-factor=1 --hide-scrollbars \
    --window-size=1280,1000 --screenshot="$2" "$1" >"$T/chromium.log" 2>&1 || {
      echo "FAIL: chromium exited with an error:" >&2; tail -20 "$T/chromium.log" >&2; exit 1; }
  [ -s "$2" ] || { echo "FAIL: chromium wrote no screenshot $2" >&2; tail -20 "$T/chromium.log" >&2; exit 1; }
}

shoot "file://$T/report/index.html" "$T/shot.png"
python3 tests/report_check.py pixels "$T/report/index.html" "$T/shot.png"

# The check must reject a page without the map drawn: the same page with its cells hidden.
sed 's|</style>|svg#feasibility-map .cells{display:none}</style>|' "$T/report/index.html" >"$T/report/hidden.html"
shoot "file://$T/report/hidden.html" "$T/hidden.png"
if python3 tests/report_check.py pixels "$T/report/hidden.html" "$T/hidden.png" 2>"$T/neg.err"; then
  echo "FAIL: the pixel check accepted a page whose map cells are hidden" >&2; exit 1
fi
echo "ok: a page with hidden cells is rejected: $(cat "$T/neg.err")"
echo "report_browser.test.sh: all checks passed"
