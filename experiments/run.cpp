#include "experiments/run.hpp"

#include <chrono>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <mutex>
#include <unordered_map>

#include "core/sim/programme_check.hpp"
#include "core/sim/step_bound.hpp"
#include "core/sim/simulate.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {

namespace {

nlohmann::ordered_json param_json(const ParamValue& v) {
  struct V {
    nlohmann::ordered_json operator()(std::monostate) const { return nullptr; }
    nlohmann::ordered_json operator()(double d) const { return d; }
    nlohmann::ordered_json operator()(std::int64_t i) const { return i; }
    nlohmann::ordered_json operator()(bool b) const { return b; }
    nlohmann::ordered_json operator()(const std::string& s) const { return s; }
    nlohmann::ordered_json operator()(const Vec3Value& a) const { return nlohmann::ordered_json::array({a[0], a[1], a[2]}); }
  };
  return std::visit(V{}, v);
}

template <std::size_t N>
nlohmann::ordered_json arr(const std::array<double, N>& a, double scale = 1.0) {
  auto j = nlohmann::ordered_json::array();
  for (double x : a) j.push_back(x * scale);
  return j;
}

nlohmann::ordered_json class_peaks(const std::array<double, kJoints>& per_joint, double scale) {
  std::array<double, 3> c{0, 0, 0};
  for (int j = 0; j < kJoints; ++j) c[j % 3] = std::max(c[j % 3], per_joint[j]);
  nlohmann::ordered_json o;
  o["alpha"] = c[0] * scale;
  o["beta"] = c[1] * scale;
  o["gamma"] = c[2] * scale;
  o["per_joint"] = arr(per_joint, scale);
  return o;
}

nlohmann::ordered_json nullable(const std::string& s) { return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s); }

