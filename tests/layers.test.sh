#!/usr/bin/env bash
# The layers (issue 39): core → experiments → analysis → cli, each including and linking only
# the layers below it.  Every `#include` of a source under core/, experiments/, analysis/ and
# cli/ is resolved (next to the including file first, then from the source root) and must not
# name a file of a higher layer; each failure is printed as file:line.  The libraries' link lines
# in CMakeLists.txt must not name a higher layer's library either.
# Usage: bash tests/layers.test.sh [HEXCLIMB]   (from the source root; ctest does this, the
# binary is not used)
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

layers=(core experiments analysis cli)
declare -A rank
for i in "${!layers[@]}"; do rank[${layers[$i]}]=$i; done

failures=0
checked=0
re='^[[:space:]]*#[[:space:]]*include[[:space:]]*["<]([^">]+)[">]'
for layer in "${layers[@]}"; do
  r=${rank[$layer]}
  while IFS= read -r hit; do
    file=${hit%%:*}; rest=${hit#*:}; line=${rest%%:*}; text=${rest#*:}
    [[ $text =~ $re ]] || continue
    inc=${BASH_REMATCH[1]}
    checked=$((checked + 1))
    dir=${file%/*}
    if [[ $inc == *..* ]]; then
      if [ -e "$dir/$inc" ]; then target=$(realpath -m --relative-to="$root" "$dir/$inc")
      else target=$(realpath -m --relative-to="$root" "$root/$inc"); fi
    elif [ -e "$dir/$inc" ]; then
      target=$dir/$inc   # next to the including file: the same layer
    else
      target=$inc
    fi
    top=${target%%/*}
    t=${rank[$top]:--1}
    if [ "$t" -gt "$r" ]; then
      echo "FAIL: $file:$line: $layer/ includes $top/ (a higher layer): $inc" >&2
      failures=$((failures + 1))
    fi
  done < <(grep -rnE --include='*.cpp' --include='*.hpp' --include='*.h' --include='*.in' \
             '^[[:space:]]*#[[:space:]]*include[[:space:]]*["<]' "$layer" | sort)
done

# Libraries: hexclimb_core, hexclimb_experiments, hexclimb_analysis; the executable hexclimb (cli).
libs=(hexclimb_core hexclimb_experiments hexclimb_analysis hexclimb)
for i in "${!libs[@]}"; do
  # the whole call, "LINE:text", continuation lines joined up to its closing parenthesis
  line=$(awk -v t="${libs[$i]}" '
    !on && $0 ~ "^[[:space:]]*target_link_libraries\\(" t "[[:space:]]" { on = 1; printf "%d:", NR }
    on { printf "%s ", $0; if ($0 ~ /\)/) { print ""; on = 0 } }' CMakeLists.txt)
  [ -n "$line" ] || { echo "FAIL: CMakeLists.txt: no target_link_libraries(${libs[$i]} …)" >&2; failures=$((failures + 1)); continue; }
  for j in "${!libs[@]}"; do
    [ "$j" -gt "$i" ] || continue
    if grep -qE "[[:space:]]${libs[$j]}([[:space:])]|$)" <<< "${line#*(${libs[$i]}}"; then
      echo "FAIL: CMakeLists.txt:${line%%:*}: ${libs[$i]} links ${libs[$j]} (a higher layer)" >&2
      failures=$((failures + 1))
    fi
  done
done

if [ "$failures" -gt 0 ]; then
  echo "layers: $failures include(s) or link(s) of a higher layer" >&2
  exit 1
fi
[ "$checked" -gt 100 ] || { echo "FAIL: only $checked includes found (is this the source root?)" >&2; exit 1; }
echo "layers: $checked includes of ${layers[*]} and the link lines go down only"
