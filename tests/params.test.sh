#!/usr/bin/env bash
# `hexclimb params` of every shipped scenario fits a terminal: no output line is wider than
# 200 characters (a long value is cut to its start and its length, a long description wraps
# onto indented lines), and `params --json` is valid JSON holding every key of the table with
# its value whole — every value the scenario file sets is in it exactly as the file has it
# (pole_climb.toml's plan, some 6000 characters read from its pole.top_plan_file, included).
#   bash tests/params.test.sh path/to/hexclimb   (from the repository root)
set -euo pipefail
HEX=$(realpath "$1")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
plans=0
for sc in configs/scenarios/*.toml; do
  "$HEX" params "$sc" > "$T/params.txt" || fail "params $sc"
  "$HEX" params "$sc" --json > "$T/params.json" || fail "params $sc --json"
  python3 - "$sc" "$T/params.txt" "$T/params.json" <<'PY' || fail "params $sc (above)"
import json, re, sys, tomllib
sc, table_path, json_path = sys.argv[1:]
lines = open(table_path, encoding="utf-8").read().splitlines()
wide = [(i + 1, len(l)) for i, l in enumerate(lines) if len(l) > 200]
assert not wide, f"{sc}: lines wider than 200 characters (line, width): {wide[:5]}"
params = json.load(open(json_path, encoding="utf-8"))
assert isinstance(params, dict) and params, f"{sc}: --json is not a non-empty object"
for key, p in params.items():
    assert set(p) == {"value", "type", "unit", "range", "description"}, f"{sc}: {key}: members {sorted(p)}"
# The table's rows (a continuation line starts with a space) are the JSON's keys, in order.
assert lines[0].split()[:5] == ["key", "value", "unit", "range", "description"], lines[0]
keys = [l.split(" ", 1)[0] for l in lines[1:] if l and not l.startswith((" ", "("))]
assert keys == list(params), f"{sc}: table keys differ from --json's"
# Every value the scenario file sets is in --json whole.
def flat(t, prefix=""):
    for k, v in t.items():
        if isinstance(v, dict): yield from flat(v, prefix + k + ".")
        else: yield prefix + k, v
compared = 0
import os
for key, v in flat(tomllib.load(open(sc, "rb"))):
    if key not in params: continue
    if key == "pole.top_plan_file":
        # The plan's file is read into pole.top_plan (its content is the run's parameter; the file key
        # is left empty): --json holds the file's text whole there.
        text = open(os.path.join(os.path.dirname(sc), v), encoding="utf-8").read()
        assert params["pole.top_plan"]["value"] == text and params[key]["value"] == "", f"{sc}: {key} = {v!r} not read into pole.top_plan"
        compared += 1
        continue
    got = params[key]["value"]
    assert got == v and type(got) is type(v) or isinstance(v, int) and isinstance(got, float) and got == v, \
        f"{sc}: {key}: --json has {str(got)[:80]!r}, the file {str(v)[:80]!r}"
    compared += 1
assert compared > 0, f"{sc}: no key of the file found in --json"
# A value too long for the table is cut there to its start and its length.
for key, p in params.items():
    v = p["value"]
    if isinstance(v, str) and len(v) > 58:
        row = next(l for l in lines if l.startswith(key + " "))
        m = re.search(r'"(.*?) \.\.\. \((\d+) chars\)', row)
        assert m and int(m.group(2)) == len(v), f"{sc}: {key} ({len(v)} characters) shows as: {row[:120]}"
        assert v.replace("\n", "\\n").startswith(m.group(1)), f"{sc}: {key}: the cut value is not its start"
if "pole.top_plan" in params and len(params["pole.top_plan"]["value"]) > 1000:
    print(f"{sc}: pole.top_plan whole in --json, {len(params['pole.top_plan']['value'])} characters")
    open(table_path + ".plan", "w").write("yes")
PY
  [ ! -e "$T/params.txt.plan" ] || { plans=$((plans + 1)); rm "$T/params.txt.plan"; }
done
[ "$plans" -ge 1 ] || fail "no scenario with a long pole.top_plan was checked (configs/scenarios/pole_climb.toml)"
# --set reaches --json.
"$HEX" params configs/scenarios/walk.toml --set contact.friction=0.35 --json |
  python3 -c 'import json, sys; v = json.load(sys.stdin)["contact.friction"]["value"]; assert v == 0.35, v' ||
  fail "params --set contact.friction=0.35 --json"
echo "params: every line of every shipped scenario's table within 200 characters, --json whole"