RunJson to_json(const LoadedScenario& sc, std::uint64_t seed, const SimResult& r, double wall_s,
                const ProgrammeStatics& statics) {
  RunJson j;
  j["scenario"] = sc.path;
  j["manoeuvre"] = sc.manoeuvre;
  j["seed"] = seed;
  nlohmann::ordered_json params;
  for (const ParamDecl& d : sc.params.all()) params[d.key] = param_json(d.value);
  j["params"] = params;
  j["status"] = r.status;
  j["success"] = r.success;
  j["failure_mode"] = nullable(r.failure_mode);
  j["failure_stage"] = nullable(r.failure_stage);
  j["failure_time_s"] = r.failure_mode.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.failure_time_s);
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = wall_s;
  j["steps"] = r.steps;
  j["collision_checks"] = r.collision_checks;
  j["body_initial"] = {{"x", r.body_initial.x()}, {"y", r.body_initial.y()}, {"z", r.body_initial.z()}};
  j["body_final"] = {{"x", r.body_final.x()}, {"y", r.body_final.y()}, {"z", r.body_final.z()}};
  j["tracking"] = {{"pos_rms_m", r.track_pos_rms_m}, {"pos_max_m", r.track_pos_max_m}, {"angle_max_deg", r.track_angle_max_deg}};
  j["slip"] = {{"total_m", r.slip_total_m},
               {"events", r.slip_events},
               {"peak_speed_mps", r.slip_peak_speed_mps},
               {"peak_utilization", r.peak_utilization},
               {"per_foot_m", arr(r.slip_per_foot_m)}};
  j["torque_peak_nm"] = class_peaks(r.torque_peak_nm, 1.0);
  j["torque_peak_norm"] = class_peaks(r.torque_peak_nm, 1.0 / r.torque_norm_nm);
  j["torque_norm_nm"] = r.torque_norm_nm;
  double sat = 0, work = 0;
  for (int k = 0; k < kJoints; ++k) {
    sat += r.saturation_s[k];
    work += r.work_j[k];
  }
  j["saturation_s"] = {{"total", sat}, {"per_joint", arr(r.saturation_s)}};
  j["work_j"] = {{"total", work}, {"per_joint", arr(r.work_j)}};
  j["max_u_over_umax"] = r.max_abs_u_over_umax;
  // Per stage name (stages of one name, e.g. the climbing cycles, are merged by maximum).
  nlohmann::ordered_json stages = nlohmann::ordered_json::object(), stage_slip = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < r.stage_names.size(); ++k) {
    const auto& p = r.stage_torque_peak_nm[k];
    if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;  // stage not reached
    const std::string& name = r.stage_names[k];
    const bool first = !stages.contains(name);
    nlohmann::ordered_json& e = stages[name];
    for (int c = 0; c < 3; ++c) {
      const char* n = c == 0 ? "alpha" : c == 1 ? "beta" : "gamma";
      const double v = p[c] / r.torque_norm_nm;
      e[n] = first ? v : std::max(e[n].get<double>(), v);
    }
    double slip = 0;
    for (double x : r.stage_stance_slip_m[k]) slip = std::max(slip, x);
    stage_slip[name] = first ? slip : std::max(stage_slip[name].get<double>(), slip);
  }
  j["stage_torque_peak_norm"] = stages;
  j["stage_stance_slip_max_m"] = stage_slip;
  {  // The balance pole, per stage in which its law ran (the beam; absent elsewhere).
    nlohmann::ordered_json bal = nlohmann::ordered_json::object();
    for (std::size_t k = 0; k < r.stage_names.size() && k < r.stage_balance.size(); ++k) {
      const SimResult::StageBalance& b = r.stage_balance[k];
      if (!(b.law_s > 0)) continue;
      const std::string& name = r.stage_names[k];
      const bool first = !bal.contains(name);
      nlohmann::ordered_json& e = bal[name];
      auto put = [&](const char* key, double v) { e[key] = first ? v : std::max(e[key].get<double>(), v); };
      put("law_s", b.law_s);
      put("torque_peak_nm", b.torque_peak_nm);
      put("xi_peak_m", b.xi_peak_m);
      put("beta_peak_rad", b.beta_peak_rad);
    }
    if (!bal.empty()) j["stage_balance"] = bal;
  }
  {
    double fz = 0;
    for (const auto& f : r.final_force_n) fz += f.z();
    j["final_contact_force_z_n"] = fz;
  }
  {
    auto fc = nlohmann::ordered_json::array();
    for (int l = 0; l < kLegs; ++l) {
      const auto& c = r.final_contacts[l];
      fc.push_back({{"leg", l + 1},
                    {"surface", nullable(c.surface)},
                    {"normal_n", {c.normal_n.x(), c.normal_n.y(), c.normal_n.z()}},
                    {"friction_n", {c.friction_n.x(), c.friction_n.y(), c.friction_n.z()}}});
    }
    j["final_contacts"] = fc;
  }
  auto ev = nlohmann::ordered_json::array();
  for (const Event& e : r.events)
    ev.push_back({{"t", e.t},
                  {"kind", e.kind},
                  {"stage", e.stage},
                  {"leg", e.leg == 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(e.leg)},
                  {"link", nullable(e.link)},
                  {"detail", e.detail}});
  j["events"] = ev;
  j["statics"] = statics_json(statics);
  if (sc.model.ledge) j["ledge"] = {{"delta_a", sc.model.ledge->delta_a}, {"variant", sc.model.ledge->variant}};
  // A run of a designed geometry names its design (a sweep's runs.design, table designs).
  if (sc.params.has("design.digest") && !sc.params.string("design.digest").empty())
    j["design"] = {{"digest", sc.params.string("design.digest")}};
  return j;
}

nlohmann::ordered_json friction_or_null(double mu) {
  return std::isfinite(mu) ? nlohmann::ordered_json(mu) : nlohmann::ordered_json(nullptr);
}

/// The process-wide cache of programme statics (see programme_statics_cached).
struct StaticsCache {
  static constexpr std::size_t kCapacity = 64;  ///< distinct programmes kept (oldest dropped first)
  std::mutex mutex;
  std::unordered_map<std::string, std::shared_ptr<const ProgrammeStatics>> map;
  std::deque<std::string> order;
  StaticsCacheStats stats;
};
StaticsCache& statics_cache() {
  static StaticsCache c;
  return c;
}
bool statics_cache_enabled() {
  static const bool on = [] {
    const char* e = std::getenv("HEXCLIMB_STATICS_CACHE");
    return !(e && std::string(e) == "0");
  }();
  return on;
}

}  // namespace

RunJson statics_json(const ProgrammeStatics& s) {
  nlohmann::ordered_json j;
  j["min_friction"] = friction_or_null(s.min_friction);
  j["reason"] = s.reason;
  auto stages = nlohmann::ordered_json::array();
  for (const StageStatics& st : s.stages)
    stages.push_back({{"stage", st.name},
                      {"min_friction", friction_or_null(st.min_friction)},
                      {"time_s", std::isfinite(st.time_s) ? nlohmann::ordered_json(st.time_s) : nlohmann::ordered_json(nullptr)},
                      {"binding", st.binding}});
  j["per_stage"] = stages;
  return j;
}

