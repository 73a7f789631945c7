#!/usr/bin/env bash
# hexclimb report on a database made by a real short sweep (tests/data/report_tiny.toml):
# the page is well-formed and self-contained, holds one feasibility map whose cells
# equal `hexclimb query --feasibility`; every map over friction draws the static bound
# (the largest runs.static_min_friction per column, an infinite one at the edge), the
# per-stage chart shows stage_statics of the run nearest the boundary; views of the
# linked runs (each cell's earliest failure and first success, the boundary run) are
# written into views/ up to --views N, the others get the replay --view command, and a
# run that does not reproduce is marked in the page and in its view; --compare gives
# B − A per cell; bad inputs (a database that is not hexclimb's, an empty sweep, a key
# that was not varied) are clear errors with a non-zero exit and no page written.
# Usage: bash tests/report.test.sh path/to/hexclimb   (from the source root; ctest does this)
set -euo pipefail
HEXCLIMB=$(realpath "${1:?usage: report.test.sh HEXCLIMB}")
cd "$(dirname "$0")/.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
X=contact.friction Y=walk.step_length

"$HEXCLIMB" sweep tests/data/report_tiny.toml --db "$T/a.sqlite" -j 2 --progress-interval 60 2>"$T/sweep.log"
"$HEXCLIMB" report --db "$T/a.sqlite" --out "$T/report" >"$T/out.txt"
grep -q "report: $T/report/index.html" "$T/out.txt"
"$HEXCLIMB" query --db "$T/a.sqlite" --feasibility $X $Y --csv >"$T/a.csv"
python3 tests/report_check.py page "$T/report/index.html" "$T/a.csv"
python3 tests/report_check.py recount "$T/report/index.html" "$T/a.sqlite"
# ... and the recount is a check: a page whose first cell says one success more is refused.
python3 -c 'import re, sys; t = open(sys.argv[1]).read(); open(sys.argv[2], "w").write(re.sub(r"data-k=\"(\d+)\"", lambda m: "data-k=\"%d\"" % (int(m.group(1)) + 1), t, count=1))' \
  "$T/report/index.html" "$T/recount_bad.html"
! cmp -s "$T/report/index.html" "$T/recount_bad.html" || { echo "FAIL: recount mutation changed nothing" >&2; exit 1; }
if python3 tests/report_check.py recount "$T/recount_bad.html" "$T/a.sqlite" 2>/dev/null; then
  echo "FAIL: report_check recount accepts a cell whose k differs from the runs" >&2; exit 1
fi
python3 tests/report_check.py views "$T/report/index.html" "$T/a.sqlite" 12

# The static bound: the walk's is 0 everywhere (level ground), so the test gives the runs
# distinct bounds (a copy of the database: the report only reads them) — per run
# 0.1 + 0.05·(run_index mod 7), and no friction enough for one run of step length 0.25 —
# and checks each map's marks against the largest per column, recomputed from the database.
sqlite3 "$T/a.sqlite" ".backup '$T/bounds.sqlite'"
sqlite3 "$T/bounds.sqlite" "UPDATE runs SET static_min_friction = 0.1 + 0.05 * (run_index % 7);
  UPDATE runs SET static_min_friction = NULL, static_reason = 'climb at 1.00 s: leg 3 beta torque'
    WHERE key = (SELECT key FROM runs WHERE p_walk_step_length = 0.25 ORDER BY run_index LIMIT 1);
  UPDATE statics_stages SET min_friction = 0.01 * stage_index + 0.001 * 40,
    binding = 'foot ' || (stage_index % 6 + 1) || ' cone';"  # stage_statics is a view over statics_stages (per programme)
