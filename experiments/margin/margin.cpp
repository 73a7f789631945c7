#include "experiments/margin/margin.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "experiments/margin/bisect.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/runner/perturbed_run.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/verify.hpp"
#include "experiments/runner/writer_lock.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb::margin {

using runner::Db;
using runner::SqlValue;
using runner::Stmt;

double default_tolerance(const std::string& kind) {
  if (kind == "friction" || kind == "umax") return 0.01;  // of the factor
  if (kind == "push") return 0.01;                        // m·g
  if (kind == "noise") return 0.0005;                     // rad
  throw InputError("margin: --kind: expected friction, push, umax or noise, got '" + kind + "'");
}

namespace {

/// One search: a parent run (and, for a push, one of its stages) and the perturbation family.
struct Task {
  std::int64_t index = 0;        ///< canonical: parent run_index · kMaxStages + stage number
  runner::PlannedRun parent;     ///< with its key
  std::string scenario_path;     ///< resolved file
  std::string scenario;          ///< as the parent's sweep file writes it (runs.scenario)
  std::string stage;             ///< label ("" = the whole run)
  double stage_mid_s = 0;        ///< push: the middle of the stage [s]
  double s0 = 0;                 ///< unperturbed size
  std::vector<double> probes;
  /// The overrides of an evaluation at (size, direction).
  std::function<std::vector<std::string>(double size, int direction)> overrides;
};

/// The value a size stands for (friction, umax: the factor 1 − size).
double natural(const std::string& kind, double size) { return kind == "friction" || kind == "umax" ? 1 - size : size; }

std::string unit_of(const std::string& kind) {
  if (kind == "push") return "m*g";
  if (kind == "noise") return "rad";
  return "factor";
}

std::string options_text(const MarginOptions& o, std::int64_t parent_sweep, double tol, int budget) {
  std::ostringstream t;
  t << "# hexclimb margin: the evaluations of a margin search (analysis/SCHEMA.md, margins)\n"
    << "parent_sweep = " << parent_sweep << "\nkind = \"" << o.kind << "\"\n";
  if (o.kind == "push")
    t << "stage = \"" << o.stage << "\"\nduration_s = " << format_double(o.duration_s) << "\ndirections = " << o.directions
      << "\n";
  if (o.kind == "umax") t << "class = \"" << o.drive_class << "\"\n";
  t << "tolerance = " << format_double(tol) << "\nbudget = " << budget << "\nchecks = " << o.checks << "\n";
  return t.str();
}

std::string file_sha1(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the scenario file");
  std::ostringstream os;
  os << in.rdbuf();
  return runner::sha1_hex(os.str());
}

/// Stage labels of a programme: its names, a repeated name numbered from its second
/// occurrence on ("climb", "climb#2", …).
std::vector<std::string> stage_labels(const Programme& prog) {
  std::map<std::string, int> seen;
  std::vector<std::string> out;
  for (const auto& st : prog.stages) {
    const int n = ++seen[st.name];
    out.push_back(n == 1 ? st.name : st.name + "#" + std::to_string(n));
  }
  return out;
}

/// The searches of one parent run.
std::vector<Task> tasks_of(const MarginOptions& o, const runner::Reconstructed& parent, std::int64_t parent_index) {
  const LoadedScenario sc = load_scenario(parent.scenario_path, parent.run.overrides);
  const ParamSet& p = sc.params;
  Task base;
  base.parent = parent.run;
  base.scenario_path = parent.scenario_path;
  base.scenario = runner::sql_text(parent.stored.columns.at("scenario"));
  base.index = parent_index * kMaxStages;
  std::vector<Task> out;
  const std::string who = "run " + parent.run.key.substr(0, 12);

  if (o.kind == "friction") {
    base.probes = {1.0};  // f = 0
    std::vector<std::pair<std::string, double>> keys;
    if (p.is_set("contact.friction")) keys.emplace_back("contact.friction", p.real("contact.friction"));
    else
      for (const auto& d : p.all())
        if (d.key.rfind("contact.friction_", 0) == 0 ||
            (d.key.rfind("obstacles.", 0) == 0 && d.key.find(".friction_") != std::string::npos))
          keys.emplace_back(d.key, p.real(d.key));
    base.overrides = [keys](double size, int) {
      std::vector<std::string> ov;
      for (const auto& [k, v] : keys) ov.push_back(k + "=" + format_double((1 - size) * v));
      return ov;
    };
    out.push_back(base);
  } else if (o.kind == "umax") {
    base.probes = {1.0};  // f = 0
    if (o.drive_class.empty()) {
      const double f0 = p.real("perturb.drive.all_factor");
      base.overrides = [f0](double size, int) {
        return std::vector<std::string>{"perturb.drive.all_factor=" + format_double((1 - size) * f0)};
      };
    } else {
      const std::size_t k = o.drive_class == "alpha" ? 0 : o.drive_class == "beta" ? 1 : 2;
      const Vec3Value f0 = p.vec3("perturb.drive.class_factor");
      base.overrides = [f0, k](double size, int) {
        Vec3Value f = f0;
        f[k] = (1 - size) * f0[k];
        return std::vector<std::string>{"perturb.drive.class_factor=" + to_text(f)};
      };
    }
    out.push_back(base);
  } else if (o.kind == "noise") {
    base.s0 = p.real("perturb.noise.angle_rad");
    const double hi = p.decl("perturb.noise.angle_rad").hi;
    for (double d = 0.001; base.s0 + d < hi; d *= 2) base.probes.push_back(base.s0 + d);
    base.probes.push_back(hi);
    base.overrides = [](double size, int) {
      return std::vector<std::string>{"perturb.noise.angle_rad=" + format_double(size)};
    };
    out.push_back(base);
  } else {  // push
    if (p.real("perturb.push.force_n") > 0)
      throw InputError(who + " already has a push (perturb.push.force_n = " + format_double(p.real("perturb.push.force_n")) +
                       " N): a push margin is measured from an unpushed run");
    const double mg = sc.model.robot.total_mass * kGravity;
    const double hi = p.decl("perturb.push.force_n").hi / mg;
    std::vector<double> probes;
    for (double s = 0.25; s < hi && s <= 8; s *= 2) probes.push_back(s);
    const bool jitter = p.real("perturb.push.start_jitter_s") != 0;
    const double duration = o.duration_s;
    const int n = o.directions;
    const auto labels = stage_labels(sc.model.programme);
    bool found = false;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (!o.stage.empty() && labels[i] != o.stage) continue;
      found = true;
      const Stage& st = sc.model.programme.stages[i];
      Task t = base;
      t.index = base.index + std::int64_t(i);
      t.stage = labels[i];
      t.stage_mid_s = (st.t0 + st.t1) / 2;
      t.probes = probes;
      const double start = std::max(0.0, t.stage_mid_s - duration / 2);
      t.overrides = [mg, start, duration, n, jitter](double size, int dir) {
        const double a = 2 * M_PI * dir / n;
        std::vector<std::string> ov{"perturb.push.force_n=" + format_double(size * mg),
                                    "perturb.push.dir=" + to_text(Vec3Value{std::cos(a), std::sin(a), 0.0}),
                                    "perturb.push.start_s=" + format_double(start),
                                    "perturb.push.duration_s=" + format_double(duration)};
        if (jitter) ov.push_back("perturb.push.start_jitter_s=0");
        return ov;
      };
      out.push_back(t);
    }
    if (!found) {
      std::string have;
      for (const auto& l : labels) have += (have.empty() ? "" : ", ") + l;
      throw InputError("margin: --stage '" + o.stage + "': " + who + " has no such stage (its stages: " + have + ")");
    }
  }
  if (out.size() > std::size_t(kMaxStages)) throw InputError(who + ": more than " + std::to_string(kMaxStages) + " stages");
  return out;
}

