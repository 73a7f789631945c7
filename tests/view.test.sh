#!/usr/bin/env bash
# 3-D replay pages (`sim --view`, `replay --view`): Debian's chromium, headless with software
# WebGL (SwiftShader), opens each page offline with ?selftest and reads back the page's own
# self-test from the DOM (analysis/view/viewer.js: no console error, no network request,
# canvas not blank, frames differ where the robot moved, event jump sets the scrubber,
# view.state() at the ends = body_initial / body_final within 1 mm, side-camera projection
# within 3 px of the drawn body).  The page's poses, as it decodes and interpolates its kept
# frames, at every row of the run's 100 Hz --trace: body and feet within 1 mm; the whole pole
# climb's page at most 3 MB.  A page with a wrong body_final must fail (the check can
# fail); a stored run that does not reproduce says so on stderr and in the page; bad input
# exits 2.
# Usage: bash tests/view.test.sh path/to/hexclimb   (from the source root; ctest does this)
set -euo pipefail
HEXCLIMB=$(realpath "${1:?usage: view.test.sh HEXCLIMB}")
cd "$(dirname "$0")/.."

scripts/install-deps.sh --browser   # idempotent: chromium and libjs-three (three.js r111)
CHROMIUM=$(command -v chromium || true)
[ -n "$CHROMIUM" ] || { echo "FAIL: scripts/install-deps.sh --browser did not provide 'chromium'" >&2; exit 1; }

T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

dump_dom() {  # dump_dom URL BUDGET_MS TIMEOUT_S OUT WHAT: headless Chromium's DOM of URL after BUDGET_MS of virtual time
  rm -rf "$T/profile"
  timeout "$3" "$CHROMIUM" --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run --disable-quic \
    --disable-extensions --user-data-dir="$T/profile" --force-device-scale-factor=1 --window-size=1280,900 \
    --virtual-time-budget="$2" --dump-dom "$1" >"$4" 2>"$T/chromium.log" ||
    { tail -20 "$T/chromium.log" >&2; fail "chromium exited with an error on $5"; }
}

selftest() {  # selftest PAGE [FRAGMENT]: prints the #selftest text of PAGE?selftest[#FRAGMENT]
  dump_dom "file://$1?selftest${2:+#$2}" 10000 180 "$T/dom.html" "$1"
  python3 - "$T/dom.html" <<'PY'
import html, re, sys
dom = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<div id="selftest"[^>]*>(.*?)</div>', dom, re.S)
print(html.unescape(m.group(1)) if m else "NO SELFTEST ELEMENT")
PY
}

# 1. sim --view of the default pole climb: under 10 MB, self-test passes.
"$HEXCLIMB" sim configs/scenarios/pole_climb.toml --view "$T/pole.html" --trace "$T/pole.csv" >"$T/sim.out" 2>"$T/sim.err" ||
  { cat "$T/sim.err" >&2; fail "sim --view exited non-zero"; }
grep -q '^view: ' "$T/sim.err" || fail "sim --view did not report the page it wrote"
size=$(stat -c %s "$T/pole.html")
[ "$size" -le 3000000 ] || fail "pole climb view is $size bytes (limit 3 MB)"
echo "ok: $(cat "$T/sim.err")"
r=$(selftest "$T/pole.html")
echo "$r"
case "$r" in "SELFTEST PASS"*) ;; *) fail "pole climb view: $r" ;; esac
# 1a. A link opens the view at a moment: #t=SECONDS, #stage=NAME (the self-test checks the clock, the
# scrubber and the stage label); a fragment naming no stage of the run fails the self-test.
r=$(selftest "$T/pole.html" "t=142.5")
case "$r" in "SELFTEST PASS"*"opened at 142.500 s as #t=142.5 says"*) ;; *) fail "pole climb view at #t=142.5: $r" ;; esac
r=$(selftest "$T/pole.html" "stage=onto_top.112")
case "$r" in "SELFTEST PASS"*"as #stage=onto_top.112 says"*) ;; *) fail "pole climb view at #stage=onto_top.112: $r" ;; esac
r=$(selftest "$T/pole.html" "stage=no_such_stage")
case "$r" in "SELFTEST FAIL"*"names no time or stage"*) ;; *) fail "a view at #stage=no_such_stage passed: $r" ;; esac
echo "ok: #t= and #stage= open the view at their moment"