"$HEXCLIMB" report --db "$T/bounds.sqlite" --out "$T/bounds" --views 3 >/dev/null 2>"$T/bounds.err"
python3 tests/report_check.py bound "$T/bounds/index.html" "$T/bounds.sqlite"
python3 tests/report_check.py stages "$T/bounds/index.html" "$T/bounds.sqlite"
python3 tests/report_check.py views "$T/bounds/index.html" "$T/bounds.sqlite" 3
grep -q 'data-kind="infinite"' "$T/bounds/index.html" || { echo "FAIL: no infinite bound marker" >&2; exit 1; }
[ "$(ls "$T/bounds/views"/*.html | wc -l)" -eq 3 ] || { echo "FAIL: --views 3 wrote $(ls "$T/bounds/views"/*.html | wc -l) views" >&2; exit 1; }
# The views share one three.js beside them: the folder is 3 pages and one library, not 3 copies of it.
[ -f "$T/bounds/views/three.js" ] || { echo "FAIL: no shared views/three.js" >&2; exit 1; }
for v in "$T"/bounds/views/*.html; do
  [ "$(stat -c %s "$v")" -lt "$(stat -c %s "$T/bounds/views/three.js")" ] || { echo "FAIL: $v is as large as three.js: a copy inlined?" >&2; exit 1; }
done
echo "ok: 3 views share views/three.js ($(stat -c %s "$T/bounds/views/three.js") bytes), pages $(stat -c %s "$T"/bounds/views/*.html | tr '\n' ' ')bytes"
# The views check fails on a view that inlines its own copy instead.
first=$(ls "$T/bounds/views"/*.html | head -1)
cp "$first" "$T/view_before_inline.html"
sed -i 's|<script src="three.js" data-shared="1"></script>|<script>/*REVISION*/</script>|' "$first"
if python3 tests/report_check.py views "$T/bounds/index.html" "$T/bounds.sqlite" 3 2>/dev/null; then
  echo "FAIL: report_check views accepted a view that does not load the shared three.js" >&2; exit 1
fi
cp "$T/view_before_inline.html" "$first"
# The checks can fail: a bound one column off, a marker moved, a stage's binding changed,
# a view file missing, a wrong limit.
python3 - "$T/bounds/index.html" "$T" <<'PY'
import re, sys
s = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'data-bin="0" data-bound="([0-9.e-]+)"', s)
open(sys.argv[2] + "/bound_wrong.html", "w").write(s[:m.start(1)] + repr(float(m.group(1)) + 0.05) + s[m.end(1):])
m = re.search(r'(<g class="bound-mark" data-kind="inside"[^>]*><title>[^<]*</title><circle cx="[0-9.]+" cy=")([0-9.]+)', s)
open(sys.argv[2] + "/bound_moved.html", "w").write(s[:m.start(2)] + repr(float(m.group(2)) + 3) + s[m.end(2):])
open(sys.argv[2] + "/stage_wrong.html", "w").write(s.replace('data-binding="foot 2 cone"', 'data-binding="foot 3 cone"', 1))
PY
for bad in bound_wrong bound_moved; do
  cp "$T/$bad.html" "$T/bounds/$bad.html"
  if python3 tests/report_check.py bound "$T/bounds/$bad.html" "$T/bounds.sqlite" 2>/dev/null; then
    echo "FAIL: report_check bound accepted $bad" >&2; exit 1
  fi
done
cp "$T/stage_wrong.html" "$T/bounds/stage_wrong.html"
if python3 tests/report_check.py stages "$T/bounds/stage_wrong.html" "$T/bounds.sqlite" 2>/dev/null; then
  echo "FAIL: report_check stages accepted a changed binding" >&2; exit 1
fi
if python3 tests/report_check.py views "$T/bounds/index.html" "$T/bounds.sqlite" 2 2>/dev/null; then
  echo "FAIL: report_check views accepted 3 views for a limit of 2" >&2; exit 1
fi
mv "$(ls "$T/bounds/views"/*.html | head -1)" "$T/moved_view.html"
if python3 tests/report_check.py views "$T/bounds/index.html" "$T/bounds.sqlite" 3 2>/dev/null; then
  echo "FAIL: report_check views accepted a page whose view file is missing" >&2; exit 1
