# Golden rows: the shipped walk and pole sweeps (small corners of configs/sweeps/walk_friction.toml
# and pole_friction.toml, tests/data/golden_*.toml) give exactly the stored `runs` rows —
# every column but the run key (it hashes the code version), wall time and commit time —
# and the programmes of the shipped scenarios (`hexclimb params`, `hexclimb check`) are
# exactly the stored ones (tests/data/golden/).  A refactor must keep them bit-identical.
#
# When the physics, a programme or a default changes ON PURPOSE, regenerate the golden
# files deliberately and commit them with the change, saying why they moved:
#   scripts/regen-golden.sh build/hexclimb
# Usage: bash tests/golden.test.sh path/to/hexclimb   (from the repository root)
set -euo pipefail
HEX=$(realpath "$1")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source tests/golden_dump.sh
golden_dump "$HEX" "$T/now" "$T"
status=0
for f in runs.txt programmes.txt; do
  if ! cmp -s "tests/data/golden/$f" "$T/now/$f"; then
    echo "FAIL: $f differs from tests/data/golden/$f (first differences, a column a line):" >&2
    diff <(tr '|' '\n' < "tests/data/golden/$f") <(tr '|' '\n' < "$T/now/$f") | head -20 | cut -c1-300 >&2
    status=1
  else
    echo "ok: $f as in tests/data/golden/$f"
  fi
done
[ $status = 0 ] || echo "If the change is deliberate: scripts/regen-golden.sh $1, and commit the golden files with it." >&2
exit $status
