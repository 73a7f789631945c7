#include "experiments/runner/merge.hpp"

#include <chrono>
#include <map>
#include <filesystem>
#include <optional>
#include <set>

#include "experiments/runner/plan.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "experiments/runner/writer_lock.hpp"

namespace hexclimb::runner {

namespace {

std::string quote_ident(const std::string& name) {
  std::string q = "\"";
  for (char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void require_integrity(Db& db, const std::string& schema, const std::string& label) {
  auto rows = db.rows("PRAGMA " + schema + ".integrity_check(5)");
  if (rows.size() == 1 && sql_text(rows[0][0]) == "ok") return;
  std::string msg = label + ": the database file is damaged: PRAGMA integrity_check reports:";
  for (const auto& r : rows) msg += "\n    " + sql_text(r[0]);
  throw InputError(msg);
}

/// The last command that wrote a shard, if it can still be read.
std::string shard_command(const std::string& in) {
  try {
    Db db(in, Db::Mode::ReadOnly);
    auto r = db.rows("SELECT command FROM executions ORDER BY id DESC LIMIT 1");
    if (!r.empty()) return sql_text(r[0][0]);
  } catch (const std::exception&) {
  }
  return "";
}

std::string redo_advice(const std::string& in, const std::string& out_path) {
  const std::string cmd = shard_command(in);
  return "Nothing was merged into " + out_path + ". Redo this shard: move " + in + " aside and run its sweep again" +
         (cmd.empty() ? std::string(" (the command is in the job's log).") : ":\n    " + cmd) +
         "\n  Then merge again; the other shards merge as they are.";
}

/// Refuses a shard that is damaged or still being written, before anything is written.
void check_shard_file(const std::string& in, const std::string& out_path) {
  if (!std::filesystem::exists(in)) throw InputError(in + ": no such database file");
  if (auto l = read_lock(in)) {
    const double now = double(std::chrono::duration_cast<std::chrono::milliseconds>(
                                  std::chrono::system_clock::now().time_since_epoch()).count()) / 1000;
    if (stale_reason(*l, now).empty())
      throw InputError("merge: " + in + " is still being written by `" + l->command + "` (pid " + std::to_string(l->pid) +
                       " on host " + l->host + ", since " + l->started_at + "): merge it once that has finished");
  }
  if (const std::string d = file_damage(in); !d.empty())
    throw InputError("merge: " + in + " is damaged: " + d + ".\n  " + redo_advice(in, out_path));
}

std::string sql_literal(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

/// Runs of the shard to take (temp.take) whose place in the sweep (sweep_runs: run_index) the output
/// holds under another key: keyed otherwise (by a hexclimb that computed their parameters otherwise).
/// The same parameters within kSameParameterTolerance: the same run, not stored twice (a duplicate,
/// said on `notes`); else the merge of the shard is refused, naming the runs.
void drop_rekeyed_runs(Db& out, const std::string& in, const std::string& out_path, std::int64_t out_id,
                       std::int64_t in_id, MergeOutcome& res, std::ostream& notes) {
  const auto rows = out.rows(
      "SELECT t.key, x.key, m.run_index, r.overrides, r.seed, o.overrides, o.seed FROM temp.take t "
      "JOIN s.sweep_runs m ON m.key = t.key AND m.sweep = ?2 "
      "JOIN main.sweep_runs x ON x.sweep = ?1 AND x.run_index = m.run_index AND x.key != t.key "
      "JOIN s.runs r ON r.key = t.key JOIN main.runs o ON o.key = x.key ORDER BY m.run_index",
      {out_id, in_id});
  auto overrides = [&](const SqlValue& v, const std::string& key) {
    try {
      return RunJson::parse(sql_text(v)).get<std::vector<std::string>>();
    } catch (const std::exception& e) {
      throw InputError(in + ": run " + key + ": column overrides is not a JSON array of strings (" + e.what() + ")");
    }
  };
  std::vector<std::string> refused;
  std::string example;
  std::size_t same = 0;
  for (const auto& r : rows) {
    const std::string key = sql_text(r[0]), stored = sql_text(r[1]);
    std::string changed;
    const std::string diff = parameter_difference(overrides(r[5], stored), std::uint64_t(std::get<std::int64_t>(r[6])),
                                                  overrides(r[3], key), std::uint64_t(std::get<std::int64_t>(r[4])), changed,
                                                  "in " + out_path, "in the shard");
    const std::string which = "run " + sql_text(r[2]) + " is key " + key.substr(0, 12) + " in the shard, " +
                              stored.substr(0, 12) + " in " + out_path;
    if (!diff.empty()) {
      refused.push_back(which + ": " + diff);
      continue;
    }
    if (example.empty()) example = which + (changed.empty() ? "" : " (" + changed + ")");
    out.rows("DELETE FROM temp.take WHERE key = ?1", {key});
    ++same;
  }
  if (!refused.empty()) {
    std::string msg = "merge: " + in + ": the run keys changed: " + std::to_string(refused.size()) +
                      " of its runs take places of the sweep that " + out_path +
                      " holds under other keys, with other parameters (more than 1e-9 apart):";
    for (std::size_t i = 0; i < refused.size() && i < 5; ++i) msg += "\n  - " + refused[i];
    if (refused.size() > 5) msg += "\n  - … " + std::to_string(refused.size() - 5) + " more";
    throw InputError(msg + "\n  nothing of this shard was merged");
  }
  if (same == 0) return;
  res.duplicates += same;
  notes << "merge: " << in << ": " << same << " run(s) keyed otherwise (the run keys changed: their parameters were "
        << "computed otherwise) are runs " << out_path << " holds, with the same parameters within 1e-9: not stored "
        << "twice; e.g. " << example << "\n";
}

}  // namespace

MergeOutcome merge_databases(const std::string& out_path, const std::vector<std::string>& inputs, std::ostream& notes) {
  namespace fs = std::filesystem;
  if (inputs.empty()) throw InputError("merge: expected at least one shard database after " + out_path);
  for (const auto& in : inputs)
    if (fs::exists(out_path) && fs::exists(in) && fs::equivalent(out_path, in))
      throw InputError("merge: " + in + " is the output database itself");

  // Check every input before writing anything.
  std::optional<SweepRow> ref;
  std::string ref_from;
  for (const auto& in : inputs) {
    check_shard_file(in, out_path);
    try {
      Db db = open_store_read_only(in);
      require_integrity(db, "main", in);
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.find("is damaged") == std::string::npos) throw;
      throw InputError("merge: " + what.substr(0, what.find("\n  A damaged")) + "\n  " + redo_advice(in, out_path));
    }
    Db db = open_store_read_only(in);
    if (!can_migrate(schema_version(db)))
      require_current_schema(db, "merging it as a shard", "merge it with the hexclimb that wrote it");
    auto sweeps = load_sweeps(db);
    if (sweeps.size() != 1)
      throw InputError(in + ": expected exactly one sweep (found " + std::to_string(sweeps.size()) +
                       "); merge combines the shard databases of one sweep");
    const SweepRow& s = sweeps[0];
    if (!ref) {
      ref = s;
      ref_from = in;
      continue;
    }
    if (s.name != ref->name)
      throw InputError(in + ": holds sweep '" + s.name + "' but " + ref_from + " holds sweep '" + ref->name + "'");
    if (s.sweep_hash != ref->sweep_hash)
      throw InputError(in + ": sweep '" + s.name + "' was run from a different sweep file than in " + ref_from +
                       " (sha1 " + s.sweep_hash.substr(0, 12) + " vs " + ref->sweep_hash.substr(0, 12) + ")");
    if (s.code_version != ref->code_version)
      throw InputError(in + ": sweep '" + s.name + "' was run with code version " + s.code_version + " but " + ref_from +
                       " with " + ref->code_version);
    if (s.scenario_hash != ref->scenario_hash)
      throw InputError(in + ": sweep '" + s.name + "' was run with a different scenario file than in " + ref_from);
  }

  // The designs tables: the same digest must be the same design (canonical()) in every input and
  // in the output, else nothing is merged.
  std::map<std::string, std::pair<std::string, std::string>> designs;  // digest → (canonical, database)
  auto check_designs = [&](const std::string& path) {
    Db db = open_store_read_only(path);
    for (const StoredDesign& d : load_designs(db)) {
      const std::string canon = d.design.canonical();
      auto [it, fresh] = designs.emplace(d.design.digest, std::make_pair(canon, path));
      if (!fresh && it->second.first != canon)
        throw InputError("merge: design " + d.design.digest + " differs between " + it->second.second + " and " + path +
                         " (the same geometry digest must give the same design; nothing was merged):\n    " +
                         it->second.first + "\n    " + canon);
    }
  };
  if (fs::exists(out_path)) check_designs(out_path);
  for (const auto& in : inputs) check_designs(in);

  const SweepSpec spec = parse_sweep_text(ref->sweep_text, ref->sweep_path + " (stored in " + ref_from + ")");
  std::string command = "hexclimb merge " + out_path;
  for (const auto& in : inputs) command += " " + in;
  WriterLock lock(out_path, command, notes);  // before the output is opened (or created)
  Db out = open_store_for_writing(out_path, &notes);
  close_stale_executions(out, notes);
  std::int64_t out_id = 0;
  Db::Tx sweep_tx(out);
  if (auto existing = latest_sweep_named(out, ref->name)) {
    if (existing->sweep_hash != ref->sweep_hash || existing->code_version != ref->code_version ||
        existing->scenario_hash != ref->scenario_hash)
      throw InputError(out_path + ": already holds sweep '" + ref->name +
                       "' from a different sweep file, scenario file or code version than " + ref_from);
    out_id = existing->id;
  } else {
    SweepRow row = *ref;
    row.finished_at.clear();
    out_id = insert_sweep(out, row);
  }
  // The columns of `runs` as a sweep creates them (the fixed list, then the sweep's p_*),
  // whatever order the shards' runs were written in.
  ensure_param_columns(out, spec);
  sweep_tx.commit();

  MergeOutcome res;
  for (const auto& shard : inputs) {
    // A shard of an older schema version is merged from a migrated copy (the shard is left as it is).
    std::string in = shard;
    struct Remove {
      std::string path;
      ~Remove() {
        std::error_code ec;
        if (!path.empty())
          for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path + suffix, ec);
      }
    } copy;
    {
      Db db = open_store_read_only(shard);
      if (schema_version(db) != kSchemaVersion) {
        copy.path = out_path + ".shard-v" + std::to_string(schema_version(db)) + ".tmp";
        std::error_code ec;
        std::filesystem::remove(copy.path, ec);
        db.exec("VACUUM INTO " + sql_literal(copy.path));
        Db migrated(copy.path, Db::Mode::ReadWrite);
        migrate_store(migrated, "", nullptr);
        notes << "merge: " << shard << " is of schema version " << schema_version(db) << ": merged from a copy migrated to "
              << kSchemaVersion << " (the shard is left as it is)\n";
        in = copy.path;
      }
    }
    out.exec("ATTACH DATABASE " + sql_literal(in) + " AS s");
    try {
      const std::int64_t in_id = out.scalar_int("SELECT id FROM s.sweeps");
      lock.check();
      Db::Tx tx(out);
      // Every column of the shard's `runs` is one of the output's (the same list and sweep).
      std::set<std::string> have;
      for (auto& r : out.rows("SELECT name FROM pragma_table_info('runs', 'main')")) have.insert(sql_text(r[0]));
      std::vector<std::string> cols;
      for (auto& r : out.rows("SELECT name FROM pragma_table_info('runs', 's') ORDER BY cid")) {
        cols.push_back(sql_text(r[0]));
        if (!have.count(cols.back()))
          throw InputError(in + ": table runs has column " + cols.back() + ", which " + out_path +
                           " lacks: not a shard of this sweep written by this version of hexclimb");
      }
      out.exec("DROP TABLE IF EXISTS temp.take");
      out.exec(
          "CREATE TEMP TABLE take AS SELECT r.key AS key FROM s.runs r LEFT JOIN main.runs m ON m.key = r.key "
          "WHERE m.key IS NULL OR (m.status = 'aborted' AND r.status != 'aborted')");
      drop_rekeyed_runs(out, in, out_path, out_id, in_id, res, notes);
      res.runs_added += std::size_t(out.scalar_int("SELECT count(*) FROM temp.take"));
      res.duplicates += std::size_t(out.scalar_int(
          "SELECT count(*) FROM s.runs r JOIN main.runs m ON m.key = r.key WHERE r.key NOT IN (SELECT key FROM temp.take)"));
      res.digest_conflicts += std::size_t(out.scalar_int(
          "SELECT count(*) FROM s.runs r JOIN main.runs m ON m.key = r.key WHERE r.key NOT IN (SELECT key FROM temp.take) "
          "AND r.status != 'aborted' AND m.status != 'aborted' AND r.digest != m.digest"));
      out.exec("DELETE FROM main.runs WHERE key IN (SELECT key FROM temp.take)");
      for (const auto& t : run_child_tables())
        out.exec("DELETE FROM main." + t + " WHERE key IN (SELECT key FROM temp.take)");
      std::string list, select;
      for (const auto& c : cols) {
        list += (list.empty() ? "" : ", ") + quote_ident(c);
        select += (select.empty() ? "" : ", ") + (c == "sweep" ? std::to_string(out_id) : quote_ident(c));
      }
      out.exec("INSERT INTO main.runs (" + list + ") SELECT " + select +
               " FROM s.runs WHERE key IN (SELECT key FROM temp.take) ORDER BY run_index");
      out.exec(
          "INSERT INTO main.torque_peaks SELECT key, joint, peak_nm, peak_norm, saturation_s FROM s.torque_peaks "
          "WHERE key IN (SELECT key FROM temp.take)");
      out.exec(
          "INSERT INTO main.events (key, t, kind, stage, leg, link, detail) SELECT key, t, kind, stage, leg, link, detail "
          "FROM s.events WHERE key IN (SELECT key FROM temp.take) ORDER BY rowid");
      // The compact parts: the shared rows by digest (ids are the output's), then each run's.
      out.exec("INSERT OR IGNORE INTO main.param_bases (digest, params) SELECT digest, params FROM s.param_bases");
      out.exec("INSERT OR IGNORE INTO main.stage_layouts (digest, skeleton) SELECT digest, skeleton FROM s.stage_layouts");
      out.exec(
          "INSERT OR IGNORE INTO main.stage_layout_rows (layout, pos, stage_index, stage, metric) SELECT m.id, r.pos, "
          "r.stage_index, r.stage, r.metric FROM s.stage_layout_rows r JOIN s.stage_layouts x ON x.id = r.layout "
          "JOIN main.stage_layouts m ON m.digest = x.digest");
      out.exec("INSERT OR IGNORE INTO main.programme_statics (digest, per_stage) SELECT digest, per_stage FROM "
               "s.programme_statics");
      out.exec(
          "INSERT OR IGNORE INTO main.statics_stages (digest, stage_index, stage, min_friction, time_s, binding) SELECT "
          "digest, stage_index, stage, min_friction, time_s, binding FROM s.statics_stages");
      out.exec(
          "INSERT INTO main.run_parts (key, params_base, params_patch, statics, stage_layout) SELECT p.key, "
          "(SELECT m.id FROM main.param_bases m JOIN s.param_bases x ON x.digest = m.digest WHERE x.id = p.params_base), "
          "p.params_patch, p.statics, "
          "(SELECT m.id FROM main.stage_layouts m JOIN s.stage_layouts x ON x.digest = m.digest WHERE x.id = p.stage_layout) "
          "FROM s.run_parts p WHERE p.key IN (SELECT key FROM temp.take)");
      out.exec("INSERT INTO main.stage_values SELECT * FROM s.stage_values WHERE key IN (SELECT key FROM temp.take) "
               "ORDER BY key, chunk");
      out.exec("INSERT OR IGNORE INTO main.sweep_runs (sweep, run_index, key) SELECT " + std::to_string(out_id) +
               ", run_index, key FROM s.sweep_runs WHERE sweep = " + std::to_string(in_id));
      out.exec(
          // An execution merged before (the same shard merged again) is not repeated.
          "INSERT INTO main.executions (sweep, started_at, finished_at, host, threads, shard, max_runs, planned, completed, "
          "outcome, command, reason, pid) SELECT " + std::to_string(out_id) +
          ", e.started_at, e.finished_at, e.host, e.threads, e.shard, e.max_runs, e.planned, e.completed, e.outcome, e.command, "
          "e.reason, e.pid "
          "FROM s.executions e WHERE NOT EXISTS (SELECT 1 FROM main.executions x WHERE x.sweep = " + std::to_string(out_id) +
          " AND x.started_at = e.started_at AND x.host = e.host AND x.shard = e.shard AND x.command = e.command)");
      out.exec("DROP TABLE temp.take");
      // The designs of the shard's geometries (checked above: a digest stored twice is the same design).
      if (has_designs_table(out) &&
          out.scalar_int("SELECT count(*) FROM s.sqlite_schema WHERE type = 'table' AND name = 'designs'") > 0)
        out.exec("INSERT OR IGNORE INTO main.designs (digest, manoeuvre, version, status, mu_star, min_clearance_m, cost, "
                 "binding, keys_json, geometry_json, evaluations, wall_s, origin, sweep, overrides, toml) SELECT digest, "
                 "manoeuvre, version, status, mu_star, min_clearance_m, cost, binding, keys_json, geometry_json, "
                 "evaluations, wall_s, origin, " + std::to_string(out_id) + ", overrides, toml FROM s.designs ORDER BY digest");
      // Units, ranges and scales of the varied parameters.
      out.exec("INSERT OR IGNORE INTO main.sweep_params (sweep, key, position, kind, unit, lo, hi, scale, doc) SELECT " +
                 std::to_string(out_id) + ", key, position, kind, unit, lo, hi, scale, doc FROM s.sweep_params WHERE sweep = " +
                 std::to_string(in_id));
      tx.commit();
    } catch (...) {
      sqlite3_exec(out.raw(), "DETACH DATABASE s", nullptr, nullptr, nullptr);
      throw;
    }
    out.exec("DETACH DATABASE s");
    ++res.inputs;
  }
  // The merged sweep is finished when every one of its runs is stored as a result.
  out.exec("UPDATE sweeps SET finished_at = (SELECT max(r.finished_at) FROM runs r JOIN sweep_runs m ON m.key = r.key "
           "WHERE m.sweep = sweeps.id) WHERE id = " + std::to_string(out_id) +
           " AND total_runs = (SELECT count(*) FROM sweep_runs m JOIN runs r ON r.key = m.key WHERE m.sweep = sweeps.id "
           "AND r.status IN ('done', 'error'))");
  require_integrity(out, "main", out_path);
  return res;
}

}  // namespace hexclimb::runner