ProgrammeStatics unbuilt_statics(const Unbuildable& u) {
  ProgrammeStatics s;
  s.min_friction = NAN;
  s.reason = "no stances: the programme cannot be built (unreachable at stage " + u.stage + ")";
  return s;
}

std::shared_ptr<const ProgrammeStatics> programme_statics_cached(const Model& model) {
  if (!statics_cache_enabled()) return std::make_shared<const ProgrammeStatics>(programme_statics(statics_input(model)));
  const std::string key = statics_key(model);
  StaticsCache& c = statics_cache();
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    auto it = c.map.find(key);
    if (it != c.map.end()) {
      ++c.stats.hits;
      return it->second;
    }
    ++c.stats.misses;
  }
  // Computed outside the lock; two threads may both compute one programme, with the same result.
  auto result = std::make_shared<const ProgrammeStatics>(programme_statics(statics_input(model)));
  std::lock_guard<std::mutex> lock(c.mutex);
  if (c.map.emplace(key, result).second) {
    c.order.push_back(key);
    if (c.order.size() > StaticsCache::kCapacity) {
      c.map.erase(c.order.front());
      c.order.pop_front();
    }
  }
  return result;
}

StaticsCacheStats statics_cache_stats() {
  std::lock_guard<std::mutex> lock(statics_cache().mutex);
  return statics_cache().stats;
}

void statics_cache_clear() {
  StaticsCache& c = statics_cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  c.map.clear();
  c.order.clear();
  c.stats = {};
}

namespace {
RunJson run_and_record(const RunRequest& req, ViewRun* view) {
  const auto wall0 = std::chrono::steady_clock::now();
  LoadedScenario sc = load_scenario(req.scenario_path, req.overrides);
  std::ofstream trace;
  SimOptions opts;
  opts.seed = req.seed;
  opts.wall_limit_s = req.wall_limit_s;
  if (!req.trace_path.empty()) {
    trace.open(req.trace_path);
    if (!trace) throw InputError(req.trace_path + ": cannot write the trace file");
    opts.trace = &trace;
  }
  if (view) {
    view->frames.clear();
    opts.frames = &view->frames;
    opts.frame_hz = 1e12;  // every step: simulate() samples when t >= the next sample time
  }
  const SimResult r = simulate(sc.model, opts);
  // A programme that could not be built has no statics to bound it (only the stages before its stop).
  const std::shared_ptr<const ProgrammeStatics> statics =
      sc.model.unbuildable ? std::make_shared<const ProgrammeStatics>(unbuilt_statics(*sc.model.unbuildable))
                           : programme_statics_cached(sc.model);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  RunJson j = to_json(sc, req.seed, r, wall, *statics);
  if (view) {
    view->result = r;
    view->scenario = std::move(sc);
  }
  return j;
}
}  // namespace

RunJson run_scenario(const RunRequest& req) { return run_and_record(req, nullptr); }
RunJson run_scenario_with_frames(const RunRequest& req, ViewRun& view) { return run_and_record(req, &view); }

namespace {
std::string range_text(const ParamDecl& d) {
  std::string range;
  if (d.type == ParamType::Real || d.type == ParamType::Int || d.type == ParamType::Vec3)
    range = "[" + format_double(d.lo) + ", " + format_double(d.hi) + "]";
  else if (!d.choices.empty())
    for (auto& c : d.choices) range += (range.empty() ? "" : "|") + c;
  return range;
}
}  // namespace

std::vector<ParamRow> list_param_keys(const std::string& path, const std::vector<std::string>& overrides) {
  const ScenarioKeys k = load_params(path, overrides);
  std::vector<ParamRow> rows;
  for (const ParamDecl& d : k.params.all()) rows.push_back({d.key, to_text(d.value), d.unit, range_text(d), d.doc});
  return rows;
}

std::vector<ParamRow> list_params(const std::string& path, const std::vector<std::string>& overrides) {
  LoadedScenario sc = load_scenario(path, overrides);
  std::vector<ParamRow> rows;
  for (const ParamDecl& d : sc.params.all()) rows.push_back({d.key, to_text(d.value), d.unit, range_text(d), d.doc});
  return rows;
}

