#include "experiments/runner/record.hpp"

#include <algorithm>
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

bool is_execution_column(const std::string& name) { return name == "wall_time_s" || name == "finished_at"; }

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

namespace {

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

std::string pointer_token(const std::string& key) {  // RFC 6901 escaping
  std::string t;
  for (char ch : key) t += ch == '~' ? std::string("~0") : ch == '/' ? std::string("~1") : std::string(1, ch);
  return t;
}

const char* json_kind(const RunJson& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return "an integer";
    case nlohmann::json::value_t::number_float: return "a real";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "an array";
    default: return "an object";
  }
}

// Whether a JSON scalar fits a column of SQL type `type` without changing (NULL fits any).
bool fits(const RunJson& j, const std::string& type) {
  if (j.is_null()) return true;
  if (type == "INTEGER") return j.is_boolean() || j.is_number_integer();
  if (type == "REAL") return j.is_number();
  if (type == "TEXT") return j.is_string();
  return true;
}

// The result's scalar metric values: scalars at depth 1 (max_u_over_umax) and 2
// (slip.total_m), elements of primitive arrays at depth 1 or 2 (slip.per_foot_m), by
// JSON pointer, each placed in its metric column.  Not metrics: non_metric_keys(),
// per-stage keys (stage_metrics), per_joint arrays (torque_peaks; work_j.per_joint
// stays in result_json), objects and arrays deeper than that (result_json only).
void place_metrics(const RunJson& j, const std::string& pointer, const std::string& last_key, int depth,
                   std::vector<SqlValue>& values, std::vector<std::string>& violations) {
  auto place = [&](const std::string& p, const RunJson& v) {
    const int i = metric_column_at(p);
    if (i < 0) {
      violations.push_back("result value at " + p + " (" + json_kind(v) +
                           ") has no column in table runs: add it to metric_columns() in experiments/runner/columns.cpp");
      return;
    }
    const RunColumn& c = metric_columns()[std::size_t(i)];
    if (!fits(v, c.type)) {
      violations.push_back("result value at " + p + " is " + json_kind(v) + ", but column " + c.name + " is " + c.type);
      return;
    }
    values[std::size_t(i)] = from_json(v);
  };
  if (j.is_object()) {
    if (depth >= 2) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (depth == 0 && (non_metric_keys().count(it.key()) || is_per_stage_key(it.key(), it.value()) ||
                         stage_keys_with_own_table().count(it.key())))
        continue;
      place_metrics(it.value(), pointer + "/" + pointer_token(it.key()), it.key(), depth + 1, values, violations);
    }
  } else if (j.is_array()) {
    if (last_key == "per_joint") return;
    for (std::size_t i = 0; i < j.size(); ++i)
      if (j[i].is_primitive()) place(pointer + "/" + std::to_string(i), j[i]);
  } else {
    place(pointer, j);
  }
}

// Rows of table stage_metrics from the per-stage keys: stage_X: {stage: v} gives metric X,
// stage_X: {stage: {y: v}} metric X_y, a primitive array v: X_1 … X_n.  A stage's index
// is the position of its name's first appearance among the per-stage keys' stages
// (experiments/run.cpp emits the reached stages in programme order, one entry per name).
// The rows are in document order: the order of the leaves of the result's per-stage keys.
void stage_rows(const RunJson& phys, std::vector<StageMetricRow>& rows, std::vector<std::string>& violations) {
  std::vector<std::string> order;
  auto index_of = [&](const std::string& stage) {
    auto it = std::find(order.begin(), order.end(), stage);
    if (it != order.end()) return std::int64_t(it - order.begin());
    order.push_back(stage);
    return std::int64_t(order.size() - 1);
  };
  std::set<std::pair<std::int64_t, std::string>> seen;
  for (auto it = phys.begin(); it != phys.end(); ++it) {
    if (!is_per_stage_key(it.key(), it.value())) continue;
    const std::string base = sanitize(it.key().substr(6));
    for (auto st = it.value().begin(); st != it.value().end(); ++st) {
      const std::int64_t idx = index_of(st.key());
      const std::string where = "/" + pointer_token(it.key()) + "/" + pointer_token(st.key());
      auto add = [&](const std::string& metric, const RunJson& v, const std::string& p) {
        if (!(v.is_number() || v.is_boolean() || v.is_null())) {
          violations.push_back("per-stage result value at " + p + " is " + json_kind(v) +
                               "; stage_metrics holds numbers (a table of its own: stage_keys_with_own_table())");
          return;
        }
        if (!seen.insert({idx, metric}).second) {
          violations.push_back("per-stage result value at " + p + " repeats metric " + metric + " of stage " + st.key());
          return;
        }
        rows.push_back({idx, st.key(), metric, from_json(v)});
      };
      auto add_value = [&](const std::string& metric, const RunJson& v, const std::string& p) {
        if (v.is_array()) {
          for (std::size_t i = 0; i < v.size(); ++i) add(metric + "_" + std::to_string(i + 1), v[i], p + "/" + std::to_string(i));
        } else {
          add(metric, v, p);
        }
      };
      if (st.value().is_object()) {
        for (auto m = st.value().begin(); m != st.value().end(); ++m)
          add_value(base + "_" + sanitize(m.key()), m.value(), where + "/" + pointer_token(m.key()));
      } else {
        add_value(base, st.value(), where);
      }
    }
  }
}