struct StoredOutcome {
  bool success = false;
  std::string failure_mode, failure_stage;
};

std::int64_t find_or_create_margin_sweep(Db& db, const runner::SweepRow& parent, const std::string& options,
                                         const std::string& kind, const runner::CodeVersion& code, int threads) {
  {
    auto rows = db.rows("SELECT m.sweep FROM margin_sweeps m JOIN sweeps s ON s.id = m.sweep "
                        "WHERE m.parent_sweep = ?1 AND m.options = ?2 AND s.code_version = ?3 ORDER BY m.sweep DESC LIMIT 1",
                        {parent.id, options, code.id()});
    if (!rows.empty()) return std::get<std::int64_t>(rows[0][0]);
  }
  runner::SweepRow row = parent;
  row.name = parent.name + ".margin." + kind;
  row.sweep_text = options;
  row.sweep_hash = runner::sha1_hex(options);
  runner::stamp_code_version(row, code);
  row.host = runner::host_name();
  row.threads = threads;
  row.total_runs = 0;
  row.created_at = runner::utc_now();
  Db::Tx tx(db);
  const std::int64_t id = runner::insert_sweep(db, row);
  Stmt s = db.prepare("INSERT INTO margin_sweeps (sweep, kind, parent_sweep, options) VALUES (?1, ?2, ?3, ?4)");
  s.bind(1, id).bind(2, kind).bind(3, parent.id).bind(4, options).run();
  tx.commit();
  return id;
}

