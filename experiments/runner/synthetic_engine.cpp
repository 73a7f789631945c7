#include "experiments/runner/synthetic_engine.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <cmath>
#include <thread>

#include <toml++/toml.h>

#include "core/sim/params.hpp"
#include "experiments/runner/hash.hpp"

namespace hexclimb::runner {

namespace {

ParamSet load(const std::string& path, const std::vector<std::string>& overrides) {
  ParamSet p;
  auto real = [&](const char* key, double v, double lo, double hi, const char* unit, const char* doc) {
    p.declare({key, ParamType::Real, v, unit, lo, hi, doc, false, {}});
  };
  real("synthetic.x", 0.5, 0, 1, "-", "first coordinate of the synthetic test engine");
  real("synthetic.y", 0.5, 0, 1, "-", "second coordinate: success above the curve f(x, z)");
  real("synthetic.z", 0.5, 0, 1, "-", "third coordinate (shifts the curve by 0.1 (z - 0.5))");
  real("synthetic.width", 0.0, 0, 1, "-", "width s of the logistic p = logistic((y - f) / s); 0 = noise-free");
  real("synthetic.delay_s", 0.0, 0, 10, "s", "wall-clock sleep per run (tests); no effect on the result");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ": malformed TOML: " + std::string(e.description()));
  }
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key == "engine" || key == "payload") continue;
    if (key != "synthetic" || !v.is_table())
      throw InputError(path + ": key '" + key + "': unknown key of a synthetic scenario (expected engine, [synthetic])");
    for (const auto& [sk, sv] : *v.as_table()) {
      const std::string full = "synthetic." + std::string(sk.str());
      if (!p.has(full)) throw InputError(path + ": key '" + full + "': unknown key (expected x, y, z, width, delay_s)");
      if (auto d = sv.as_floating_point()) p.set(full, d->get(), path);
      else if (auto i = sv.as_integer()) p.set(full, double(i->get()), path);
      else throw InputError(path + ": key '" + full + "': expected a number");
    }
  }
  for (const auto& o : overrides) p.set_from_text(o, "--set");
  return p;
}

// The payload file of a scenario (its key `payload`, relative to the scenario file; "" none).
std::string payload_path(const std::string& scenario_path) {
  try {
    const toml::table root = toml::parse_file(scenario_path);
    const auto* p = root.get("payload");
    if (!p || !p->as_string()) return "";
    std::filesystem::path f(p->as_string()->get());
    if (f.is_relative()) f = std::filesystem::path(scenario_path).parent_path() / f;
    return f.string();
  } catch (...) {
    return "";
  }
}

// Parsed once per file: the runs of a benchmark share it.
const RunJson& payload_of(const std::string& path) {
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<const RunJson>> cache;
  std::lock_guard lk(mu);
  auto& slot = cache[path];
  if (!slot) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot read the synthetic engine's payload file");
    slot = std::make_shared<const RunJson>(RunJson::parse(in));
  }
  return *slot;
}

// Every number of `j` (not of `params`) scaled by 1 ± 10 %, drawn from the seed and the number's
// position; with `variant`, the statics' per-stage values of one of 4 programmes.
void vary(RunJson& j, std::uint64_t seed, std::uint64_t& n) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "params" && it.key() != "per_stage") vary(it.value(), seed, n);
  } else if (j.is_array()) {
    for (auto& e : j) vary(e, seed, n);
  } else if (j.is_number_float()) {
    j = j.get<double>() * (0.9 + 0.2 * unit_interval(counter_hash(seed, "payload", {n++})));
  }
}

}  // namespace

double synthetic_boundary(double x, double z) { return 0.5 + 0.2 * std::sin(2 * M_PI * x) + 0.1 * (z - 0.5); }

bool is_synthetic_scenario(const std::string& path) {
  try {
    const toml::table root = toml::parse_file(path);
    const auto* e = root.get("engine");
    return e && e->as_string() && e->as_string()->get() == "synthetic";
  } catch (...) {
    return false;
  }
}

RunJson synthetic_run(const RunRequest& req) {
  const ParamSet p = load(req.scenario_path, req.overrides);
  const double x = p.real("synthetic.x"), y = p.real("synthetic.y"), z = p.real("synthetic.z");
  const double s = p.real("synthetic.width"), delay = p.real("synthetic.delay_s");
  if (delay > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay));
  const double d = y - synthetic_boundary(x, z);
  const double prob = s > 0 ? 1.0 / (1.0 + std::exp(-d / s)) : (d > 0 ? 1.0 : 0.0);
  const bool ok = unit_interval(counter_hash(req.seed, "synthetic", {})) < prob;
  RunJson r;
  const std::string payload = payload_path(req.scenario_path);
  if (!payload.empty()) {
    // A realistic result (a real run's `sim --json`): its parameters, stage metrics, statics and
    // events, with varied values; the outcome below is the synthetic one.
    r = payload_of(payload);
    r.erase("wall_time_s");
    std::uint64_t n = 0;
    vary(r, req.seed, n);
    const int variant = int(std::floor(4 * x)) % 4;  // one of 4 programmes, by x
    if (r.contains("statics") && r["statics"].is_object() && r["statics"].contains("per_stage"))
      for (auto& st : r["statics"]["per_stage"])
        if (st.contains("min_friction") && st["min_friction"].is_number())
          st["min_friction"] = st["min_friction"].get<double>() * (1 + 0.01 * variant);
  }
  r["scenario"] = req.scenario_path;
  if (payload.empty()) r["manoeuvre"] = "synthetic";
  r["seed"] = req.seed;
  RunJson params = payload.empty() ? RunJson::object() : r["params"];
  for (const auto& decl : p.all()) params[decl.key] = std::get<double>(decl.value);
  r["params"] = params;
  r["status"] = "done";
  r["success"] = ok;
  r["failure_mode"] = ok ? RunJson(nullptr) : RunJson("synthetic");
  r["failure_stage"] = ok ? RunJson(nullptr) : RunJson("synthetic");
  r["failure_time_s"] = ok ? RunJson(nullptr) : RunJson(0.0);
  if (payload.empty()) {
    r["sim_time_s"] = 0.0;
    r["wall_time_s"] = delay;
    r["steps"] = std::int64_t(0);
    r["events"] = RunJson::array();
  } else {
    r["wall_time_s"] = delay;
  }
  return r;
}

std::vector<ParamRow> synthetic_params(const std::string& path, const std::vector<std::string>& overrides) {
  std::vector<ParamRow> rows;
  const ParamSet p = load(path, overrides);
  for (const auto& d : p.all())
    rows.push_back({d.key, to_text(d.value), d.unit, "[" + format_double(d.lo) + ", " + format_double(d.hi) + "]", d.doc});
  return rows;
}

}  // namespace hexclimb::runner