# 1b. Every pose the page shows, decoded and interpolated by the page itself in the browser, at each
# row of the run's 100 Hz trace: the body box's corners and the drawn feet within 1 mm of the trace's,
# and the stage and each foot's contact state (air, contact, sliding) the trace's.
python3 - "$T/pole.html" "$T/pole.csv" "$T/probe.html" <<'PY'
import csv, json, sys
page, rows = open(sys.argv[1], encoding="utf-8").read(), list(csv.DictReader(open(sys.argv[2])))
tag = '<script type="application/json" id="run-data">'
times = json.dumps([float(r["t"]) for r in rows])
page = page.replace(tag, '<script type="application/json" id="probe-times">%s</script>\n%s' % (times, tag), 1)
open(sys.argv[3], "w", encoding="utf-8").write(page)
PY
dump_dom "file://$T/probe.html?probe" 30000 300 "$T/probe.dom" "the probe page"
cat >"$T/compare.py" <<'PY'
import csv, html, json, math, re, sys
dom = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<pre id="probe">(\[.*?)</pre>', dom, re.S)
if not m: print("FAIL: the page wrote no probe"); sys.exit(1)
shown, rows = json.loads(html.unescape(m.group(1))), list(csv.DictReader(open(sys.argv[2])))
page = open(sys.argv[3], encoding="utf-8").read()
robot = json.loads(re.search(r'"robot":(\{[^{}]*\})', page).group(1))
h = (robot["a"] / 2, robot["b"] / 2, robot["c"] / 2)
def rot(q, v):  # q = (w, x, y, z) applied to v
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z); w, x, y, z = w / n, x / n, y / n, z / n
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)
corners = [(sx * h[0], sy * h[1], sz * h[2]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
if len(shown) != len(rows): print("FAIL: %d poses for %d trace rows" % (len(shown), len(rows))); sys.exit(1)
body = feet = 0.0; at_body = at_feet = 0.0; states = 0
for s, r in zip(shown, rows):
    want = [r["stage"]] + [(2 if r["sliding%d" % l] == "1" else 1) if r["contact%d" % l] == "1" else 0 for l in range(1, 7)]
    if s[26:33] != want:
        states += 1
        if states <= 3: print("at %.3f s the page shows stage and feet %s, the trace %s" % (s[0], s[26:33], want))
    t, p, q = s[0], s[1:4], s[4:8]
    tp, tq = [float(r[k]) for k in ("x", "y", "z")], [float(r[k]) for k in ("qw", "qx", "qy", "qz")]
    for c in corners:
        a, b = rot(q, c), rot(tq, c)
        e = math.dist([p[i] + a[i] for i in range(3)], [tp[i] + b[i] for i in range(3)])
        if e > body: body, at_body = e, t
    for l in range(6):
        f = s[8 + 3 * l: 11 + 3 * l]
        e = math.dist(f, [float(r["foot%d_%s" % (l + 1, k)]) for k in "xyz"])
        if e > feet: feet, at_feet = e, t
print("the page at the %d rows of the 100 Hz trace: body corners within %.3f mm (worst at %.2f s), feet within %.3f mm (at %.2f s); "
      "%d rows with another stage or contact state" % (len(rows), body * 1e3, at_body, feet * 1e3, at_feet, states))
sys.exit(0 if body <= 1e-3 and feet <= 1e-3 and states == 0 else 1)
PY
python3 "$T/compare.py" "$T/probe.dom" "$T/pole.csv" "$T/pole.html" || fail "the pole climb view misses its trace by more than 1 mm"
echo "ok: the page's poses at the trace's rows are within 1 mm"
# The comparison can fail: one foot of one row 2 mm off, or one foot's state another, fails it.
python3 - "$T/probe.dom" "$T/bad1.dom" "$T/bad2.dom" <<'PY'
import html, json, re, sys
dom = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<pre id="probe">(\[.*?)</pre>', dom, re.S)
rows = json.loads(html.unescape(m.group(1)))
def write(path, rows):
    open(path, "w", encoding="utf-8").write(dom[:m.start(1)] + html.escape(json.dumps(rows), quote=False) + dom[m.end(1):])
k = len(rows) // 2
bad = json.loads(json.dumps(rows)); bad[k][10] += 2e-3; write(sys.argv[2], bad)
bad = json.loads(json.dumps(rows)); bad[k][29] = (bad[k][29] + 1) % 3; write(sys.argv[3], bad)
PY
for b in bad1 bad2; do
  if python3 "$T/compare.py" "$T/$b.dom" "$T/pole.csv" "$T/pole.html" >"$T/$b.out"; then
    fail "the trace comparison accepted a probe with a foot off ($b): $(cat "$T/$b.out")"
  fi
done
echo "ok: a foot 2 mm off or in another contact state fails the comparison"

# 1c. One simulation gives the result and the view: `sim --json --view` prints the same result,
# bit for bit (all but the wall time), as `sim --json` without a view.
"$HEXCLIMB" sim configs/scenarios/walk.toml --seed 3 --set perturb.noise.angle_rad=0.004 --json >"$T/plain.json"
"$HEXCLIMB" sim configs/scenarios/walk.toml --seed 3 --set perturb.noise.angle_rad=0.004 --json \
  --view "$T/walk.html" >"$T/viewed.json" 2>"$T/walk.err"
python3 - "$T/plain.json" "$T/viewed.json" <<'PY' || fail "sim --view changed the run's result"
import hashlib, json, sys
def physical(path):
    r = json.load(open(path))
    r.pop("wall_time_s")
    return hashlib.sha1(json.dumps(r, sort_keys=False).encode()).hexdigest()
a, b = physical(sys.argv[1]), physical(sys.argv[2])
print("ok: sim --json with and without --view: digest %s / %s" % (a[:12], b[:12]))
sys.exit(0 if a == b else 1)
PY

# 2. The check can fail: the same page with body_final moved by 1 cm.
python3 - "$T/pole.html" "$T/bad.html" <<'PY'
import re, sys
s = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'"body_final":\[([-0-9.e]+)', s)
s = s[:m.start(1)] + repr(float(m.group(1)) + 0.01) + s[m.end(1):]
open(sys.argv[2], "w", encoding="utf-8").write(s)
PY
r=$(selftest "$T/bad.html")
case "$r" in "SELFTEST FAIL:"*"body_final"*) echo "ok: a page with a wrong body_final fails: ${r:0:120}" ;;
  *) fail "the self-test accepted a page whose body_final is 1 cm off: $r" ;; esac

