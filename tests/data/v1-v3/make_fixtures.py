#!/usr/bin/env python3
"""Writes the fixtures of schema versions 1, 2 and 3 (tests/data/v1-v3/README.md) from those of
version 4 (tests/data/v4: written by hexclimb at commit 3a984d4): the same sweeps, runs, keys and
results, in the tables and columns the hexclimb of each version wrote (experiments/runner/store.cpp
and record.cpp at commits 0e607d0, f721ea3 and e6b141f).

    python3 tests/data/v1-v3/make_fixtures.py      (from the repository root)

What each version lacks or has otherwise:
  3: runs without adaptive_round and parent, and without the metric columns added later in
     version 4 (collision_checks, body_initial_*, static_reason); no margin_sweeps, margins,
     stage_statics (e6b141f had none);
  2: runs with the fixed columns, then the p_* and metric columns in the order the runs first gave
     them (ALTER TABLE), the metrics named and typed as record.cpp at f721ea3 flattened the result
     (scalars at depth 1 and 2, primitive arrays: stage_stance_slip_max_m_settle, statics_min_friction,
     ...); no stage_metrics;
  1: as 2, without sweep_params.
"""
import json
import os
import sqlite3

HERE = os.path.dirname(os.path.abspath(__file__))
V4 = os.path.join(HERE, "..", "v4")

SWEEPS_SQL = """
CREATE TABLE sweeps (
  id               INTEGER PRIMARY KEY,
  name             TEXT NOT NULL,
  sweep_path       TEXT NOT NULL,
  base_dir         TEXT NOT NULL,
  sweep_text       TEXT NOT NULL,
  sweep_hash       TEXT NOT NULL,
  scenario         TEXT NOT NULL,
  scenario_hash    TEXT NOT NULL,
  code_version     TEXT NOT NULL,
  git_commit       TEXT NOT NULL,
  git_dirty        INTEGER NOT NULL,
  source_hash      TEXT NOT NULL,
  hexclimb_version TEXT NOT NULL,
  compiler         TEXT NOT NULL,
  flags            TEXT NOT NULL,
  host             TEXT NOT NULL,
  threads          INTEGER NOT NULL,
  total_runs       INTEGER NOT NULL,
  created_at       TEXT NOT NULL,
  finished_at      TEXT
);
CREATE INDEX sweeps_by_name ON sweeps(name);
CREATE TABLE executions (
  id           INTEGER PRIMARY KEY,
  sweep        INTEGER NOT NULL REFERENCES sweeps(id),
  started_at   TEXT NOT NULL,
  finished_at  TEXT,
  host         TEXT NOT NULL,
  threads      INTEGER NOT NULL,
  shard        TEXT NOT NULL,
  max_runs     INTEGER,
  planned      INTEGER NOT NULL,
  completed    INTEGER NOT NULL DEFAULT 0,
  outcome      TEXT NOT NULL DEFAULT 'running',
  command      TEXT NOT NULL
);
"""

FIXED = [  # (name, declaration) of runs' fixed columns in versions 1 to 3
    ("key", "TEXT PRIMARY KEY"), ("sweep", "INTEGER NOT NULL REFERENCES sweeps(id)"),
    ("run_index", "INTEGER NOT NULL"), ("point", "INTEGER NOT NULL"), ("replicate", "INTEGER NOT NULL"),
    ("scenario", "TEXT NOT NULL"), ("manoeuvre", "TEXT"), ("seed", "INTEGER NOT NULL"),
    ("overrides", "TEXT NOT NULL"),
    ("status", "TEXT NOT NULL CHECK (status IN ('done', 'error', 'aborted'))"), ("success", "INTEGER"),
    ("failure_mode", "TEXT"), ("failure_stage", "TEXT"), ("failure_time_s", "REAL"), ("error", "TEXT"),
    ("sim_time_s", "REAL"), ("wall_time_s", "REAL"), ("steps", "INTEGER"), ("digest", "TEXT NOT NULL"),
    ("result_json", "TEXT"), ("finished_at", "TEXT NOT NULL")]