SqlValue opt(const std::optional<double>& v) { return v ? SqlValue{*v} : SqlValue{}; }
SqlValue text_or_null(const std::string& s) { return s.empty() ? SqlValue{} : SqlValue{s}; }

MarginRow row_of(const std::string& kind, const Task& t, const SearchResult& r, int directions) {
  MarginRow m;
  m.key = t.parent.key;
  m.kind = kind;
  m.stage = t.stage;
  m.status = r.status;
  m.unit = unit_of(kind);
  m.evaluations = r.evaluations;
  m.ok_value = natural(kind, r.ok_size);
  m.ok_key = r.ok.key;
  if (std::isfinite(r.fail_size)) {
    m.fail_value = natural(kind, r.fail_size);
    m.fail_key = r.fail.key;
    m.failure_mode = r.fail.failure_mode;
    m.failure_stage = r.fail.failure_stage;
    if (r.status == "margin" || r.status == "budget") {
      m.value = natural(kind, r.ok_size + (r.fail_size - r.ok_size) / 2);
      m.tolerance = (r.fail_size - r.ok_size) / 2;
    }
  }
  if (kind == "push") m.direction_deg = 360.0 * r.direction / directions;
  nlohmann::json seen = nlohmann::json::array();
  for (const auto& e : r.seen)
    seen.push_back({natural(kind, e.size), e.direction, e.success ? std::string("success") : e.failure_mode});
  m.sizes = seen.dump();
  return m;
}

void insert_margin(Db& db, std::int64_t margin_sweep, std::int64_t position, const MarginRow& m) {
  Db::Tx tx(db);
  Stmt s = db.prepare(
      "INSERT OR REPLACE INTO margins (margin_sweep, key, position, kind, stage, status, value, tolerance, unit, ok_value, "
      "fail_value, ok_key, fail_key, failure_mode, failure_stage, direction_deg, evaluations, sizes) VALUES "
      "(?1, ?2, ?18, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)");
  s.bind(1, margin_sweep).bind(2, m.key).bind(3, m.kind).bind(4, m.stage).bind(5, m.status).bind(6, opt(m.value));
  s.bind(7, opt(m.tolerance)).bind(8, m.unit).bind(9, opt(m.ok_value)).bind(10, opt(m.fail_value));
  s.bind(11, text_or_null(m.ok_key)).bind(12, text_or_null(m.fail_key)).bind(13, text_or_null(m.failure_mode));
  s.bind(14, text_or_null(m.failure_stage)).bind(15, opt(m.direction_deg)).bind(16, std::int64_t(m.evaluations));
  s.bind(17, m.sizes).bind(18, position).run();
  tx.commit();
}

std::optional<double> real_or_none(const SqlValue& v) {
  if (std::holds_alternative<double>(v)) return std::get<double>(v);
  if (std::holds_alternative<std::int64_t>(v)) return double(std::get<std::int64_t>(v));
  return std::nullopt;
}