fi
# A report with fewer views into the same folder removes the views it no longer links.
"$HEXCLIMB" report --db "$T/bounds.sqlite" --out "$T/bounds" --views 1 >/dev/null 2>"$T/bounds.err"
python3 tests/report_check.py views "$T/bounds/index.html" "$T/bounds.sqlite" 1
grep -q "report: 1 view(s) in $T/bounds/views" "$T/bounds.err" || { cat "$T/bounds.err" >&2; exit 1; }

# A stored run whose re-simulation differs (its stored result altered): the report marks it
# and its view says so, as replay --view does.
sqlite3 "$T/a.sqlite" ".backup '$T/tampered.sqlite'"
sqlite3 "$T/tampered.sqlite" "UPDATE runs SET result_json = replace(result_json, '\"steps\":', '\"steps\":1')"  # 1449 -> 11449
"$HEXCLIMB" report --db "$T/tampered.sqlite" --out "$T/tampered" --views 2 >/dev/null 2>"$T/tampered.err"
grep -q "2 do NOT reproduce the stored run" "$T/tampered.err" || { cat "$T/tampered.err" >&2; exit 1; }
[ "$(grep -o 'does NOT reproduce the stored run</span>' "$T/tampered/index.html" | wc -l)" -ge 2 ] ||
  { echo "FAIL: the report does not mark the views that do not reproduce" >&2; exit 1; }
