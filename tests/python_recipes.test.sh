#!/usr/bin/env bash
# The recipes of docs/python.md, run: every ```python block of the page with python3 (pandas:
# Debian's python3-pandas, scripts/install-deps.sh), and every sqlite3 command of its ```sh
# blocks, in a folder whose results/x.sqlite is the page's small sweep (a walk, friction x step
# length, stored as sweeps "old" and "new", as the docs test's fixture). Each must exit 0 and print.
source tests/runner_common.sh "$1"
# python3-pandas is Debian's: an interpreter on PATH that has it, else the system one.
PY=""
for cand in python3 /usr/bin/python3; do "$cand" -c "import pandas" 2>/dev/null && { PY=$cand; break; }; done
[ -n "$PY" ] || fail "python3-pandas is needed (scripts/install-deps.sh installs it)"
mkdir -p "$T/results"
for s in old:5 new:6; do
  sed -e "s|@NAME@|${s%:*}|" -e "s|@SEED@|${s#*:}|" -e "s|@SCENARIO@|$ROOT/configs/scenarios/walk.toml|" \
    tests/data/tiny_walk_sweep.toml.in > "$T/${s%:*}.toml"
  "$HEX" sweep "$T/${s%:*}.toml" --db "$T/results/x.sqlite" -j 2 --wall-limit 0 2>/dev/null
done
python3 - "$ROOT/docs/python.md" "$T/recipe" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
blocks = re.findall(r"^```(python|sh)\n(.*?)^```", text, re.S | re.M)
n = 0
for lang, body in blocks:
    if lang == "python":
        open(f"{sys.argv[2]}{n}.py", "w").write(body); n += 1
    else:
        for line in body.splitlines():
            if line.startswith("sqlite3 "):
                open(f"{sys.argv[2]}{n}.sh", "w").write(line + "\n"); n += 1
print(n)
PY
count=0
for f in "$T"/recipe*; do
  case "$f" in *.py) cmd=("$PY" "$f") ;; *) cmd=(bash "$f") ;; esac
  (cd "$T" && "${cmd[@]}") > "$T/out" 2> "$T/err" || fail "recipe $(basename "$f") failed: $(cat "$f" | head -3) ... $(cat "$T/err")"
  [ -s "$T/out" ] || fail "recipe $(basename "$f") printed nothing"
  count=$((count + 1))
done
[ $count -ge 8 ] || fail "only $count recipes found in docs/python.md"
pass "docs/python.md: $count recipes (sqlite3 one-liners, pandas read_sql) run against a small sweep"
