# hexclimb margin from the command line: a search killed with kill -9 and resumed gives the
# same margins table as an uninterrupted one, without simulating a stored evaluation again;
# every evaluation is an ordinary run that verify re-simulates bit for bit; the report shows
# the margins.  Usage: bash tests/margin.test.sh path/to/hexclimb   (from the repository root)
set -euo pipefail
HEX=$(realpath "$1")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cat > "$T/s.toml" <<TOML
name = "m"
scenario = "$(realpath configs/scenarios/walk.toml)"
seed = 3
replicates = 1
[set]
"walk.distance" = 0.3
[grid]
"contact.friction" = [0.6, 0.8, 1.0]
"walk.step_length" = [0.2, 0.25]
TOML
"$HEX" sweep "$T/s.toml" --db "$T/a.sqlite" -j 2 2> /dev/null
cp "$T/a.sqlite" "$T/b.sqlite"
q() { sqlite3 "$1" "$2"; }

"$HEX" margin --db "$T/a.sqlite" --kind noise -j 2 > "$T/a.txt" 2> "$T/a.log"
total=$(q "$T/a.sqlite" "SELECT count(*) FROM runs WHERE parent IS NOT NULL")
[ "$(q "$T/a.sqlite" "SELECT count(*) FROM margins")" -ge 1 ] || { echo "FAIL: no margins"; cat "$T/a.log"; exit 1; }

# Kill -9 once some evaluations are stored, then resume.
"$HEX" margin --db "$T/b.sqlite" --kind noise -j 2 > /dev/null 2> "$T/b1.log" &
pid=$!
for _ in $(seq 600); do
  n=$(q "$T/b.sqlite" "SELECT count(*) FROM runs WHERE parent IS NOT NULL" 2> /dev/null || echo 0)
  [ "$n" -ge $((total / 2)) ] && break
  sleep 0.05
done
kill -9 $pid 2> /dev/null || { echo "FAIL: the search ended before it could be killed"; exit 1; }
wait $pid 2> /dev/null || true
before=$(q "$T/b.sqlite" "SELECT count(*) FROM runs WHERE parent IS NOT NULL")
margins_before=$(q "$T/b.sqlite" "SELECT count(*) FROM margins")
echo "killed after $before of $total evaluations, $margins_before margin(s) finished"
"$HEX" margin --db "$T/b.sqlite" --kind noise -j 1 > "$T/b.txt" 2> "$T/b2.log"
simulated=$(sed -n 's/.* \([0-9]*\) run(s) simulated.*/\1/p' "$T/b2.log")
dump() { q "$1" "SELECT key, kind, stage, status, value, tolerance, ok_value, fail_value, ok_key, fail_key,
                   failure_mode, failure_stage, evaluations, sizes FROM margins ORDER BY key, stage"; }
if [ "$(dump "$T/a.sqlite")" != "$(dump "$T/b.sqlite")" ]; then
  echo "FAIL: the resumed margins differ from the uninterrupted ones"; diff <(dump "$T/a.sqlite") <(dump "$T/b.sqlite"); exit 1
fi
after=$(q "$T/b.sqlite" "SELECT count(*) FROM runs WHERE parent IS NOT NULL")
[ "$after" = "$total" ] || { echo "FAIL: $after evaluations stored after resuming, $total without interruption"; exit 1; }
[ "$simulated" = $((total - before)) ] ||
  { echo "FAIL: the resumed search simulated $simulated runs; $((total - before)) were missing"; cat "$T/b2.log"; exit 1; }
echo "ok: resumed: $simulated run(s) simulated, margins identical to the uninterrupted search"

# Every evaluation reproduces from its parent and the overrides it adds.
"$HEX" verify --db "$T/b.sqlite" -j 2 > "$T/v.txt" || { echo "FAIL: verify"; cat "$T/v.txt"; exit 1; }
echo "ok: $(tail -1 "$T/v.txt")"

# The report of the parent sweep (the default: the latest sweep that is not one of margins)
# shows the margin map and the per-run table.
"$HEX" report --db "$T/b.sqlite" --out "$T/report" > /dev/null
grep -q 'class="margin-map" data-kind="noise"' "$T/report/index.html" || { echo "FAIL: no margin map in the report"; exit 1; }
grep -q 'class="margin-runs" data-kind="noise"' "$T/report/index.html" || { echo "FAIL: no margin table in the report"; exit 1; }
echo "ok: report shows the noise margins"