for v in "$T"/tampered/views/*.html; do
  grep -q "This re-simulation does NOT reproduce stored run" "$v" || { echo "FAIL: $v does not say it differs" >&2; exit 1; }
done

# Units, allowed ranges and scales of the varied keys are stored with the sweep
# (sweep_params, from `hexclimb params`), so the report needs no scenario file for them.
got=$(sqlite3 "$T/a.sqlite" "SELECT key, position, kind, unit, lo, hi, scale FROM sweep_params ORDER BY position")
want=$'contact.friction|0|grid|-|0.0|10.0|linear\nwalk.step_length|1|grid|m|0.01|1.0|linear'
[ "$got" = "$want" ] || { echo "FAIL: sweep_params: got"$'\n'"$got"$'\n'"expected"$'\n'"$want" >&2; exit 1; }
[ "$(sqlite3 "$T/a.sqlite" 'PRAGMA user_version')" = 7 ] || { echo "FAIL: user_version is not 7" >&2; exit 1; }
sqlite3 "$T/a.sqlite" ".backup '$T/moved.sqlite'"
sqlite3 "$T/moved.sqlite" "UPDATE sweeps SET scenario = 'gone/walk.toml', base_dir = '/nonexistent', sweep_path = '/nonexistent/report_tiny.toml'"
"$HEXCLIMB" report --db "$T/moved.sqlite" --out "$T/moved" --views 1 >/dev/null 2>"$T/moved.err"
grep -q "could not be re-simulated here" "$T/moved/index.html" ||
  { echo "FAIL: a run whose scenario is gone is not said to be unviewable" >&2; exit 1; }
grep -q 'Units: stored with the sweep (table sweep_params' "$T/moved/index.html" ||
  { echo "FAIL: report did not take the units from sweep_params" >&2; exit 1; }
grep -q 'walk.step_length \[m\]' "$T/moved/index.html" || { echo "FAIL: no unit on the step length axis" >&2; exit 1; }
# A database of schema version 1 (no sweep_params) is still reported, with units from the
# scenario file (here: gone, so the built-in table), and the page says so.
sqlite3 "$T/moved.sqlite" "DROP TABLE sweep_params; PRAGMA user_version = 1"
"$HEXCLIMB" report --db "$T/moved.sqlite" --out "$T/v1" --views 0 >/dev/null 2>&1
grep -q 'this database (schema version 1) predates table sweep_params' "$T/v1/index.html" ||
  { echo "FAIL: v1 report does not say where its units came from" >&2; exit 1; }
grep -q 'walk.step_length \[m\]' "$T/v1/index.html" || { echo "FAIL: v1 report: no unit on the step length axis" >&2; exit 1; }
sqlite3 "$T/moved.sqlite" "PRAGMA user_version = 8"
if "$HEXCLIMB" report --db "$T/moved.sqlite" --out "$T/v5" 2>"$T/v5.err"; then
  echo "FAIL: a database of a newer schema version was reported" >&2; exit 1
fi
grep -q "schema version 8, newer than this hexclimb reads" "$T/v5.err" || { cat "$T/v5.err" >&2; exit 1; }

# The checker itself rejects a page whose numbers or markup are off.
sed '0,/data-n="3"/s//data-n="2"/' "$T/report/index.html" >"$T/wrong_n.html"
if python3 tests/report_check.py page "$T/wrong_n.html" "$T/a.csv" 2>/dev/null; then
  echo "FAIL: report_check accepted a cell whose run count differs from query" >&2; exit 1
fi
sed '0,/<\/g>/s///' "$T/report/index.html" >"$T/broken.html"
if python3 tests/report_check.py page "$T/broken.html" "$T/a.csv" 2>/dev/null; then
  echo "FAIL: report_check accepted a page with an unclosed element" >&2; exit 1
fi

# Axes given explicitly, swapped: the map follows, still equal to query.
"$HEXCLIMB" report --db "$T/bounds.sqlite" --sweep report_tiny --x $Y --y $X --out "$T/swapped" --views 0 >/dev/null 2>&1
"$HEXCLIMB" query --db "$T/bounds.sqlite" --feasibility $Y $X --csv >"$T/swapped.csv"
python3 tests/report_check.py page "$T/swapped/index.html" "$T/swapped.csv"
python3 tests/report_check.py bound "$T/swapped/index.html" "$T/bounds.sqlite"   # friction on x: one mark per row

# A Sobol sampler: continuous ranges binned as query bins them, and the runs as points.
"$HEXCLIMB" sweep tests/data/report_sobol.toml --db "$T/s.sqlite" -j 2 --progress-interval 60 2>>"$T/sweep.log"
sqlite3 "$T/s.sqlite" "UPDATE runs SET static_min_friction = 0.02 + 0.11 * (run_index % 5)"
"$HEXCLIMB" report --db "$T/s.sqlite" --out "$T/sobol" --views 0 >/dev/null 2>&1
"$HEXCLIMB" query --db "$T/s.sqlite" --feasibility $X $Y --csv >"$T/s.csv"
python3 tests/report_check.py page "$T/sobol/index.html" "$T/s.csv"
python3 tests/report_check.py bound "$T/sobol/index.html" "$T/s.sqlite"   # binned like the map
[ "$(grep -o '<g class="run"' "$T/sobol/index.html" | wc -l)" -eq 16 ] || { echo "FAIL: sobol page: not 16 run points" >&2; exit 1; }

# Comparison: the same grid with three times the sensor noise (a different
# fixed override), two sweeps in two files.
sed -e 's/^name = .*/name = "report_tiny_b"/' \
    -e "s|^scenario = .*|scenario = \"$PWD/configs/scenarios/walk.toml\"|" \
    -e 's/"perturb.noise.angle_rad" = 0.004/"perturb.noise.angle_rad" = 0.012/' \
    tests/data/report_tiny.toml >"$T/b.toml"
"$HEXCLIMB" sweep "$T/b.toml" --db "$T/b.sqlite" -j 2 --progress-interval 60 2>>"$T/sweep.log"
"$HEXCLIMB" query --db "$T/b.sqlite" --feasibility $X $Y --csv >"$T/b.csv"
"$HEXCLIMB" report --compare "$T/a.sqlite" "$T/b.sqlite" --out "$T/compare" >/dev/null
python3 tests/report_check.py compare "$T/compare/index.html" "$T/a.csv" "$T/b.csv"
# Two sweeps in one file.
sqlite3 "$T/a.sqlite" ".backup '$T/ab.sqlite'"
"$HEXCLIMB" sweep "$T/b.toml" --db "$T/ab.sqlite" -j 2 --progress-interval 60 2>>"$T/sweep.log"
"$HEXCLIMB" report --compare "$T/ab.sqlite" "$T/ab.sqlite" --sweep report_tiny --sweep-b report_tiny_b \
  --out "$T/compare_one_file" >/dev/null
