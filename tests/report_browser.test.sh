#!/usr/bin/env bash
# Browser check of `hexclimb report`: Debian's chromium, installed by the project's
# own dependency script, renders the page headless and offline; inside the
# feasibility map's box the screenshot shows the cells in their own colours — more
# than one colour of the scale, not blank, not one flat colour — and the static
# bound's markers in its colour.  The same check on a page without the cells, or
# without the bound, must fail (the check can fail).  A view the report linked passes
# its own ?selftest (software WebGL, as tests/view.test.sh runs it).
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
sed 's|</style>|svg .static-bound{display:none}</style>|' "$T/report/index.html" >"$T/report/nobound.html"
shoot "file://$T/report/nobound.html" "$T/nobound.png"
if python3 tests/report_check.py pixels "$T/report/nobound.html" "$T/nobound.png" 2>"$T/neg.err"; then
  echo "FAIL: the pixel check accepted a page whose static bound is hidden" >&2; exit 1
fi
echo "ok: a page with the static bound hidden is rejected: $(cat "$T/neg.err")"

# A linked view (the run nearest the boundary) passes its self-test.
view=$(python3 - "$T/report/index.html" <<'PY'
import re, sys
s = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<p id="boundary-run" data-key="[0-9a-f]+">.*?<a class="view-link" href="(views/[0-9a-f]+\.html)"', s)
print(m.group(1) if m else "")
PY
)
[ -n "$view" ] || { echo "FAIL: the run nearest the boundary has no view link" >&2; exit 1; }
rm -rf "$T/profile"
timeout 180 "$CHROMIUM" --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
  --disable-background-networking --disable-component-update --disable-sync --no-first-run --disable-quic \
  --disable-extensions --user-data-dir="$T/profile" --force-device-scale-factor=1 --window-size=1280,900 \
  --virtual-time-budget=10000 --dump-dom "file://$T/report/$view?selftest" >"$T/dom.html" 2>"$T/chromium.log" ||
  { tail -20 "$T/chromium.log" >&2; echo "FAIL: chromium exited with an error on $view" >&2; exit 1; }
r=$(python3 -c 'import html, re, sys
m = re.search(r"<div id=\"selftest\"[^>]*>(.*?)</div>", open(sys.argv[1], encoding="utf-8").read(), re.S)
print(html.unescape(m.group(1)) if m else "NO SELFTEST ELEMENT")' "$T/dom.html")
case "$r" in "SELFTEST PASS"*) echo "ok: linked view $view: ${r:0:100}" ;;
  *) echo "FAIL: linked view $view: $r" >&2; exit 1 ;; esac
echo "report_browser.test.sh: all checks passed"