# Version 3's metric columns (columns.cpp at e6b141f), all but slip_events REAL.
V3_METRICS = (["body_final_x", "body_final_y", "body_final_z", "tracking_pos_rms_m", "tracking_pos_max_m",
               "tracking_angle_max_deg", "slip_total_m", "slip_events", "slip_peak_speed_mps",
               "slip_peak_utilization"] + [f"slip_per_foot_m_{i}" for i in range(1, 7)] +
              [f"{g}_{c}" for g in ("torque_peak_nm", "torque_peak_norm") for c in ("alpha", "beta", "gamma")] +
              ["torque_norm_nm", "saturation_s_total", "work_j_total", "max_u_over_umax", "final_contact_force_z_n",
               "static_min_friction", "ledge_delta_a", "ledge_variant"])
V3_TYPES = {"slip_events": "INTEGER", "ledge_variant": "TEXT"}

CHILD_SQL = """
CREATE INDEX runs_by_sweep ON runs(sweep, run_index);
CREATE INDEX runs_by_status ON runs(status);
CREATE INDEX runs_by_failure_mode ON runs(failure_mode);
CREATE TABLE sweep_runs (
  sweep     INTEGER NOT NULL REFERENCES sweeps(id),
  run_index INTEGER NOT NULL,
  key       TEXT NOT NULL REFERENCES runs(key),
  PRIMARY KEY (sweep, run_index)
) WITHOUT ROWID;
CREATE INDEX sweep_runs_by_key ON sweep_runs(key);
CREATE TABLE torque_peaks (
  key          TEXT NOT NULL REFERENCES runs(key),
  joint        INTEGER NOT NULL,
  peak_nm      REAL,
  peak_norm    REAL,
  saturation_s REAL,
  PRIMARY KEY (key, joint)
) WITHOUT ROWID;
CREATE TABLE events (
  key    TEXT NOT NULL REFERENCES runs(key),
  t      REAL,
  kind   TEXT,
  stage  TEXT,
  leg    INTEGER,
  link   TEXT,
  detail TEXT
);
CREATE INDEX events_by_key ON events(key);
CREATE INDEX events_by_kind ON events(kind);
"""

STAGE_METRICS_SQL = """
CREATE TABLE stage_metrics (
  key         TEXT NOT NULL REFERENCES runs(key),
  stage_index INTEGER NOT NULL,
  stage       TEXT NOT NULL,
  metric      TEXT NOT NULL,
  value       REAL,
  PRIMARY KEY (key, stage_index, metric)
) WITHOUT ROWID;
"""

SWEEP_PARAMS_SQL = """
CREATE TABLE sweep_params (
  sweep    INTEGER NOT NULL REFERENCES sweeps(id),
  key      TEXT NOT NULL,
  position INTEGER NOT NULL,
  kind     TEXT NOT NULL CHECK (kind IN ('grid', 'grid-range', 'sample')),
  unit     TEXT NOT NULL,
  lo       REAL,
  hi       REAL,
  scale    TEXT NOT NULL CHECK (scale IN ('linear', 'log')),
  doc      TEXT NOT NULL,
  PRIMARY KEY (sweep, key)
) WITHOUT ROWID;
"""

# record.cpp at f721ea3: result keys that were not metric columns.
V2_NON_METRIC = {"scenario", "manoeuvre", "seed", "params", "status", "success", "failure_mode", "failure_stage",
                 "failure_time_s", "sim_time_s", "wall_time_s", "realtime_factor", "steps", "events", "error"}


def sanitize(s):
    return "".join(c if c.isalnum() else "_" for c in s)


def v2_metrics(j, prefix="", last_key="", depth=0):
    """The metric columns version 2 gave a result: (name, value) in result order."""
    out = []
    if isinstance(j, dict):
        if depth >= 2:
            return out
        for k, v in j.items():
            if not prefix and k in V2_NON_METRIC:
                continue
            out += v2_metrics(v, sanitize(k) if not prefix else prefix + "_" + sanitize(k), k, depth + 1)
    elif isinstance(j, list):
        if last_key != "per_joint":
            out += [(f"{prefix}_{i + 1}", e) for i, e in enumerate(j) if not isinstance(e, (dict, list))]
    else:
        out.append((prefix, j))
    return out