RunJson list_params_json(const std::string& path, const std::vector<std::string>& overrides) {
  LoadedScenario sc = load_scenario(path, overrides);
  RunJson j = RunJson::object();
  for (const ParamDecl& d : sc.params.all()) {
    RunJson& row = j[d.key];
    row["value"] = param_json(d.value);
    row["type"] = type_name(d.type);
    row["unit"] = d.unit;
    row["range"] = range_text(d);
    row["description"] = d.doc;
  }
  return j;
}

std::vector<StageCheckRow> check_scenario(const std::string& path, const std::vector<std::string>& overrides,
                                          double sample_s, const std::string& trace_csv, CheckStep* step) {
  if (!(sample_s > 0)) throw InputError("--sample must be a positive time in seconds");
  LoadedScenario sc = load_scenario(path, overrides);
  if (step) {
    const StepBound b = step_bound(sc.model, true);
    *step = {sc.model.sim.dt_s, b.allowed_s, b.worst_stage,
             sc.model.unbuildable ? sc.model.unbuildable->stage + ": " + sc.model.unbuildable->detail : ""};
  }
  std::vector<StageCheckRow> rows;
  std::ofstream trace;
  if (!trace_csv.empty()) {
    trace.open(trace_csv);
    if (!trace) throw InputError("cannot write the check trace '" + trace_csv + "'");
  }
  for (const StageCheck& c : check_programme(sc.model, sample_s, trace_csv.empty() ? nullptr : &trace)) {
    if (c.samples == 0) continue;
    StageCheckRow* row = nullptr;
    for (auto& r : rows)
      if (r.stage == c.name) row = &r;
    if (!row) {
      rows.push_back({c.name, 0, 0, 0, 1e9, 0, 1e9, "", 0, 0, "", NAN});
      row = &rows.back();
    }
    row->samples += c.samples;
    row->unreachable += c.unreachable;
    row->joint_limit += c.joint_limit;
    row->min_reach_margin_m = std::min(row->min_reach_margin_m, c.min_reach_margin_m);
    row->max_abs_alpha_deg = std::max(row->max_abs_alpha_deg, c.max_abs_alpha_rad * 180 / M_PI);
    if (c.min_clearance_m < row->min_clearance_m) {
      row->min_clearance_m = c.min_clearance_m;
      row->closest = c.closest;
      row->closest_t = c.closest_t;
    }
    if (row->worst_stop.empty()) row->worst_stop = c.worst_stop;
    row->max_joint_jump_deg = std::max(row->max_joint_jump_deg, c.max_joint_jump_deg);
    if (!(row->min_friction >= c.min_friction)) row->min_friction = c.min_friction;  // NaN-aware maximum
    if (c.min_axis_m < row->min_axis_m) {
      row->min_axis_m = c.min_axis_m;
      row->axis_leg = c.axis_leg;
    }
    if (c.max_support_gap_m > row->max_support_gap_m) {
      row->max_support_gap_m = c.max_support_gap_m;
      row->gap_leg = c.gap_leg;
    }
  }
  return rows;
}

ProgrammeStatics statics_scenario(const std::string& path, const std::vector<std::string>& overrides, double sample_s,
                                  const std::string& csv, double torque_share) {
  if (!(sample_s > 0)) throw InputError("--sample-s must be a positive time in seconds");
  if (!(torque_share > 0 && torque_share <= 1))
    throw InputError("--torque-share must lie in (0, 1], got " + format_double(torque_share));
  LoadedScenario sc = load_scenario(path, overrides);
  for (DriveParams& d : sc.model.drives.cls) d.u_max *= torque_share;
  ProgrammeStaticsOptions opts;
  opts.sample_s = sample_s;
  const StaticsInput in = statics_input(sc.model, opts);
  if (!csv.empty()) {
    std::ofstream out(csv);
    if (!out) throw InputError("cannot write the statics CSV '" + csv + "'");
    out << "t_s,stage,min_friction,standing,reason\n";
    const std::vector<SampleStatics> per = sample_statics(in);
    for (std::size_t k = 0; k < per.size(); ++k) {
      const StaticsSample& s = in.stances.samples[k];
      out << format_double(s.t_s) << "," << in.stage_names[s.stage] << ","
          << (std::isfinite(per[k].min_friction) ? format_double(per[k].min_friction) : std::string("inf")) << ","
          << standing_feet(s.stance) << ",\"" << per[k].reason << "\"\n";
    }
  }
  return programme_statics(in);
}

RunJson physical_part(const RunJson& r) {
  RunJson out = r;
  out.erase("wall_time_s");
  return out;
}

}  // namespace hexclimb
