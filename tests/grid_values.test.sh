#!/usr/bin/env bash
# The points of every shipped sweep's { start, stop, count } grid axes are stored as the
# decimals a user would write (1.55, 1.2, not 1.5499999999999998, 1.2000000000000002:
# grid_decimal() in experiments/runner/sweep_spec.hpp), so that an equality query on a
# printed value finds its runs.  Each axis is swept as contact.friction of the walk (the
# cheapest scenario), 20 steps a run, two step lengths: `hexclimb query --csv` prints each
# point as its shortest decimal (at most 10 significant digits: the shipped steps are
# decimal), `WHERE p_contact_friction = <that text>` counts the point's two runs, and
# `query --feasibility --csv` labels its rows with the same text.
source tests/runner_common.sh "$1"
python3 - "$ROOT" "$T" <<'PY' || fail "writing the sweeps (above)"
import glob, os, sys, tomllib
root, t = sys.argv[1:]
def axes(table, prefix=""):
    for k, v in table.items():
        if isinstance(v, dict) and "start" in v: yield prefix + k, v
        elif isinstance(v, dict) and "values" not in v: yield from axes(v, prefix + k + ".")
n = 0
for f in sorted(glob.glob(os.path.join(root, "configs/sweeps/*.toml"))):
    for key, ax in axes(tomllib.load(open(f, "rb")).get("grid", {})):
        name = f"{os.path.basename(f)[:-5]}__{key}"
        scale = f', scale = "{ax["scale"]}"' if "scale" in ax else ""
        open(os.path.join(t, name + ".toml"), "w").write(f'''name = "{name}"
scenario = "{root}/configs/scenarios/walk.toml"
seed = 5
[set]
"sim.max_steps" = 20
[grid]
"contact.friction" = {{ start = {ax["start"]!r}, stop = {ax["stop"]!r}, count = {ax["count"]}{scale} }}
"walk.step_length" = [0.1, 0.2]
''')
        open(os.path.join(t, name + ".count"), "w").write(str(ax["count"]))
        n += 1
assert n >= 5, f"only {n} axes {{ start, stop, count }} in configs/sweeps/*.toml"
PY
axes=0
for sw in "$T"/*.toml; do
  name=$(basename "$sw" .toml)
  db="$T/$name.sqlite"
  count=$(cat "$T/$name.count")
  "$HEX" sweep "$sw" --db "$db" -j 2 --wall-limit 0 > /dev/null 2> "$T/$name.log" || { cat "$T/$name.log" >&2; fail "sweep $name"; }
  values=$("$HEX" query --db "$db" --csv "SELECT DISTINCT p_contact_friction FROM runs ORDER BY 1" | tail -n +2)
  [ "$(echo "$values" | wc -l)" = "$count" ] || fail "$name: $(echo "$values" | wc -l) distinct values stored, expected $count"
  for v in $values; do
    digits=$(echo "$v" | sed 's/[eE].*//; s/[^0-9]//g; s/^0*//; s/0*$//')
    [ "${#digits}" -le 10 ] || fail "$name: point stored as $v (${#digits} significant digits)"
    n=$(sqlite3 "$db" "SELECT count(*) FROM runs WHERE p_contact_friction = $v")
    [ "$n" = 2 ] || fail "$name: WHERE p_contact_friction = $v finds $n runs, expected 2"
  done
  labels=$("$HEX" query --db "$db" --feasibility contact.friction walk.step_length --csv | tail -n +2 | cut -d, -f1 | sort -u -g)
  [ "$labels" = "$(echo "$values" | sort -u -g)" ] || fail "$name: feasibility labels"$'\n'"$labels"$'\n'"differ from the values"$'\n'"$values"
  axes=$((axes + 1))
done
# The axis of the issue: pole_ledge_side's friction gives 1.2 (it was 1.2000000000000002).
[ "$(sqlite3 "$T/pole_ledge_side__contact.friction.sqlite" "SELECT count(*) FROM runs WHERE p_contact_friction = 1.2")" = 2 ] ||
  fail "pole_ledge_side: WHERE p_contact_friction = 1.2 finds no runs"
[ "$(sqlite3 "$T/pole_ledge_side__ledge.delta_a.sqlite" "SELECT count(*) FROM runs WHERE p_contact_friction IN (1.55, 1.6, 1.8)")" = 6 ] ||
  fail "pole_ledge_side: ledge.delta_a's 1.55, 1.6, 1.8 not found"
pass "grid points of the $axes shipped { start, stop, count } axes stored as short decimals, found by equality"
