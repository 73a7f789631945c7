// What the report reads from the database: the sweep (select_sweep), its counted runs,
// units, scales and executions (load_sweep_data), the units of known keys, axis titles
// and the default map axes.
#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/margin_report.hpp"
#include "analysis/report/internal.hpp"
#include "experiments/run.hpp"

namespace hexclimb::analysis {

using namespace report_detail;

std::string known_unit(const std::string& key) {
  // Keys of the parameter set (core/sim/params.hpp) whose unit the report needs when
  // it cannot load the scenario; `hexclimb params SCENARIO.toml` lists the full set.
  static const std::vector<std::pair<std::string, std::string>> exact{
      {"contact.friction", "-"},      {"contact.stiffness", "N/m"},  {"contact.damping", "N*s/m^2"},
      {"walk.distance", "m"},         {"walk.step_length", "m"},     {"walk.step_height", "m"},
      {"walk.stage_time", "s"},       {"walk.body_height", "m"},     {"walk.foot_span", "m"},
      {"walk.settle_time", "s"},      {"walk.hold_time", "s"},       {"sim.dt_s", "s"},
      {"perturb.noise.rate_rads", "rad/s"}, {"perturb.drive.factor", "-"}, {"perturb.drive.joint", "-"}};
  for (const auto& [k, u] : exact)
    if (k == key) return u;
  auto ends = [&](const std::string& suf) {
    return key.size() >= suf.size() && key.compare(key.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (key.find("friction") != std::string::npos || key.find("ratio") != std::string::npos) return "-";
  if (ends(".kp")) return "N*m/rad";
  if (ends(".kd") || ends(".c_e")) return "N*m*s/rad";
  if (ends(".u_max")) return "N*m";
  if (ends("_mass")) return "kg";
  if (ends("_m") || ends("_radius") || ends("height") || ends("width")) return "m";
  if (ends("_s") || ends("_time")) return "s";
  if (ends("_deg")) return "deg";
  if (ends("_rad")) return "rad";
  if (ends("_n")) return "N";
  if (ends("_mps")) return "m/s";
  return "";
}

std::string axis_title(const std::string& key, const std::string& unit) {
  if (unit == "-") return key + " [–]";
  if (unit.empty()) return key;
  std::string u;
  for (char c : unit) u += c == '*' ? std::string("·") : std::string(1, c);
  return key + " [" + u + "]";
}

std::optional<std::pair<std::string, std::string>> default_axes(const std::vector<std::string>& varied) {
  if (varied.size() < 2) return std::nullopt;
  // The paper's map: height (ratio) on x, friction on y.  An obstacle height
  // ("pole.height", "ledge.height") stands in for the ratio when no ratio is varied.
  std::string ratio, height, friction;
  for (const auto& k : varied) {
    if (ratio.empty() && k.find("height_ratio") != std::string::npos) ratio = k;
    if (height.empty() && k.size() > 7 && k.compare(k.size() - 7, 7, ".height") == 0) height = k;
    if (friction.empty() && k.find("friction") != std::string::npos) friction = k;
  }
  if (ratio.empty()) ratio = height;
  if (!ratio.empty() && !friction.empty()) return std::make_pair(ratio, friction);
  return std::make_pair(varied[0], varied[1]);
}

runner::SweepRow select_sweep(runner::Db& db, const std::string& selector) {
  const auto sweeps = runner::load_sweeps(db);
  if (sweeps.empty()) throw InputError(db.path() + ": the database holds no sweep (run `hexclimb sweep` into it first)");
  if (selector.empty())  // the latest sweep of its own, not one of margin evaluations
    for (auto it = sweeps.rbegin(); it != sweeps.rend(); ++it)
      if (!is_margin_sweep(db, it->id)) return *it;
  const bool numeric = std::all_of(selector.begin(), selector.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (numeric)
    for (const auto& s : sweeps)
      if (std::to_string(s.id) == selector) return s;
  if (auto s = runner::latest_sweep_named(db, selector)) return *s;
  std::string have;
  for (const auto& s : sweeps) have += (have.empty() ? "" : ", ") + s.name + " (id " + std::to_string(s.id) + ")";
  throw InputError(db.path() + ": no sweep named or numbered '" + selector + "' (sweeps: " + have + ")");
}

namespace {
InputError no_runs_error(runner::Db& db, const runner::SweepRow& sweep) {
  return InputError(db.path() + ": sweep '" + sweep.name + "' (id " + std::to_string(sweep.id) +
                    ") has no finished run yet (0 of " + std::to_string(sweep.total_runs) +
                    " planned runs with status done or error): nothing to report");
}
}  // namespace

SweepData load_sweep_data(runner::Db& db, const runner::SweepRow& sweep) {
  SweepData d;
  d.db_path = db.path();
  d.sweep = sweep;
  d.spec = runner::parse_sweep_text(sweep.sweep_text, "sweep '" + sweep.name + "' in " + db.path());
  d.varied = d.spec.varied_keys();

  // Units and scales: stored with the sweep (table sweep_params, schema version 2).
  const auto stored = runner::load_sweep_params(db, sweep.id);
  bool complete = stored && !stored->empty();
  for (const auto& key : d.varied) {
    bool found = false;
    if (stored)
      for (const auto& r : *stored) found |= r.key == key;
    complete = complete && found;
  }
  for (const auto& a : d.spec.grid) d.scales[a.key] = a.scale;
  for (const auto& r : d.spec.ranges) d.scales[r.key] = r.scale;
  if (complete) {
    d.params = *stored;
    for (const auto& r : d.params) {
      d.units[r.key] = r.unit;
      d.scales[r.key] = r.scale == "log" ? runner::AxisScale::Log : runner::AxisScale::Linear;
    }
    d.units_source = "stored with the sweep (table sweep_params: the scenario's parameter set when the sweep was created)";
  } else {
    // An older database: ask the scenario's own parameter set if its file is still there, else the known-unit table.
    const std::string why = !stored ? "this database (schema version " + std::to_string(runner::schema_version(db)) +
                                          ") predates table sweep_params"
                                    : "table sweep_params holds no rows for this sweep";
    try {
      fs::path scen = sweep.scenario;
      if (scen.is_relative()) scen = fs::path(sweep.base_dir) / scen;
      const auto rows = list_params(scen.string(), {});
      for (const auto& key : d.varied)
        for (const auto& r : rows)
          if (r.key == key) d.units[key] = r.unit;
      d.units_source = why + "; units from the parameter set of the scenario " + scen.lexically_normal().string() +
                       " as it is now (as `hexclimb params` lists them)";
    } catch (const std::exception& e) {
      d.units_source = why + "; units from the report's table of known keys (the scenario could not be loaded: " +
                       std::string(e.what()) + ")";
    }
    for (const auto& key : d.varied)
      if (!d.units.count(key)) d.units[key] = known_unit(key);
  }

  for (const auto& row : db.rows("SELECT r.status, count(*) FROM runs r JOIN sweep_runs m ON m.key = r.key "
                                 "WHERE m.sweep = ?1 GROUP BY r.status",
                                 {sweep.id})) {
    const std::string st = as_text(row[0]);
    const std::int64_t n = std::get<std::int64_t>(row[1]);
    if (st == "done") d.stored_done = n;
    else if (st == "error") d.stored_error = n;
    else if (st == "aborted") d.stored_aborted = n;
  }

  if (d.stored_done + d.stored_error == 0) throw no_runs_error(db, sweep);

  const auto cols = runner::run_columns(db);
  auto has = [&](const std::string& c) { return std::find(cols.begin(), cols.end(), c) != cols.end(); };
  d.has_slip = has("slip_total_m");
  d.has_saturation = has("saturation_s_total");
  std::string sel = "SELECT r.key, r.status, r.success, r.failure_mode, r.failure_stage, r.failure_time_s, r.wall_time_s, " +
                    std::string(d.has_slip ? "r.slip_total_m" : "NULL") + ", " +
                    (d.has_saturation ? "r.saturation_s_total" : "NULL");
  for (const auto& key : d.varied) {
    const std::string c = runner::param_column(key);
    if (!has(c))
      throw InputError(db.path() + ": sweep '" + sweep.name + "' varies '" + key + "' but table runs has no column " + c);
    sel += ", r.\"" + c + "\"";
  }
  d.has_statics = has("static_min_friction") && has("static_reason");
  sel += d.has_statics ? ", r.static_min_friction, r.static_reason" : ", NULL, NULL";
  sel += has("ledge_variant") ? ", r.ledge_variant" : ", NULL";
  sel += " FROM runs r JOIN sweep_runs m ON m.key = r.key WHERE m.sweep = ?1 AND r.status IN ('done', 'error') "
         "ORDER BY m.run_index";
  std::map<std::string, std::size_t> index;
  for (const auto& row : db.rows(sel, {sweep.id})) {
    ReportRun r;
    r.key = as_text(row[0]);
    const std::string status = as_text(row[1]);
    r.success = status == "done" && as_real(row[2], 0) == 1;  // as feasibility(): success = 1
    r.outcome = r.success ? "success" : status == "error" ? "error" : as_text(row[3]);
    if (r.outcome.empty()) r.outcome = "unknown";
    r.failure_stage = r.success ? "" : as_text(row[4]);
    r.failure_time_s = as_real(row[5]);
    r.wall_time_s = as_real(row[6]);
    r.slip_total_m = as_real(row[7]);
    r.saturation_s = as_real(row[8]);
    for (std::size_t i = 0; i < d.varied.size(); ++i) r.params.push_back(row[9 + i]);
    // The static bound: NULL with a reason is "no friction is enough", unless the programme
    // has no stances at all (then there is no bound); an error run has neither.
    const SqlValue& bound = row[9 + d.varied.size()];
    r.static_reason = as_text(row[10 + d.varied.size()]);
    if (!std::holds_alternative<std::monostate>(bound)) r.static_bound = as_real(bound);
    else if (status == "done" && !r.static_reason.empty() && r.static_reason.rfind("no stances", 0) != 0)
      r.static_bound = std::numeric_limits<double>::infinity();
    r.variant = as_text(row[11 + d.varied.size()]);
    d.has_variants |= !r.variant.empty();
    for (double& t : r.torque_peak_norm) t = std::numeric_limits<double>::quiet_NaN();
    index[r.key] = d.runs.size();
    d.runs.push_back(std::move(r));
  }
  if (d.runs.empty()) throw no_runs_error(db, sweep);

  // Torque peaks per joint class, and saturation when runs has no total column.
  std::vector<double> sat_sum(d.runs.size(), 0.0);
  for (const auto& row : db.rows("SELECT t.key, t.joint % 3, max(t.peak_norm), sum(t.saturation_s) FROM torque_peaks t "
                                 "JOIN sweep_runs m ON m.key = t.key WHERE m.sweep = ?1 GROUP BY t.key, t.joint % 3",
                                 {sweep.id})) {
    auto it = index.find(as_text(row[0]));
    if (it == index.end()) continue;
    const auto cls = std::get<std::int64_t>(row[1]);
    if (cls < 0 || cls > 2) continue;
    d.runs[it->second].torque_peak_norm[cls] = as_real(row[2]);
    sat_sum[it->second] += as_real(row[3], 0);
    d.has_torque = true;
  }
  if (!d.has_saturation && d.has_torque) {
    for (std::size_t i = 0; i < d.runs.size(); ++i) d.runs[i].saturation_s = sat_sum[i];
    d.has_saturation = true;
  }

  // design = true: each designed geometry of the sweep's runs (table designs, schema version 6).
  if (d.spec.design && has("design") && runner::has_designs_table(db)) {
    std::string friction;
    for (const auto& key : d.varied)
      if (friction.empty() && is_friction_key(key)) friction = key;
    const std::string fcol = friction.empty() ? "NULL" : "r.\"" + runner::param_column(friction) + "\"";
    for (const auto& row : db.rows(
             "SELECT x.digest, x.status, x.mu_star, x.binding, x.geometry_json, x.toml, count(r.key), "
             "sum(CASE WHEN r.success = 1 THEN 1 ELSE 0 END), min(CASE WHEN r.success = 1 THEN " + fcol + " END) "
             "FROM runs r JOIN sweep_runs m ON m.key = r.key JOIN designs x ON x.digest = r.design "
             "WHERE m.sweep = ?1 AND r.status IN ('done', 'error') GROUP BY x.digest ORDER BY min(m.run_index)",
             {sweep.id})) {
      GeometryDesign g;
      g.digest = as_text(row[0]);
      g.status = as_text(row[1]);
      g.mu_star = std::holds_alternative<std::monostate>(row[2]) ? std::numeric_limits<double>::infinity() : as_real(row[2]);
      g.binding = as_text(row[3]);
      try {
        const auto geo = nlohmann::json::parse(as_text(row[4]));
        std::string all;
        for (const auto& [k, v] : geo.items()) {
          const std::string item = k + " = " + v.get<std::string>();
          all += (all.empty() ? "" : ", ") + item;
          if (std::find(d.varied.begin(), d.varied.end(), k) != d.varied.end())
            g.geometry += (g.geometry.empty() ? "" : ", ") + item;
        }
        if (g.geometry.empty()) g.geometry = all;
        g.torque_share = parse_design(as_text(row[5]), db.path() + ": designs " + g.digest).torque_share;
      } catch (const std::exception& e) {
        throw InputError(db.path() + ": table designs, digest " + g.digest + ": " + e.what());
      }
      g.runs = std::uint64_t(as_real(row[6], 0));
      g.successes = std::uint64_t(as_real(row[7], 0));
      g.friction_key = friction;
      g.threshold = as_real(row[8]);
      d.designs.push_back(std::move(g));
    }
  }

  for (const auto& row : db.rows("SELECT started_at, finished_at, host, threads, shard, max_runs, completed, outcome, "
                                 "command FROM executions WHERE sweep = ?1 ORDER BY id",
                                 {sweep.id})) {
    std::vector<std::string> e;
    for (const auto& v : row) e.push_back(as_text(v));
    d.executions.push_back(std::move(e));
  }
  return d;
}

}  // namespace hexclimb::analysis