std::vector<MarginRow> read_margins(Db& db, const std::string& where, const std::vector<SqlValue>& args) {
  std::vector<MarginRow> out;
  for (const auto& r : db.rows("SELECT key, kind, stage, status, unit, ok_key, fail_key, failure_mode, failure_stage, "
                               "sizes, value, tolerance, ok_value, fail_value, direction_deg, evaluations FROM margins " +
                                   where,
                               args)) {
    MarginRow m;
    auto s = [&](int i) { return std::holds_alternative<std::string>(r[std::size_t(i)]) ? std::get<std::string>(r[std::size_t(i)]) : ""; };
    m.key = s(0), m.kind = s(1), m.stage = s(2), m.status = s(3), m.unit = s(4), m.ok_key = s(5), m.fail_key = s(6);
    m.failure_mode = s(7), m.failure_stage = s(8), m.sizes = s(9);
    m.value = real_or_none(r[10]), m.tolerance = real_or_none(r[11]), m.ok_value = real_or_none(r[12]);
    m.fail_value = real_or_none(r[13]), m.direction_deg = real_or_none(r[14]);
    m.evaluations = int(std::get<std::int64_t>(r[15]));
    out.push_back(m);
  }
  return out;
}

bool has_margin_tables(Db& db) {
  return db.scalar_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'margins'") > 0;
}

/// The sweep the command measures: --sweep NAME-OR-ID, the sweep of --run, or the latest
/// sweep that is not itself a margin sweep.
runner::SweepRow parent_sweep_of(Db& db, const MarginOptions& o, const std::string& run_key) {
  std::optional<runner::SweepRow> s;
  if (!run_key.empty()) {
    s = runner::sweep_by_id(db, db.scalar_int("SELECT sweep FROM runs WHERE key = ?1", {run_key}));
  } else if (!o.sweep.empty()) {
    if (o.sweep.find_first_not_of("0123456789") == std::string::npos) s = runner::sweep_by_id(db, std::stoll(o.sweep));
    if (!s) s = runner::latest_sweep_named(db, o.sweep);
    if (!s) throw InputError(db.path() + ": --sweep: no sweep named or numbered '" + o.sweep + "'");
  } else {
    auto rows = db.rows("SELECT max(id) FROM sweeps WHERE id NOT IN (SELECT sweep FROM margin_sweeps)");
    if (rows.empty() || !std::holds_alternative<std::int64_t>(rows[0][0]))
      throw InputError(db.path() + ": the database holds no sweep (run `hexclimb sweep` into it first)");
    s = runner::sweep_by_id(db, std::get<std::int64_t>(rows[0][0]));
  }
  if (!s) throw InputError(db.path() + ": the sweep of the selected run is not stored");
  if (db.scalar_int("SELECT count(*) FROM margin_sweeps WHERE sweep = ?1", {s->id}) > 0)
    throw InputError(db.path() + ": sweep '" + s->name + "' (id " + std::to_string(s->id) +
                     ") is a margin sweep: measure the margins of the runs of an ordinary sweep");
  return *s;
}

}  // namespace

