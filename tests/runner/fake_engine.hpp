#pragma once
// A cheap, deterministic stand-in for run_scenario/list_params, so the runner's
// logic is tested without physics.  Keys: fake.a (real), fake.b (real), fake.mode
// (string: "ok" | "throw" | "abort").  The result is a pure function of (a, b, seed).
//
// Like the real engine, a run that fails produces fewer metrics than one that
// succeeds: it has no body_final / tracking, and per-stage values only for the
// stages it reached ("settle", "stage.1"; a success also "stage.2", "hold").  So the
// set of metrics in a result depends on the run, as with the real programmes.
#include <cmath>

#include "core/sim/params.hpp"
#include "experiments/runner/plan.hpp"

namespace hexclimb::test {

inline ParamSet fake_params(const std::vector<std::string>& overrides) {
  ParamSet p;
  p.declare({"fake.a", ParamType::Real, 0.5, "-", 0.0, 10.0, "a", false, {}});
  p.declare({"fake.b", ParamType::Real, 1.0, "m", 0.001, 100.0, "b", false, {}});
  p.declare({"fake.mode", ParamType::String, std::string("ok"), "-", 0, 0, "mode", false, {"ok", "throw", "abort"}});
  for (const auto& o : overrides) p.set_from_text(o, "--set");
  return p;
}

inline runner::Engine fake_engine() {
  runner::Engine e;
  e.resolve = [](const std::string&, const std::vector<std::string>& overrides) {
    std::vector<ParamRow> rows;
    ParamSet p = fake_params(overrides);
    for (const auto& d : p.all()) {  // range text as list_params() writes it
      std::string range;
      if (d.type == ParamType::Real) range = "[" + format_double(d.lo) + ", " + format_double(d.hi) + "]";
      for (const auto& c : d.choices) range += (range.empty() ? "" : "|") + c;
      rows.push_back({d.key, to_text(d.value), d.unit, range, d.doc});
    }
    return rows;
  };
  e.run = [](const RunRequest& req) {
    ParamSet p = fake_params(req.overrides);
    const double a = p.real("fake.a"), b = p.real("fake.b");
    if (p.string("fake.mode") == "throw" && a > 0.5) throw std::runtime_error("fake failure at a = " + format_double(a));
    const double noise = double(req.seed % 1000) * 1e-6;
    const bool ok = a * b < 1.0;
    RunJson r;
    r["scenario"] = req.scenario_path;
    r["manoeuvre"] = "fake";
    r["seed"] = req.seed;
    r["status"] = p.string("fake.mode") == "abort" && a > 0.5 ? "aborted" : "done";
    r["success"] = ok;
    r["failure_mode"] = ok ? RunJson(nullptr) : RunJson(a > 1.0 ? "slip" : "fall");
    r["failure_stage"] = ok ? RunJson(nullptr) : RunJson("stage.1");
    r["failure_time_s"] = ok ? RunJson(nullptr) : RunJson(a * 0.1);
    r["sim_time_s"] = 1.0 + a;
    r["wall_time_s"] = 0.001;
    r["steps"] = std::int64_t(1000 + 10 * a);
    if (ok) {  // only a run that got to the end has a final pose and a tracking error
      r["body_final"] = {{"x", a}, {"y", b}, {"z", 0.1 + noise}};
      r["tracking"] = {{"pos_rms_m", 0.01 * a}};
    }
    r["slip"] = {{"total_m", std::sin(a) * b + noise}, {"per_foot_m", {a, b, a * b, 0.0, 1.0, 2.0}}};
    RunJson per_joint = RunJson::array();
    for (int j = 0; j < 18; ++j) per_joint.push_back(std::cos(a + j) * b);
    r["torque_peak_nm"] = {{"alpha", a}, {"per_joint", per_joint}};
    r["torque_peak_norm"] = {{"alpha", a / 50}, {"per_joint", per_joint}};
    r["saturation_s"] = {{"total", 0.0}, {"per_joint", per_joint}};
    // Per stage name, in programme order, only the stages reached (as experiments/run.cpp).
    RunJson stage_peaks = RunJson::object(), stage_slip = RunJson::object();
    const std::vector<std::string> reached =
        ok ? std::vector<std::string>{"settle", "stage.1", "stage.2", "hold"} : std::vector<std::string>{"settle", "stage.1"};
    for (std::size_t s = 0; s < reached.size(); ++s) {
      const double k = double(s + 1);
      stage_peaks[reached[s]] = {{"alpha", a / 50 * k}, {"beta", b / 50 * k}, {"gamma", (a + b) / 100 * k}};
      stage_slip[reached[s]] = 0.001 * k * a + noise;
    }
    r["stage_torque_peak_norm"] = stage_peaks;
    r["stage_stance_slip_max_m"] = stage_slip;
    r["events"] = RunJson::array();
    if (!ok) r["events"].push_back({{"t", a * 0.1}, {"kind", "slip"}, {"stage", "stage.1"}, {"leg", 2}, {"link", nullptr},
                                    {"detail", "fake"}});
    return r;
  };
  return e;
}

}  // namespace hexclimb::test