# 3. replay --view of a stored run: reproduces, self-test passes.
"$HEXCLIMB" sweep tests/data/report_tiny.toml --db "$T/r.sqlite" -j 2 --progress-interval 60 2>"$T/sweep.log"
key=$(sqlite3 "$T/r.sqlite" "SELECT key FROM runs WHERE status='done' ORDER BY success DESC, run_index LIMIT 1")
"$HEXCLIMB" replay --db "$T/r.sqlite" --run "$key" --view "$T/replay.html" >"$T/replay.out" 2>"$T/replay.err" ||
  { cat "$T/replay.out" "$T/replay.err" >&2; fail "replay --view exited non-zero"; }
grep -q "reproduces the stored run" "$T/replay.out" || fail "replay --view: run does not reproduce"
r=$(selftest "$T/replay.html")
echo "$r"
case "$r" in "SELFTEST PASS"*) ;; *) fail "replay view: $r" ;; esac

# 4. A stored run that the re-simulation does not reproduce: said on stderr and in the page.
sqlite3 "$T/r.sqlite" "UPDATE runs SET result_json = replace(result_json, '\"steps\":', '\"steps\":1') WHERE key = '$key'"
set +e
"$HEXCLIMB" replay --db "$T/r.sqlite" --run "$key" --view "$T/mismatch.html" >"$T/mm.out" 2>"$T/mm.err"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "replay --view of a tampered run exited $rc (expected 1)"
grep -q "does NOT reproduce stored run" "$T/mm.err" || fail "replay --view: no mismatch on stderr: $(cat "$T/mm.err")"
grep -q "This re-simulation does NOT reproduce stored run" "$T/mismatch.html" || fail "the page does not state the mismatch"
echo "ok: a run that does not reproduce is flagged on stderr and in the page"

# 5. Bad input: exit code 2 and a clear message.
expect2() {  # expect2 WHAT PATTERN CMD...
  local what=$1 pat=$2; shift 2
  set +e; "$@" >"$T/bad.out" 2>"$T/bad.err"; local rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "$what: exit code $rc (expected 2): $(cat "$T/bad.err")"
  grep -q "$pat" "$T/bad.err" || fail "$what: message '$(cat "$T/bad.err")' lacks '$pat'"
  echo "ok: $what: $(cat "$T/bad.err")"
}
expect2 "unknown run key" "no stored run" "$HEXCLIMB" replay --db "$T/r.sqlite" --run ffffffffffff --view "$T/x.html"
expect2 "unwritable view path (replay)" "cannot write the view" \
  "$HEXCLIMB" replay --db "$T/r.sqlite" --run "$key" --view "$T/no/such/dir/x.html"
expect2 "unwritable view path (sim)" "cannot write the view" \
  "$HEXCLIMB" sim configs/scenarios/walk.toml --view "$T/no/such/dir/x.html"
expect2 "view path is a directory" "cannot write the view" "$HEXCLIMB" sim configs/scenarios/walk.toml --view "$T"
echo "view.test.sh: all checks passed"