void add_metric_columns(std::vector<Column>& cols, std::vector<SqlValue> values) {
  const auto& list = metric_columns();
  values.resize(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) cols.push_back({list[i].name, std::move(values[i])});
}

std::vector<Column> common_columns(const PlannedRun& run, const std::string& scenario) {
  nlohmann::json ov = run.overrides;
  return {{"run_index", std::int64_t(run.run_index)},
          {"point", std::int64_t(run.point)},
          {"replicate", std::int64_t(run.replicate)},
          {"adaptive_round", run.adaptive_round ? SqlValue(*run.adaptive_round) : SqlValue{}},
          {"scenario", scenario},
          {"manoeuvre", std::monostate{}},
          {"seed", std::int64_t(run.seed)},
          {"overrides", ov.dump()},
          {"parent", run.parent.empty() ? SqlValue{} : SqlValue{run.parent}}};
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

void stage_metric_leaves(const RunJson& phys, std::vector<StageMetricRow>& rows, std::vector<std::string>& violations) {
  stage_rows(phys, rows, violations);
}

std::vector<StageMetricRow> sorted_stage_metrics(std::vector<StageMetricRow> rows) {
  std::sort(rows.begin(), rows.end(), [](const StageMetricRow& a, const StageMetricRow& b) {
    return a.stage_index != b.stage_index ? a.stage_index < b.stage_index : a.metric < b.metric;
  });
  return rows;
}

std::vector<SqlValue> metric_values(const RunJson& phys) {
  std::vector<SqlValue> values(metric_columns().size());
  std::vector<std::string> violations;
  place_metrics(phys, "", "", 0, values, violations);
  return values;
}

std::vector<StageStaticRow> stage_static_rows(const RunJson& phys) {
  std::vector<StageStaticRow> out;
  if (phys.contains("statics") && phys["statics"].is_object() && phys["statics"].contains("per_stage") &&
      phys["statics"]["per_stage"].is_array()) {
    const RunJson& ps = phys["statics"]["per_stage"];
    for (std::size_t i = 0; i < ps.size(); ++i)
      out.push_back({std::int64_t(i), ps[i].value("stage", std::string()), member(ps[i], "min_friction"),
                     member(ps[i], "time_s"), member(ps[i], "binding")});
  }
  return out;
}

RunRecord record_from_result(const PlannedRun& run, const std::string& scenario, const RunJson& result) {
  RunRecord rec;
  rec.key = run.key;
  auto phys_ptr = std::make_shared<RunJson>(physical_part(result));
  RunJson& phys = *phys_ptr;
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
  std::vector<SqlValue> metrics(metric_columns().size());
  place_metrics(phys, "", "", 0, metrics, rec.schema_violations);
  add_metric_columns(rec.columns, std::move(metrics));
  add_params(rec.columns, run);
  rec.result = phys_ptr;
  stage_rows(phys, rec.stage_leaves, rec.schema_violations);
  rec.stage_metrics = sorted_stage_metrics(rec.stage_leaves);
  rec.stage_statics = stage_static_rows(phys);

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
  add_metric_columns(rec.columns, {});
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
