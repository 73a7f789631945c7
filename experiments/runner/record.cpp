#include "experiments/runner/record.hpp"

#include <chrono>
#include <cstring>
#include <set>

#include "experiments/runner/hash.hpp"

namespace hexclimb::runner {

std::string sql_text(const SqlValue& v) {
  struct V {
    std::string operator()(std::monostate) const { return "NULL"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return format_double(d); }
    std::string operator()(const std::string& s) const { return s; }
  };
  return std::visit(V{}, v);
}

bool same_value(const SqlValue& a, const SqlValue& b) {
  auto as_real = [](const SqlValue& v, double& out) {
    if (auto d = std::get_if<double>(&v)) { out = *d; return true; }
    if (auto i = std::get_if<std::int64_t>(&v)) { out = double(*i); return true; }
    return false;
  };
  if (a.index() == b.index()) {
    if (auto da = std::get_if<double>(&a)) {
      const double db = std::get<double>(b);
      return std::memcmp(da, &db, sizeof(double)) == 0;
    }
    return a == b;
  }
  double x, y;
  if (as_real(a, x) && as_real(b, y)) return std::memcmp(&x, &y, sizeof(double)) == 0;
  return false;
}

std::string to_string(RunStatus s) {
  switch (s) {
    case RunStatus::Done: return "done";
    case RunStatus::Error: return "error";
    case RunStatus::Aborted: return "aborted";
  }
  return "?";
}

std::string param_column(const std::string& key) {
  std::string c = "p_";
  for (char ch : key) c += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return c;
}

const std::vector<std::string>& fixed_run_columns() {
  static const std::vector<std::string> cols{
      "key", "sweep", "run_index", "point", "replicate", "scenario", "manoeuvre", "seed", "overrides",
      "status", "success", "failure_mode", "failure_stage", "failure_time_s", "error", "sim_time_s",
      "wall_time_s", "steps", "digest", "result_json", "finished_at"};
  return cols;
}

bool is_execution_column(const std::string& name) { return name == "wall_time_s" || name == "finished_at"; }

namespace {

SqlValue from_json(const RunJson& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return std::monostate{};
    case nlohmann::json::value_t::boolean: return std::int64_t(j.get<bool>() ? 1 : 0);
    case nlohmann::json::value_t::number_integer: return j.get<std::int64_t>();
    case nlohmann::json::value_t::number_unsigned: return std::int64_t(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return j.get<double>();
    case nlohmann::json::value_t::string: return j.get<std::string>();
    default: return j.dump();
  }
}

SqlValue member(const RunJson& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return std::monostate{};
  return from_json(j.at(key));
}

SqlValue param_value(const ParamValue& v) {
  struct V {
    SqlValue operator()(std::monostate) const { return std::monostate{}; }
    SqlValue operator()(double d) const { return d; }
    SqlValue operator()(std::int64_t i) const { return i; }
    SqlValue operator()(bool b) const { return std::int64_t(b ? 1 : 0); }
    SqlValue operator()(const std::string& s) const { return s; }
    SqlValue operator()(const Vec3Value& a) const { return to_text(a); }
  };
  return std::visit(V{}, v);
}

std::string sanitize(const std::string& s) {
  std::string c;
  for (char ch : s) c += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return c;
}

// Top-level result keys that have their own fixed column (or table) and are not metrics.
const std::set<std::string>& non_metric_keys() {
  static const std::set<std::string> k{"scenario", "manoeuvre", "seed", "params", "status", "success",
                                       "failure_mode", "failure_stage", "failure_time_s", "sim_time_s",
                                       "wall_time_s", "realtime_factor", "steps", "events", "error"};
  return k;
}

// Scalars at depth 1 (steps) and 2 (slip.total_m), and primitive arrays at depth 2 (slip.per_foot_m →
// slip_per_foot_m_1..6) become columns.  Deeper objects (stage_torque_peak_norm.{stage}.alpha: keys that
// depend on the run) stay in result_json only, so the number of columns stays bounded.
void flatten_metrics(const RunJson& j, const std::string& prefix, const std::string& last_key,
                     std::vector<Column>& out, int depth = 0) {
  if (j.is_object()) {
    if (depth >= 2) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (prefix.empty() && non_metric_keys().count(it.key())) continue;
      flatten_metrics(it.value(), prefix.empty() ? sanitize(it.key()) : prefix + "_" + sanitize(it.key()), it.key(), out,
                      depth + 1);
    }
  } else if (j.is_array()) {
    if (last_key == "per_joint") return;  // torque_peaks table (work_j per joint: result_json)
    for (std::size_t i = 0; i < j.size(); ++i)
      if (j[i].is_primitive()) out.push_back({prefix + "_" + std::to_string(i + 1), from_json(j[i])});
  } else {
    out.push_back({prefix, from_json(j)});
  }
}

std::vector<Column> common_columns(const PlannedRun& run, const std::string& scenario) {
  nlohmann::json ov = run.overrides;
  return {{"run_index", std::int64_t(run.run_index)},
          {"point", std::int64_t(run.point)},
          {"replicate", std::int64_t(run.replicate)},
          {"scenario", scenario},
          {"manoeuvre", std::monostate{}},
          {"seed", std::int64_t(run.seed)},
          {"overrides", ov.dump()}};
}

void set_column(std::vector<Column>& cols, const std::string& name, SqlValue v) {
  for (auto& c : cols)
    if (c.name == name) { c.value = std::move(v); return; }
  cols.push_back({name, std::move(v)});
}

void add_params(std::vector<Column>& cols, const PlannedRun& run) {
  for (const auto& [k, v] : run.varied) cols.push_back({param_column(k), param_value(v)});
}

}  // namespace

