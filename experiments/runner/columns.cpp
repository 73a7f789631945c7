#include "experiments/runner/columns.hpp"

#include <algorithm>
#include <unordered_map>

namespace hexclimb::runner {

const std::vector<RunColumn>& fixed_columns() {
  static const std::vector<RunColumn> cols{
      {"key", "TEXT", "PRIMARY KEY", ""},
      {"sweep", "INTEGER", "NOT NULL REFERENCES sweeps(id)", ""},
      {"run_index", "INTEGER", "NOT NULL", ""},
      {"point", "INTEGER", "NOT NULL", ""},
      {"replicate", "INTEGER", "NOT NULL", ""},
      {"adaptive_round", "INTEGER", "", ""},
      {"scenario", "TEXT", "NOT NULL", ""},
      {"manoeuvre", "TEXT", "", ""},
      {"seed", "INTEGER", "NOT NULL", ""},
      {"overrides", "TEXT", "NOT NULL", ""},
      {"parent", "TEXT", "", ""},
      {"status", "TEXT", "NOT NULL CHECK (status IN ('done', 'error', 'aborted'))", ""},
      {"success", "INTEGER", "", ""},
      {"failure_mode", "TEXT", "", ""},
      {"failure_stage", "TEXT", "", ""},
      {"failure_time_s", "REAL", "", ""},
      {"error", "TEXT", "", ""},
      {"sim_time_s", "REAL", "", ""},
      {"wall_time_s", "REAL", "", ""},
      {"steps", "INTEGER", "", ""},
      {"digest", "TEXT", "NOT NULL", ""},
      {"result_json", "TEXT", "", ""},
      {"finished_at", "TEXT", "NOT NULL", ""}};
  return cols;
}

// The metric columns: name, SQL type, JSON pointer into the result of `hexclimb sim --json`
// (experiments/run.cpp), in the order the result emits them.
//
// Adding a metric: append it here (a column name not starting with p_, documented in
// analysis/SCHEMA.md, whose test checks the two agree) and bump kSchemaVersion
// (store.hpp) — a database of the previous version lacks the column. A run whose
// result lacks one stores NULL: ledge_delta_a and ledge_variant (ledge.delta_a,
// ledge.variant) are set by pole_ledge runs only.
const std::vector<RunColumn>& metric_columns() {
  static const std::vector<RunColumn> cols = [] {
    std::vector<RunColumn> c;
    auto add = [&](const std::string& name, const std::string& type, const std::string& pointer) {
      c.push_back({name, type, "", pointer});
    };
    add("collision_checks", "INTEGER", "/collision_checks");
    add("body_initial_x", "REAL", "/body_initial/x");
    add("body_initial_y", "REAL", "/body_initial/y");
    add("body_initial_z", "REAL", "/body_initial/z");
    add("body_final_x", "REAL", "/body_final/x");
    add("body_final_y", "REAL", "/body_final/y");
    add("body_final_z", "REAL", "/body_final/z");
    add("tracking_pos_rms_m", "REAL", "/tracking/pos_rms_m");
    add("tracking_pos_max_m", "REAL", "/tracking/pos_max_m");
    add("tracking_angle_max_deg", "REAL", "/tracking/angle_max_deg");
    add("slip_total_m", "REAL", "/slip/total_m");
    add("slip_events", "INTEGER", "/slip/events");
    add("slip_peak_speed_mps", "REAL", "/slip/peak_speed_mps");
    add("slip_peak_utilization", "REAL", "/slip/peak_utilization");
    for (int leg = 1; leg <= 6; ++leg)
      add("slip_per_foot_m_" + std::to_string(leg), "REAL", "/slip/per_foot_m/" + std::to_string(leg - 1));
    for (const char* group : {"torque_peak_nm", "torque_peak_norm"})
      for (const char* cls : {"alpha", "beta", "gamma"})
        add(std::string(group) + "_" + cls, "REAL", std::string("/") + group + "/" + cls);
    add("torque_norm_nm", "REAL", "/torque_norm_nm");
    add("saturation_s_total", "REAL", "/saturation_s/total");
    add("work_j_total", "REAL", "/work_j/total");
    add("max_u_over_umax", "REAL", "/max_u_over_umax");
    add("final_contact_force_z_n", "REAL", "/final_contact_force_z_n");
    // Statics (minimum friction coefficient the programme needs; per stage: its own table).
    add("static_min_friction", "REAL", "/statics/min_friction");
    add("static_reason", "TEXT", "/statics/reason");
    // Ledge facts.
    add("ledge_delta_a", "REAL", "/ledge/delta_a");
    add("ledge_variant", "TEXT", "/ledge/variant");
    // The design of the run's geometry (table designs; schema version 6): NULL when not designed.
    add("design", "TEXT", "/design/digest");
    return c;
  }();
  return cols;
}

int metric_column_at(const std::string& pointer) {
  static const std::unordered_map<std::string, int> index = [] {
    std::unordered_map<std::string, int> m;
    const auto& cols = metric_columns();
    for (std::size_t i = 0; i < cols.size(); ++i) m.emplace(cols[i].json, int(i));
    return m;
  }();
  auto it = index.find(pointer);
  return it == index.end() ? -1 : it->second;
}

std::string runs_table_sql() {
  std::string sql = "CREATE TABLE runs (";
  bool first = true;
  for (const auto* list : {&fixed_columns(), &metric_columns()})
    for (const auto& c : *list) {
      sql += (first ? "\n  " : ",\n  ") + c.name + " " + c.type + (c.constraints.empty() ? "" : " " + c.constraints);
      first = false;
    }
  return sql + "\n);\n";
}

const std::set<std::string>& non_metric_keys() {
  static const std::set<std::string> k{"scenario", "manoeuvre", "seed", "params", "status", "success",
                                       "failure_mode", "failure_stage", "failure_time_s", "sim_time_s",
                                       "wall_time_s", "realtime_factor", "steps", "events", "error"};
  return k;
}

// A per-stage result key whose values go to a table of its own (e.g. a future
// stage_statics → table stage_statics(key, stage_index, stage, …)) is listed here; its
// writer, merge, load_run and verify then handle that table like torque_peaks.
const std::set<std::string>& stage_keys_with_own_table() {
  static const std::set<std::string> k{};
  return k;
}

bool is_per_stage_key(const std::string& key, const RunJson& value) {
  return key.rfind("stage_", 0) == 0 && value.is_object() && !stage_keys_with_own_table().count(key);
}

std::string param_column(const std::string& key) {
  std::string c = "p_";
  for (char ch : key) c += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return c;
}

namespace {
const char* value_type(const ParamValue& v) {
  struct V {
    const char* operator()(std::monostate) const { return ""; }
    const char* operator()(double) const { return "REAL"; }
    const char* operator()(std::int64_t) const { return "INTEGER"; }
    const char* operator()(bool) const { return "INTEGER"; }
    const char* operator()(const std::string&) const { return "TEXT"; }
    const char* operator()(const Vec3Value&) const { return "TEXT"; }
  };
  return std::visit(V{}, v);
}
}  // namespace

std::vector<ParamColumn> param_columns(const SweepSpec& spec) {
  std::vector<ParamColumn> out;
  for (const auto& ax : spec.grid) {
    std::set<std::string> types;
    for (const auto& v : ax.values) types.insert(value_type(v));
    std::string type = types.size() == 1 ? *types.begin() : "";
    if (types == std::set<std::string>{"INTEGER", "REAL"}) type = "REAL";
    out.push_back({ax.key, param_column(ax.key), type});
  }
  for (const auto& r : spec.ranges) out.push_back({r.key, param_column(r.key), "REAL"});
  std::sort(out.begin(), out.end(), [](const ParamColumn& a, const ParamColumn& b) { return a.name < b.name; });
  for (std::size_t i = 1; i < out.size(); ++i)
    if (out[i].name == out[i - 1].name)
      throw InputError(spec.source + ": varied keys '" + out[i - 1].key + "' and '" + out[i].key +
                       "' both map to column " + out[i].name + " of table runs (non-alphanumerics become '_')");
  return out;
}

}  // namespace hexclimb::runner
