# The golden outputs of hexclimb's shipped manoeuvres (sourced by tests/golden.test.sh and
# scripts/regen-golden.sh; run from the repository root):
#   golden_dump HEX OUTDIR TMPDIR
# writes OUTDIR/runs.txt — every `runs` column of the golden walk and pole sweeps
# (tests/data/golden_*.toml) except the run key (it hashes the code version), the wall time,
# the commit time and result_json (its SHA-1, `digest`, stands for it), exact reals — and
# OUTDIR/programmes.txt — `hexclimb params` and `hexclimb check` of the walk and of the
# pole climb (rim from the ground, cycles from the pole, onto the top): the programmes.
golden_runs() {  # golden_runs DB: one line per run, columns by name
  local db=$1 cols
  cols=$(sqlite3 "$db" "SELECT group_concat('''' || name || '='' || quote(\"' || name || '\")', ' || ''|'' || ') FROM
           (SELECT name FROM pragma_table_info('runs')
            WHERE name NOT IN ('key', 'wall_time_s', 'finished_at', 'result_json') ORDER BY name)")
  sqlite3 "$db" "SELECT $cols FROM runs ORDER BY run_index"
}

golden_dump() {
  local hex=$1 out=$2 tmp=$3 s
  mkdir -p "$out"
  : > "$out/runs.txt"
  for s in walk pole pole_top pole_whole; do
    rm -f "$tmp/golden_$s.sqlite"
    "$hex" sweep "tests/data/golden_$s.toml" --db "$tmp/golden_$s.sqlite" -j 2 > /dev/null 2> "$tmp/sweep_$s.log" ||
      { cat "$tmp/sweep_$s.log" >&2; return 1; }
    echo "## sweep tests/data/golden_$s.toml" >> "$out/runs.txt"
    golden_runs "$tmp/golden_$s.sqlite" >> "$out/runs.txt"
  done
  : > "$out/programmes.txt"
  local walk=configs/scenarios/walk.toml pole=configs/scenarios/pole_climb.toml
  # the rim climb's step and press share (the scenario's defaults are the manoeuvre onto the top)
  local rim=(--set sim.scheme=implicit --set sim.dt_s=0.002 --set control.stance_press_share=0.7)
  {
    echo "## params $walk"; "$hex" params "$walk"
    echo "## params $pole"; "$hex" params "$pole"
    echo "## check $walk"; "$hex" check "$walk" || echo "(exit $?)"
    echo "## check $pole (the default: from the ground onto the top)"; "$hex" check "$pole" || echo "(exit $?)"
    echo "## check $pole (pole.until = rim from the ground)"
    "$hex" check "$pole" --set 'pole.until="rim"' "${rim[@]}" || echo "(exit $?)"
    echo "## check $pole pole.start=pole pole.until=cycles"
    "$hex" check "$pole" --set 'pole.start="pole"' --set 'pole.until="cycles"' "${rim[@]}" || echo "(exit $?)"
    echo "## check $pole pole.until=top, the seven stages"
    "$hex" check "$pole" --set 'pole.until="top"' --set 'pole.top_plan=""' --set pole.top_rearrange=true "${rim[@]}" ||
      echo "(exit $?)"
  } >> "$out/programmes.txt" 2>&1
}
