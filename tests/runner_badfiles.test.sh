#!/usr/bin/env bash
# Bad sweep files are refused before any run starts, each error naming the key.
source tests/runner_common.sh "$1"
SC="$ROOT/configs/scenarios/walk.toml"
check() {  # check LABEL EXPECTED_KEY_TEXT TOML_BODY
  local f="$T/bad.toml" rc=0
  printf '%s\n' "$3" > "$f"
  rm -f "$T/bad.sqlite"
  local extra=(); [ "$1" = "bad shard" ] && extra=(--shard 3/3)
  "$HEX" sweep "$f" --db "$T/bad.sqlite" -j 1 "${extra[@]}" 2> "$T/err" || rc=$?
  [ $rc -eq 2 ] || fail "$1: exit status $rc, expected 2 ($(cat "$T/err"))"
  grep -qF -- "$2" "$T/err" || fail "$1: message does not name $2: $(cat "$T/err")"
  [ "$1" = "bad shard" ] || grep -qF -- "$f" "$T/err" || fail "$1: message does not name the file: $(cat "$T/err")"
  [ ! -e "$T/bad.sqlite" ] || fail "$1: a database was created before the error"
  pass "$1 → $(head -1 "$T/err" | cut -c1-150)"
}
HEAD="name = \"bad\"
scenario = \"$SC\"
seed = 1"
check "unknown top-level key" "key 'replicatez'" "$HEAD
replicatez = 2"
check "unknown parameter" "key 'grid.contact.frictio'" "$HEAD
[grid]
\"contact.frictio\" = [0.5]"
check "empty list" "key 'grid.contact.friction'" "$HEAD
[grid]
\"contact.friction\" = []"
check "empty range (start = stop)" "key 'grid.walk.step_length'" "$HEAD
[grid]
\"walk.step_length\" = { start = 0.2, stop = 0.2, count = 3 }"
check "empty sampled range" "key 'sample.ranges.contact.friction'" "$HEAD
[sample]
method = \"lhs\"
count = 4
[sample.ranges]
\"contact.friction\" = { lo = 0.8, hi = 0.2 }"
check "unknown sampler" "key 'sample.method'" "$HEAD
[sample]
method = \"halton\"
count = 4
[sample.ranges]
\"contact.friction\" = { lo = 0.2, hi = 0.8 }"
check "wrong type (seed)" "key 'seed'" "name = \"bad\"
scenario = \"$SC\"
seed = \"one\""
check "wrong type (grid value)" "key 'grid.walk.step_length'" "$HEAD
[grid]
\"walk.step_length\" = [\"long\", \"short\"]"
check "value out of range" "key 'set.walk.distance'" "$HEAD
[set]
\"walk.distance\" = -1.0"
check "unknown key in an axis" "key 'grid.walk.step_length.cout'" "$HEAD
[grid]
\"walk.step_length\" = { start = 0.1, stop = 0.2, cout = 3 }"
check "missing scenario" "key 'scenario'" "name = \"bad\"
seed = 1"
check "bad shard" "--shard" "$HEAD"