python3 tests/report_check.py compare "$T/compare_one_file/index.html" "$T/a.csv" "$T/b.csv"

# While a sweep writes the database (WAL), reports succeed and stay consistent: every
# query of one report reads one snapshot (else the map and the per-cell aggregates
# could disagree, an internal error).
sed -e 's/^name = .*/name = "report_live"/' -e "s|^scenario = .*|scenario = \"$PWD/configs/scenarios/walk.toml\"|" \
    -e 's/^replicates = 3/replicates = 30/' -e 's/"walk.distance" = 0.3/"walk.distance" = 0.6/' \
    tests/data/report_tiny.toml >"$T/live.toml"
"$HEXCLIMB" sweep "$T/live.toml" --db "$T/live.sqlite" -j 2 --progress-interval 60 2>>"$T/sweep.log" &
SWEEP_PID=$!
reports=0
while kill -0 $SWEEP_PID 2>/dev/null; do
  if [ -f "$T/live.sqlite" ]; then
    if "$HEXCLIMB" report --db "$T/live.sqlite" --out "$T/live" --views 0 >/dev/null 2>"$T/live.err"; then
      reports=$((reports + 1))
    elif ! grep -q "has no finished run yet" "$T/live.err"; then
      echo "FAIL: report during the sweep:" >&2; cat "$T/live.err" >&2; kill $SWEEP_PID; exit 1
    fi
  fi
  sleep 0.1
done
wait $SWEEP_PID
[ "$reports" -ge 1 ] || { echo "FAIL: the sweep finished before a report could run during it" >&2; exit 1; }
echo "ok: $reports reports while the sweep was writing"

# Bad inputs: exit status 2, a message naming the culprit, no page.
expect_error() {  # expect_error "message part" args...
  local want=$1; shift
  rm -rf "$T/bad"
  if "$HEXCLIMB" report "$@" --out "$T/bad" >"$T/bad.out" 2>"$T/bad.err"; then
    echo "FAIL: report $* succeeded, expected an error containing: $want" >&2; exit 1
  fi
  if ! grep -qF -- "$want" "$T/bad.err"; then
    echo "FAIL: report $*: error does not contain '$want':" >&2; cat "$T/bad.err" >&2; exit 1
  fi
  if [ -e "$T/bad/index.html" ]; then echo "FAIL: report $* wrote a page despite the error" >&2; exit 1; fi
  echo "ok: report $* -> $(head -c 200 "$T/bad.err")"
}
echo "just some text, not a database at all" >"$T/text.sqlite"
expect_error "$T/text.sqlite" --db "$T/text.sqlite"
sqlite3 "$T/foreign.sqlite" "CREATE TABLE measurements (t REAL, v REAL); INSERT INTO measurements VALUES (0, 1);"
expect_error "$T/foreign.sqlite: not a hexclimb result database" --db "$T/foreign.sqlite"
expect_error "$T/missing.sqlite: no such database file" --db "$T/missing.sqlite"
"$HEXCLIMB" sweep tests/data/report_tiny.toml --db "$T/empty.sqlite" --max-runs 0 2>>"$T/sweep.log"
expect_error "sweep 'report_tiny' (id 1) has no finished run yet" --db "$T/empty.sqlite"
expect_error "key 'sim.dt_s' is not varied by sweep 'report_tiny' (varied: contact.friction, walk.step_length)" \
  --db "$T/a.sqlite" --x sim.dt_s --y $X
expect_error "no sweep named or numbered 'nope'" --db "$T/a.sqlite" --sweep nope
expect_error "give both --x and --y" --db "$T/a.sqlite" --x $X
expect_error "A and B are the same sweep 'report_tiny'" --compare "$T/a.sqlite" "$T/a.sqlite"
echo "report.test.sh: all checks passed"