def sql_type(v):
    if isinstance(v, bool) or isinstance(v, int):
        return "INTEGER"
    if isinstance(v, float):
        return "REAL"
    if isinstance(v, str):
        return "TEXT"
    return ""


def quote(name):
    return '"' + name.replace('"', '""') + '"'


def copy_rows(src, dst, table, columns):
    cols = ", ".join(quote(c) for c in columns)
    rows = src.execute(f"SELECT {cols} FROM {table} ORDER BY rowid" if table in ("runs", "events", "executions", "sweeps")
                       else f"SELECT {cols} FROM {table}").fetchall()
    dst.executemany(f"INSERT INTO {table} ({cols}) VALUES ({', '.join('?' * len(columns))})", rows)


def write(version, v4_name, out_name):
    src = sqlite3.connect(os.path.join(V4, v4_name))
    path = os.path.join(HERE, out_name)
    if os.path.exists(path):
        os.remove(path)
    dst = sqlite3.connect(path)
    dst.executescript(SWEEPS_SQL)
    runs = src.execute("SELECT * FROM runs ORDER BY rowid")
    names = [d[0] for d in runs.description]
    rows = [dict(zip(names, r)) for r in runs.fetchall()]
    params = [n for n in names if n.startswith("p_")]
    if version == 3:
        cols = [(n, d) for n, d in FIXED] + [(m, V3_TYPES.get(m, "REAL")) for m in V3_METRICS]
        cols += [(p, src.execute(f"SELECT type FROM pragma_table_info('runs') WHERE name = ?", (p,)).fetchone()[0])
                 for p in params]
        values = [{c: r[c] for c, _ in cols} for r in rows]
    else:  # the columns in the order the runs first gave them: the fixed ones, p_*, then metrics
        cols, values, seen = [(n, d) for n, d in FIXED], [], set(n for n, _ in FIXED)
        for r in rows:
            v = {c: r[c] for c, _ in FIXED}
            varied = [p for p in params if r[p] is not None]
            extra = [(p, r[p]) for p in varied] + v2_metrics(json.loads(r["result_json"]))
            for name, value in extra:
                value = int(value) if isinstance(value, bool) else value
                if name not in seen:
                    seen.add(name)
                    cols.append((name, sql_type(value)))
                v[name] = value
            values.append(v)
    dst.execute("CREATE TABLE runs (\n  " + ",\n  ".join(f"{quote(n)} {d}".strip() for n, d in cols) + "\n)")
    dst.executescript(CHILD_SQL)
    for p in params:
        dst.execute(f"CREATE INDEX {quote('runs_by_' + p)} ON runs({quote(p)})")
    if version == 3:
        dst.executescript(STAGE_METRICS_SQL)
    if version >= 2:
        dst.executescript(SWEEP_PARAMS_SQL)
    sweep_cols = [d[0] for d in src.execute("SELECT * FROM sweeps").description]
    copy_rows(src, dst, "sweeps", sweep_cols)
    copy_rows(src, dst, "executions", [d[0] for d in src.execute("SELECT * FROM executions").description])
    for v in values:
        dst.execute(f"INSERT INTO runs ({', '.join(quote(c) for c in v)}) VALUES ({', '.join('?' * len(v))})",
                    list(v.values()))
    copy_rows(src, dst, "sweep_runs", ["sweep", "run_index", "key"])
    copy_rows(src, dst, "torque_peaks", ["key", "joint", "peak_nm", "peak_norm", "saturation_s"])
    copy_rows(src, dst, "events", ["key", "t", "kind", "stage", "leg", "link", "detail"])
    if version == 3:
        copy_rows(src, dst, "stage_metrics", ["key", "stage_index", "stage", "metric", "value"])
    if version >= 2:
        copy_rows(src, dst, "sweep_params", ["sweep", "key", "position", "kind", "unit", "lo", "hi", "scale", "doc"])
    dst.execute(f"PRAGMA user_version = {version}")
    dst.commit()
    dst.execute("VACUUM")
    dst.close()


for version in (1, 2, 3):
    write(version, "v4.sqlite", f"v{version}.sqlite")
    write(version, "v4_shard.sqlite", f"v{version}_shard.sqlite")