RunRecord record_from_result(const PlannedRun& run, const std::string& scenario, const RunJson& result) {
  RunRecord rec;
  rec.key = run.key;
  RunJson phys = physical_part(result);
  // The result echoes the scenario path it was given, which depends on the working directory
  // and on where the sweep file was found; store the path as the sweep file writes it.
  if (phys.contains("scenario")) phys["scenario"] = scenario;
  const std::string status = result.value("status", std::string("done"));
  rec.status = status == "aborted" ? RunStatus::Aborted : RunStatus::Done;
  rec.success = result.value("success", false);
  rec.failure_mode = result.contains("failure_mode") && result["failure_mode"].is_string()
                         ? result["failure_mode"].get<std::string>() : "";
  rec.wall_time_s = result.value("wall_time_s", 0.0);

  rec.columns = common_columns(run, scenario);
  set_column(rec.columns, "manoeuvre", member(result, "manoeuvre"));
  const std::string dumped = phys.dump();
  rec.columns.insert(rec.columns.end(),
                     {{"status", to_string(rec.status)},
                      {"success", std::int64_t(rec.success ? 1 : 0)},
                      {"failure_mode", member(result, "failure_mode")},
                      {"failure_stage", member(result, "failure_stage")},
                      {"failure_time_s", member(result, "failure_time_s")},
                      {"error", member(result, "error")},
                      {"sim_time_s", member(result, "sim_time_s")},
                      {"wall_time_s", rec.wall_time_s},
                      {"steps", member(result, "steps")},
                      {"digest", sha1_hex(dumped)},
                      {"result_json", dumped}});
  add_params(rec.columns, run);
  std::vector<Column> metrics;
  flatten_metrics(phys, "", "", metrics);
  const auto& fixed = fixed_run_columns();
  for (auto& m : metrics) {
    if (std::find(fixed.begin(), fixed.end(), m.name) != fixed.end() || m.name.rfind("p_", 0) == 0)
      m.name = "m_" + m.name;
    rec.columns.push_back(std::move(m));
  }

  auto per_joint = [&](const char* group) -> const RunJson* {
    if (!phys.contains(group) || !phys[group].is_object() || !phys[group].contains("per_joint")) return nullptr;
    const RunJson& a = phys[group]["per_joint"];
    return a.is_array() ? &a : nullptr;
  };
  const RunJson* nm = per_joint("torque_peak_nm");
  const RunJson* norm = per_joint("torque_peak_norm");
  const RunJson* sat = per_joint("saturation_s");
  std::size_t joints = 0;
  for (const RunJson* a : {nm, norm, sat})
    if (a) joints = std::max(joints, a->size());
  auto at = [](const RunJson* a, std::size_t i) -> SqlValue {
    return a && i < a->size() ? from_json((*a)[i]) : SqlValue{};
  };
  for (std::size_t i = 0; i < joints; ++i)
    rec.torque_peaks.push_back({std::int64_t(i), at(nm, i), at(norm, i), at(sat, i)});

  if (phys.contains("events") && phys["events"].is_array())
    for (const auto& e : phys["events"])
      rec.events.push_back({member(e, "t"), member(e, "kind"), member(e, "stage"), member(e, "leg"), member(e, "link"),
                            member(e, "detail")});
  return rec;
}

RunRecord record_from_error(const PlannedRun& run, const std::string& scenario, const std::string& message,
                            double wall_time_s) {
  RunRecord rec;
  rec.key = run.key;
  rec.status = RunStatus::Error;
  rec.failure_mode = "error";
  rec.wall_time_s = wall_time_s;
  rec.columns = common_columns(run, scenario);
  rec.columns.insert(rec.columns.end(), {{"status", std::string("error")},
                                         {"success", std::int64_t(0)},
                                         {"failure_mode", std::string("error")},
                                         {"failure_stage", std::monostate{}},
                                         {"failure_time_s", std::monostate{}},
                                         {"error", message},
                                         {"sim_time_s", std::monostate{}},
                                         {"wall_time_s", wall_time_s},
                                         {"steps", std::monostate{}},
                                         {"digest", sha1_hex("error\n" + message)},
                                         {"result_json", std::monostate{}}});
  add_params(rec.columns, run);
  return rec;
}

RunRecord execute_run(const Engine& engine, const std::string& scenario_path, const std::string& scenario,
                      const PlannedRun& run, double wall_limit_s, const std::string& trace_path) {
  RunRequest req{scenario_path, run.overrides, run.seed, trace_path, wall_limit_s};
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  try {
    RunJson result = engine.run(req);
    RunRecord rec = record_from_result(run, scenario, result);
    if (!result.contains("wall_time_s")) {
      rec.wall_time_s = elapsed();
      set_column(rec.columns, "wall_time_s", rec.wall_time_s);
    }
    return rec;
  } catch (const std::exception& e) {
    return record_from_error(run, scenario, e.what(), elapsed());
  } catch (...) {
    return record_from_error(run, scenario, "unknown exception (not derived from std::exception)", elapsed());
  }
}

}  // namespace hexclimb::runner