MarginOutcome run_margins(const MarginOptions& o, const runner::Engine& engine, const runner::CodeVersion& code,
                          std::ostream& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  const double tol = o.tol > 0 ? o.tol : default_tolerance(o.kind);
  const int budget = o.budget > 0 ? o.budget : kDefaultBudget;
  if (budget > kEvalStride) throw InputError("margin: --budget: at most " + std::to_string(kEvalStride) + " runs per margin");
  if (o.kind != "push" && !o.stage.empty())
    throw InputError("margin: --stage applies to --kind push only (a " + o.kind + " margin perturbs the whole run)");
  if (o.kind == "push" && o.directions != 4 && o.directions != 8)
    throw InputError("margin: --directions: expected 4 or 8, got " + std::to_string(o.directions));
  if (o.kind == "push" && !(o.duration_s > 0)) throw InputError("margin: --duration: expected a positive time in s");
  if (o.kind != "umax" && !o.drive_class.empty()) throw InputError("margin: --class applies to --kind umax only");
  if (!o.drive_class.empty() && o.drive_class != "alpha" && o.drive_class != "beta" && o.drive_class != "gamma")
    throw InputError("margin: --class: expected alpha, beta or gamma, got '" + o.drive_class + "'");
  if (!o.sweep.empty() && !o.run.empty()) throw InputError("margin: give --sweep or --run, not both");
  if (o.checks < 0) throw InputError("margin: --checks: expected a count >= 0");

  runner::WriterLock lock(o.db_path, o.command_line.empty() ? "hexclimb margin" : o.command_line, progress);
  Db db = runner::open_store_for_writing(o.db_path);
  runner::require_current_schema(db, "writing margins into it", "measure margins in a database of this version");

  const std::string run_key = o.run.empty() ? "" : runner::resolve_key(db, o.run);
  const runner::SweepRow parent = parent_sweep_of(db, o, run_key);
  if (parent.code_version != code.id())
    throw InputError(db.path() + ": sweep '" + parent.name + "' (id " + std::to_string(parent.id) +
                     ") was run with code version " + parent.code_version + ", this binary is " + code.id() +
                     ": its runs would be perturbed by other code than computed them; refusing (as verify notes). "
                     "Re-run the sweep with this build, or measure with the build that ran it");

  // The parent runs, in the sweep's canonical order.
  MarginOutcome out;
  std::vector<std::pair<std::int64_t, std::string>> parents;
  std::size_t failed = 0;
  for (const auto& r : db.rows("SELECT m.run_index, r.key, r.status, r.success, coalesce(r.failure_mode, ''), "
                               "coalesce(r.failure_stage, ''), coalesce(r.failure_time_s, 0) FROM sweep_runs m JOIN runs r ON "
                               "r.key = m.key WHERE m.sweep = ?1 ORDER BY m.run_index",
                               {parent.id})) {
    const std::string key = std::get<std::string>(r[1]);
    if (!run_key.empty() && key != run_key) continue;
    const bool ok = std::get<std::string>(r[2]) == "done" && std::holds_alternative<std::int64_t>(r[3]) &&
                    std::get<std::int64_t>(r[3]) == 1;
    if (ok) {
      parents.emplace_back(std::get<std::int64_t>(r[0]), key);
      continue;
    }
    if (!run_key.empty()) {
      const std::string how = std::get<std::string>(r[2]) != "done"
                                  ? "its status is '" + std::get<std::string>(r[2]) + "'"
                                  : "it ends in " + std::get<std::string>(r[4]) + " in " + std::get<std::string>(r[5]) +
                                        " at " + runner::sql_text(r[6]) + " s";
      throw InputError(db.path() + ": run " + key + " did not succeed (" + how +
                       "): a margin is the distance of a success from failure, so a failed run has none");
    }
    ++failed;
  }
  if (failed) out.notes.push_back(std::to_string(failed) + " run(s) of sweep '" + parent.name + "' did not succeed: no margin");
  if (parents.empty())
    throw InputError(db.path() + ": sweep '" + parent.name + "' (id " + std::to_string(parent.id) +
                     ") has no successful run to measure" + (failed ? " (all " + std::to_string(failed) + " failed)" : ""));

  const std::string options = options_text(o, parent.id, tol, budget);
  out.margin_sweep = find_or_create_margin_sweep(db, parent, options, o.kind, code, o.threads);

  std::vector<Task> tasks;
  for (const auto& [index, key] : parents) {
    const auto rec = runner::reconstruct(db, key, o.base_dir);
    for (auto& t : tasks_of(o, rec, index)) tasks.push_back(std::move(t));
  }
  out.margins = tasks.size();

  std::map<std::pair<std::string, std::string>, bool> finished;
  for (const auto& r : db.rows("SELECT key, stage FROM margins WHERE margin_sweep = ?1", {out.margin_sweep}))
    finished[{std::get<std::string>(r[0]), std::get<std::string>(r[1])}] = true;
  std::vector<const Task*> pending;
  for (const auto& t : tasks)
    if (!finished.count({t.parent.key, t.stage})) pending.push_back(&t);
  out.already = tasks.size() - pending.size();

  std::unordered_map<std::string, StoredOutcome> stored;
  for (const auto& r : db.rows("SELECT key, status, coalesce(success, 0), coalesce(failure_mode, ''), "
                               "coalesce(failure_stage, '') FROM runs WHERE status IN ('done', 'error')"))
    stored[std::get<std::string>(r[0])] = {std::get<std::string>(r[1]) == "done" && std::get<std::int64_t>(r[2]) == 1,
                                           std::get<std::string>(r[3]), std::get<std::string>(r[4])};
  std::map<std::string, std::string> scenario_sha1;
  for (const auto& t : tasks)
    if (!scenario_sha1.count(t.scenario_path)) scenario_sha1[t.scenario_path] = file_sha1(t.scenario_path);

  std::mutex mu;  // guards db, writer, stored, out counters
  runner::RunWriter writer(db, out.margin_sweep);
  std::exception_ptr error;
  const long n = long(pending.size());
  progress << "margin: " << out.margins << " " << o.kind << " margin(s) of " << parents.size() << " run(s), "
           << out.already << " already stored; margin sweep " << out.margin_sweep << "\n";
#pragma omp parallel for num_threads(std::max(1, o.threads)) schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) {
    {
      std::lock_guard lk(mu);
      if (error) continue;
    }
    try {
      const Task& t = *pending[std::size_t(i)];
      std::int64_t e = 0;  // evaluations of this search, in its (deterministic) order
      auto evaluate = [&](double size, int direction) {
        runner::PlannedRun run = runner::with_extra_overrides(t.parent, t.overrides(size, direction));
        run.run_index = std::uint64_t(t.index * kEvalStride + e++);
        run.parent = t.parent.key;
        run.key = runner::run_key(code.id(), scenario_sha1.at(t.scenario_path), engine.resolve(t.scenario_path, run.overrides),
                                  run.seed);
        Evaluation ev;
        ev.key = run.key;
        {
          std::lock_guard lk(mu);
          if (auto it = stored.find(run.key); it != stored.end()) {
            runner::add_memberships(db, out.margin_sweep, {{run.run_index, run.key}});
            ++out.reused;
            ev.success = it->second.success, ev.failure_mode = it->second.failure_mode;
            ev.failure_stage = it->second.failure_stage;
            return ev;
          }
        }
        runner::RunRecord rec = runner::execute_run(engine, t.scenario_path, t.scenario, run, 0);
        ev.success = rec.success;
        ev.failure_mode = rec.failure_mode;
        for (const auto& c : rec.columns)
          if (c.name == "failure_stage" && std::holds_alternative<std::string>(c.value))
            ev.failure_stage = std::get<std::string>(c.value);
        std::lock_guard lk(mu);
        lock.check();  // a writer whose lock was taken over commits nothing more
        writer.write({rec}, runner::utc_now());
        stored[run.key] = {ev.success, ev.failure_mode, ev.failure_stage};
        ++out.evaluated;
        return ev;
      };
      SearchSpec spec;
      spec.s0 = t.s0;
      spec.probes = t.probes;
      spec.tol = tol;
      spec.directions = o.kind == "push" ? o.directions : 1;
      spec.budget = budget;
      spec.checks = o.checks;
      spec.parent_key = t.parent.key;
      const SearchResult r = find_margin(spec, evaluate);
      const MarginRow row = row_of(o.kind, t, r, spec.directions);
      std::lock_guard lk(mu);
      lock.check();
      insert_margin(db, out.margin_sweep, t.index, row);
      progress << "margin: run " << t.parent.key.substr(0, 12) << (t.stage.empty() ? "" : " stage " + t.stage) << ": "
               << row.status;
      if (row.value) progress << " " << format_double(*row.value) << " ± " << format_double(*row.tolerance) << " " << row.unit;
      progress << " (" << row.evaluations << " runs)\n";
    } catch (...) {
      std::lock_guard lk(mu);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  out.rows = read_margins(db, "WHERE margin_sweep = ?1 ORDER BY position", {out.margin_sweep});
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return out;
}

std::vector<MarginRow> load_margins(const std::string& db_path, std::optional<std::int64_t> parent_sweep) {
  Db db = runner::open_store_read_only(db_path);
  if (!has_margin_tables(db)) return {};
  if (parent_sweep)
    return read_margins(db, "WHERE margin_sweep IN (SELECT sweep FROM margin_sweeps WHERE parent_sweep = ?1) ORDER BY margin_sweep, position",
                        {*parent_sweep});
  return read_margins(db, "ORDER BY margin_sweep, position", {});
}

}  // namespace hexclimb::margin
